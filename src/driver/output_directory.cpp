// The run's output directory (output_directory.hpp).
#include "output_directory.hpp"

#include "femdem/core/error.hpp"
#include "femdem/io/input_file.hpp"

#include <algorithm>
#include <fstream>
#include <system_error>
#include <utility>
#include <vector>

#include <unistd.h>

namespace femdem::cli {

namespace fs = std::filesystem;

bool is_run_output(const fs::path& file) {
  const std::string name = file.filename().string();
  if (name == "summary.json" || name == "history.csv" || name == "conversions.csv" || name == "blocks.pvd" ||
      name == "particles.pvd")
    return true;
  // a temporary of an atomic write that a killed run left behind: NAME.tmpPID
  const auto tmp = name.rfind(".tmp");
  return tmp != std::string::npos && tmp + 4 < name.size() &&
         std::all_of(name.begin() + std::ptrdiff_t(tmp + 4), name.end(), [](char c) { return c >= '0' && c <= '9'; });
}

long checkpoint_step(const fs::path& file) {
  const std::string name = file.filename().string();
  constexpr std::string_view prefix = "checkpoint_", suffix = ".femdem";
  if (!name.starts_with(prefix) || !name.ends_with(suffix) || name.size() <= prefix.size() + suffix.size()) return -1;
  const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.size() > 15 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return -1;
  return std::stol(digits);
}

void prepare_output_directory(const fs::path& dir, bool restarting) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir.string(), "cannot create the output directory" + (ec ? ": " + ec.message() : std::string()),
                     "choose a writable directory with --out or [output] directory");
  const fs::path probe = dir / fmt::format(".femdem-probe.tmp{}", ::getpid());
  {
    std::ofstream out(probe);
    if (!out)
      throw InputError(dir.string(), "the output directory is not writable", "choose another with --out or [output] directory");
  }
  fs::remove(probe, ec);
  auto clean = [&](const fs::path& d, auto&& is_old) {
    if (!fs::is_directory(d, ec)) return;
    std::vector<fs::path> old;
    for (const auto& entry : fs::directory_iterator(d, ec))
      if (entry.is_regular_file(ec) && is_old(entry.path())) old.push_back(entry.path());
    for (const auto& f : old) fs::remove(f, ec);
  };
  clean(dir, is_run_output);
  clean(dir / "vtk", [&](const fs::path& f) {
    const std::string name = f.filename().string();
    return is_run_output(f) ||
           (!restarting && (name.starts_with("blocks_") || name.starts_with("particles_")) &&
           (f.extension() == ".vtu" || f.extension() == ".pvtu"));
  });
  clean(dir / "checkpoints", [&](const fs::path& f) { return is_run_output(f) || (!restarting && checkpoint_step(f) >= 0); });
}

CheckpointLabels checkpoint_labels(const io::Scene& sc) {
  CheckpointLabels labels = sc.table_digests;
  auto file_digest = [](const fs::path& f, const io::InputKind& kind) {
    return fmt::format("{:016x}", detail::fnv1a(io::read_input_file(f, kind)));
  };
  if (sc.mesh_file) labels.emplace_back(fmt::format("the mesh file {}", sc.mesh_file->string()), file_digest(*sc.mesh_file, io::mesh_file));
  for (const auto& p : sc.particles)
    if (!p.generated)
      labels.emplace_back(fmt::format("the particle file {}", p.file.string()), file_digest(p.file, io::particle_file));
  return labels;
}

fs::path write_checkpoint(const fs::path& dir, Index step, const std::string& bytes, long keep) {
  const fs::path folder = dir / "checkpoints";
  const fs::path file = folder / fmt::format("checkpoint_{:06d}.femdem", step);
  io::write_file_atomically(file, bytes);
  std::vector<std::pair<long, fs::path>> existing;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (const long s = checkpoint_step(entry.path()); s >= 0 && entry.is_regular_file(ec)) existing.emplace_back(s, entry.path());
  std::sort(existing.begin(), existing.end());
  for (std::size_t i = 0; i + std::size_t(keep) < existing.size(); ++i) fs::remove(existing[i].second, ec);
  return file;
}

}  // namespace femdem::cli
