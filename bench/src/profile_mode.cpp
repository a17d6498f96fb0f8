#include "profile_mode.hpp"

#include <algorithm>
#include <cstdio>

namespace bench {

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
