// The scene-to-Simulator pieces that do not depend on the Simulator's policies (io/configure.hpp).
#include "femdem/io/configure.hpp"

#include "femdem/io/gmsh.hpp"
#include "femdem/material/linear_elastic.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"
#include "femdem/mesh/crack.hpp"
#include "femdem/simulator_options.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

namespace femdem::io {

bool face_contact_wanted(const Scene& sc) {
  if (!sc.contact || !sc.mesh_file) return false;  // (a block of no elements has no faces to touch)
  return sc.contact->face_contact.value_or(face_contact_by_default(true, !sc.cracks.empty(), sc.conversion_rule != "none"));
}

Real steps_per_collision(const Scene& sc) {
  if (sc.contact && sc.contact->steps_per_collision >= 0) return sc.contact->steps_per_collision;
  return sc.damping == "local" && sc.damp_particles ? 0 : -1;
}

template <int Dim>
Mesh<Dim> scene_mesh(const Scene& sc, const std::filesystem::path& work_dir) {
  if (!sc.mesh_file) return MeshBuilder<Dim>().build();
  const std::filesystem::path& f = *sc.mesh_file;
  Mesh<Dim> mesh = [&] {
    if (f.extension() != ".geo") return read_gmsh<Dim>(f);
    const std::filesystem::path msh = work_dir / (f.stem().string() + ".msh");
    mesh_geo(f, msh, Dim);
    std::ifstream in(msh);
    std::stringstream text;
    text << in.rdbuf();
    return parse_gmsh<Dim>(text.str(), fmt::format("{} (meshed by gmsh)", f.filename().string()));
  }();
  if constexpr (Dim == 3) mesh.set_hex_integration(sc.hexahedra);
  if (sc.cracks.empty()) return mesh;
  auto where = [&](const SceneCrack& c) { return fmt::format("{}:{}", sc.file.string(), c.line); };
  if constexpr (Dim == 2) {
    std::vector<CrackSegment<2>> cracks;
    for (const auto& c : sc.cracks) cracks.push_back({vec_of<2>(c.from), vec_of<2>(c.to), where(c)});
    return cut_along_cracks(mesh, cracks);
  } else {
    std::vector<CrackPlane> cracks;
    for (const auto& c : sc.cracks) {
      CrackPlane p;
      p.center = vec_of<3>(c.center);
      p.normal = vec_of<3>(c.normal);
      p.axis = vec_of<3>(c.axis);
      p.length = c.size[0];
      p.width = c.size[1];
      p.radius = c.radius;
      p.where = where(c);
      cracks.push_back(p);
    }
    return cut_along_cracks(mesh, cracks);
  }
}
template Mesh<2> scene_mesh<2>(const Scene&, const std::filesystem::path&);
template Mesh<3> scene_mesh<3>(const Scene&, const std::filesystem::path&);

template <>
std::vector<LinearElastic> scene_materials<LinearElastic>(const Scene& sc) {
  std::vector<LinearElastic> materials;
  for (const auto& m : sc.materials)
    in_scene(sc, m.line, "[[material]]", [&] {
      if (m.model != "linear-elastic")
        throw InputError("model", fmt::format("\"{}\" is not linear-elastic", m.model),
                         "read the scene's materials as MohrCoulombSoftening");
      materials.emplace_back(m.parameters.density, m.parameters.young_modulus, m.parameters.poisson_ratio);
    });
  return materials;
}

template <>
std::vector<MohrCoulombSoftening> scene_materials<MohrCoulombSoftening>(const Scene& sc) {
  std::vector<MohrCoulombSoftening> materials;
  for (const auto& m : sc.materials)
    in_scene(sc, m.line, "[[material]]", [&] {
      if (m.model == "linear-elastic") {
        materials.push_back(MohrCoulombSoftening::elastic(m.parameters.density, m.parameters.young_modulus, m.parameters.poisson_ratio));
        return;
      }
      materials.emplace_back(m.parameters);
    });
  return materials;
}

}  // namespace femdem::io
