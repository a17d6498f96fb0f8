#include "profile_mode.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "bench_common.hpp"

namespace bench {

void runPhases(const Case& c, const std::vector<InitialState>& states, int N, const std::vector<int>& threads,
               int repeats, const SweepSettings& settings) {
  // The two halves of one iteration, each timed alone: the parallel part (Algorithm 1 lines 1-3 over all
  // stages: dynamics, derivatives, costs, condensing) and the serial part (Riccati recursion lines 4-6,
  // then the expansion lines 7-9). Both at the first iterate of the first state, repeated.
  auto problem = c.kidoProblem(N, settings.horizon);
  problem->setInitialState(states.front().q0, states.front().v0);
  for (int t : threads) {
    kido::SolverOptions options;
    options.threads = t;
    kido::Solver solver(problem, options);
    std::vector<double> evaluate_ms, direction_ms;
    for (int k = 0; k < repeats + 3; ++k) {  // 3 warm-up rounds
      auto start = Clock::now();
      solver.evaluate();
      const double e = millisecondsSince(start);
      start = Clock::now();
      solver.computeDirection();
      const double d = millisecondsSince(start);
      if (k >= 3) evaluate_ms.push_back(e), direction_ms.push_back(d);
    }
    std::printf(
        "phases %s N=%d threads=%d: evaluate (lines 1-3) %.4f ms, Riccati + expansion (4-9) %.4f ms "
        "(medians of %d)\n",
        c.name.c_str(), N, t, summarize(evaluate_ms).median, summarize(direction_ms).median, repeats);
  }
}

void runProfile(const Case& c, const std::vector<InitialState>& states, const std::string& solver, int N,
                int solves, const SweepSettings& settings) {
  auto problem = c.kidoProblem(N, settings.horizon);
  kido::SolverOptions options;
  options.max_iterations = settings.max_iterations;
  options.line_search = solver != "kido-noLS";
  options.switch_to_exact_hessian = solver != "kido-noLS";  // as in the sweep: the paper's method
  kido::Solver kido_solver(problem, options);
  std::unique_ptr<CrocRunner> croc;
  CrocOptions co;
  co.num_stages = N;
  co.horizon = settings.horizon;
  co.max_iterations = settings.max_iterations;
  if (solver == "fddp") croc = c.crocRunner(CrocMethod::FDDP, co);
  if (solver == "ddp") croc = c.crocRunner(CrocMethod::DDP, co);
  if (solver == "intro") croc = c.crocRunner(CrocMethod::IntroInvDyn, co);
  long iterations = 0;
  const auto start = Clock::now();
  for (int k = 0; k < solves; ++k) {
    const InitialState& s = states[k % states.size()];
    if (croc) {
      croc->setInitialState(s.q0, s.v0);
      iterations += croc->solve().iterations;
    } else {
      problem->setInitialState(s.q0, s.v0);
      kido_solver.initializeFromInitialState();
      iterations += kido_solver.solve().iterations;
    }
  }
  const double ms = millisecondsSince(start);
  std::printf("profile %s on %s, N=%d: %d solves, %ld iterations, %.4f ms per iteration\n", solver.c_str(),
              c.name.c_str(), N, solves, iterations, ms / std::max(1L, iterations));
}

}  // namespace bench
