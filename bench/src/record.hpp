#pragma once
// What the sweep measures for one solver in one cell (case × N × threads).

#include <string>
#include <vector>

#include "bench_common.hpp"

namespace bench {

struct Record {
  std::string solver;
  std::string init;                       ///< initial guess, in words
  std::vector<double> solve_ms, iter_ms;  ///< one entry per timed solve (repeats × states)
  std::vector<int> iterations;            ///< per initial state (first timed repeat)
  std::vector<double> cost;               ///< per initial state
  std::vector<int> converged;             ///< per initial state
  std::vector<double> final_stop;         ///< per state: kido's KKT error, crocoddyl's stopping value
  std::vector<std::string> status;        ///< per state
  bool deterministic = true;              ///< same iterations and cost in every repeat

  Record() = default;
  Record(std::string name, std::string initial_guess, int states)
      : solver(std::move(name)),
        init(std::move(initial_guess)),
        iterations(states, 0),
        cost(states, 0),
        converged(states, 0),
        final_stop(states, 0),
        status(states, "") {}

  Summary solveSummary() const { return summarize(solve_ms); }
  Summary iterSummary() const { return summarize(iter_ms); }
  /// Solve time of the converged solves only (time to converge).
  Summary convergedSolveSummary() const {
    std::vector<double> ms;
    const std::size_t S = converged.size();
    for (std::size_t k = 0; k < solve_ms.size(); ++k)
      if (S > 0 && converged[k % S]) ms.push_back(solve_ms[k]);
    return summarize(ms);
  }
  int convergedCount() const {
    int c = 0;
    for (int x : converged) c += x;
    return c;
  }
  int minIterations() const;
  int maxIterations() const;

  void add(int repeat, int state, double ms, int iters, double cost_value, bool ok, double stop,
           const std::string& status_text) {
    solve_ms.push_back(ms);
    iter_ms.push_back(iters > 0 ? ms / iters : ms);
    if (repeat == 0) {
      iterations[state] = iters;
      cost[state] = cost_value;
      converged[state] = ok ? 1 : 0;
      final_stop[state] = stop;
      status[state] = status_text;
    } else if (iterations[state] != iters || cost[state] != cost_value) {
      deterministic = false;
    }
  }
};

inline int Record::minIterations() const {
  int m = iterations.empty() ? 0 : iterations.front();
  for (int x : iterations) m = std::min(m, x);
  return m;
}
inline int Record::maxIterations() const {
  int m = 0;
  for (int x : iterations) m = std::max(m, x);
  return m;
}

}  // namespace bench
