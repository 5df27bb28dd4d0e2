#include "femdem/io/vtk.hpp"

#include "femdem/io/atomic_file.hpp"

#include <fmt/format.h>

#include <cstring>

namespace femdem::io {

namespace {

std::string base64(const unsigned char* data, std::size_t n) {
  static constexpr char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (unsigned(data[i]) << 16) | (unsigned(data[i + 1]) << 8) | data[i + 2];
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < n) {
    unsigned v = unsigned(data[i]) << 16;
    if (i + 1 < n) v |= unsigned(data[i + 1]) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < n ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// VTK's inline binary encoding: base64(UInt64 byte count) followed by base64(bytes).
template <class T>
std::string encode(const std::vector<T>& v) {
  const std::uint64_t bytes = v.size() * sizeof(T);
  return base64(reinterpret_cast<const unsigned char*>(&bytes), sizeof bytes) +
         base64(reinterpret_cast<const unsigned char*>(v.data()), bytes);
}

template <class T>
const char* vtk_type();
template <>
const char* vtk_type<double>() { return "Float64"; }
template <>
const char* vtk_type<std::int64_t>() { return "Int64"; }
template <>
const char* vtk_type<std::uint8_t>() { return "UInt8"; }
template <>
const char* vtk_type<std::int32_t>() { return "Int32"; }

/// What a piece declares of its arrays (the .pvtu repeats it).
struct DeclaredArray {
  std::string type, name;
  int components;
};

template <class T>
void array(std::string& out, const std::string& name, int components, const std::vector<T>& v,
           std::vector<DeclaredArray>* declared = nullptr) {
  if (declared) declared->push_back({vtk_type<T>(), name, components});
  out += fmt::format("        <DataArray type=\"{}\"{} NumberOfComponents=\"{}\" format=\"binary\">\n", vtk_type<T>(),
                     name.empty() ? std::string{} : fmt::format(" Name=\"{}\"", name), components);
  out += "          " + encode(v) + "\n        </DataArray>\n";
}

template <int Dim>
std::vector<double> padded(std::span<const Real> a) {
  const std::size_t n = a.size() / Dim;
  std::vector<double> out(n * 3, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < Dim; ++k) out[i * 3 + k] = a[i * Dim + k];
  return out;
}

template <int Dim>
void push_tensor(std::vector<double>& out, const Voigt<Dim>& v) {
  const Eigen::Matrix3d m = to_matrix3<Dim>(v);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.push_back(m(i, j));
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

}  // namespace

template <int Dim>
Voigt<Dim> element_green_lagrange_strain(const Mesh<Dim>& mesh, std::span<const Real> x, ElementId e) {
  Voigt<Dim> out = Voigt<Dim>::Zero();
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    if (e.value < b.first || e.value >= b.first + b.size()) return;
    const Index* n = b.nodes(e.value - b.first);
    typename S::Point centre{};
    if constexpr (is_simplex<S>) centre = S::points[0];
    Eigen::Matrix<Real, Dim, S::n_nodes> dN, X, xc;
    for (int a = 0; a < S::n_nodes; ++a) {
      for (int k = 0; k < Dim; ++k) dN(k, a) = S::shape_gradient(a, k, centre);
      X.col(a) = mesh.reference_position(NodeId(n[a]));
      for (int k = 0; k < Dim; ++k) xc(k, a) = x[std::size_t(n[a]) * Dim + k];
    }
    const Mat<Dim> J0 = X * dN.transpose();
    const Mat<Dim> F = (xc * dN.transpose()) * J0.inverse();
    const Mat<Dim> E = 0.5 * (F.transpose() * F - Mat<Dim>::Identity());
    out[0] = E(0, 0);
    out[1] = E(1, 1);
    out[3] = E(0, 1);
    if constexpr (Dim == 3) {
      out[2] = E(2, 2);
      out[4] = E(1, 2);
      out[5] = E(0, 2);
    }
  });
  return out;
}

namespace {

/// The point and cell arrays of a blocks file, for the .pvtu of its pieces.
struct BlocksArrays {
  std::vector<DeclaredArray> point, cell;
};

/// The blocks as one .vtu: every alive element and every node, or (`own_part`) the alive
/// elements this rank owns and the nodes they use, numbered in ascending id, with `node_id`.
template <int Dim>
BlocksArrays write_blocks(const SimulatorView<Dim>& sim, const std::filesystem::path& file, bool own_part) {
  const Mesh<Dim>& mesh = sim.mesh();
  std::vector<std::int64_t> connectivity, offsets, tags;
  std::vector<std::uint8_t> types;
  std::vector<std::int32_t> ids;
  std::vector<double> stress, strain;
  const auto field_names = sim.state_field_names();
  std::vector<std::vector<double>> fields(field_names.size());
  std::vector<std::int32_t> status;
  // the nodes written: all, or those of the part's elements (local number, -1: not written)
  std::vector<std::int64_t> local(own_part ? std::size_t(mesh.n_nodes()) : 0, -1), node_ids;
  auto in_part = [&](ElementId id) { return mesh.alive(id) && (!own_part || sim.owns_element(id)); };
  if (own_part) {
    mesh.for_each_block([&](const auto& b) {
      for (Index e = 0; e < b.size(); ++e)
        if (in_part(ElementId(b.first + e)))
          for (int a = 0; a < std::decay_t<decltype(b)>::Shape::n_nodes; ++a) local[std::size_t(b.nodes(e)[a])] = 0;
    });
    for (Index i = 0; i < mesh.n_nodes(); ++i)
      if (local[std::size_t(i)] == 0) local[std::size_t(i)] = std::int64_t(node_ids.size()), node_ids.push_back(i);
  }
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      const ElementId id(b.first + e);
      if (!in_part(id)) continue;
      for (int a = 0; a < S::n_nodes; ++a) connectivity.push_back(own_part ? local[std::size_t(b.nodes(e)[a])] : b.nodes(e)[a]);
      offsets.push_back(std::int64_t(connectivity.size()));
      types.push_back(std::uint8_t(S::vtk_type));
      ids.push_back(id.value);
      tags.push_back(mesh.element_tag(id));
      push_tensor<Dim>(stress, sim.element_stress(id));
      push_tensor<Dim>(strain, element_green_lagrange_strain<Dim>(mesh, sim.positions(), id));
      for (std::size_t f = 0; f < fields.size(); ++f) fields[f].push_back(sim.element_state_field(id, int(f)));
      status.push_back(sim.element_reached_limit(id) ? 1 : 0);
    }
  });
  // point fields padded to 3 components, of the nodes written
  auto points = [&](std::span<const Real> a) {
    std::vector<double> all = padded<Dim>(a);
    if (!own_part) return all;
    std::vector<double> part(node_ids.size() * 3);
    for (std::size_t k = 0; k < node_ids.size(); ++k)
      for (int c = 0; c < 3; ++c) part[k * 3 + std::size_t(c)] = all[std::size_t(node_ids[k]) * 3 + std::size_t(c)];
    return part;
  };
  std::vector<Real> reaction(std::size_t(mesh.n_nodes()) * Dim, 0.0);
  for (Index i = 0; i < mesh.n_nodes(); ++i) {
    const Vec<Dim> r = sim.reaction(NodeId(i));
    for (int k = 0; k < Dim; ++k) reaction[std::size_t(i) * Dim + k] = r[k];
  }
  BlocksArrays declared;
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += fmt::format("  <UnstructuredGrid>\n    <FieldData>\n");
  out += fmt::format("      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:.17g}</DataArray>\n",
                     sim.time());
  out += "    </FieldData>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", own_part ? Index(node_ids.size()) : mesh.n_nodes(),
                     types.size());
  out += "      <PointData Vectors=\"displacement\">\n";
  array(out, "displacement", 3, points(sim.displacements()), &declared.point);
  array(out, "velocity", 3, points(sim.velocities()), &declared.point);
  array(out, "reaction", 3, points(reaction), &declared.point);
  if (own_part) array(out, "node_id", 1, node_ids, &declared.point);
  out += "      </PointData>\n";
  out += "      <CellData Tensors=\"stress\">\n";
  array(out, "stress", 9, stress, &declared.cell);
  array(out, "strain", 9, strain, &declared.cell);
  for (std::size_t f = 0; f < fields.size(); ++f) array(out, xml_escape(std::string(field_names[f])), 1, fields[f], &declared.cell);
  array(out, "status", 1, status, &declared.cell);
  array(out, "element_id", 1, ids, &declared.cell);
  array(out, "element_tag", 1, tags, &declared.cell);
  out += "      </CellData>\n";
  out += "      <Points>\n";
  array(out, "", 3, points(sim.positions()));
  out += "      </Points>\n";
  out += "      <Cells>\n";
  array(out, "connectivity", 1, connectivity);
  array(out, "offsets", 1, offsets);
  array(out, "types", 1, types);
  out += "      </Cells>\n";
  out += "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(file, out);
  return declared;
}

