#include "cases.hpp"

#include <cmath>
#include <random>

#include "arm_problem.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;

}  // namespace

Case makeRegulationCase(const RobotSpec& spec) {
  Case c;
  c.name = spec.name;
  c.robot = spec.description;
  c.problem =
      "fixed-base regulation, the paper's (28)/(29): running dt*(0.5|q-q_ref|^2 + 0.5|v|^2 + "
      "0.5*1e-3|u-u_ref|^2), terminal 0.5|q_N-q_ref|^2 + 0.5|v_N|^2";
  c.urdf = spec.urdf;
  c.locked_joints = spec.locked_joints;
  c.q_ref_rule = "q_ref_j = 0 (j even), pi/2 (j odd), clipped into the joint limits; u_ref = g(q_ref)";
  c.kido_robot = std::make_shared<kido::Robot>(buildRobotModel(spec));
  const int n = c.kido_robot->nv();
  VectorXd q_ref(n);
  for (int j = 0; j < n; ++j) q_ref[j] = (j % 2 == 0) ? 0.0 : M_PI / 2;
  c.q_ref = q_ref.cwiseMax(c.kido_robot->lowerPositionLimit()).cwiseMin(c.kido_robot->upperPositionLimit());
  c.u_ref = c.kido_robot->gravityTorque(c.q_ref);
  const auto robot = c.kido_robot;
  const VectorXd qr = c.q_ref, ur = c.u_ref;
  c.kidoProblem = [robot, qr, ur](int N, double T) { return buildArmProblem(robot, qr, ur, N, T); };
  c.crocRunner = [robot, qr, ur](CrocMethod method, const CrocOptions& options) {
    return makeCrocRunner(method, robot->model(), qr, ur, options);
  };
  return c;
}

std::vector<InitialState> makeInitialStates(const Case& c, int count, unsigned seed, double v_scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = c.nv();
  std::vector<InitialState> states;
  for (int s = 0; s < count; ++s) {
    VectorXd q(n), v(n);
    for (int j = 0; j < n; ++j) q[j] = unit(rng);
    for (int j = 0; j < n; ++j) v[j] = v_scale * unit(rng);
    states.push_back(
        {q.cwiseMax(c.kido_robot->lowerPositionLimit()).cwiseMin(c.kido_robot->upperPositionLimit()), v});
  }
  return states;
}

}  // namespace bench
