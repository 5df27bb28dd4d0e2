// The femdem driver: reads a scene, builds the Simulator the scene needs (the policies are
// chosen here, once, never inside the step), runs it and writes the outputs of the contract.
#include "femdem/cli.hpp"

#include "check_report.hpp"
#include "output_directory.hpp"
#include "run_summary.hpp"
#include "../io/nearest_name.hpp"

#include "femdem/core/communicator.hpp"
#include "femdem/femdem.hpp"
#include "femdem/io/atomic_file.hpp"
#include "femdem/io/configure.hpp"
#include "femdem/io/gmsh.hpp"
#include "femdem/io/history.hpp"
#include "femdem/io/input_file.hpp"
#include "femdem/io/json.hpp"
#include "femdem/io/particles_csv.hpp"
#include "femdem/io/probes.hpp"
#include "femdem/io/scene.hpp"
#include "femdem/io/vtk.hpp"
#include "femdem/version.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <array>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <numbers>
#include <ostream>
#include <thread>
#include <type_traits>

#include <sys/resource.h>
#include <unistd.h>

namespace femdem::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// The signal (SIGINT, SIGTERM) that asked a run to stop, 0 while none did: the step loop ends
/// after the step in progress and the outputs record the run as interrupted.
std::atomic<int> stop_signal{0};
extern "C" void request_stop(int signal) { stop_signal.store(signal); }

/// Installs request_stop() for SIGINT and SIGTERM while a run lasts (the defaults again after).
class StopOnSignals {
 public:
  StopOnSignals() {
    stop_signal.store(0);
    previous_int_ = std::signal(SIGINT, request_stop);
    previous_term_ = std::signal(SIGTERM, request_stop);
  }
  ~StopOnSignals() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};


/// This process's peak resident memory so far (getrusage: every page it touched, the libraries'
/// and MPI's shared buffers included), in bytes; 0 where the system does not say.
long long peak_resident_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<long long>(usage.ru_maxrss) * 1024;  // (Linux counts ru_maxrss in KiB)
}

/// The cores this process may use — shared among the ranks on this machine when mpirun did not
/// bind each to its own (--bind-to none): every core the process may use otherwise.
int default_threads() {
  const int cores = parallel::available_cores();
  const int machine = int(std::max(1u, std::thread::hardware_concurrency()));
  return cores >= machine ? std::max(1, cores / parallel::launched_ranks_on_this_machine()) : cores;
}

struct Arguments {
  std::string command;
  fs::path scene;
  std::optional<fs::path> out;
  std::optional<fs::path> restart;  ///< a checkpoint to continue from
  int threads = default_threads();  ///< by default, every core the process may use (shared by its machine's ranks)
  bool quiet = false;
  bool profile = false;
};

using io::face_contact_wanted;
using io::in_scene;
using io::vec_of;

/// Above this lower-quartile unbalanced-force ratio a quasi-static run is loaded too fast (the
/// seed's compression test gives 2e-3 at its speed, 1e-3 at half of it, 7e-2 at twenty times it).
constexpr Real quasi_static_ratio_limit = 1e-2;

const char* usage =
    "usage: femdem run SCENE.toml [--out DIR] [--threads N] [--quiet] [--profile] [--restart CHECKPOINT]\n"
    "       femdem check SCENE.toml\n"
    "       femdem --version\n";

/// The fix for an unknown option: the option it was likely meant as (one whose name begins it or
/// that it begins, --output or --thread, else the nearest spelling), then the usage.
std::string unknown_option_fix(std::string_view option) {
  static constexpr std::array<std::string_view, 5> options{"--out", "--threads", "--quiet", "--profile", "--restart"};
  std::string meant;
  for (std::string_view o : options)
    if (meant.empty() && option.size() >= 4 && (option.starts_with(o) || o.starts_with(option))) meant = o;
  if (meant.empty()) meant = io::nearest_name(option, options);
  return (meant.empty() ? std::string("the options are:") : fmt::format("did you mean {}?", meant)) + "\n" + usage;
}

