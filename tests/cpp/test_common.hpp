#pragma once
// Shared helpers of the kido C++ tests: robots, random points with fixed seeds, problem builders, and
// comparisons of Eigen objects with readable failure messages.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "kido/ocp/frame_costs.hpp"
#include "kido/ocp/problem.hpp"
#include "kido/ocp/state_costs.hpp"
#include "kido/robot/robot.hpp"
#include "kido/solver/solution.hpp"
#include "kido/solver/solver.hpp"

#ifndef KIDO_TEST_URDF
#error "KIDO_TEST_URDF (path to panda.urdf) must be defined by the build"
#endif

namespace kido_test {

using kido::Matrix;
using kido::Vector;
using Rng = std::mt19937;

inline const char* pandaUrdfPath() { return KIDO_TEST_URDF; }

/// The 7-DOF Panda arm (fingers locked), loaded once.
inline std::shared_ptr<const kido::Robot> panda() {
  static const auto robot = std::make_shared<const kido::Robot>(
      kido::Robot::fromUrdfFile(pandaUrdfPath(), {"panda_finger_joint1", "panda_finger_joint2"}));
  return robot;
}

/// A 3-joint chain whose first and last joints are continuous (nq = 5 > nv = 3): exercises every place
/// where configurations and tangent vectors differ. Frame "tip" is at the end of the chain.
inline const char* kContinuousChainUrdf = R"(<?xml version="1.0"?>
<robot name="continuous_chain">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.02 0 0.2"/><mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.025" iyz="0" izz="0.006"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0 0.01 0.15"/><mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0.002" iyy="0.02" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.01 0 0.1"/><mass value="0.8"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.007" iyz="0.0005" izz="0.002"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="5"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="l2"/><child link="l3"/><origin xyz="0 0 0.3"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l3"/><child link="tip"/><origin xyz="0 0.05 0.2"/>
  </joint>
</robot>
)";

inline std::shared_ptr<const kido::Robot> continuousChain() {
  static const auto robot =
      std::make_shared<const kido::Robot>(kido::Robot::fromUrdfString(kContinuousChainUrdf));
  return robot;
}

inline const std::string& pandaHand() {
  static const std::string name = "panda_hand";
  return name;
}

inline Vector uniform(Rng& rng, int size, double lo, double hi) {
  std::uniform_real_distribution<double> dist(lo, hi);
  Vector x(size);
  for (int k = 0; k < size; ++k) x[k] = dist(rng);
  return x;
}

/// A random configuration: uniform within the joint limits for bounded joints; continuous joints are
/// reached by integrating a random tangent vector from the neutral configuration.
inline Vector randomConfiguration(const kido::Robot& robot, Rng& rng) {
  Vector q(robot.nq());
  if (robot.nq() == robot.nv()) {
    const Vector lo = robot.lowerPositionLimit().cwiseMax(-M_PI),
                 hi = robot.upperPositionLimit().cwiseMin(M_PI);
    for (int k = 0; k < robot.nq(); ++k) q[k] = std::uniform_real_distribution<double>(lo[k], hi[k])(rng);
  } else {
    robot.integrate(robot.neutralConfiguration(), uniform(rng, robot.nv(), -2.5, 2.5), q);
  }
  return q;
}

/// q ⊕ dv.
inline Vector integrate(const kido::Robot& robot, const Vector& q, const Vector& dv) {
  Vector out(robot.nq());
  robot.integrate(q, dv, out);
  return out;
}

/// δ(q1, q0) = q1 ⊖ q0.
inline Vector subtract(const kido::Robot& robot, const Vector& q1, const Vector& q0) {
  Vector out(robot.nv());
  robot.subtract(q1, q0, out);
  return out;
}

/// Relative difference with an absolute floor of 1: |a - b| / max(1, |a|, |b|) (Frobenius norms).
inline double relativeError(const Matrix& a, const Matrix& b) {
  return (a - b).norm() / std::max({1.0, a.norm(), b.norm()});
}

