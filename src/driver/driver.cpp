// The femdem driver: reads a scene, builds the Simulator the scene needs (the policies are
// chosen here, once, never inside the step), runs it and writes the outputs of the contract.
#include "femdem/cli.hpp"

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

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>
#include <ostream>
#include <type_traits>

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

/// Contacts may start overlapping by this share of the smaller radius without
/// [contact] allow_initial_overlap: a generated packing's round-off, not a misplaced particle.
constexpr Real initial_overlap_limit = 0.05;

/// The files a run writes into its output directory (the contract's and femdem's additions).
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

/// checkpoints/checkpoint_NNNNNN.femdem: the step number, or -1 for another file.
long checkpoint_step(const fs::path& file) {
  const std::string name = file.filename().string();
  constexpr std::string_view prefix = "checkpoint_", suffix = ".femdem";
  if (!name.starts_with(prefix) || !name.ends_with(suffix) || name.size() <= prefix.size() + suffix.size()) return -1;
  const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.size() > 15 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return -1;
  return std::stol(digits);
}

/// Makes the output directory ready for a new run: creates it (a bad path is bad input, exit
/// 1), and removes what an earlier run left there — its summary, history, collection files, VTU
/// series, checkpoints and stray temporaries — so that no old file stands beside the new ones.
/// A restart keeps the VTU series (the restored series keeps its files up to the checkpoint and
/// removes the later ones) and the checkpoints (it may be restarting from one of them).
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
           (!restarting && (name.starts_with("blocks_") || name.starts_with("particles_")) && f.extension() == ".vtu");
  });
  clean(dir / "checkpoints", [&](const fs::path& f) { return is_run_output(f) || (!restarting && checkpoint_step(f) >= 0); });
}

/// What a checkpoint of this scene is labelled with (and a restart compares): a digest of each
/// table of the scene (io::Scene::table_digests) and of the bytes of its mesh and particle files.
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

/// Writes DIR/checkpoints/checkpoint_NNNNNN.femdem (atomically) and removes the oldest beyond `keep`.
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

struct Arguments {
  std::string command;
  fs::path scene;
  std::optional<fs::path> out;
  std::optional<fs::path> restart;  ///< a checkpoint to continue from
  int threads = 1;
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

Arguments parse_arguments(const std::vector<std::string>& args) {
  Arguments a;
  if (args.empty()) throw InputError("femdem", "no command given", std::string("run femdem --help\n") + usage);
  a.command = args[0];
  if (a.command == "--version" || a.command == "--help" || a.command == "-h") return a;
  if (a.command != "run" && a.command != "check")
    throw InputError("femdem", fmt::format("unknown command '{}'", a.command), std::string("\n") + usage);
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& s = args[i];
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
      try {
        a.threads = std::stoi(v);
      } catch (...) {
        a.threads = 0;
      }
      if (a.threads < 1) throw InputError("femdem", fmt::format("--threads {} is not a positive integer", v), "e.g. --threads 2");
    } else if (s == "--quiet") a.quiet = true;
    else if (s == "--profile") a.profile = true;
    else if (!s.empty() && s[0] == '-')
      throw InputError("femdem", fmt::format("unknown option '{}'", s), std::string("\n") + usage);
    else if (a.scene.empty()) a.scene = s;
    else throw InputError("femdem", fmt::format("unexpected argument '{}'", s), "give one scene file");
  }
  if (a.scene.empty()) throw InputError("femdem", fmt::format("{} needs a scene file", a.command), std::string("\n") + usage);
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

