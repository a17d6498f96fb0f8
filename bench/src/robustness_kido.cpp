// kido trials of the robustness experiment.
#include "robustness_kido.hpp"

#include <exception>
#include <sstream>

#include "bench_common.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;

bool solutionFinite(const kido::Solution& s) {
  for (const auto* vs : {&s.q, &s.v, &s.a, &s.u})
    for (const VectorXd& x : *vs)
      if (!x.allFinite()) return false;
  return true;
}

void copyHistory(const kido::SolverResult& r, TrialRecord& t) {
  for (const kido::IterationStats& s : r.history)
    t.history.push_back(
        {s.iteration, s.kkt_error, s.cost, s.primal_residual, s.dual_residual, s.step_size, 0.0, s.time_ms});
}

}  // namespace

TrialRecord runKidoTrial(kido::Problem& problem, kido::Solver& solver, const VectorXd& q0,
                         const VectorXd& v0) {
  problem.setInitialState(q0, v0);
  solver.initializeFromInitialState();
  TrialRecord t;
  kido::SolverResult r;
  bool threw = false;
  const auto start = Clock::now();
  try {
    r = solver.solve();
  } catch (const std::exception& e) {
    threw = true;
    t.reason = e.what();
  }
  t.time_ms = millisecondsSince(start);
  copyHistory(r, t);
  t.iterations = r.iterations;
  t.final_measure = r.kkt_error;
  t.final_cost = r.cost;
  t.initial_cost = t.history.empty() ? r.cost : t.history.front().cost;
  t.status = threw ? "exception" : kido::toString(r.status);
  if (r.converged()) {
    t.outcome = Outcome::Converged;
    t.reason = r.reason;
    return t;
  }
  if (!threw) t.reason = r.reason;
  const bool healthy = historyFinite(t) && solutionFinite(solver.solution()) &&
                       r.status != kido::SolverStatus::NumericalFailure;
  classifyFailure(t, threw, healthy, r.reason);
  return t;
}

std::string describe(const kido::SolverOptions& o) {
  std::ostringstream s;
  s << "kido::Solver: line_search = " << (o.line_search ? "true" : "false")
    << ", exact_hessian = " << (o.exact_hessian ? "true" : "false")
    << ", switch_to_exact_hessian = " << (o.switch_to_exact_hessian ? "true" : "false")
    << ", max_iterations = " << o.max_iterations << ", kkt_tolerance = " << o.kkt_tolerance
    << ", threads = " << o.threads;
  if (o.line_search)
    s << ", armijo = " << o.armijo << ", backtracking = " << o.backtracking << ", min_step = " << o.min_step;
  return s.str();
}

}  // namespace bench
