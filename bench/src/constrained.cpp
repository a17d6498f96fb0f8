// The constrained arm (issue 4): the Panda, N = 50, with torque limits its unconstrained optimum violates.
// Rows: kido with torque, velocity and position limits; kido with the torque limits; crocoddyl BoxFDDP with
// that torque box (all crocoddyl can express), at its default th_stop and at 1e-14; kido without limits.
#include <cstdio>

#include "problem.hpp"

namespace bench {

namespace {

/// Which limits a row's problem carries; Box: crocoddyl's torque box.
enum Limited { None, Torque, All, Box };
struct Limits {
  VectorXd torque, velocity, peak_torque, peak_velocity, gravity_peak;
};
constexpr double kVScale = 1.0, kMargin = 0.05;  ///< v0 in [-1, 1]; q0 at least 0.05 rad inside the limits

/// From the unconstrained optimum of the first 5 states (whatever --states: quick mode solves the same
/// instance): torque = max(0.5 x its peak |u_j|, 1.2 x the largest |g_j(q)| over 2000 random configurations
/// within the limits, the states' and q_ref); velocity = max(0.6 x its peak |v_j|, 1.25 x v_scale), at most
/// the URDF's.
Limits calibrate(const ProblemSpec& arm, unsigned seed) {
  const kido::Robot& robot = *arm.robot;
  const int n = robot.nv();
  Limits l{{}, {}, VectorXd::Zero(n), VectorXd::Zero(n), robot.gravityTorque(arm.q_ref).cwiseAbs()};
  KidoRunner unconstrained("", kidoProblem(arm, 50), {});
  for (const State& s : drawStates(arm, 5, seed, kVScale, kMargin)) {
    const Solve r = unconstrained.solve(s);
    if (!r.converged) throw std::runtime_error("unconstrained calibration solve failed: " + r.reason);
    const kido::Solution sol = unconstrained.trajectory();
    for (const VectorXd& u : sol.u) l.peak_torque = l.peak_torque.cwiseMax(u.cwiseAbs());
    for (const VectorXd& v : sol.v) l.peak_velocity = l.peak_velocity.cwiseMax(v.cwiseAbs());
    l.gravity_peak = l.gravity_peak.cwiseMax(robot.gravityTorque(s.q0).cwiseAbs());
  }
  Random random(seed + 1);
  for (int k = 0; k < 2000; ++k)
    l.gravity_peak =
        l.gravity_peak.cwiseMax(robot.gravityTorque(random.configuration(robot.model(), 1)).cwiseAbs());
  l.torque = (0.5 * l.peak_torque).cwiseMax(1.2 * l.gravity_peak);
  l.velocity = (0.6 * l.peak_velocity)
                   .cwiseMax(VectorXd::Constant(n, 1.25 * kVScale))
                   .cwiseMin(robot.upperVelocityLimit());
  return l;
}

}  // namespace

int runConstrained(Options& o) {
  Experiment e(o, "constrained", 300);
  const int states_count = o.get("states", e.quick ? 2 : 5), repeats = o.get("repeats", e.quick ? 2 : 20);
  const ProblemSpec arm = makeSpec("panda", e.robots_dir);
  o.finish();
  if (!arm.robot) throw std::invalid_argument(arm.missing);
  printMachine(
      strf("kido constrained arm (issue 4): panda (7 DOF), costs (28)/(29), T = 1 s, N = 50; %s mode, %d "
           "states (seed %u), %d repeats, max %d iterations, 1 thread",
           e.mode(), states_count, e.seed, repeats, e.max_iterations));
  const Limits l = calibrate(arm, e.seed);
  const std::vector<State> states = drawStates(arm, states_count, e.seed, kVScale, kMargin);
  for (const State& s : states)
    if ((s.v0.cwiseAbs().array() >= l.velocity.array()).any())
      throw std::runtime_error("an initial velocity is not strictly inside the velocity limits");

  // --- the rows -----------------------------------------------------------------------------------------
  Runners rows;
  std::vector<Limited> limited;  // per row
  auto kido = [&](const char* name, Limited which) {
    const kido::Robot& robot = *arm.robot;
    auto p = kidoProblem(arm, 50);
    if (which != None)
      p->addRunningConstraint(std::make_shared<kido::TorqueLimits>(robot, -l.torque, l.torque));
    if (which == All) {
      p->addRunningConstraint(std::make_shared<kido::VelocityLimits>(robot, -l.velocity, l.velocity));
      p->addRunningConstraint(std::make_shared<kido::PositionLimits>(robot));
      p->addTerminalConstraint(std::make_shared<kido::PositionLimits>(robot));
    }
    kido::SolverOptions options;
    options.kkt_tolerance = 1e-8, options.max_iterations = e.max_iterations, options.threads = 1;
    rows.push_back(std::make_unique<KidoRunner>(name, p, options));
    limited.push_back(which);
  };
  auto box = [&](const char* name, double th_stop) {
    CrocSpec spec{&arm, 50, 1, e.max_iterations, false, l.torque, th_stop};
    rows.push_back(makeCroc(name, CrocMethod::BoxFDDP, spec));
    limited.push_back(Box);
  };
  kido("kido, torque, velocity and position limits", All);
  kido("kido, torque limits", Torque);
  box("crocoddyl BoxFDDP, torque box", 0);
  box("crocoddyl BoxFDDP, torque box, th_stop 1e-14", 1e-14);
  kido("kido, no limits (reference)", None);

  // --- every solve: its trajectory against every limit (torque and velocity at i < N, position at i <= N) --
  Checks& c = e.checks;
  double excess = INFINITY;  // by how much the unconstrained optimum exceeds the torque limits (min)
  auto after = [&](const Runner& row, std::size_t k, std::size_t i, Solve& s) {
    const kido::Solution t = row.trajectory();
    const std::size_t N = t.u.size();
    const double torque = s.extra["violation_torque"] = outside(t.u, N, -l.torque, l.torque);
    const double velocity = s.extra["violation_velocity"] = outside(t.v, N, -l.velocity, l.velocity);
    const double position = s.extra["violation_position"] =
        outside(t.q, N + 1, arm.robot->lowerPositionLimit(), arm.robot->upperPositionLimit());
    const double reported = s.extra.count("reported_violation") ? s.extra["reported_violation"] : NAN;
    if (limited[k] == Box)
      return c.atMost("crocoddyl BoxFDDP: violation of its own torque box", 1e-12, reported);
    const Replay r = replay(arm.robot->model(), t, s.stop);
    s.extra["one_step_defect"] = r.one_step, s.extra["one_step_ratio"] = r.ratio;
    if (s.converged) {
      c.atMost("kido rows: aba explicit-Euler one-step defect / its bound from the KKT error", 1, r.ratio);
      c.atMost("kido rows: aba explicit-Euler one-step defect, |.|_inf over stages", kOneStepTolerance,
               r.one_step);
    }
    if (limited[k] == None && i < 5) excess = std::min(excess, torque);
    if (limited[k] == None) return;
    const double own = limited[k] == All ? std::max({torque, velocity, position}) : torque;
    c.require("constrained kido rows: converged from every state (1 = a failure)", s.converged);
    c.atMost("constrained kido rows: final KKT error", 1e-8, s.stop);
    c.atMost("constrained kido rows: violation of their own bounds, every stage", 1e-8, own);
    c.atMost("constrained kido rows: |SolverResult::max_violation - measured here|", 1e-8,
             std::abs(reported - own));
  };
  // One untimed warm-up solve per row, then `repeats` rounds of every (state, row).
  e.timing.min_repeats = e.timing.max_repeats = repeats;
  e.cells = {runCell({"panda", 7, 50, 1, states}, rows, e.timing, nullptr, after)};
  for (const Series& row : e.cells.front().series)
    c.require("every row: same iterations, cost and status in every repeat (1 = not)", row.deterministic,
              row.deterministic ? "" : row.name);
  c.add(
      "unconstrained kido: by how much it exceeds the torque limits, min over the calibration states (> tol)",
      1e-2, excess, excess > 1e-2);
  const J limits =
      J().add("torque", l.torque, "velocity", l.velocity, "unconstrained_peak_torque", l.peak_torque,
              "gravity_peak", l.gravity_peak, "unconstrained_peak_velocity", l.peak_velocity);
  return e.finish(J().add("benchmark", "constrained_issue4", "mode", e.mode(), "problem", arm.json(), "seed",
                          e.seed, "limits", limits, "repeats", repeats, "max_iterations", e.max_iterations));
}

}  // namespace bench