/// conversions.csv: one row per converted element, in the order they converted.
template <int Dim, class Sim>
void write_conversions(const fs::path& file, const Sim& sim) {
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

template <int Dim, class M, class Conversion, class ContactLaw = NoContact>
RunResult run_model(const io::Scene& sc, Mesh<Dim> mesh, std::vector<M> materials, const Arguments& args,
                    const fs::path& out_dir, std::ostream& out, std::ostream& err) {
  Simulator<Dim, M, ContactLaw, Conversion> sim(std::move(mesh), io::simulator_options<Dim>(sc, args.threads));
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
  if (restarting) {
    checkpoint_bytes = io::read_input_file(*args.restart, io::checkpoint_file);
    (void)Sim::check_checkpoint(checkpoint_bytes, args.restart->string(), labels);
  }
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
  if constexpr (!std::is_same_v<ContactLaw, NoContact>) if (!restarting) {
    const InitialOverlap& o = sim.initial_overlap();
    if (o.n_overlaps > 0) {
      const auto at = [&](Index i) {
        const Vec<Dim> x = sim.particles().position(ParticleId(i));
        return Dim == 2 ? fmt::format("({:.4g}, {:.4g})", x[0], x[1]) : fmt::format("({:.4g}, {:.4g}, {:.4g})", x[0], x[1], x[Dim - 1]);
      };
      std::string pair = fmt::format("particle {} at {}", o.particle, at(o.particle));
      if (o.with == InitialOverlap::With::particle) pair = fmt::format("particles {} at {} and {} at {}", o.particle, at(o.particle), o.other, at(o.other));
      else if (o.with == InitialOverlap::With::wall) pair += fmt::format(" and wall {}", o.other);
      else pair += " and a face of the block";
      overlap_note = fmt::format("{} start{} overlapping, storing {:.4g} J; the deepest: {} by {:.4g} m ({:.3g} % of the {} radius)",
                                 o.n_overlaps == 1 ? std::string("1 contact") : fmt::format("{} contacts", o.n_overlaps),
                                 o.n_overlaps == 1 ? "s" : "", o.total_energy, pair, o.overlap, 100 * o.relative(),
                                 o.with == InitialOverlap::With::particle ? "smaller" : "particle's");
      if (o.relative() > initial_overlap_limit && !sc.contact->allow_initial_overlap)
        throw InputError(fmt::format("{}:{}", sc.file.string(), sc.contact->line),
                         fmt::format("{}, beyond {:.0f} % of the radius: their springs would throw them apart at the first step",
                                     overlap_note, 100 * initial_overlap_limit),
                         "place the particles apart (or give smaller radii), or set [contact] allow_initial_overlap = true "
                         "to let the stored energy act");
    }
  }

  const auto stable = sim.stable_time_step();
  const Real dt = sim.time_step();
  const double n_steps = sc.steps ? double(*sc.steps) : std::ceil(*sc.end_time / dt);
  if (args.command == "check") {
    const Mesh<Dim>& m = sim.mesh();
    std::string shapes;
    m.for_each_block([&](const auto& b) {
      using S = typename std::decay_t<decltype(b)>::Shape;
      if (b.size()) shapes += fmt::format("{}{} {}", shapes.empty() ? "" : ", ", b.size(), S::name);
    });
    std::string groups;
    for (const auto& g : m.groups()) groups += (groups.empty() ? "" : ", ") + g.name;
    fmt::print(out, "femdem check: {}\n", sc.file.string());
    fmt::print(out, "  model      {}D{}\n", Dim,
               Dim == 2 ? fmt::format(" plane {}, thickness {} m", sc.plane == Plane::strain ? "strain" : "stress", sc.thickness)
                        : std::string{});
    if (m.n_elements() > 0)
      fmt::print(out, "  mesh       {}: {} nodes, {} elements ({})\n", m.source(), m.n_nodes(), m.n_elements(), shapes);
    if (sim.n_particles() > 0) fmt::print(out, "  particles  {}\n", sim.n_particles());
    fmt::print(out, "  groups     {}\n", groups);
    fmt::print(out, "  materials  {}\n", sc.materials.size());
    if constexpr (Solid<Dim, M>::state_field_index("cohesion") >= 0) {
      constexpr int cohesion_field = Solid<Dim, M>::state_field_index("cohesion");  // (looked up by name)
      for (const auto& mat : sc.materials) {
        if (mat.strength_weibull_modulus == 0 || !(mat.cohesion > 0) || !m.has_group(mat.group)) continue;
        // read back from the elements' states, so that the line shows what the model holds
        Real lo = infinity, hi = 0, sum = 0;
        const auto& elements = m.group(mat.group).elements;
        for (const ElementId e : elements) {
          const Real w = sim.element_state_field(e, cohesion_field) / mat.cohesion;
          lo = std::min(lo, w);
          hi = std::max(hi, w);
          sum += w;
        }
        fmt::print(out, "  strength   {}: Weibull modulus {}, seed {}: factors {:.3f} to {:.3f}, mean {:.4f} over {} elements\n",
                   mat.group, mat.strength_weibull_modulus, mat.strength_seed, lo, hi, sum / Real(elements.size()),
                   elements.size());
      }
    }
    if (face_contact_wanted(sc)) fmt::print(out, "  contact    the block's faces touch each other (face contact)\n");
    if (!overlap_note.empty()) fmt::print(out, "  overlap    {}\n", overlap_note);
    if (std::isfinite(stable.dt)) fmt::print(out, "  stable Δt  {:.6g} s (set by {})\n", stable.dt, sim.stable_step_cause());
    fmt::print(out, "  Δt         {:.6g} s ({})\n", dt, sc.dt ? "fixed" : fmt::format("auto, safety {}", sc.safety));
    if constexpr (Conversion::removes_elements)
      fmt::print(out, "  conversion {}{}\n", sc.conversion_rule,
                 sim.release_time() > 0 ? fmt::format(", a converted element's forces fall to zero over {:.6g} s (~{:.0f} steps)",
                                                      sim.release_time(), sim.release_time() / dt)
                                        : std::string(", a converted element's forces vanish at once"));
    fmt::print(out, "  run        {:.0f} steps{}\n", n_steps, sc.end_time ? fmt::format(" to t = {:.6g} s", *sc.end_time) : "");
    fmt::print(out, "OK\n");
    return {0, ""};
  }

  const Real end_time = sc.end_time.value_or(0);
  const Real history_interval = sc.history_interval.value_or(sc.end_time ? end_time / 200 : 0);
  const Schedule history_schedule =
      sc.end_time || sc.history_interval ? every_seconds(history_interval) : every_steps(std::max<Index>(1, Index(*sc.steps / 200)));
  prepare_output_directory(out_dir, restarting);  // validated: now the earlier run's outputs may go
  io::VtkSeries<Dim> vtk(out_dir, sc.vtk_interval > 0 ? every_seconds(sc.vtk_interval) : at_end());
  io::HistoryRecorder<Dim> history(out_dir / "history.csv", history_schedule, probes);
  sim.add_observer(vtk);
  sim.add_observer(history);

  // Quasi-static runs (local damping) watch the unbalanced-force ratio. Its lower quartile over the
  // run measures the loading phase (failure itself is dynamic and raises the ratio for a while):
  // far above the ~1e-3 of a well-resolved loading, it says the loading is too fast.
  std::vector<Real> ratios;
  Real last_ratio = 0;  // the unbalanced-force ratio of the last observed (consistent) state
  sim.add_observer(history_schedule, [&](const SimulatorView<Dim>& s) {
    last_ratio = s.unbalanced_force_ratio();
    if (sc.damping == "local" && s.step_count() > 0) ratios.push_back(last_ratio);
  });
  // the driver's own state travels in the checkpoints as an observer's that never observes
  Real next_checkpoint = sc.checkpoint_interval;
  double wall_before = 0;  // of the runs this one continues
  long n_checkpoints = 0;
  {
    Observer<Dim> driver_state{at_end(), {}, {}, {}, {}};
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
      if (const int sig = stop_signal.load()) {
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
        last_checkpoint = write_checkpoint(out_dir, sim.step_count(), sim.save_checkpoint(labels), sc.checkpoint_keep);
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

  const EnergyLedger e = sim.energy();
  io::JsonObject energy;
  energy.set("external_work", e.external_work).set("kinetic", e.kinetic).set("strain", e.strain).set("plastic", e.plastic);
  energy.set("damping", e.damping).set("contact", e.contact).set("friction", e.friction).set("conversion", e.conversion);
  energy.set("balance_error", e.balance_error()).set("initial", e.initial).set("internal_work", e.internal_work);
  io::JsonObject probe_values;
  for (const auto& [name, value] : history.last_probe_values()) probe_values.set(name, value);
  io::JsonObject summary;
  summary.set("status", status).set("message", result.message);
  summary.set("steps", static_cast<long long>(sim.step_count())).set("time", sim.time()).set("wall_seconds", wall);
  summary.set("dt", sim.time_step()).set("n_nodes", static_cast<long long>(sim.mesh().n_nodes()));
  summary.set("n_elements", static_cast<long long>(sim.mesh().n_elements()));
  summary.set("n_elements_deleted", static_cast<long long>(sim.mesh().n_elements() - sim.n_elements_alive()));
  summary.set("n_particles", static_cast<long long>(sim.n_particles()));
  if constexpr (!std::is_same_v<ContactLaw, NoContact>) {
    Real mass = 0;
    for (Real m : sim.particles().mass()) mass += m;
    summary.set("particle_mass", mass);  // their weight, with [model] gravity, is what supports carry at rest
  }
  summary.set("n_contacts", static_cast<long long>(sim.n_contacts()));
  summary.set("element_steps_per_second", wall > 0 ? double(sim.mesh().n_elements()) * double(sim.step_count()) / wall : 0.0);
  summary.set("particle_steps_per_second", wall > 0 ? double(sim.n_particles()) * double(sim.step_count()) / wall : 0.0);
  summary.set("energy", energy).set("probes", probe_values);
  if (std::isfinite(sim.stable_time_step().dt)) summary.set("stable_dt", sim.stable_time_step().dt);
  summary.set("unbalanced_force_ratio", sim.failed() ? last_ratio : sim.unbalanced_force_ratio());
  summary.set("energy_step", static_cast<long long>(sim.energy_step()));
  summary.set("unbalanced_force_ratio_lower_quartile", ratio_lower_quartile);
  summary.set("threads", args.threads).set("femdem_version", FEMDEM_VERSION_STRING).set("warnings", warnings);
  summary.set("restarted_from", restarting ? fs::absolute(*args.restart).string() : std::string());
  summary.set("n_checkpoints", static_cast<long long>(n_checkpoints));
  summary.set("last_checkpoint", last_checkpoint.string());
  const StepProfile& prof = sim.profile();
  io::JsonObject profile;
  std::string profile_line;
  for (const auto& [name, seconds] : prof.parts()) {
    profile.set(std::string(name), seconds);
    profile_line += fmt::format("{}{} {:.3f} ({:.1f} %)", profile_line.empty() ? "" : ", ", name, seconds,
                                wall > 0 ? 100 * seconds / wall : 0.0);
  }
  profile.set("steps_total", prof.total());
  summary.set("profile", profile).set("n_conversions", static_cast<long long>(sim.n_converted()));
  if (args.profile) fmt::print(out, "profile (wall s): {}; steps {:.3f} of {:.3f} s\n", profile_line, prof.total(), wall);
  Index n_face_contacts = -1;  // -1: off
  if constexpr (requires { sim.face_contact(); })
    if (const auto* faces = sim.face_contact()) n_face_contacts = faces->size();
  summary.set("face_contact", n_face_contacts >= 0);
  if (n_face_contacts >= 0) summary.set("n_face_contacts", static_cast<long long>(n_face_contacts));
  if constexpr (creates_particles_v<Conversion>) {
    summary.set("n_conversions_limited", static_cast<long long>(sim.n_conversions_limited()));
    if (sim.n_conversions_limited() > 0 && !args.quiet)
      fmt::print(err,
                 "femdem: note: {} of {} converted elements had a face or a particle reaching into their void; their "
                 "particles were made smaller to start without overlap{}\n",
                 sim.n_conversions_limited(), sim.n_converted(),
                 n_face_contacts >= 0 ? "" : " (face contact is off: faces that slide into each other are not stopped)");
    write_conversions<Dim>(out_dir / "conversions.csv", sim);
  }
  try {
    io::write_file_atomically(out_dir / "summary.json", summary.dump() + "\n");
  } catch (const OutputError& e) {
    fmt::print(err, "femdem: output failure: {}\n", e.what());
    return {3, e.what()};
  }
  if (!args.quiet && status == "finished")
    fmt::print(out, "finished {} steps to t = {:.6g} s in {:.2f} s; energy balance error {:.2e}; outputs in {}\n",
               sim.step_count(), sim.time(), wall, e.balance_error(), out_dir.string());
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
    return run_with_contacts<Dim, LinearElastic, NoConversion>(true, sc, MeshBuilder<Dim>().build(), {}, args, out_dir,
                                                               out, err);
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
  fs::path work = args.command == "check" ? fs::temp_directory_path() / fmt::format("femdem-check-{}", ::getpid()) : out_dir;
  Mesh<Dim> mesh = [&] {
    try {
      Mesh<Dim> m = io::scene_mesh<Dim>(sc, work);
      if (args.command == "check") fs::remove_all(work);
      return m;
    } catch (...) {
      if (args.command == "check") fs::remove_all(work);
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
