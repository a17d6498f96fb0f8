#include "kido/solver/iteration_log.hpp"

#include <cstdio>

namespace kido {

void printIterationHeader(const Problem& problem, const SolverOptions& options) {
  std::printf("kido IDRR: robot '%s', nv = %d, N = %d, T = %g s, threads = %d, %s\n",
              problem.robot().name().c_str(), problem.robot().nv(), problem.numStages(), problem.horizon(),
              options.threads, options.line_search ? "line search" : "full Newton steps");
  if (problem.hasInequalities()) {
    int m = 0;
    for (int i = 0; i <= problem.numStages(); ++i) m += problem.numInequalities(i);
    std::printf("interior point: %d inequalities, barrier %s from %g, fraction to boundary %g\n", m,
                toString(options.barrier_update), options.barrier_init, options.fraction_to_boundary);
  }
  std::printf("%4s  %14s  %9s  %9s  %9s  %8s  %9s  %9s  %9s  %4s  %10s\n", "iter", "objective", "kkt_error",
              "inf_pr", "inf_du", "barrier", "viol", "alpha_pr", "alpha_du", "hess", "time[ms]");
  std::fflush(stdout);
}

void printIterationRow(const IterationStats& s) {
  // hess: GN = the paper's Gauss-Newton Hessian, ex = exact (second derivatives of ID included)
  // viol: largest violation of an inequality; barrier, viol and alpha_du are 0 without inequalities.
  // "r" after the iteration number: the restoration phase (its objective and KKT error), as in Ipopt.
  std::printf("%4d%c %14.7e  %9.2e  %9.2e  %9.2e  %8.1e  %9.2e  %9.2e  %9.2e  %4s  %10.3f\n", s.iteration,
              s.restoration ? 'r' : ' ', s.cost, s.kkt_error, s.primal_residual, s.dual_residual, s.barrier,
              s.max_violation, s.step_size, s.step_size_dual, s.exact_hessian ? "ex" : "GN", s.time_ms);
  std::fflush(stdout);
}

void printIterationSummary(const SolverResult& r) {
  std::printf("status: %s (%s)\niterations: %d, KKT error: %.3e, cost: %.10e, time: %.3f ms\n",
              toString(r.status), r.reason.c_str(), r.iterations, r.kkt_error, r.cost, r.solve_time_ms);
  if (r.barrier > 0) std::printf("barrier: %.2e, max violation: %.2e\n", r.barrier, r.max_violation);
  std::fflush(stdout);
}

}  // namespace kido
