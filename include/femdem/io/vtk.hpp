#pragma once
/// \file io/vtk.hpp
/// VTK XML output for ParaView (and meshio): one .vtu per saved state, and a .pvd collection
/// that lists them with their times. Arrays are written binary (base64, UInt64 headers).
///
/// Point data: displacement, velocity, reaction (3 components in 2D and 3D).
/// Cell data (alive elements only): stress and strain (Green–Lagrange at the element centre)
/// as full 3 × 3 tensors, the material's state fields, the material index, the element's
/// status and its tag in the mesh file.
#include "femdem/observer.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace femdem::io {

/// Writes the current state of the blocks (elements) as one .vtu file.
template <int Dim>
void write_blocks_vtu(const SimulatorView<Dim>& sim, const std::filesystem::path& file);

/// A .pvd collection file: (time, relative file name) entries, rewritten whole on each add.
class PvdCollection {
 public:
  explicit PvdCollection(std::filesystem::path file) : file_(std::move(file)) {}
  /// Adds an entry and writes the file (unless write_file is false: a rank that keeps count
  /// of the series the first rank writes).
  void add(double time, const std::string& relative_file, bool write_file = true);
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
  /// Writes the file with the entries so far.
  void write() const;
  /// The entries, for checkpoints (core/checkpoint.hpp).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(entries_);
  }

 private:
  std::filesystem::path file_;
  std::vector<std::pair<double, std::string>> entries_;
};

/// How a VtkSeries writes the blocks: one .vtu per state, or (pieces) one piece per rank —
/// DIR/vtk/blocks_NNNNNN_R.vtu with the alive elements rank R computes and their nodes (point
/// data `node_id`: the node's id in the mesh), written by that rank — joined by
/// DIR/vtk/blocks_NNNNNN.pvtu, which blocks.pvd lists. One process writes one piece.
enum class VtkLayout { one_file, pieces };

/// An observer that writes DIR/vtk/blocks_NNNNNN.vtu at every scheduled time and keeps
/// DIR/blocks.pvd up to date; finish() writes the final state if it is not saved yet.
/// A schedule of at_end() saves the final state only. Restored from a checkpoint, the series
/// lists the files written before it, copies them from the saving run's directory when this
/// one lacks them, and removes the later files a longer earlier run left (continuing the series).
template <int Dim>
class VtkSeries {
 public:
  /// `rank`: this process's in a run spread over ranks (the first writes the collection files
  /// and the particles, and alone keeps the files on a restart).
  VtkSeries(std::filesystem::path directory, Schedule schedule, VtkLayout layout = VtkLayout::one_file, int rank = 0);
  /// The Observer to give Simulator::add_observer (it shares this series' state).
  [[nodiscard]] Observer<Dim> observer() const;
  operator Observer<Dim>() const { return observer(); }  // NOLINT: reads like the design card
  /// Where the observer is called: pieces are written by every rank.
  [[nodiscard]] ObservedOn observed_on() const {
    return layout_ == VtkLayout::pieces ? ObservedOn::every_rank : ObservedOn::first_rank;
  }

 private:
  struct State {
    std::filesystem::path directory;
    PvdCollection pvd;
    PvdCollection particles_pvd;
    Index last_step = -1;
    VtkLayout layout = VtkLayout::one_file;
    int rank = 0;
    void write(const SimulatorView<Dim>& sim);
    void save(CheckpointWriter& w) const;
    void restore(CheckpointReader& r);
  };
  Schedule schedule_;
  VtkLayout layout_;
  std::shared_ptr<State> state_;
};

/// Green–Lagrange strain ½(FᵀF − I) of an element at its centre (Voigt, tensor components).
template <int Dim>
[[nodiscard]] Voigt<Dim> element_green_lagrange_strain(const Mesh<Dim>& mesh, std::span<const Real> positions,
                                                       ElementId e);

/// The particles as VTK vertices: point data `radius`, `velocity`, `angular_velocity` (3
/// components; z only in 2D), `particle_id` (in ParaView: a Point Gaussian or Glyph filter scaled
/// by `radius`).
template <int Dim>
void write_particles_vtu(const ParticleSet<Dim>& particles, double time, const std::filesystem::path& file);

extern template void write_particles_vtu<2>(const ParticleSet<2>&, double, const std::filesystem::path&);
extern template void write_particles_vtu<3>(const ParticleSet<3>&, double, const std::filesystem::path&);
extern template void write_blocks_vtu<2>(const SimulatorView<2>&, const std::filesystem::path&);
extern template void write_blocks_vtu<3>(const SimulatorView<3>&, const std::filesystem::path&);
extern template class VtkSeries<2>;
extern template class VtkSeries<3>;

}  // namespace femdem::io
