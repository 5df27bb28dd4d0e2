#include "femdem/io/history.hpp"

#include "femdem/io/atomic_file.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace femdem::io {

template <int Dim>
HistoryRecorder<Dim>::HistoryRecorder(std::filesystem::path file, Schedule schedule, std::vector<Probe<Dim>> probes,
                                      double flush_seconds, int rank)
    : schedule_(schedule), state_(std::make_shared<State>()) {
  state_->file = std::move(file);
  state_->rank = rank;
  state_->probes = std::move(probes);
  state_->flush_seconds = flush_seconds;
  std::string h = "step,time";
  for (const auto& p : state_->probes) h += "," + p.name();
  h += ",kinetic,strain,plastic,damping,contact,friction,external_work,n_elements,n_particles,n_contacts";
  h += ",conversion,balance_error,unbalanced_ratio,dt,hourglass";
  state_->header = h;
}

template <int Dim>
void HistoryRecorder<Dim>::State::record(const SimulatorView<Dim>& sim) {
  if (last_step == sim.step_count()) return;
  last_step = sim.step_count();
  const EnergyLedger e = sim.energy();
  std::string row = fmt::format("{},{:.10e}", sim.step_count(), sim.time());
  last_values.clear();
  for (const auto& p : probes) {
    const Real v = p.evaluate(sim);
    last_values.push_back(v);
    row += fmt::format(",{:.10e}", v);
  }
  row += fmt::format(",{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e}", e.kinetic, e.strain, e.plastic,
                     e.damping, e.contact, e.friction, e.external_work);
  row += fmt::format(",{},{},{}", sim.n_elements_alive(), sim.n_particles(), sim.n_contacts());
  row += fmt::format(",{:.10e},{:.6e},{:.6e},{:.6e},{:.10e}", e.conversion, e.balance_error(), sim.unbalanced_force_ratio(),
                     sim.time_step(), e.hourglass);
  rows.push_back(std::move(row));
  const auto now = std::chrono::steady_clock::now();
  if (sim.rank() == 0 && std::chrono::duration<double>(now - last_flush).count() >= flush_seconds) {
    write();
    last_flush = now;
  }
}

template <int Dim>
void HistoryRecorder<Dim>::State::write() const {
  std::string out = header + "\n";
  for (const auto& r : rows) out += r + "\n";
  write_file_atomically(file, out);
}

template <int Dim>
Observer<Dim> HistoryRecorder<Dim>::observer() const {
  auto s = state_;
  Observer<Dim> o{schedule_, [s](const SimulatorView<Dim>& sim) { s->record(sim); },
                  [s](const SimulatorView<Dim>& sim) {
                    if (!sim.failed()) s->record(sim);  // a failed step's state may hold NaN
                    if (sim.rank() == 0) s->write();
                  },
                  {},
                  {},
                  false,  // (a mean stress sums its rank's own elements: collective)
                  std::any_of(s->probes.begin(), s->probes.end(), [](const Probe<Dim>& p) { return p.collective(); })};
  o.save = [s](CheckpointWriter& w) { s->serialize(w); };
  o.restore = [s](CheckpointReader& r) {
    s->serialize(r);
    if (s->rank == 0) s->write();
  };
  return o;
}

template <int Dim>
std::vector<std::pair<std::string, Real>> HistoryRecorder<Dim>::last_probe_values() const {
  std::vector<std::pair<std::string, Real>> out;
  for (std::size_t i = 0; i < state_->probes.size() && i < state_->last_values.size(); ++i)
    out.emplace_back(state_->probes[i].name(), state_->last_values[i]);
  return out;
}

template <int Dim>
void HistoryRecorder<Dim>::flush() const {
  state_->write();
}

template class HistoryRecorder<2>;
template class HistoryRecorder<3>;

}  // namespace femdem::io