Arguments parse_arguments(const std::vector<std::string>& args) {
  Arguments a;
  if (args.empty()) throw InputError("femdem", "no command given", std::string("run femdem --help\n") + usage);
  a.command = args[0];
  if (a.command == "--version" || a.command == "--help" || a.command == "-h") return a;
  if (a.command != "run" && a.command != "check")
    throw InputError("femdem", fmt::format("unknown command '{}'", a.command), std::string("the commands are:\n") + usage);
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& s = args[i];
    if (s == "--help" || s == "-h") {  // `femdem run --help` asks for the usage, as `femdem --help` does
      a.command = "--help";
      return a;
    }
    auto value = [&](const char* what) {
      if (i + 1 >= args.size()) throw InputError("femdem", fmt::format("{} needs a value", s), what);
      return args[++i];
    };
    if (s == "--out") {
      a.out = value("give the output directory: --out DIR");
      if (a.out->empty()) throw InputError("femdem", "--out \"\" names no directory", "give the output directory: --out DIR");
    }
    else if (s == "--restart") {
      a.restart = value("give the checkpoint to continue from: --restart DIR/checkpoints/checkpoint_001000.femdem");
      if (a.restart->empty()) throw InputError("femdem", "--restart \"\" names no file", "give a checkpoint file");
    } else if (s == "--threads") {
      const std::string v = value("give the number of threads: --threads 4");
      // the whole value, digits only (a stoi read "2x" as 2, "1e3" as 1)
      const auto [end, error] = std::from_chars(v.data(), v.data() + v.size(), a.threads);
      if (error != std::errc{} || end != v.data() + v.size() || a.threads < 1)
        throw InputError("femdem", fmt::format("--threads {} is not a positive integer", v), "e.g. --threads 2");
    } else if (s == "--quiet") a.quiet = true;
    else if (s == "--profile") a.profile = true;
    else if (!s.empty() && s[0] == '-')
      throw InputError("femdem", fmt::format("unknown option '{}'", s), unknown_option_fix(s));
    else if (a.scene.empty()) a.scene = s;
    else throw InputError("femdem", fmt::format("unexpected argument '{}'", s), "give one scene file");
  }
  if (a.scene.empty()) throw InputError("femdem", fmt::format("{} needs a scene file", a.command), std::string("give one:\n") + usage);
  if (a.command == "check" && (a.out || a.quiet || a.profile || a.restart))
    throw InputError("femdem", "check takes only the scene file", "femdem check SCENE.toml");
  return a;
}

struct RunResult {
  int status = 0;
  std::string message;
};

class Progress {
 public:
  Progress(std::ostream& err, bool quiet) : err_(err), quiet_(quiet), tty_(::isatty(2) != 0) {}
  void update(Index step, Real t, double fraction, double elapsed, Index converted, Index contacts, bool final = false) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (!final && std::chrono::duration<double>(now - last_).count() < (tty_ ? 0.5 : 10.0)) return;
    last_ = now;
    const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
    const std::string line = fmt::format("step {:>9}  t = {:.4e} s  {:5.1f} %  ETA {:>6.0f} s  converted {}  contacts {}",
                                         step, t, 100 * fraction, eta, converted, contacts);
    if (tty_) fmt::print(err_, "\r{}{}", line, final ? "\n" : "");
    else fmt::print(err_, "{}\n", line);
    err_.flush();
  }

 private:
  std::ostream& err_;
  bool quiet_, tty_;
  Clock::time_point last_ = Clock::now() - std::chrono::hours(1);
};


