#pragma once
/// \file observer.hpp
/// Observers — output writers, probes, user callbacks — and when they are called. An
/// ObserverList keeps each observer's next due time and step; the Simulator asks it whether a
/// step ends at an observation (the energy ledger is evaluated then) and calls the due ones.
#include "femdem/core/checkpoint.hpp"
#include "femdem/simulator_view.hpp"

#include <exception>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace femdem {

/// When an observer is called: every `seconds` of simulated time, or every `steps` steps.
struct Schedule {
  Real seconds = 0;
  Index steps = 0;
};
[[nodiscard]] inline Schedule every_seconds(Real s) { return {s, 0}; }
[[nodiscard]] inline Schedule every_steps(Index n) { return {0, n}; }
/// Only at finish(): the final state.
[[nodiscard]] inline Schedule at_end() { return {0, 0}; }

template <int Dim>
struct Observer {
  Schedule schedule;
  std::function<void(const SimulatorView<Dim>&)> observe;
  std::function<void(const SimulatorView<Dim>&)> finish;  ///< optional, called by finish()
  /// Optional: the observer's own state (rows recorded, files listed) into a checkpoint, and
  /// back from one, so that a restarted run's outputs continue those of the run that saved it.
  std::function<void(CheckpointWriter&)> save;
  std::function<void(CheckpointReader&)> restore;
  /// Whether it reads the stresses or states of elements its rank does not compute (a run on
  /// ranks brings every element's to every rank before calling such an observer; outputs of
  /// nodes, particles and energies alone need not wait for that).
  bool reads_element_states = true;
  /// Whether it calls the ranks' collectives (view.communicator()): then every rank calls it,
  /// alike, whatever ObservedOn it was added with.
  bool collective = false;
};

/// Where an observer is called in a run spread over ranks: on the first rank (which then sees
/// every element's state; the outputs written once), or on every rank (a collective writer,
/// each rank writing its own part: SimulatorView::owns_element()).
enum class ObservedOn { first_rank, every_rank };

/// The observers of a run with their schedules' next due time and step.
template <int Dim>
class ObserverList {
 public:
  void add(Observer<Dim> o, ObservedOn on = ObservedOn::first_rank) {
    if (o.collective) on = ObservedOn::every_rank;
    entries_.push_back({std::move(o), 0, 0, on});
  }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }

  /// Every schedule starts again at time 0 and step 0 (the run starts).
  void restart() {
    for (auto& e : entries_) e.next_time = 0, e.next_step = 0;
  }

  /// Whether an observer is due after the step from (time, step) with dt.
  [[nodiscard]] bool due_after_step(Real time, Real dt, Index step) const {
    const Real t_next = time + dt;
    for (const auto& e : entries_) {
      const Schedule& s = e.observer.schedule;
      if (s.seconds > 0 && t_next >= e.next_time - 1e-9 * s.seconds) return true;
      if (s.steps > 0 && step + 1 >= e.next_step) return true;
    }
    return false;
  }

  /// Whether observe_due(…, time, step, initial) would call an observer; `reading_states`: one
  /// that reads element states (Observer::reads_element_states).
  [[nodiscard]] bool due_now(Real time, Index step, bool initial, bool reading_states = false) const {
    for (const auto& e : entries_) {
      if (reading_states && !e.observer.reads_element_states) continue;
      const Schedule& s = e.observer.schedule;
      if (initial && (s.seconds > 0 || s.steps > 0)) return true;
      if (s.seconds > 0 && time >= e.next_time - 1e-9 * s.seconds) return true;
      if (s.steps > 0 && step >= e.next_step) return true;
    }
    return false;
  }

  /// Calls the observers due at (time, step) and moves their schedules on; `initial`: every
  /// observer with a schedule is due (the state before the first step). `first_rank` false (the
  /// other ranks of a distributed run): only the every-rank observers are called, the others'
  /// schedules move on. An observer that throws does not stop the others (a collective one must
  /// still meet the other ranks): the first exception is thrown after them.
  void observe_due(const SimulatorView<Dim>& view, Real time, Index step, bool initial, bool first_rank = true) {
    std::exception_ptr failed;
    for (auto& e : entries_) {
      const Schedule& s = e.observer.schedule;
      bool due = false;
      if (s.seconds > 0 && time >= e.next_time - 1e-9 * s.seconds) {
        due = true;
        while (e.next_time <= time + 1e-9 * s.seconds) e.next_time += s.seconds;
      }
      if (s.steps > 0 && step >= e.next_step) {
        due = true;
        e.next_step = step + s.steps;
      }
      if (initial && (s.seconds > 0 || s.steps > 0)) due = true;
      if (due && called_here(e, first_rank) && e.observer.observe) call(failed, e.observer.observe, view);
    }
    if (failed) std::rethrow_exception(failed);
  }

  /// Calls the finish hooks (last outputs, collection files); `first_rank` as for observe_due().
  void finish(const SimulatorView<Dim>& view, bool first_rank = true) {
    std::exception_ptr failed;
    for (auto& e : entries_)
      if (called_here(e, first_rank) && e.observer.finish) call(failed, e.observer.finish, view);
    if (failed) std::rethrow_exception(failed);
  }

  /// The schedules and each observer's own state as one string (its hooks may be absent).
  template <class Archive>
  void serialize(Archive& ar) {
    std::uint64_t n = entries_.size();
    ar(n);
    if constexpr (Archive::loading) ar.expect_size("observers", std::size_t(n), entries_.size());
    for (auto& e : entries_) {
      ar(e.next_time, e.next_step);
      std::string own;
      if constexpr (Archive::loading) {
        ar(own);
        if (e.observer.restore) {
          CheckpointReader r(own, ar.source());
          e.observer.restore(r);
          r.expect_end();
        }
      } else {
        if (e.observer.save) {
          CheckpointWriter w;
          e.observer.save(w);
          own = w.take();
        }
        ar(own);
      }
    }
  }

 private:
  struct Entry {
    Observer<Dim> observer;
    Real next_time;
    Index next_step;
    ObservedOn on;
  };
  static bool called_here(const Entry& e, bool first_rank) { return first_rank || e.on == ObservedOn::every_rank; }
  /// hook(view), its exception kept in `failed` when it is the first.
  static void call(std::exception_ptr& failed, const std::function<void(const SimulatorView<Dim>&)>& hook,
                   const SimulatorView<Dim>& view) {
    try {
      hook(view);
    } catch (...) {
      if (!failed) failed = std::current_exception();
    }
  }
  std::vector<Entry> entries_;
};

}  // namespace femdem
