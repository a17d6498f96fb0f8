// The constrained arm instance: initial states, limits calibrated on the unconstrained optimum, kido
// problems.
#include "constrained_setup.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "robots.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;

const RobotSpec& pandaSpec(const std::vector<RobotSpec>& robots) {
  for (const RobotSpec& r : robots)
    if (r.name == "panda") return r;
  throw std::runtime_error("no panda in the sweep's robots");
}

void addCosts(kido::Problem& problem, const kido::Robot& robot, const VectorXd& q_ref,
              const VectorXd& u_ref) {
  const VectorXd ones = VectorXd::Ones(robot.nv());
  problem.addRunningCost(std::make_shared<kido::ConfigurationCost>(robot, ones, q_ref));
  problem.addRunningCost(std::make_shared<kido::VelocityCost>(robot, ones));
  problem.addRunningCost(std::make_shared<kido::TorqueCost>(robot, 1e-3 * ones, u_ref));
  problem.addTerminalCost(std::make_shared<kido::ConfigurationCost>(robot, ones, q_ref));
  problem.addTerminalCost(std::make_shared<kido::VelocityCost>(robot, ones));
}

std::vector<InitialStateQV> drawStates(const kido::Robot& robot, const ConstrainedSettings& s) {
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = robot.nv();
  const VectorXd lo = robot.lowerPositionLimit().array() + s.position_margin;
  const VectorXd hi = robot.upperPositionLimit().array() - s.position_margin;
  std::vector<InitialStateQV> states;
  for (int k = 0; k < s.states; ++k) {
    VectorXd q(n), v(n);
    for (int j = 0; j < n; ++j) q[j] = unit(rng);
    for (int j = 0; j < n; ++j) v[j] = s.v_scale * unit(rng);
    states.push_back({q.cwiseMax(lo).cwiseMin(hi), v});
  }
  return states;
}

/// max_j |g_j(q)| over random configurations within the limits, the initial states and q_ref.
VectorXd gravityPeak(const ConstrainedInstance& in) {
  const kido::Robot& robot = *in.robot;
  const VectorXd lo = robot.lowerPositionLimit(), hi = robot.upperPositionLimit();
  std::mt19937 rng(in.settings.seed + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  VectorXd peak = robot.gravityTorque(in.q_ref).cwiseAbs();
  for (const InitialStateQV& s : in.states) peak = peak.cwiseMax(robot.gravityTorque(s.q0).cwiseAbs());
  for (int k = 0; k < in.settings.gravity_samples; ++k) {
    VectorXd q(robot.nq());
    for (int j = 0; j < robot.nq(); ++j) q[j] = lo[j] + unit(rng) * (hi[j] - lo[j]);
    peak = peak.cwiseMax(robot.gravityTorque(q).cwiseAbs());
  }
  return peak;
}

/// Solves the unconstrained problem from every state; peak |u_j| and |v_j| over states and stages.
void unconstrainedPeaks(ConstrainedInstance& in) {
  auto problem = makeKidoProblem(in, ConstraintSet::None);
  kido::Solver solver(problem, kido::SolverOptions{});
  const int n = in.robot->nv();
  in.limits.unconstrained_peak_torque = VectorXd::Zero(n);
  in.limits.unconstrained_peak_velocity = VectorXd::Zero(n);
  ConstrainedSettings calibration = in.settings;
  calibration.states = in.settings.calibration_states;
  for (const InitialStateQV& s : drawStates(*in.robot, calibration)) {
    problem->setInitialState(s.q0, s.v0);
    solver.initializeFromInitialState();
    const kido::SolverResult r = solver.solve();
    if (!r.converged()) throw std::runtime_error("unconstrained calibration solve failed: " + r.reason);
    for (const VectorXd& u : solver.solution().u)
      in.limits.unconstrained_peak_torque = in.limits.unconstrained_peak_torque.cwiseMax(u.cwiseAbs());
    for (const VectorXd& v : solver.solution().v)
      in.limits.unconstrained_peak_velocity = in.limits.unconstrained_peak_velocity.cwiseMax(v.cwiseAbs());
  }
}

}  // namespace

const char* toString(ConstraintSet set) {
  switch (set) {
    case ConstraintSet::None:
      return "none";
    case ConstraintSet::TorqueOnly:
      return "torque limits";
    case ConstraintSet::All:
      return "torque, velocity and position limits";
  }
  return "?";
}

ConstrainedInstance makeInstance(const std::string& erd_robots_dir, const ConstrainedSettings& settings) {
  const std::vector<RobotSpec> robots = knownRobots(erd_robots_dir, "");
  const RobotSpec& spec = pandaSpec(robots);
  if (spec.urdf.empty()) throw std::runtime_error(spec.missing_note);
  ConstrainedInstance in;
  in.settings = settings;
  in.urdf = spec.urdf;
  in.robot = std::make_shared<kido::Robot>(buildRobotModel(spec));
  const int n = in.robot->nv();
  VectorXd q_ref(n);
  for (int j = 0; j < n; ++j) q_ref[j] = (j % 2 == 0) ? 0.0 : M_PI / 2;
  in.q_ref = q_ref.cwiseMax(in.robot->lowerPositionLimit()).cwiseMin(in.robot->upperPositionLimit());
  in.u_ref = in.robot->gravityTorque(in.q_ref);
  in.states = drawStates(*in.robot, settings);
  in.limits.position_lower = in.robot->lowerPositionLimit();
  in.limits.position_upper = in.robot->upperPositionLimit();
  return in;
}

std::shared_ptr<kido::Problem> makeKidoProblem(const ConstrainedInstance& in, ConstraintSet set) {
  const kido::Robot& robot = *in.robot;
  auto problem = std::make_shared<kido::Problem>(in.robot, in.settings.horizon, in.settings.num_stages);
  addCosts(*problem, robot, in.q_ref, in.u_ref);
  if (set == ConstraintSet::None) return problem;
  const Limits& l = in.limits;
  problem->addRunningConstraint(std::make_shared<kido::TorqueLimits>(robot, -l.torque, l.torque));
  if (set == ConstraintSet::TorqueOnly) return problem;
  problem->addRunningConstraint(std::make_shared<kido::VelocityLimits>(robot, -l.velocity, l.velocity));
  problem->addRunningConstraint(std::make_shared<kido::PositionLimits>(robot));
  problem->addTerminalConstraint(std::make_shared<kido::PositionLimits>(robot));
  return problem;
}

void calibrateLimits(ConstrainedInstance& in) {
  const ConstrainedSettings& s = in.settings;
  unconstrainedPeaks(in);
  Limits& l = in.limits;
  l.gravity_peak = gravityPeak(in);
  l.torque = (s.torque_fraction * l.unconstrained_peak_torque).cwiseMax(s.gravity_margin * l.gravity_peak);
  const VectorXd floor = VectorXd::Constant(in.robot->nv(), s.velocity_margin * s.v_scale);
  l.velocity = (s.velocity_fraction * l.unconstrained_peak_velocity)
                   .cwiseMax(floor)
                   .cwiseMin(in.robot->upperVelocityLimit());
  for (const InitialStateQV& st : in.states)
    if ((st.v0.cwiseAbs().array() >= l.velocity.array()).any())
      throw std::runtime_error("an initial velocity is not strictly inside the velocity limits");
}

}  // namespace bench