template <int Dim, class M, class Conversion, class ContactLaw = NoContact>
RunResult run_model(const io::Scene& sc, Mesh<Dim> mesh, std::vector<M> materials, const Arguments& args,
                    const fs::path& out_dir, std::ostream& out, std::ostream& err) {
  const parallel::Communicator& ranks = parallel::world();
  const bool first_rank = ranks.rank() == 0;
  SimulatorOptions<Dim> options = io::simulator_options<Dim>(sc, args.threads);
  options.ranks = &ranks;
  Simulator<Dim, M, ContactLaw, Conversion> sim(std::move(mesh), options);
  io::configure(sim, sc, materials);
  std::vector<io::Probe<Dim>> probes;
  for (const auto& p : sc.probes)
    in_scene(sc, p.line, "[[probe]]", [&] { probes.emplace_back(sim.mesh(), p.name, p.group, p.quantity); });
  // a restart continues a run that passed the start's checks: its checkpoint is checked instead,
  // before the output directory is touched
  const bool restarting = args.restart.has_value();
  using Sim = decltype(sim);
  std::string checkpoint_bytes;
  CheckpointLabels labels;
  if (restarting || sc.checkpoint_interval > 0) labels = checkpoint_labels(sc);
  if (restarting)  // (every rank reads it: a rank that cannot ends them all)
    parallel::agree_on_failure(ranks, [&] {
      checkpoint_bytes = io::read_input_file(*args.restart, io::checkpoint_file);
      (void)Sim::check_checkpoint(checkpoint_bytes, args.restart->string(), labels);
    });
  std::optional<std::string> unstable_start;
  if (!restarting) try {
    in_scene(sc, 0, "the model", [&] { sim.prepare(); });
  } catch (const NumericalError& e) {
    if (args.command == "check") {
      fmt::print(err, "femdem: error: {}\n", e.what());
      return {1, e.what()};
    }
    unstable_start = e.what();
  }
  if (!restarting && sim.nothing_left())
    throw InputError(sc.file.string(), "the model has nothing to simulate: no elements and no particles",
                     "give a [mesh] with element groups, or [[particles]]");
  std::string overlap_note;  // the deepest initial overlap, when particles start overlapping
  if constexpr (!std::is_same_v<ContactLaw, NoContact>)
    if (!restarting) overlap_note = initial_overlap_note<Dim>(sc, sim);

  const double n_steps = sc.steps ? double(*sc.steps) : std::ceil(*sc.end_time / sim.time_step());
  if (args.command == "check") {
    print_check_report<Dim, Conversion>(out, sc, sim, overlap_note, n_steps);
    return {0, ""};
  }

  const Real end_time = sc.end_time.value_or(0);
  const Real history_interval = sc.history_interval.value_or(sc.end_time ? end_time / 200 : 0);
  const Schedule history_schedule =
      sc.end_time || sc.history_interval ? every_seconds(history_interval) : every_steps(std::max<Index>(1, Index(*sc.steps / 200)));
  // validated: now the earlier run's outputs may go (the first rank writes them)
  parallel::agree_on_failure(ranks, [&] {
    if (first_rank) prepare_output_directory(out_dir, restarting);
  });
  io::VtkSeries<Dim> vtk(out_dir, sc.vtk_interval > 0 ? every_seconds(sc.vtk_interval) : at_end(),
                         sc.vtk_pieces ? io::VtkLayout::pieces : io::VtkLayout::one_file, ranks.rank());
  // (every rank holds the same observers: their schedules decide when states are shared)
  io::HistoryRecorder<Dim> history(out_dir / "history.csv", history_schedule, probes, 2.0, ranks.rank());
  sim.add_observer(vtk, vtk.observed_on());
  sim.add_observer(history);

  // Quasi-static runs (local damping) watch the unbalanced-force ratio. Its lower quartile over the
  // run measures the loading phase (failure itself is dynamic and raises the ratio for a while):
  // far above the ~1e-3 of a well-resolved loading, it says the loading is too fast.
  std::vector<Real> ratios;
  Real last_ratio = 0;  // the unbalanced-force ratio of the last observed (consistent) state
  sim.add_observer(Observer<Dim>{history_schedule,
                                 [&](const SimulatorView<Dim>& s) {
                                   last_ratio = s.unbalanced_force_ratio();
                                   if (sc.damping == "local" && s.step_count() > 0) ratios.push_back(last_ratio);
                                 },
                                 {}, {}, {}, false});
  // the driver's own state travels in the checkpoints as an observer's that never observes
  Real next_checkpoint = sc.checkpoint_interval;
  double wall_before = 0;  // of the runs this one continues
  long n_checkpoints = 0;
  {
    Observer<Dim> driver_state{at_end(), {}, {}, {}, {}, false};
    driver_state.save = [&](CheckpointWriter& w) { w(ratios, last_ratio, next_checkpoint, wall_before, n_checkpoints); };
    driver_state.restore = [&](CheckpointReader& r) { r(ratios, last_ratio, next_checkpoint, wall_before, n_checkpoints); };
    sim.add_observer(std::move(driver_state));
  }
  if (restarting) sim.restore_checkpoint(checkpoint_bytes, args.restart->string(), labels);
  checkpoint_bytes = std::string();
  fs::path last_checkpoint;

  RunResult result;
  std::string status = "finished";
  Progress progress(err, args.quiet);
  const StopOnSignals stop_on_signals;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto fraction = [&] { return sc.end_time ? sim.time() / end_time : double(sim.step_count()) / double(*sc.steps); };
  auto report_failure = [&](int code, const Error& e) {
    progress.update(sim.step_count(), sim.time(), fraction(), elapsed(), sim.n_converted(), sim.n_contacts(), true);
    result = {code, e.what()};
    status = "failed";
    fmt::print(err, "femdem: {}{}\n", code == 3 ? "output failure: " : "", e.what());
  };
  try {
    if (unstable_start) throw NumericalError("", *unstable_start);
    const Real t_last = end_time * (1 - 1e-12);
    while (sc.end_time ? sim.time() < t_last : sim.step_count() < *sc.steps) {
      // (every rank stops after the same step: the signal any of them got, agreed on every
      // 32nd step — a collective, not worth one per step)
      const auto signal_now = [&] {
        if (!ranks.distributed()) return stop_signal.load();
        return sim.step_count() % 32 == 0 ? int(ranks.max(stop_signal.load())) : 0;
      };
      if (const int sig = signal_now()) {
        status = "interrupted";
        result = {128 + sig, fmt::format("stopped by signal {} ({}) after step {} (t = {:.6g} s)", sig,
                                         sig == SIGINT ? "SIGINT" : (sig == SIGTERM ? "SIGTERM" : "?"), sim.step_count(),
                                         sim.time())};
        break;
      }
      if (sim.nothing_left()) {
        status = "nothing_left";
        result = {0, fmt::format("nothing is left to simulate after step {} (t = {:.6g} s): every element has been "
                                 "removed and there are no particles",
                                 sim.step_count(), sim.time())};
        break;
      }
      if (sc.end_time ? sim.time() + sim.time_step() >= t_last : sim.step_count() + 1 == *sc.steps) sim.request_energy();
      sim.step();
      if (sc.checkpoint_interval > 0 && sim.time() >= next_checkpoint * (1 - 1e-12)) {
        while (next_checkpoint <= sim.time() * (1 + 1e-12)) next_checkpoint += sc.checkpoint_interval;
        ++n_checkpoints;
        const double wall_earlier = wall_before;
        wall_before += elapsed();  // what a run restarted from it has behind it
        const std::string bytes = sim.save_checkpoint(labels);  // (on every rank)
        parallel::agree_on_failure(ranks, [&] {
          if (first_rank) last_checkpoint = write_checkpoint(out_dir, sim.step_count(), bytes, sc.checkpoint_keep);
        });
        wall_before = wall_earlier;
      }
      progress.update(sim.step_count(), sim.time(), fraction(), elapsed(), sim.n_converted(), sim.n_contacts());
    }
    progress.update(sim.step_count(), sim.time(), status == "finished" ? 1.0 : fraction(), elapsed(), sim.n_converted(),
                    sim.n_contacts(), true);
    if (status != "finished") fmt::print(err, "femdem: {}\n", result.message);
  } catch (const NumericalError& e) {
    report_failure(2, e);
  } catch (const OutputError& e) {
    report_failure(3, e);
  }
  const double wall = wall_before + elapsed();
  try {
    sim.finish();
  } catch (const OutputError& e) {
    if (result.status != 3) report_failure(3, e);
  }
  std::string warnings;
  auto warn = [&](const std::string& w) {
    warnings += (warnings.empty() ? "" : "; ") + w;
    fmt::print(err, "femdem: warning: {}\n", w);
  };
  if (!sc.cracks.empty() && !(sc.contact && sc.contact->face_contact.value_or(true)))
    warn(std::string("the faces of the [[crack]]s do not touch each other (no face contact): they pass through each "
                     "other where they close; ") +
         (sc.contact ? "set [contact] face_contact = true"
                     : "add [contact] (its normal_stiffness, shear_stiffness and friction_angle act between the faces)"));
  if (const int local = parallel::launched_ranks_on_this_machine(), machine = int(std::max(1u, std::thread::hardware_concurrency()));
      local > 1 && local * args.threads > machine && args.threads <= parallel::available_cores())
    warn(fmt::format("{} ranks × {} thread{} on this machine's {} cores: they share cores (the results are the same bits; "
                     "the run is slower than {})",
                     local, args.threads, args.threads == 1 ? "" : "s", machine,
                     // (with as many ranks as cores or more, fewer threads cannot help: fewer ranks can)
                     local >= machine ? fmt::format("on {} ranks with --threads 1", machine)
                                      : fmt::format("with --threads {}", machine / local)));
  else if (const int cores = parallel::available_cores(); args.threads > cores)
    warn(fmt::format("--threads {} is more than the {} core{} this process may use: threads share cores (the results are "
                     "the same bits; the run is slower than with --threads {})",
                     args.threads, cores, cores == 1 ? "" : "s", cores));
  Real ratio_lower_quartile = 0;
  if (ratios.size() >= 10) {
    std::vector<Real> r = ratios;
    std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(r.size() / 4), r.end());
    const Real quartile = r[r.size() / 4];
    ratio_lower_quartile = quartile;
    if (quartile > quasi_static_ratio_limit) {
      warn(fmt::format(
          "the unbalanced-force ratio stays above {:.3g} for three quarters of the run (limit {:.0e}): the loading is "
          "too fast for a quasi-static result and the apparent strength is raised; lower the boundary velocities "
          "(halve them and compare the peaks)",
          quartile, quasi_static_ratio_limit));
    }
  }

  // every rank's peak resident memory, for the summary (a collective: every rank gets here)
  const long long peak_memory = peak_resident_bytes();
  const std::vector<long long> peak_memories = parallel::all_gather(ranks, std::span<const long long>(&peak_memory, 1));
  RunFacts facts{status, result.message, wall, args.threads, ranks.size(),
                 static_cast<long long>(sim.element_ranks().bytes_per_step()),
                 static_cast<long long>(sim.element_ranks().shared_nodes()),
                 static_cast<long long>(sim.element_ranks().shared_corners()), warnings,
                 restarting ? fs::absolute(*args.restart).string() : std::string(), n_checkpoints, last_checkpoint.string(),
                 last_ratio, ratio_lower_quartile, {}, peak_memories};
  for (const auto& [name, value] : history.last_probe_values()) facts.probe_values.set(name, value);
  const io::JsonObject summary = run_summary<Conversion>(sim, facts);
  if (args.profile)
    fmt::print(out, "profile (wall s): {}; steps {:.3f} of {:.3f} s\n", profile_line(sim.profile(), wall), sim.profile().total(), wall);
  if constexpr (creates_particles_v<Conversion>) {
    if (sim.n_conversions_limited() > 0 && !args.quiet)
      fmt::print(err,
                 "femdem: note: {} of {} converted elements had a face or a particle reaching into their void; their "
                 "particles were made smaller to start without overlap{}\n",
                 sim.n_conversions_limited(), sim.n_converted(),
                 face_contact_count(sim) >= 0 ? "" : " (face contact is off: faces that slide into each other are not stopped)");
    if (first_rank) write_conversions<Dim>(out_dir / "conversions.csv", sim);
  }
  try {
    if (first_rank) io::write_file_atomically(out_dir / "summary.json", summary.dump() + "\n");
  } catch (const OutputError& e) {
    fmt::print(err, "femdem: output failure: {}\n", e.what());
    return {3, e.what()};
  }
  if (!args.quiet && status == "finished")
    fmt::print(out, "finished {} steps to t = {:.6g} s in {:.2f} s; energy balance error {:.2e}; outputs in {}\n",
               sim.step_count(), sim.time(), wall, sim.energy().balance_error(), out_dir.string());
  return result;
}

