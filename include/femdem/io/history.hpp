#pragma once
/// \file io/history.hpp
/// history.csv: one row per history interval with the probes and the energy ledger.
/// Columns (the scene-format contract, then femdem's additions at the end):
///   step,time,<probes...>,kinetic,strain,plastic,damping,contact,friction,external_work,
///   n_elements,n_particles,n_contacts,conversion,balance_error,unbalanced_ratio,dt
/// The file is rewritten whole (atomically) at most every `flush_seconds` of wall time and at
/// finish(), so a killed run leaves a complete file with the rows written so far. A checkpoint
/// holds the rows; restored, the recorder writes them at once and continues after them.
#include "femdem/io/probes.hpp"
#include "femdem/observer.hpp"

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace femdem::io {

template <int Dim>
class HistoryRecorder {
 public:
  /// `rank`: this process's in a run spread over ranks (only the first writes; it alone
  /// rewrites the file on a restart). With a collective probe (a mean stress) the observer is
  /// called on every rank, which sums its own elements (Observer::collective).
  HistoryRecorder(std::filesystem::path file, Schedule schedule, std::vector<Probe<Dim>> probes,
                  double flush_seconds = 2.0, int rank = 0);
  [[nodiscard]] Observer<Dim> observer() const;
  operator Observer<Dim>() const { return observer(); }  // NOLINT

  /// The last recorded value of each probe (for summary.json), in probe order.
  [[nodiscard]] std::vector<std::pair<std::string, Real>> last_probe_values() const;
  /// Writes the file now.
  void flush() const;

 private:
  struct State {
    std::filesystem::path file;
    std::vector<Probe<Dim>> probes;
    double flush_seconds;
    std::string header;
    std::vector<std::string> rows;
    std::vector<Real> last_values;
    Index last_step = -1;
    int rank = 0;
    std::chrono::steady_clock::time_point last_flush = std::chrono::steady_clock::now();
    void record(const SimulatorView<Dim>& sim);
    void write() const;
    template <class Archive>
    void serialize(Archive& ar) {
      ar(rows, last_values, last_step);
    }
  };
  Schedule schedule_;
  std::shared_ptr<State> state_;
};

extern template class HistoryRecorder<2>;
extern template class HistoryRecorder<3>;

}  // namespace femdem::io