inline ::testing::AssertionResult matricesNear(const char* a_expr, const char* b_expr, const char*,
                                               const Matrix& a, const Matrix& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << a_expr << " is " << a.rows() << "x" << a.cols() << " but "
                                         << b_expr << " is " << b.rows() << "x" << b.cols();
  const double err = relativeError(a, b);
  if (err <= tol) return ::testing::AssertionSuccess();
  Eigen::IOFormat fmt(6, 0, " ", "\n", "  [", "]");
  return ::testing::AssertionFailure()
         << "relative error " << err << " > " << tol << " between " << a_expr << " and " << b_expr << "\n"
         << a_expr << " =\n"
         << a.format(fmt) << "\n"
         << b_expr << " =\n"
         << b.format(fmt) << "\ndifference =\n"
         << (a - b).format(fmt);
}

#define EXPECT_MATRIX_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::kido_test::matricesNear, a, b, tol)
#define ASSERT_MATRIX_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::kido_test::matricesNear, a, b, tol)

/// Expects fn() to throw std::invalid_argument whose message contains `needle`.
template <class F>
::testing::AssertionResult throwsInvalidArgument(F&& fn, const std::string& needle) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.find(needle) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "std::invalid_argument thrown, but its message '" << what
                                         << "' does not contain '" << needle << "'";
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception type: " << e.what();
  }
  return ::testing::AssertionFailure() << "no exception thrown (expected one mentioning '" << needle << "')";
}

/// A random primal-dual iterate (not optimal, not feasible).
inline kido::Solution randomSolution(const kido::Robot& robot, int N, Rng& rng) {
  const int n = robot.nv();
  kido::Solution s(robot.nq(), n, N);
  for (int i = 0; i <= N; ++i) {
    s.q[i] = randomConfiguration(robot, rng);
    s.v[i] = uniform(rng, n, -2, 2);
    s.lambda[i] = uniform(rng, n, -5, 5);
    s.gamma[i] = uniform(rng, n, -5, 5);
    if (i == N) break;
    s.a[i] = uniform(rng, n, -3, 3);
    s.u[i] = uniform(rng, n, -20, 20);
    s.beta[i] = uniform(rng, n, -5, 5);
  }
  return s;
}

/// Which cost terms a test problem gets.
struct ProblemSpec {
  int N = 3;
  double T = 0.3;
  bool frame_costs = false;  ///< running FramePositionCost and FrameVelocityCost, terminal FramePlacementCost
  bool per_stage_references = false;  ///< configuration and torque references differ per stage
  bool acceleration_cost = false;
  bool torque_cost = true;
  std::string frame;  ///< frame of the frame costs
};

/// Random weights in [0.5, 2] (times scale).
inline Vector randomWeight(Rng& rng, int size, double scale) { return scale * uniform(rng, size, 0.5, 2.0); }

