// Floating-base robots at the Robot level: free-flyer detection and refusals, limits of the base, the
// manifold operations and their SE(3) base blocks (against pinocchio and central finite differences),
// quaternion checks, reference configurations.

#include <cmath>
#include <limits>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include "kido/ocp/frame_costs.hpp"
#include "legged_test_robots.hpp"

namespace {

using namespace kido_test;
using kido::Robot;

pinocchio::Model modelWithRoot(const pinocchio::JointModel& root, const pinocchio::JointModel& child) {
  pinocchio::Model model;
  const auto j1 = model.addJoint(0, root, pinocchio::SE3::Identity(), "root");
  model.appendBodyToJoint(j1, pinocchio::Inertia::Random());
  const auto j2 = model.addJoint(j1, child, pinocchio::SE3::Random(), "child");
  model.appendBodyToJoint(j2, pinocchio::Inertia::Random());
  return model;
}

TEST(FloatingBase, FreeFlyerRootIsDetected) {
  const Robot& robot = *anymal();
  EXPECT_EQ(robot.nq(), 19);
  EXPECT_EQ(robot.nv(), 18);
  EXPECT_TRUE(robot.hasFloatingBase());
  EXPECT_EQ(robot.numPassiveJoints(), 6);
  EXPECT_EQ(robot.numActuatedJoints(), 12);
  const std::vector<int> actuated = robot.actuatedVelocityIndices();
  ASSERT_EQ(actuated.size(), 12u);
  EXPECT_EQ(actuated.front(), 6);
  EXPECT_EQ(actuated.back(), 17);
  EXPECT_FALSE(robot.hasEuclideanTangent());
  EXPECT_TRUE(robot.hasEuclideanJointTangent());
  EXPECT_FALSE(panda()->hasFloatingBase());
  EXPECT_EQ(panda()->numPassiveJoints(), 0);
  EXPECT_TRUE(panda()->hasEuclideanJointTangent());
  // The same URDF without the flag: a fixed base (the URDF's root link is welded to the world).
  EXPECT_FALSE(Robot::fromUrdfFile(anymalUrdf()).hasFloatingBase());
  // Locking joints keeps the free-flyer.
  const Robot locked = robot.withLockedJoints({"LF_HAA"});
  EXPECT_TRUE(locked.hasFloatingBase());
  EXPECT_EQ(locked.nv(), 17);
}

TEST(FloatingBase, OtherUnactuatedJointsAreRefused) {
  EXPECT_TRUE(throwsInvalidArgument(
      [] { Robot{modelWithRoot(pinocchio::JointModelPlanar(), pinocchio::JointModelRX())}; },
      "joint 'root' (JointModelPlanar"));
  EXPECT_TRUE(throwsInvalidArgument(
      [] { Robot{modelWithRoot(pinocchio::JointModelRX(), pinocchio::JointModelFreeFlyer())}; },
      "joint 'child' (JointModelFreeFlyer"));
  EXPECT_TRUE(throwsInvalidArgument(
      [] { Robot{modelWithRoot(pinocchio::JointModelTranslation(), pinocchio::JointModelRX())}; },
      "free-flyer root"));
  // A spherical root is an actuated ball joint: accepted, without a floating base.
  const Robot ball(modelWithRoot(pinocchio::JointModelSpherical(), pinocchio::JointModelRY()));
  EXPECT_FALSE(ball.hasFloatingBase());
  EXPECT_FALSE(ball.hasEuclideanJointTangent());
}

TEST(FloatingBase, BaseLimitsAreInfiniteJointLimitsAreTheModels) {
  const Robot& robot = *anymal();
  const double inf = std::numeric_limits<double>::infinity();
  const auto& m = robot.model();
  EXPECT_TRUE((robot.lowerPositionLimit().head(7).array() == -inf).all());
  EXPECT_TRUE((robot.upperPositionLimit().head(7).array() == inf).all());
  for (const Vector* lower : {&robot.lowerVelocityLimit(), &robot.lowerEffortLimit()})
    EXPECT_TRUE((lower->head(6).array() == -inf).all());
  for (const Vector* upper : {&robot.upperVelocityLimit(), &robot.upperEffortLimit()})
    EXPECT_TRUE((upper->head(6).array() == inf).all());
  EXPECT_MATRIX_NEAR(Vector(robot.lowerPositionLimit().tail(12)), Vector(m.lowerPositionLimit.tail(12)), 0);
  EXPECT_MATRIX_NEAR(Vector(robot.upperEffortLimit().tail(12)), Vector(m.upperEffortLimit.tail(12)), 0);
  EXPECT_TRUE(robot.upperEffortLimit().tail(12).allFinite());
  EXPECT_GT(robot.upperEffortLimit().tail(12).minCoeff(), 0);
}

TEST(FloatingBase, SubtractAndIntegrateMatchPinocchio) {
  for (const auto& robot_ptr : {anymal(), talos()}) {
    const Robot& robot = *robot_ptr;
    SCOPED_TRACE(robot.name());
    Rng rng(21);
    for (int trial = 0; trial < 5; ++trial) {
      const Vector q0 = randomManifoldConfiguration(robot, rng), q1 = randomManifoldConfiguration(robot, rng);
      const Vector dv = uniform(rng, robot.nv(), -2, 2);
      EXPECT_MATRIX_NEAR(subtract(robot, q1, q0), Vector(pinocchio::difference(robot.model(), q0, q1)),
                         1e-12);
      EXPECT_MATRIX_NEAR(integrate(robot, q0, dv), Vector(pinocchio::integrate(robot.model(), q0, dv)),
                         1e-12);
      EXPECT_MATRIX_NEAR(integrate(robot, q0, subtract(robot, q1, q0)), q1, 1e-10);
    }
  }
}

TEST(FloatingBase, BaseBlocksOfTheManifoldJacobians) {
  for (const auto& robot_ptr : {anymal(), talos()}) {
    const Robot& robot = *robot_ptr;
    const int n = robot.nv(), m = n - 6;
    SCOPED_TRACE(robot.name());
    Rng rng(22);
    for (int trial = 0; trial < 3; ++trial) {
      const Vector q0 = randomManifoldConfiguration(robot, rng), q1 = randomManifoldConfiguration(robot, rng);
      const Vector dv = uniform(rng, n, -2, 2);
      Matrix d1(n, n), d0(n, n);
      robot.subtractJacobians(q1, q0, d1, d0);
      EXPECT_MATRIX_NEAR(d1, fdTangent(robot, q1, [&](const Vector& x) { return subtract(robot, x, q0); }),
                         1e-6);
      EXPECT_MATRIX_NEAR(d0, fdTangent(robot, q0, [&](const Vector& x) { return subtract(robot, q1, x); }),
                         1e-6);
      kido::Matrix6 b1, b0;
      robot.subtractJacobiansBase(q1, q0, b1, b0);
      EXPECT_MATRIX_NEAR(Matrix(b1), Matrix(d1.topLeftCorner(6, 6)), 1e-14);
      EXPECT_MATRIX_NEAR(Matrix(b0), Matrix(d0.topLeftCorner(6, 6)), 1e-14);
      // The rest: +-I on the joints, zero elsewhere (what the Riccati's floating-base path assumes).
      Matrix rest1 = d1, rest0 = d0;
      rest1.topLeftCorner(6, 6).setZero();
      rest0.topLeftCorner(6, 6).setZero();
      Matrix eye = Matrix::Zero(n, n);
      eye.bottomRightCorner(m, m).setIdentity();
      EXPECT_MATRIX_NEAR(rest1, eye, 0);
      EXPECT_MATRIX_NEAR(rest0, Matrix(-eye), 0);
      EXPECT_GT((b1 - kido::Matrix6::Identity()).norm(), 1e-3);  // not the identity: the test means something

      Matrix i_q(n, n), i_v(n, n);
      robot.integrateJacobians(q0, dv, i_q, i_v);
      const auto integ = [&](const Vector& x) { return subtract(robot, integrate(robot, x, dv), q1); };
      // d(q ⊕ dv)/dq read through δ(·, q1) at the result: fd of δ(q(x) ⊕ dv, q1) = δ_q1-Jacobian * i_q.
      Matrix dres(n, n), unused(n, n);
      robot.subtractJacobians(integrate(robot, q0, dv), q1, dres, unused);
      EXPECT_MATRIX_NEAR(Matrix(dres * i_q), fdTangent(robot, q0, integ), 1e-6);
      const auto integ_dv = [&](const Vector& x) { return subtract(robot, integrate(robot, q0, x), q1); };
      EXPECT_MATRIX_NEAR(Matrix(dres * i_v), fdVector(dv, integ_dv), 1e-6);
      kido::Matrix6 iq6, iv6;
      robot.integrateJacobiansBase(q0, dv, iq6, iv6);
      EXPECT_MATRIX_NEAR(Matrix(iq6), Matrix(i_q.topLeftCorner(6, 6)), 1e-14);
      EXPECT_MATRIX_NEAR(Matrix(iv6), Matrix(i_v.topLeftCorner(6, 6)), 1e-14);
    }
  }
  EXPECT_TRUE(throwsInvalidArgument(
      [] {
        kido::Matrix6 a, b;
        const Vector q = panda()->neutralConfiguration();
        panda()->subtractJacobiansBase(q, q, a, b);
      },
      "no floating base"));
}

TEST(FloatingBase, QuaternionNormIsChecked) {
  const Robot& robot = *anymal();
  Rng rng(23);
  Vector q = randomManifoldConfiguration(robot, rng);
  EXPECT_NO_THROW(robot.checkConfiguration(q, "q"));
  EXPECT_LT(robot.quaternionNormError(q), 1e-14);
  q.segment<4>(3) *= 1.0 + 0.5 * Robot::kQuaternionNormTolerance;  // float32-level error: accepted
  EXPECT_NO_THROW(robot.checkConfiguration(q, "q"));
  q.segment<4>(3) *= 1.01;
  EXPECT_NEAR(robot.quaternionNormError(q), 0.01, 1e-5);
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.checkConfiguration(q, "initial q"); },
                                    "initial q: the quaternion of joint 'root_joint'"));
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.checkConfiguration(q, "q"); }, "has norm 1.01"));
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.checkConfiguration(q, "q"); }, "call normalize(q)"));
  EXPECT_NO_THROW(robot.checkConfiguration(robot.normalize(q), "q"));
  q.segment<4>(3).setZero();
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.checkConfiguration(q, "q"); }, "has norm 0"));
}

