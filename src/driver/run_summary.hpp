#pragma once
// summary.json (docs/scene-format.md's keys and femdem's additions), from the Simulator at the
// end of a run and what the driver's loop saw of it.
#include "femdem/conversion/rules.hpp"
#include "femdem/core/thread_pool.hpp"
#include "femdem/io/json.hpp"
#include "femdem/time/energy_ledger.hpp"
#include "femdem/time/step_profile.hpp"
#include "femdem/version.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

namespace femdem::cli {

/// What the driver's loop knows of a run that the Simulator does not.
struct RunFacts {
  std::string status, message;
  double wall_seconds = 0;               ///< of this run and those it continues
  int threads = 1;
  int ranks = 1;                         ///< MPI processes (mpirun -np N)
  long long exchange_bytes = 0;          ///< all ranks send per step (fem/element_ranks.hpp)
  long long shared_nodes = 0, shared_corners = 0;  ///< on the parts' boundaries (fem/element_ranks.hpp)
  std::string warnings;                  ///< "; "-separated
  std::string restarted_from;            ///< the checkpoint (absolute), "" for a fresh run
  long n_checkpoints = 0;
  std::string last_checkpoint;
  Real last_ratio = 0;                   ///< the unbalanced-force ratio last observed
  Real ratio_lower_quartile = 0;
  io::JsonObject probe_values;
  std::vector<long long> peak_memory_bytes;  ///< of each rank, in rank order (getrusage)
};

/// The step profile as `name seconds (share %)`, comma-separated (the --profile line).
[[nodiscard]] inline std::string profile_line(const StepProfile& prof, double wall) {
  std::string line;
  for (const auto& [name, seconds] : prof.parts())
    line += fmt::format("{}{} {:.3f} ({:.1f} %)", line.empty() ? "" : ", ", name, seconds, wall > 0 ? 100 * seconds / wall : 0.0);
  return line;
}

/// The number of face contacts, -1 where face contact is off (or the Simulator has no contacts).
template <class Sim>
[[nodiscard]] Index face_contact_count(const Sim& sim) {
  if constexpr (requires { sim.face_contact(); })
    if (const auto* faces = sim.face_contact()) return faces->size();
  return -1;
}

template <class Conversion, class Sim>
[[nodiscard]] io::JsonObject run_summary(const Sim& sim, const RunFacts& f) {
  const double wall = f.wall_seconds;
  const EnergyLedger e = sim.energy();
  io::JsonObject energy;
  energy.set("external_work", e.external_work).set("kinetic", e.kinetic).set("strain", e.strain).set("plastic", e.plastic);
  energy.set("hourglass", e.hourglass);
  energy.set("damping", e.damping).set("contact", e.contact).set("friction", e.friction).set("conversion", e.conversion);
  energy.set("balance_error", e.balance_error()).set("initial", e.initial).set("internal_work", e.internal_work);
  io::JsonObject summary;
  summary.set("status", f.status).set("message", f.message);
  summary.set("steps", static_cast<long long>(sim.step_count())).set("time", sim.time()).set("wall_seconds", wall);
  summary.set("dt", sim.time_step()).set("n_nodes", static_cast<long long>(sim.mesh().n_nodes()));
  summary.set("n_elements", static_cast<long long>(sim.mesh().n_elements()));
  summary.set("n_elements_deleted", static_cast<long long>(sim.mesh().n_elements() - sim.n_elements_alive()));
  summary.set("n_particles", static_cast<long long>(sim.n_particles()));
  if constexpr (requires { sim.particles(); }) {
    Real mass = 0;
    for (Real m : sim.particles().mass()) mass += m;
    summary.set("particle_mass", mass);  // their weight, with [model] gravity, is what supports carry at rest
  }
  summary.set("n_contacts", static_cast<long long>(sim.n_contacts()));
  summary.set("element_steps_per_second", wall > 0 ? double(sim.mesh().n_elements()) * double(sim.step_count()) / wall : 0.0);
  summary.set("particle_steps_per_second", wall > 0 ? double(sim.n_particles()) * double(sim.step_count()) / wall : 0.0);
  summary.set("energy", energy).set("probes", f.probe_values);
  if (std::isfinite(sim.stable_time_step().dt)) summary.set("stable_dt", sim.stable_time_step().dt);
  summary.set("unbalanced_force_ratio", sim.failed() ? f.last_ratio : sim.unbalanced_force_ratio());
  summary.set("energy_step", static_cast<long long>(sim.energy_step()));
  summary.set("unbalanced_force_ratio_lower_quartile", f.ratio_lower_quartile);
  summary.set("threads", f.threads).set("ranks", f.ranks).set("femdem_version", FEMDEM_VERSION_STRING).set("warnings", f.warnings);
  // how the threads fared: loops the pool ran alone because its workers did not get the cores
  const auto pool = parallel::ChunkPool::instance().statistics();
  io::JsonObject thread_pool;
  thread_pool.set("loops_shared", static_cast<long long>(pool.loops_shared));
  thread_pool.set("loops_backed_off", static_cast<long long>(pool.loops_backed_off));
  thread_pool.set("back_offs", static_cast<long long>(pool.back_offs));
  summary.set("thread_pool", thread_pool);
  // the largest rank's peak resident memory: what one machine must hold (each rank holds the
  // whole model today, docs/performance.md); with ranks, their sum too
  if (!f.peak_memory_bytes.empty()) {
    long long largest = 0, all = 0;
    for (long long b : f.peak_memory_bytes) largest = std::max(largest, b), all += b;
    summary.set("peak_memory_bytes", largest);
    if (f.ranks > 1) summary.set("peak_memory_bytes_all_ranks", all);
  }
  if (f.ranks > 1) {  // what the ranks exchange per step
    summary.set("exchange_bytes_per_step", f.exchange_bytes);
    summary.set("shared_nodes", f.shared_nodes).set("shared_corners", f.shared_corners);
    if constexpr (requires { sim.n_balances(); })  // (SimulatorOptions::balance_interval)
      summary.set("load_balances", static_cast<long long>(sim.n_balances())).set("yield_cost_factor", sim.yield_cost_factor());
  }
  summary.set("restarted_from", f.restarted_from);
  summary.set("n_checkpoints", static_cast<long long>(f.n_checkpoints));
  summary.set("last_checkpoint", f.last_checkpoint);
  const StepProfile& prof = sim.profile();
  io::JsonObject profile;
  for (const auto& [name, seconds] : prof.parts()) profile.set(std::string(name), seconds);
  profile.set("steps_total", prof.total());
  summary.set("profile", profile).set("n_conversions", static_cast<long long>(sim.n_converted()));
  const Index n_face_contacts = face_contact_count(sim);
  summary.set("face_contact", n_face_contacts >= 0);
  if (n_face_contacts >= 0) summary.set("n_face_contacts", static_cast<long long>(n_face_contacts));
  if constexpr (creates_particles_v<Conversion>)
    summary.set("n_conversions_limited", static_cast<long long>(sim.n_conversions_limited()));
  return summary;
}

}  // namespace femdem::cli
