// The speed sweeps on grids of cells (horizons x threads), each cell with its dynamics floor; correctness
// checks per robot and over the cells; --profile. The Fig. 1 sweep (issue 3): kido (with and without line
// search) against crocoddyl 3.2.1's FDDP, DDP and Intro (its inverse-dynamics formulation) on fixed-base
// robots of 7, 14 and 32 DOF, N = 50/100. --legged (issue 10): the same solvers on the paper's Fig. 3 posture
// problem, ANYmal on four point contacts, N = 20/50: crocoddyl on its contact forward and inverse dynamics,
// with the same costs as far as it expresses them; it has no hard inequalities, so its friction cones are
// quadratic-barrier costs and it has no joint limits.
#include <strings.h>

#include <cstdio>

#include "problem.hpp"

namespace bench {

namespace {

/// The experiment: which robots, sizes and thread counts, how many states and repeats; --legged: other
/// defaults.
struct Sweep : Experiment {
  Sweep(Options& o, bool legged) : Experiment(o, legged ? "legged" : "sweep", legged ? 300 : 100) {
    const std::vector<std::string> arms = {"panda", "iiwa", "baxter", "talos"};
    robots = o.get("robots", legged ? std::vector<std::string>{"anymal"} : arms);
    const bool horizons_given = o.flag("horizons");  // else quick mode's cells: the first horizon only
    check_horizons = o.get("horizons", legged ? std::vector<int>{20, 50} : std::vector<int>{50, 100});
    horizons = quick && !horizons_given ? std::vector<int>{check_horizons.front()} : check_horizons;
    threads = o.get("threads", std::vector<int>{1, 2});
    states = o.get("states", quick ? 1 : 5);          // initial states per robot
    v_scale = o.get("v-scale", legged ? 0.2 : 10.0);  // v0 in [-10, 10] as in the paper; ANYmal: standing
    readTiming(o, legged ? 20 : 30);
  }
  std::vector<std::string> robots;
  std::vector<int> check_horizons;
  int states;
  double v_scale;
};

/// The solvers of a cell: kido (defaults), kido-noLS (the paper: full Gauss-Newton steps), crocoddyl's FDDP,
/// DDP and Intro.
Runners solvers(const ProblemSpec& arm, int N, int threads, int max_iterations) {
  Runners out;
  for (const bool paper : {false, true}) {
    kido::SolverOptions o;
    o.max_iterations = max_iterations, o.threads = threads,
    o.line_search = o.switch_to_exact_hessian = !paper;
    out.push_back(std::make_unique<KidoRunner>(paper ? "kido-noLS" : "kido", kidoProblem(arm, N), o));
  }
  const std::pair<const char*, CrocMethod> croc[] = {
      {"FDDP", CrocMethod::FDDP}, {"DDP", CrocMethod::DDP}, {"Intro-invdyn", CrocMethod::Intro}};
  for (const auto& [name, method] : croc)
    out.push_back(makeCroc(name, method, {&arm, N, threads, max_iterations}));
  return out;
}

/// Per robot, before the timings: the same costs everywhere, crocoddyl's dynamics are pinocchio's, kido's
/// solutions obey pinocchio's dynamics, and (once) that wrong torques fail that replay check.
void checkArm(const ProblemSpec& arm, Sweep& s, const State& x, bool negative_control) {
  const pinocchio::Model& model = arm.robot->model();
  Checks& checks = s.checks;
  const double aba = crocAbaMismatch(arm, 100, s.seed + 1);
  checks.atMost(arm.name + ": crocoddyl's forward dynamics vs pinocchio::aba, max |da|", 1e-9, aba);
  const int N = s.check_horizons.front();
  const kido::Solution traj = commonTrajectory(arm, x.q0, N, s.seed + 5);
  const double k = KidoRunner("", kidoProblem(arm, N), {}).cost(traj);
  const double f = makeCroc("", CrocMethod::FDDP, {&arm, N})->cost(traj);
  const double i = makeCroc("", CrocMethod::Intro, {&arm, N})->cost(traj);
  const double gap = std::max(std::abs(f - k), std::abs(i - k)) / std::abs(k);
  checks.atMost(arm.name + ": a common trajectory's cost, kido vs crocoddyl fwd- and inv-dyn (relative)",
                1e-10, gap, strf("N=%d: kido %.12g, crocoddyl fwd-dyn %.12g, inv-dyn %.12g", N, k, f, i));
  for (int n : s.check_horizons) {
    kido::SolverOptions options;
    options.max_iterations = s.max_iterations;
    KidoRunner kido("kido", kidoProblem(arm, n), options);
    const Solve r = kido.solve(x);
    const Replay re = replay(model, kido.trajectory(), r.stop);
    checks.add(
        arm.name + ": kido's torques through aba + explicit Euler: one-step defect (rollout <= 1e-4)",
        kOneStepTolerance, re.one_step, r.converged && replayPasses(re),
        strf("N=%d: %s in %d it., KKT %.1e; one-step defect %.2e, open-loop rollout %.2e", n,
             r.converged ? "converged" : "NOT converged", r.iterations, r.stop, re.one_step, re.rollout));
    if (!negative_control || n != N) continue;
    kido::Solution wrong = kido.trajectory();
    for (VectorXd& u : wrong.u) u = -u;
    const Replay bad = replay(model, wrong, r.stop);
    checks.add("negative control: kido's torques with flipped sign fail the replay check", kOneStepTolerance,
               bad.one_step, !replayPasses(bad),
               strf("%s N=%d, u -> -u: one-step defect %.2e, rollout %.2e: the replay check %s",
                    arm.name.c_str(), n, bad.one_step, bad.rollout,
                    replayPasses(bad) ? "PASSES: it misses wrong torques" : "fails, as it must"));
  }
}

/// kido (defaults) converged everywhere (kido-noLS's misses are only printed: pure Gauss-Newton converges
/// linearly); the final costs are within the O(dt) gap between the discretisations (7.5% x 50 / N) of FDDP's,
/// or with contacts of Intro's (FDDP on crocoddyl's contact forward dynamics stops at costs up to 15x
/// kido's).
void checkCell(const Cell& c, Checks& checks, bool contacts) {
  const std::string reference = contacts ? "Intro-invdyn" : "FDDP";
  for (std::size_t i = 0; i < c.states.size(); ++i)
    for (const std::string name : {"kido", "kido-noLS"}) {
      const Solve &r = c.of(name).solves[i], &ref = c.of(reference).solves[i];
      const std::string miss = strf("%s N=%d thr=%d %s state %zu: not converged (%s)", c.name.c_str(), c.N,
                                    c.threads, name.c_str(), i, r.status.c_str());
      if (name == "kido")  // kido-noLS's misses: in printCell's lines
        checks.require("every kido solve converged (1 = a miss)", r.converged, r.converged ? "" : miss);
      const double gap = std::abs(r.cost - ref.cost) / std::abs(ref.cost);
      if (ref.converged)
        checks.atMost(strf("kido and kido-noLS vs %s final cost, N=%d (explicit vs semi-implicit Euler)",
                           reference.c_str(), c.N),
                      0.075 * 50 / c.N, gap);
    }
}

/// --profile SOLVER (any case; intro: Intro-invdyn): `solves` solves of only that solver (1 thread) on the
/// first robot, round its states, for perf/callgrind.
void profile(const ProblemSpec& arm, const Sweep& s, const std::string& which, int N, int solves) {
  Runners one;
  auto is = [](const Runner& r, const std::string& n) { return !strcasecmp(r.name.c_str(), n.c_str()); };
  for (auto& runner : solvers(arm, N, 1, s.max_iterations))
    if (is(*runner, which) || is(*runner, which + "-invdyn")) one.push_back(std::move(runner));
  if (one.empty()) throw std::invalid_argument("--profile takes kido|kido-noLS|fddp|ddp|intro");
  const int repeats = (solves + s.states - 1) / s.states;
  runCell({arm.name, arm.robot->nv(), N, 1, drawStates(arm, s.states, s.seed, s.v_scale)}, one,
          {false, repeats, repeats, 0, 0});
}

}  // namespace

int runSweep(Options& o, bool legged) {
  Sweep s(o, legged);
  const std::string which = o.get<std::string>("profile", ""), iiwa = o.get<std::string>("iiwa-urdf", "");
  const int profile_N = o.get("profile-N", 50), profile_solves = o.get("profile-solves", 200);
  o.finish();
  std::vector<ProblemSpec> arms;
  std::vector<std::string> skipped;
  for (const std::string& name : s.robots) {
    ProblemSpec arm = makeSpec(name, s.robots_dir, iiwa);
    if (arm.robot) arms.push_back(arm);
    if (!arm.robot) skipped.push_back(name + ": " + arm.missing);
  }
  if (arms.empty()) throw std::invalid_argument("no robot to run (see --robots, --robots-dir)");
  if (!which.empty()) return profile(arms.front(), s, which, profile_N, profile_solves), 0;
  printMachine(
      strf("kido %s: kido vs crocoddyl FDDP, DDP and Intro; %s mode, %d state(s) per robot, v0 in "
           "[-%g, %g], T = 1 s",
           legged ? "legged benchmark (the paper's Fig. 3 posture problem)" : "benchmark sweep (Fig. 1)",
           s.mode(), s.states, s.v_scale, s.v_scale));
  for (const std::string& k : skipped) std::printf("skipped  : %s\n", k.c_str());
  std::vector<J> cases;
  for (const ProblemSpec& arm : arms) {
    const std::vector<State> states = drawStates(arm, s.states, s.seed, s.v_scale);
    // crocoddyl's contact dynamics is not aba, and a common trajectory has no contact forces.
    if (arm.contacts.empty()) checkArm(arm, s, states.front(), &arm == &arms.front());
    cases.push_back(arm.json());
    auto passive = [&](const Runner& kido, std::size_t k, std::size_t, Solve&) {
      if (k > 0 || !arm.robot->hasFloatingBase()) return;
      double worst = 0;
      for (const VectorXd& u : kido.trajectory().u) worst = std::max(worst, u.head<6>().norm());
      s.checks.atMost("kido: torques on the free-flyer, |u_base| max over stages", 1e-8, worst);
    };
    const std::size_t first = s.cells.size();
    s.grid(
        arm.name, arm.robot->model(), states,
        [&](int N, int t) { return solvers(arm, N, t, s.max_iterations); }, passive);
    for (std::size_t c = first; c < s.cells.size(); ++c)
      checkCell(s.cells[c], s.checks, !arm.contacts.empty());
  }
  const Timing& t = s.timing;
  const J settings =
      J().add("T", 1.0, "horizons", s.horizons, "threads", s.threads, "states", s.states, "v_scale",
              s.v_scale, "seed", s.seed, "max_iterations", s.max_iterations, "repeats",
              std::vector<int>{t.min_repeats, t.max_repeats}, "budget_s", t.budget_s);
  return s.finish(J().add("benchmark", legged ? "legged_fig3" : "sweep_fig1", "mode", s.mode(), "settings",
                          settings, "skipped", skipped, "cases", cases));
}

}  // namespace bench