/// The .pvtu that joins the pieces (names relative to it) whose arrays are `declared`.
void write_pvtu(const std::filesystem::path& file, const BlocksArrays& declared, const std::vector<std::string>& pieces) {
  auto declare = [](std::string& out, const std::vector<DeclaredArray>& arrays) {
    for (const auto& a : arrays)
      out += fmt::format("      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", a.type, a.name, a.components);
  };
  std::string out = "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += "  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData Vectors=\"displacement\">\n";
  declare(out, declared.point);
  out += "    </PPointData>\n    <PCellData Tensors=\"stress\">\n";
  declare(out, declared.cell);
  out += "    </PCellData>\n    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
  for (const auto& p : pieces) out += fmt::format("    <Piece Source=\"{}\"/>\n", xml_escape(p));
  out += "  </PUnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(file, out);
}

}  // namespace

template <int Dim>
void write_blocks_vtu(const SimulatorView<Dim>& sim, const std::filesystem::path& file) {
  (void)write_blocks<Dim>(sim, file, false);
}

template <int Dim>
void write_particles_vtu(const ParticleSet<Dim>& p, double time, const std::filesystem::path& file) {
  const std::size_t n = std::size_t(p.size());
  std::vector<std::int64_t> connectivity(n), offsets(n);
  std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
  std::vector<std::int32_t> ids(n);
  std::vector<double> radius(p.radius().begin(), p.radius().end()), spin(n * 3, 0.0), stress;
  std::vector<std::int32_t> origin(n);
  for (std::size_t i = 0; i < n; ++i) {
    connectivity[i] = std::int64_t(i);
    offsets[i] = std::int64_t(i + 1);
    ids[i] = std::int32_t(i);
    origin[i] = std::int32_t(p.origin_element()[i]);
    push_tensor<Dim>(stress, Voigt<Dim>(Eigen::Map<const Voigt<Dim>>(p.inherited_stress().data() + i * voigt_size<Dim>)));
    if constexpr (Dim == 2) spin[i * 3 + 2] = p.angular_velocities()[i];
    else
      for (int k = 0; k < 3; ++k) spin[i * 3 + std::size_t(k)] = p.angular_velocities()[i * 3 + std::size_t(k)];
  }
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += "  <UnstructuredGrid>\n    <FieldData>\n";
  out += fmt::format("      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:.17g}</DataArray>\n",
                     time);
  out += "    </FieldData>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  out += "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  array(out, "radius", 1, radius);
  array(out, "velocity", 3, padded<Dim>(p.velocities()));
  array(out, "angular_velocity", 3, spin);
  array(out, "particle_id", 1, ids);
  array(out, "origin_element", 1, origin);
  array(out, "inherited_stress", 9, stress);
  out += "      </PointData>\n      <Points>\n";
  array(out, "", 3, padded<Dim>(p.positions()));
  out += "      </Points>\n      <Cells>\n";
  array(out, "connectivity", 1, connectivity);
  array(out, "offsets", 1, offsets);
  array(out, "types", 1, types);
  out += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(file, out);
}

