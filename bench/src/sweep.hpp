#pragma once
// One cell of the sweep: a case at one horizon N and thread count, every solver timed over the same
// initial states, interleaved (for each repeat, for each state: kido, kido-noLS, FDDP, DDP, Intro), with
// the dynamics floor N·(t_RNEA + t_dRNEA) sampled between the repeats of that cell.

#include <string>
#include <vector>

#include "cases.hpp"
#include "record.hpp"

namespace bench {

/// Solver names, in the order they run and are reported.
extern const std::vector<std::string> kSolverNames;

struct SweepSettings {
  double horizon = 1.0;       ///< T
  int max_iterations = 100;   ///< every solver
  int max_repeats = 30;       ///< timed repeats of each (solver, state), at most
  int min_repeats = 3;        ///< at least (when the budget is exceeded)
  double budget_seconds = 8;  ///< per cell: repeats = budget / (time of one repeat), clamped
  bool warmup = true;         ///< one untimed round first
  int floor_batches = 5;      ///< floor samples per repeat (of 50 calls each)
  unsigned seed = 20210530;
};

struct Cell {
  std::string case_name;
  int nv = 0, N = 0, threads = 0;
  int repeats = 0;
  std::vector<Record> records;  ///< in kSolverNames order
  Summary floor_rnea_us, floor_drnea_us;
  double th_stop = 0;           ///< crocoddyl's stopping threshold (FDDP's; default)
  bool croc_threads_ok = true;  ///< every crocoddyl problem runs the requested thread count
  std::string load_start, load_end;
  double floorMs() const { return N * (floor_rnea_us.median + floor_drnea_us.median) / 1e3; }
  const Record& record(const std::string& solver) const;
};

Cell runCell(const Case& c, const std::vector<InitialState>& states, int N, int threads,
             const SweepSettings& settings);

}  // namespace bench
