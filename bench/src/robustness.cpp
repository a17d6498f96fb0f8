// The paper's Fig. 2 with many trials: the 7-DOF arm (T = 1 s, N = 50) from random initial states, four kido
// variants and crocoddyl's FDDP and DDP at their defaults; outcomes, iterations, times, per-iterate measures.
#include <cstdio>

#include "problem.hpp"

namespace bench {

int runRobustness(Options& o) {
  Experiment e(o, "robustness", 300);
  const int trials = o.get("trials", e.quick ? 5 : 200);
  const ProblemSpec arm = makeSpec("panda", e.robots_dir, "", o.get<std::string>("urdf", ""));
  o.finish();
  if (!arm.robot) throw std::invalid_argument(arm.missing + "; or pass --urdf path/to/panda.urdf");

  Runners solvers;
  using Method = kido::LineSearchMethod;
  auto kido = [&](const char* name, bool line_search, bool exact_hessian, bool switch_to_exact_hessian,
                  Method method = Method::Filter) {
    kido::SolverOptions options;
    options.max_iterations = e.max_iterations, options.kkt_tolerance = 1e-8,
    options.line_search = line_search, options.line_search_method = method;
    options.exact_hessian = exact_hessian, options.switch_to_exact_hessian = switch_to_exact_hessian;
    solvers.push_back(std::make_unique<KidoRunner>(name, kidoProblem(arm, 50), options));
  };
  kido("kido-noLS (full Newton, Gauss-Newton: the paper)", false, false, false);
  kido("kido GN (line search, no Hessian switch)", true, false, false);
  kido("kido (defaults: filter line search, Hessian switch)", true, false, true);
  kido("kido, merit line search (Hessian switch)", true, false, true, Method::Merit);
  kido("kido exact Hessian (line search)", true, true, false);
  const std::size_t kido_count = solvers.size();
  const CrocSpec recorded{&arm, 50, 1, e.max_iterations, true};
  solvers.push_back(makeCroc("crocoddyl-FDDP", CrocMethod::FDDP, recorded));
  solvers.push_back(makeCroc("crocoddyl-DDP", CrocMethod::DDP, recorded));

  // Trial t starts from mt19937(seed + t).
  std::vector<State> states;
  for (int t = 0; t < trials; ++t) states.push_back(drawStates(arm, 1, e.seed + t, 10.0).front());
  printMachine(
      strf("kido robustness (the paper's Fig. 2): panda (7 DOF), costs (28)/(29), T = 1 s, N = 50; %s mode, "
           "%d trials (seeds %u + t), max %d iterations, 1 thread",
           e.mode(), trials, e.seed, e.max_iterations));

  // crocoddyl's costs are kido's: the sweep checks that on this spec (makeSpec("panda")), one builder for
  // both.
  Checks& checks = e.checks;
  auto after = [&](const Runner& solver, std::size_t k, std::size_t, Solve& s) {
    if (k >= kido_count) {
      const double stop = s.extra.at("stop_definition_mismatch");
      return checks.atMost("crocoddyl get_stop() vs |d_0 + d_1/2| from get_d() (relative)", 1e-12, stop);
    }
    if (!s.converged) return;
    const double kkt = std::max(s.stop, s.history.back().measure);
    checks.atMost("converged kido trials: final KKT error", 1e-8, kkt);
    const kido::Solution solution = solver.trajectory();
    const Replay r = replay(arm.robot->model(), solution, kkt);
    s.extra["rollout_drift"] = r.rollout, s.extra["one_step_defect"] = r.one_step;
    checks.atMost("converged kido trials: aba explicit-Euler one-step defect / its bound from the KKT error",
                  1, r.ratio);
    checks.atMost("converged kido trials: |(q, v) - aba explicit-Euler rollout of u|_inf", kRolloutTolerance,
                  r.rollout);
    if (k > 0) return;
    const double croc = solvers[kido_count]->cost(solution);  // crocoddyl's cost at kido's solution
    const double gap = std::abs(croc - s.cost) / std::max(std::abs(s.cost), 1e-300);
    checks.atMost("crocoddyl's cost vs kido's at the same trajectory (relative)", 1e-12, gap);
  };
  e.timing.warmup = false;
  e.cells = {runCell({"panda", 7, 50, 1, states}, solvers, e.timing, nullptr, after)};
  return e.finish(J().add("benchmark", "robustness_fig2", "mode", e.mode(), "problem", arm.json(), "seed",
                          e.seed, "trials", trials, "max_iterations", e.max_iterations));  // BENCHMARKS.md
}

}  // namespace bench