void PvdCollection::add(double time, const std::string& relative_file, bool write_file) {
  entries_.emplace_back(time, relative_file);
  if (write_file) write();
}

void PvdCollection::write() const {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const auto& [t, f] : entries_)
    out += fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, xml_escape(f));
  out += "  </Collection>\n</VTKFile>\n";
  write_file_atomically(file_, out);
}

template <int Dim>
VtkSeries<Dim>::VtkSeries(std::filesystem::path directory, Schedule schedule, VtkLayout layout, int rank)
    : schedule_(schedule),
      layout_(layout),
      state_(std::make_shared<State>(State{directory, PvdCollection(directory / "blocks.pvd"),
                                           PvdCollection(directory / "particles.pvd"), -1, layout, rank})) {}

template <int Dim>
void VtkSeries<Dim>::State::write(const SimulatorView<Dim>& sim) {
  if (last_step == sim.step_count()) return;
  const bool first = sim.rank() == 0;  // (one process: always)
  if (sim.mesh().n_elements() > 0 || sim.particle_set() == nullptr) {
    const std::string stem = fmt::format("blocks_{:06d}", pvd.size());
    if (layout == VtkLayout::one_file) {
      write_blocks_vtu<Dim>(sim, directory / "vtk" / (stem + ".vtu"));
      pvd.add(sim.time(), "vtk/" + stem + ".vtu");
    } else {  // every rank its piece; the first the .pvtu that joins them
      const BlocksArrays declared = write_blocks<Dim>(sim, directory / "vtk" / fmt::format("{}_{}.vtu", stem, sim.rank()), true);
      if (first) {
        std::vector<std::string> pieces;
        for (int r = 0; r < sim.n_ranks(); ++r) pieces.push_back(fmt::format("{}_{}.vtu", stem, r));
        write_pvtu(directory / "vtk" / (stem + ".pvtu"), declared, pieces);
      }
      pvd.add(sim.time(), "vtk/" + stem + ".pvtu", first);
    }
  }
  if (!first) {
    last_step = sim.step_count();
    return;
  }
  if (const ParticleSet<Dim>* p = sim.particle_set()) {
    const std::string name = fmt::format("vtk/particles_{:06d}.vtu", particles_pvd.size());
    write_particles_vtu<Dim>(*p, sim.time(), directory / name);
    particles_pvd.add(sim.time(), name);
  }
  last_step = sim.step_count();
}