/// The contact slot: the shipped law when the scene has particles or makes them, or its faces
/// touch each other; none otherwise.
template <int Dim, class M, class Conversion>
RunResult run_with_contacts(bool dem, const io::Scene& sc, Mesh<Dim> mesh, std::vector<M> materials,
                            const Arguments& args, const fs::path& out_dir, std::ostream& out, std::ostream& err) {
  using Law = contact::LinearSpringMohrCoulomb<Dim>;
  if constexpr (creates_particles_v<Conversion>)
    return run_model<Dim, M, Conversion, Law>(sc, std::move(mesh), std::move(materials), args, out_dir, out, err);
  else if (dem)
    return run_model<Dim, M, Conversion, Law>(sc, std::move(mesh), std::move(materials), args, out_dir, out, err);
  else
    return run_model<Dim, M, Conversion>(sc, std::move(mesh), std::move(materials), args, out_dir, out, err);
}

template <int Dim>
RunResult run_scene(const io::Scene& sc, const Arguments& args, const fs::path& out_dir, std::ostream& out,
                    std::ostream& err) {
  for (const auto& p : sc.particles)  // a bad particle file is reported before anything else
    if (!p.generated) (void)io::read_particles_csv<Dim>(p.file);
  const bool dem = !sc.particles.empty() || face_contact_wanted(sc);
  if (!sc.particles.empty() && !sc.contact)
    throw InputError(fmt::format("{}:{}", sc.file.string(), sc.particles.front().line),
                     "[[particles]] need a [contact] table (their contact law)",
                     "add [contact] with normal_stiffness, shear_stiffness and friction_angle");
  if (!sc.walls.empty() && sc.particles.empty())
    throw InputError(fmt::format("{}:{}", sc.file.string(), sc.walls.front().line),
                     "[[wall]] needs [[particles]] (walls touch particles only)", "add particles, or remove the wall");
  if (!sc.cracks.empty() && !sc.mesh_file)
    throw InputError(fmt::format("{}:{}", sc.file.string(), sc.cracks.front().line),
                     "[[crack]] needs a [mesh] (a crack cuts the mesh)", "add a [mesh] or remove the crack");
  if (!sc.mesh_file) {  // pure DEM (the scene reader made sure there are particles)
    if (!sc.materials.empty())
      throw InputError(fmt::format("{}:{}", sc.file.string(), sc.materials.front().line),
                       "[[material]] without a [mesh]: there are no elements to take it", "add a [mesh] or remove the material");
    // (run_model, not run_with_contacts: its no-contact branch would compile a Simulator of NoMaterial
    // without contacts, which nothing runs and the library does not ship)
    return run_model<Dim, NoMaterial, NoConversion, contact::LinearSpringMohrCoulomb<Dim>>(sc, MeshBuilder<Dim>().build(), {},
                                                                                         args, out_dir, out, err);
  }
  if (sc.materials.empty())
    throw InputError(sc.file.string(), "the scene has no [[material]]", "give each element group a [[material]]");
  const bool makes_particles = sc.conversion_rule == "inscribed-particle" || sc.conversion_rule == "particle-cluster";
  if (makes_particles && !sc.contact)
    throw InputError(sc.file.string(),
                     fmt::format("[conversion] rule \"{}\" makes particles, and they need a [contact] table (their contact law)",
                                 sc.conversion_rule),
                     "add [contact] with normal_stiffness (of the order of E / h per unit area: 1e13 Pa/m for "
                     "rock of 30 GPa and 3 mm elements), shear_stiffness and friction_angle");
  // The mesh of a .geo scene is made in the output directory (run) or a scratch one (check).
  // (Under mpirun every rank meshes alike; all but the first in a scratch directory of their own.)
  const bool scratch = args.command == "check" || parallel::world().rank() != 0;
  fs::path work = scratch ? fs::temp_directory_path() / fmt::format("femdem-{}-{}", args.command, ::getpid()) : out_dir;
  Mesh<Dim> mesh = [&] {
    try {
      Mesh<Dim> m = io::scene_mesh<Dim>(sc, work);
      if (scratch) fs::remove_all(work);
      return m;
    } catch (...) {
      if (scratch) fs::remove_all(work);
      throw;
    }
  }();
  // The policies, chosen once here: an all-elastic scene runs the LinearElastic kernel; a scene
  // with a softening material runs Mohr-Coulomb (its elastic regions as never-yielding MC).
  const bool all_elastic = std::all_of(sc.materials.begin(), sc.materials.end(),
                                       [](const io::SceneMaterial& m) { return m.model == "linear-elastic"; });
  if (all_elastic)
    return run_with_contacts<Dim, LinearElastic, NoConversion>(dem, sc, std::move(mesh), io::scene_materials<LinearElastic>(sc),
                                                               args, out_dir, out, err);
  std::vector<MohrCoulombSoftening> materials = io::scene_materials<MohrCoulombSoftening>(sc);
  if (sc.conversion_rule == "delete")
    return run_with_contacts<Dim, MohrCoulombSoftening, DeleteElement>(dem, sc, std::move(mesh), std::move(materials), args,
                                                                       out_dir, out, err);
  if (sc.conversion_rule == "inscribed-particle")
    return run_with_contacts<Dim, MohrCoulombSoftening, InscribedParticle>(true, sc, std::move(mesh), std::move(materials),
                                                                           args, out_dir, out, err);
  if (sc.conversion_rule == "particle-cluster")
    return run_with_contacts<Dim, MohrCoulombSoftening, ParticleCluster>(true, sc, std::move(mesh), std::move(materials),
                                                                         args, out_dir, out, err);
  return run_with_contacts<Dim, MohrCoulombSoftening, NoConversion>(dem, sc, std::move(mesh), std::move(materials), args,
                                                                    out_dir, out, err);
}

}  // namespace

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    const Arguments a = parse_arguments(args);
    if (a.command == "--version") {
      fmt::print(out, "femdem {}\n", FEMDEM_VERSION_STRING);
      return 0;
    }
    if (a.command == "--help" || a.command == "-h") {
      fmt::print(out, "{}", usage);
      return 0;
    }
    if (!parallel::built_with_mpi() && parallel::launched_ranks() > 1)
      throw InputError("femdem", fmt::format("started as one of {} MPI ranks, but this femdem was built without MPI (each "
                                             "rank would run the whole scene into the same outputs)", parallel::launched_ranks()),
                       "install libopenmpi-dev and build again (tools/build.sh), or run without mpirun");
    const io::Scene sc = io::read_scene(a.scene);
    const fs::path out_dir = a.out ? fs::absolute(*a.out) : sc.output_directory;
    const RunResult r = sc.dimension == 2 ? run_scene<2>(sc, a, out_dir, out, err) : run_scene<3>(sc, a, out_dir, out, err);
    return r.status;
  } catch (const InputError& e) {
    fmt::print(err, "femdem: error: {}\n", e.what());
    return 1;
  } catch (const NumericalError& e) {
    fmt::print(err, "femdem: numerical failure: {}\n", e.what());
    return 2;
  } catch (const OutputError& e) {
    fmt::print(err, "femdem: output failure: {}\n", e.what());
    return 3;
  } catch (const Error& e) {
    fmt::print(err, "femdem: error: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(err, "femdem: internal error: {}. Please report it with the scene file.\n", e.what());
    return 1;
  }
}

}  // namespace femdem::cli