inline std::shared_ptr<kido::Problem> makeProblem(std::shared_ptr<const kido::Robot> robot,
                                                  const ProblemSpec& spec, Rng& rng) {
  const kido::Robot& r = *robot;
  const int n = r.nv();
  auto problem = std::make_shared<kido::Problem>(robot, spec.T, spec.N);
  problem->setInitialState(randomConfiguration(r, rng), uniform(rng, n, -1, 1));
  const Vector q_ref = randomConfiguration(r, rng);
  if (spec.per_stage_references) {
    for (int i = 0; i < spec.N; ++i) {
      problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(r, randomWeight(rng, n, 1.0),
                                                                        randomConfiguration(r, rng)),
                              i);
      if (spec.torque_cost)
        problem->addRunningCost(
            std::make_shared<kido::TorqueCost>(r, randomWeight(rng, n, 1e-2), uniform(rng, n, -5, 5)), i);
    }
  } else {
    problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(r, randomWeight(rng, n, 1.0), q_ref));
    if (spec.torque_cost)
      problem->addRunningCost(
          std::make_shared<kido::TorqueCost>(r, randomWeight(rng, n, 1e-2), r.gravityTorque(q_ref)));
  }
  problem->addRunningCost(
      std::make_shared<kido::VelocityCost>(r, randomWeight(rng, n, 0.5), uniform(rng, n, -1, 1)));
  if (spec.acceleration_cost)
    problem->addRunningCost(
        std::make_shared<kido::AccelerationCost>(r, randomWeight(rng, n, 1e-2), uniform(rng, n, -1, 1)));
  problem->addTerminalCost(std::make_shared<kido::ConfigurationCost>(r, randomWeight(rng, n, 2.0), q_ref));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(r, randomWeight(rng, n, 1.0)));
  if (spec.frame_costs) {
    // References: the frame's placement at a random configuration, so the residuals are moderate.
    kido::RobotData data = r.createData();
    r.framesForwardKinematics(data, randomConfiguration(r, rng));
    const pinocchio::SE3 target = data.pin.oMf[r.frameId(spec.frame)];
    // Entry by entry: GCC 12's -Warray-bounds misreads Eigen's AVX copy of the SE3's 3-vector into a Vector.
    const Eigen::Vector3d& p = target.translation();
    const Vector position = (Vector(3) << p[0], p[1], p[2]).finished();
    problem->addRunningCost(
        std::make_shared<kido::FramePositionCost>(r, spec.frame, randomWeight(rng, 3, 3.0), position));
    problem->addTerminalCost(
        std::make_shared<kido::FramePlacementCost>(r, spec.frame, randomWeight(rng, 6, 5.0), target));
    // A cost of q and v together: its Gauss-Newton Hessian has a (q, v) block.
    problem->addRunningCost(std::make_shared<kido::FrameVelocityCost>(
        r, spec.frame, randomWeight(rng, 6, 0.5), uniform(rng, 6, -0.5, 0.5),
        pinocchio::LOCAL_WORLD_ALIGNED));
  }
  return problem;
}

/// The paper's Fig. 2 reaching problem (as examples/cpp/arm_reaching.cpp): T = 1 s, N = 50, Qq = Qv = I,
/// Qu = 1e-3 I, q_ref = [0, π/2, 0, π/2, 0, π/2, 0] clipped into the limits, u_ref = gravity at q_ref.
inline std::shared_ptr<kido::Problem> makeArmReachingProblem(const Vector& q0, const Vector& v0, int N = 50) {
  const auto robot = panda();
  const int n = robot->nv();
  Vector q_ref(n);
  q_ref << 0, M_PI / 2, 0, M_PI / 2, 0, M_PI / 2, 0;
  q_ref = q_ref.cwiseMax(robot->lowerPositionLimit()).cwiseMin(robot->upperPositionLimit());
  const Vector ones = Vector::Ones(n);
  auto problem = std::make_shared<kido::Problem>(robot, 1.0, N);
  problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  problem->addRunningCost(
      std::make_shared<kido::TorqueCost>(*robot, 1e-3 * ones, robot->gravityTorque(q_ref)));
  problem->addTerminalCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  problem->setInitialState(q0, v0);
  return problem;
}

/// The Panda at rest, shoulder raised, every joint within ±0.03 rad and |v| <= 0.05 on every stage, the
/// shoulder's torque box torque_fraction of its gravity torque (infeasible below 1).
inline std::shared_ptr<kido::Problem> heldArmProblem(double torque_fraction) {
  const auto robot = panda();
  const int n = robot->nv();
  Vector q0 = Vector::Zero(n);
  q0[1] = 1.0;
  q0[3] = -1.5;
  auto problem = makeArmReachingProblem(q0, Vector::Zero(n), 20);
  const Vector gravity = robot->gravityTorque(q0).cwiseAbs();
  Vector tau = Vector::Constant(n, 80.0);
  tau[1] = torque_fraction * gravity[1];
  const auto box = std::make_shared<kido::PositionLimits>(*robot, q0.array() - 0.03, q0.array() + 0.03);
  const auto speed =
      std::make_shared<kido::VelocityLimits>(*robot, Vector::Constant(n, -0.05), Vector::Constant(n, 0.05));
  problem->addRunningConstraint(std::make_shared<kido::TorqueLimits>(*robot, -tau, tau));
  problem->addRunningConstraint(box);
  problem->addRunningConstraint(speed);
  problem->addTerminalConstraint(box);
  return problem;
}

