// The scene reader: parses the TOML, runs one reader per table (scene_solid.cpp, scene_dem.cpp,
// scene_run.cpp) and labels the scene with a digest per table (what a checkpoint carries).
#include "femdem/io/scene.hpp"

#include "scene_table.hpp"

#include "femdem/core/checkpoint.hpp"
#include "femdem/io/input_file.hpp"

#include <sstream>

namespace femdem::io {

Scene parse_scene(std::string_view text, const std::filesystem::path& file) {
  using namespace scene_reader;
  Scene sc;
  sc.file = file;
  sc.directory = file.has_parent_path() ? std::filesystem::absolute(file).parent_path() : std::filesystem::current_path();
  const std::string fname = file.string();
  toml::table root;
  try {
    root = toml::parse(text, fname);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}", fname, e.source().begin.line), fmt::format("not valid TOML: {}", e.description()),
                     "correct the syntax (strings in quotes, one key = value per line)");
  }
  Section top(root, "the scene", file,
              {"model", "mesh", "crack", "material", "boundary", "initial_stress", "particles", "wall", "contact",
               "conversion", "damping", "time", "output", "probe", "checks", "parallel"});
  const SceneSource src{root, file, top};
  for (auto* read : {read_model, read_mesh, read_materials, read_boundaries, read_initial_stresses, read_particles,
                     read_walls, read_contact, read_conversion, read_damping, read_time, read_output, read_probes,
                     read_checks, read_parallel})
    read(src, sc);
  if (!sc.mesh_file && sc.particles.empty())
    throw InputError(fname, "the scene has neither a [mesh] nor [[particles]]", "give a mesh file, particles, or both");
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (name == "output" || name == "parallel") continue;  // (neither changes the results' bits)
    std::ostringstream text;
    std::string label = node.is_array() ? "[[" + name + "]]" : "[" + name + "]";
    if (name == "time" && node.is_table()) {
      toml::table t = *node.as_table();
      t.erase("end_time");
      t.erase("steps");
      text << t;
      label += " (but end_time and steps)";
    } else if (node.is_table()) {
      text << *node.as_table();
    } else if (node.is_array()) {
      text << *node.as_array();
    } else {
      text << name;
    }
    sc.table_digests.emplace_back(label, fmt::format("{:016x}", detail::fnv1a(text.str())));
  }
  return sc;
}

Scene read_scene(const std::filesystem::path& file) {
  return parse_scene(read_input_file(file, scene_file), file);
}

}  // namespace femdem::io