template <int Dim>
void VtkSeries<Dim>::State::save(CheckpointWriter& w) const {
  std::string dir = std::filesystem::absolute(directory).string();
  w.put(dir);
  w.put(pvd);
  w.put(particles_pvd);
  w.put(last_step);
}

template <int Dim>
void VtkSeries<Dim>::State::restore(CheckpointReader& r) {
  std::string saved_dir;
  r(saved_dir, pvd, particles_pvd, last_step);
  namespace fs = std::filesystem;
  const fs::path from(saved_dir);
  std::error_code ec;
  const bool elsewhere = !fs::equivalent(from, directory, ec);
  if (rank != 0) return;  // (the first rank keeps the files of a run spread over ranks)
  auto copy_earlier = [&](const fs::path& name) {
    const fs::path here = directory / name, there = from / name;
    if (elsewhere && !fs::exists(here, ec) && fs::is_regular_file(there, ec)) {
      fs::create_directories(here.parent_path(), ec);
      fs::copy_file(there, here, ec);
      if (ec)
        throw OutputError(here.string(), fmt::format("cannot copy the earlier state {}: {}", there.string(), ec.message()),
                          "check the output directory's space and permissions");
    }
  };
  // a state's files: NAME.vtu, or NAME.pvtu and its pieces NAME_0.vtu, NAME_1.vtu, … (of the
  // ranks that wrote it, which may be more or fewer than this run's)
  auto pieces_of = [](const fs::path& pvtu, int r) { return pvtu.parent_path() / fmt::format("{}_{}.vtu", pvtu.stem().string(), r); };
  auto continue_series = [&](const PvdCollection& c, const std::string& prefix) {
    for (const auto& [time, name] : c.entries()) {
      copy_earlier(name);
      if (fs::path(name).extension() == ".pvtu")
        for (int r = 0; fs::is_regular_file(from / pieces_of(name, r), ec); ++r) copy_earlier(pieces_of(name, r));
    }
    // the files after the checkpoint's (of the run that went on from it) leave the series
    for (std::size_t i = c.size();; ++i) {
      const fs::path later = directory / fmt::format("vtk/{}_{:06d}", prefix, i);
      bool any = fs::remove(later.string() + ".vtu", ec);
      if (fs::remove(later.string() + ".pvtu", ec)) {
        any = true;
        for (int r = 0; fs::remove(pieces_of(later.string() + ".pvtu", r), ec); ++r) {}
      }
      if (!any) break;
    }
    if (c.size() > 0) c.write();
  };
  continue_series(pvd, "blocks");
  continue_series(particles_pvd, "particles");
}

template <int Dim>
Observer<Dim> VtkSeries<Dim>::observer() const {
  auto s = state_;
  Observer<Dim> o{schedule_, [s](const SimulatorView<Dim>& sim) { s->write(sim); },
                  [s](const SimulatorView<Dim>& sim) {
                    if (!sim.failed()) s->write(sim);  // a failed step's state may hold NaN
                  },
                  {},
                  {},
                  layout_ != VtkLayout::pieces};  // (a piece holds the elements its rank computes)
  o.save = [s](CheckpointWriter& w) { s->save(w); };
  o.restore = [s](CheckpointReader& r) { s->restore(r); };
  return o;
}

template void write_particles_vtu<2>(const ParticleSet<2>&, double, const std::filesystem::path&);
template void write_particles_vtu<3>(const ParticleSet<3>&, double, const std::filesystem::path&);
template void write_blocks_vtu<2>(const SimulatorView<2>&, const std::filesystem::path&);
template void write_blocks_vtu<3>(const SimulatorView<3>&, const std::filesystem::path&);
template Voigt<2> element_green_lagrange_strain<2>(const Mesh<2>&, std::span<const Real>, ElementId);
template Voigt<3> element_green_lagrange_strain<3>(const Mesh<3>&, std::span<const Real>, ElementId);
template class VtkSeries<2>;
template class VtkSeries<3>;

}  // namespace femdem::io