TEST(FloatingBase, ReferenceConfigurations) {
  Robot robot = *anymal();
  const Robot before = robot;
  EXPECT_TRUE(robot.referenceConfigurationNames().empty());
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.referenceConfiguration("standing"); }, "it has none"));
  robot.loadReferenceConfigurations(anymalSrdf());
  const std::vector<std::string> names = robot.referenceConfigurationNames();
  ASSERT_EQ(names, std::vector<std::string>{"standing"});
  const Vector standing = robot.referenceConfiguration("standing");
  ASSERT_EQ(standing.size(), 19);
  EXPECT_NEAR(standing[2], 0.4792, 1e-12);  // base height in anymal.srdf
  EXPECT_NEAR(standing.segment<4>(3).norm(), 1.0, 1e-15);
  EXPECT_NO_THROW(robot.checkConfiguration(standing, "standing"));
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.referenceConfiguration("half_sitting"); },
                                    "no reference configuration 'half_sitting'; known: standing"));
  EXPECT_TRUE(before.referenceConfigurationNames().empty());  // the earlier copy keeps its model
  // Copied with the model, kept by joint locking.
  EXPECT_EQ(Robot(robot.model()).referenceConfigurationNames(), names);
  const Robot locked = robot.withLockedJoints({"LF_HAA"});
  ASSERT_EQ(locked.referenceConfigurationNames(), names);
  EXPECT_EQ(locked.referenceConfiguration("standing").size(), 18);
  EXPECT_TRUE(throwsInvalidArgument([&] { robot.loadReferenceConfigurations("/nonexistent.srdf"); },
                                    "cannot open SRDF"));
}

