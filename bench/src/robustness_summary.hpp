#pragma once
// Per-solver counts and statistics of the robustness experiment, and the JSON of it all.

#include <string>
#include <vector>

#include "bench_common.hpp"
#include "robustness_trial.hpp"

namespace bench {

/// Every trial of one solver.
struct SolverRun {
  std::string name;
  std::string settings;  ///< what was set, what was left at the defaults
  std::string measure;   ///< what IterationRecord::measure is for this solver
  double tolerance = 0;  ///< convergence threshold on the measure (for the plot)
  std::vector<TrialRecord> trials;
};

struct SolverSummary {
  int converged = 0, diverged = 0, stalled = 0;
  Summary iterations;  ///< over the converged trials
  Summary time_ms;     ///< over the converged trials
};

SolverSummary summarize(const SolverRun& run);

/// One trial with its per-iterate history as parallel arrays.
std::string jsonTrial(const TrialRecord& t);
/// One solver: settings, summary and every trial.
std::string jsonSolverRun(const SolverRun& run);

}  // namespace bench
