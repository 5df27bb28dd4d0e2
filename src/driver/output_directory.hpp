#pragma once
// The run's output directory (the driver's, not the library's): what an earlier run left there,
// the checkpoints kept in it, and conversions.csv.
#include "femdem/core/checkpoint.hpp"
#include "femdem/io/atomic_file.hpp"
#include "femdem/io/scene.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <string>

namespace femdem::cli {

/// The files a run writes into its output directory (the contract's and femdem's additions).
[[nodiscard]] bool is_run_output(const std::filesystem::path& file);
/// checkpoints/checkpoint_NNNNNN.femdem: the step number, or -1 for another file.
[[nodiscard]] long checkpoint_step(const std::filesystem::path& file);
/// Makes the output directory ready for a new run: creates it (a bad path is bad input, exit
/// 1), and removes what an earlier run left there — its summary, history, collection files, VTU
/// series, checkpoints and stray temporaries — so that no old file stands beside the new ones.
/// A restart keeps the VTU series (the restored series keeps its files up to the checkpoint and
/// removes the later ones) and the checkpoints (it may be restarting from one of them).
void prepare_output_directory(const std::filesystem::path& dir, bool restarting);
/// What a checkpoint of this scene is labelled with (and a restart compares): a digest of each
/// table of the scene (io::Scene::table_digests) and of the bytes of its mesh and particle files.
[[nodiscard]] CheckpointLabels checkpoint_labels(const io::Scene& sc);
/// Writes DIR/checkpoints/checkpoint_NNNNNN.femdem (atomically) and removes the oldest beyond `keep`.
std::filesystem::path write_checkpoint(const std::filesystem::path& dir, Index step, const std::string& bytes, long keep);

/// conversions.csv: one row per converted element, in the order they converted.
template <int Dim, class Sim>
void write_conversions(const std::filesystem::path& file, const Sim& sim) {
  std::string text = "step,time,element,element_tag,first_particle,n_particles,x,y";
  if (Dim == 3) text += ",z";
  text += ",mass,radius";
  for (std::string_view name : sim.state_field_names()) text += fmt::format(",{}", name);
  text += "\n";
  const auto radius = sim.particles().radius();
  for (const auto& c : sim.conversions()) {
    text += fmt::format("{},{:.9g},{},{},{},{}", c.step, c.time, c.element.value, sim.mesh().element_tag(c.element),
                        c.first_particle, c.n_particles);
    for (int k = 0; k < Dim; ++k) text += fmt::format(",{:.9g}", c.centre[k]);
    text += fmt::format(",{:.9g},{:.9g}", c.mass, radius[std::size_t(c.first_particle)]);
    for (Real v : c.state) text += fmt::format(",{:.9g}", v);
    text += "\n";
  }
  io::write_file_atomically(file, text);
}

}  // namespace femdem::cli
