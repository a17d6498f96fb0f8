#pragma once
// What one run of the constrained arm benchmark produced: per row, the outcome from every initial state
// (first timed repeat) and the solve times of every repeat; the correctness checks; the run's context.

#include <string>
#include <vector>

#include "constrained_run.hpp"

namespace bench {

struct RowResults {
  std::string name, description;
  bool kido = false;
  ConstraintSet constraints = ConstraintSet::None;
  std::vector<SolveOutcome> outcomes;      ///< per initial state (the first timed repeat)
  std::vector<std::vector<double>> times;  ///< per initial state, per repeat: solve() wall time, ms
  bool repeatable = true;                  ///< every repeat took the same iterations to the same status
};

struct CheckResult {
  std::string name;
  double worst = 0;
  double tolerance = 0;
  bool ok = true;
  void add(double value, bool pass);
};

struct RunContext {
  bool quick = false;
  int repeats = 0;
  int max_iterations = 0;
  std::string cpu, load_start, load_end, kido_source, versions, build;
  int logical_cpus = 0;
};

}  // namespace bench