TEST(FloatingBase, UrdfStringWithFloatingBase) {
  std::ifstream file(anymalUrdf());
  const std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const Robot robot = Robot::fromUrdfString(xml, {}, Vector(), true);
  EXPECT_TRUE(robot.hasFloatingBase());
  EXPECT_EQ(robot.nq(), anymal()->nq());
  Rng rng(24);
  const Vector q = randomManifoldConfiguration(robot, rng), v = uniform(rng, 18, -1, 1);
  kido::RobotData a = robot.createData(), b = anymal()->createData();
  robot.rnea(a, q, v, v);
  anymal()->rnea(b, q, v, v);
  EXPECT_MATRIX_NEAR(Vector(a.pin.tau), Vector(b.pin.tau), 1e-12);
}

}  // namespace

// FrameVelocityCost on the free-flyer's own frame and on a foot, both axis conventions: the residual is
// pinocchio's frame velocity minus the reference, its Jacobian over (q, v) matches central differences on
// the manifold, and calcDiff adds J^T W r and J^T W J to the stage's (q, v) block only.
TEST(FrameVelocityCost, MatchesPinocchioAndFiniteDifferences) {
  const Robot& robot = *anymal();
  const int n = robot.nv();
  for (const pinocchio::ReferenceFrame rf : {pinocchio::LOCAL, pinocchio::LOCAL_WORLD_ALIGNED}) {
    for (const char* frame : {"root_joint", "LF_FOOT"}) {
      SCOPED_TRACE(std::string(frame) + (rf == pinocchio::LOCAL ? ", LOCAL" : ", LOCAL_WORLD_ALIGNED"));
      Rng rng(77);
      const Vector q = randomManifoldConfiguration(robot, rng), v = uniform(rng, n, -2, 2);
      const Vector a = Vector::Zero(n), u = Vector::Zero(n), reference = uniform(rng, 6, -1, 1);
      const Vector weight = randomWeight(rng, 6, 1.0);
      kido::FrameVelocityCost cost(robot, frame, weight, reference, rf);
      auto data = cost.createData(robot);
      kido::RobotData rd = robot.createData();
      auto residual = [&](const Vector& qq, const Vector& vv) {
        robot.computeKinematicsAndJacobians(rd, qq);
        cost.calc(*data, robot, rd, kido::StagePoint{qq, vv, a, u});
        return Vector(data->r);
      };
      pinocchio::Data pd(robot.model());
      pinocchio::forwardKinematics(robot.model(), pd, q, v);
      const Vector expected =
          pinocchio::getFrameVelocity(robot.model(), pd, robot.frameId(frame), rf).toVector() - reference;
      EXPECT_MATRIX_NEAR(residual(q, v), expected, 1e-12);
      Matrix J_fd(6, 2 * n);
      J_fd.leftCols(n) = fdTangent(robot, q, [&](const Vector& qq) { return residual(qq, v); });
      J_fd.rightCols(n) = fdVector(v, [&](const Vector& vv) { return residual(q, vv); });
      Vector g = Vector::Zero(4 * n);
      Matrix H = Matrix::Zero(4 * n, 4 * n);
      residual(q, v);
      cost.calcDiff(*data, robot, rd, kido::StagePoint{q, v, a, u}, 1.0, g, H);
      EXPECT_MATRIX_NEAR(data->J, J_fd, 1e-6);
      const Vector r = residual(q, v);
      EXPECT_MATRIX_NEAR(Vector(g.head(2 * n)), Vector(J_fd.transpose() * weight.asDiagonal() * r), 1e-6);
      EXPECT_MATRIX_NEAR(Matrix(H.topLeftCorner(2 * n, 2 * n)),
                         Matrix(J_fd.transpose() * weight.asDiagonal() * J_fd), 1e-5);
      EXPECT_LE(g.tail(2 * n).lpNorm<Eigen::Infinity>(), 0.0);
      EXPECT_LE(H.bottomRows(2 * n).lpNorm<Eigen::Infinity>(), 0.0);
    }
  }
  EXPECT_TRUE(throwsInvalidArgument(
      [&] {
        kido::FrameVelocityCost(robot, "root_joint", Vector::Ones(6), Vector::Zero(6), pinocchio::WORLD);
      },
      "LOCAL or LOCAL_WORLD_ALIGNED"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { kido::FrameVelocityCost(robot, "root_joint", Vector::Ones(6), Vector::Zero(3)); }, "size 6"));
}