inline Vector exampleInitialConfiguration() { return Vector::LinSpaced(7, -0.8, 0.8); }
inline Vector exampleInitialVelocity() { return Vector::LinSpaced(7, 5.0, -5.0); }

/// Largest difference over the stages relative to the largest entry of the reference trajectory (stages
/// without the variable, e.g. forces of a stage without contacts, are skipped; a size mismatch is +inf).
inline double trajectoryError(const std::vector<Vector>& x, const std::vector<Vector>& ref) {
  if (x.size() != ref.size()) return INFINITY;
  double scale = 1e-300, err = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i].size() != ref[i].size()) return INFINITY;
    if (x[i].size() == 0) continue;
    scale = std::max(scale, ref[i].lpNorm<Eigen::Infinity>());
    err = std::max(err, (x[i] - ref[i]).lpNorm<Eigen::Infinity>());
  }
  return err / std::max(1.0, scale);
}

/// Two Newton directions agree stage by stage: the primal steps and the multipliers every problem has and,
/// with `contacts_and_slacks`, the force steps, the contact multipliers, slacks and inequality duals too.
inline void expectDirectionsNear(const kido::Direction& d, const kido::Direction& ref, double tol,
                                 bool contacts_and_slacks = false) {
  EXPECT_LE(trajectoryError(d.dq, ref.dq), tol) << "dq";
  EXPECT_LE(trajectoryError(d.dv, ref.dv), tol) << "dv";
  EXPECT_LE(trajectoryError(d.da, ref.da), tol) << "da";
  EXPECT_LE(trajectoryError(d.du, ref.du), tol) << "du";
  EXPECT_LE(trajectoryError(d.beta, ref.beta), tol) << "beta";
  EXPECT_LE(trajectoryError(d.lambda, ref.lambda), tol) << "lambda";
  EXPECT_LE(trajectoryError(d.gamma, ref.gamma), tol) << "gamma";
  if (!contacts_and_slacks) return;
  EXPECT_LE(trajectoryError(d.df, ref.df), tol) << "df";
  EXPECT_LE(trajectoryError(d.mu, ref.mu), tol) << "mu";
  EXPECT_LE(trajectoryError(d.ds, ref.ds), tol) << "ds";
  EXPECT_LE(trajectoryError(d.dnu, ref.dnu), tol) << "dnu";
  EXPECT_LE(trajectoryError(d.dp, ref.dp), tol) << "dp";
}

/// A barrier change after evaluate() (setBarrier updates only the evaluation's ε terms) gives the direction
/// and barrier KKT error of a fresh evaluation at the new barrier; the old barrier's direction differs (so
/// the comparison would see a shift that did nothing).
inline void expectBarrierShiftMatchesFreshEvaluation(kido::Solver& solver, double old_barrier,
                                                     double new_barrier) {
  solver.setBarrier(old_barrier);
  ASSERT_TRUE(std::isfinite(solver.evaluate()));
  ASSERT_TRUE(solver.computeDirection()) << solver.reason();
  const kido::Direction before = solver.direction();
  const double kkt = solver.kktError();
  solver.setBarrier(new_barrier);
  const double shifted_barrier_kkt = solver.barrierKktError();
  ASSERT_TRUE(solver.computeDirection()) << solver.reason();
  const kido::Direction shifted = solver.direction();
  EXPECT_GT(trajectoryError(before.ds, shifted.ds), 1e-6) << "the barrier change must matter here";
  EXPECT_EQ(solver.kktError(), kkt) << "the KKT error of the original problem does not depend on ε";
  ASSERT_TRUE(std::isfinite(solver.evaluate()));  // a fresh linearisation at new_barrier
  EXPECT_NEAR(solver.barrierKktError(), shifted_barrier_kkt, 1e-12 * (1 + shifted_barrier_kkt));
  ASSERT_TRUE(solver.computeDirection()) << solver.reason();
  expectDirectionsNear(shifted, solver.direction(), 1e-10, true);
}

}  // namespace kido_test
