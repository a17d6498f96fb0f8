// Contact algorithms (contact_kinematics.hpp) on floating-base robots (ANYmal: point feet; Talos: surface
// feet, armature) and a fixed-base arm:
//  - values against pinocchio computed independently (M a + h - J_cᵀ f; frame accelerations, velocities,
//    placements), derivatives against central finite differences on the manifold (q ⊕ ε e_k);
//  - physical consistency: (a, f) from the contact-dynamics KKT system solved by hand satisfy ID = τ and r =
//  0.
// Tolerances as test_derivatives.cpp: 1e-6 relative (floor 1) for h = 1e-6 central differences.

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/spatial/explog.hpp>

#include "legged_test_robots.hpp"

namespace {

using namespace kido_test;
using kido::BaumgarteGains;
using kido::Robot;

constexpr double kFdTol = 1e-6;
const BaumgarteGains kGains{100.0, 20.0};

struct State {
  Vector q, v, a, f;
};

State randomState(const Robot& robot, const ContactSet& contacts, Rng& rng) {
  const int n = robot.nv();
  return {randomManifoldConfiguration(robot, rng), uniform(rng, n, -2, 2), uniform(rng, n, -4, 4),
          uniform(rng, contacts.dimension(), -60, 60)};
}

/// A contact set with references at the feet's placements at another random configuration: nonzero errors.
ContactSet makeContacts(const Robot& robot, const std::vector<Contact>& list, Rng& rng) {
  ContactSet contacts(robot, list);
  kido::RobotData data = robot.createData();
  contacts.setReferencesFromConfiguration(robot, data, randomManifoldConfiguration(robot, rng));
  return contacts;
}

/// Stacked contact Jacobian straight from pinocchio (force frames: LWA linear rows, LOCAL 6D).
Matrix pinocchioContactJacobian(const Robot& robot, const ContactSet& contacts, const Vector& q) {
  pinocchio::Data d(robot.model());
  pinocchio::computeJointJacobians(robot.model(), d, q);
  Matrix Jc(contacts.dimension(), robot.nv());
  for (int k = 0; k < contacts.size(); ++k) {
    Matrix J = Matrix::Zero(6, robot.nv());
    const bool point = contacts[k].type == ContactType::Point3D;
    pinocchio::getFrameJacobian(robot.model(), d, contacts[k].frame,
                                point ? pinocchio::LOCAL_WORLD_ALIGNED : pinocchio::LOCAL, J);
    Jc.middleRows(contacts[k].offset, contacts[k].dim) = J.topRows(contacts[k].dim);
  }
  return Jc;
}

/// The Baumgarte residual straight from pinocchio's frame quantities, for acceleration a.
Vector pinocchioResidual(const Robot& robot, const ContactSet& contacts, const State& s, const Vector& a) {
  pinocchio::Data d(robot.model());
  pinocchio::forwardKinematics(robot.model(), d, s.q, s.v, a);
  pinocchio::updateFramePlacements(robot.model(), d);
  Vector r(contacts.dimension());
  for (int k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    const auto& oMf = d.oMf[c.frame];
    if (c.type == ContactType::Point3D) {
      const auto rf = pinocchio::LOCAL_WORLD_ALIGNED;
      r.segment<3>(c.offset) =
          pinocchio::getFrameClassicalAcceleration(robot.model(), d, c.frame, rf).linear() +
          kGains.k_v * pinocchio::getFrameVelocity(robot.model(), d, c.frame, rf).linear() +
          kGains.k_p * (oMf.translation() - c.reference.translation());
    } else {
      const auto rf = pinocchio::LOCAL;
      r.segment<6>(c.offset) =
          pinocchio::getFrameAcceleration(robot.model(), d, c.frame, rf).toVector() +
          kGains.k_v * pinocchio::getFrameVelocity(robot.model(), d, c.frame, rf).toVector() +
          kGains.k_p * pinocchio::log6(c.reference.actInv(oMf)).toVector();
    }
  }
  return r;
}

Vector idWithContacts(const Robot& robot, const ContactSet& contacts, const Vector& q, const Vector& v,
                      const Vector& a, const Vector& f) {
  kido::RobotData data = robot.createData();
  kido::inverseDynamics(robot, data, contacts, q, v, a, f);
  return data.pin.tau;
}

Vector residual(const Robot& robot, const ContactSet& contacts, const Vector& q, const Vector& v,
                const Vector& a) {
  kido::RobotData data = robot.createData();
  Vector r(contacts.dimension());
  kido::contactResidual(robot, data, contacts, kGains, q, v, a, r);
  return r;
}

TEST(ContactInverseDynamics, EqualsMassMatrixFormWithContactJacobians) {
  for (const auto& tc : contactCases()) {
    const Robot& robot = *tc.robot;
    Rng rng(11);
    const ContactSet contacts = makeContacts(robot, tc.contacts, rng);
    for (int trial = 0; trial < 3; ++trial) {
      SCOPED_TRACE(tc.label + ", trial " + std::to_string(trial));
      const State s = randomState(robot, contacts, rng);
      pinocchio::Data d(robot.model());
      pinocchio::crba(robot.model(), d, s.q);  // armature included
      d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
      const Vector h = pinocchio::nonLinearEffects(robot.model(), d, s.q, s.v);
      const Matrix Jc = pinocchioContactJacobian(robot, contacts, s.q);
      const Vector expected = d.M * s.a + h - Jc.transpose() * s.f;
      EXPECT_MATRIX_NEAR(idWithContacts(robot, contacts, s.q, s.v, s.a, s.f), expected, 1e-10);
    }
  }
}

TEST(ContactInverseDynamics, DerivativesMatchFiniteDifferences) {
  for (const auto& tc : contactCases()) {
    const Robot& robot = *tc.robot;
    const int n = robot.nv();
    Rng rng(12);
    const ContactSet contacts = makeContacts(robot, tc.contacts, rng);
    for (int trial = 0; trial < 2; ++trial) {
      SCOPED_TRACE(tc.label + ", trial " + std::to_string(trial));
      const State s = randomState(robot, contacts, rng);
      kido::RobotData data = robot.createData();
      Matrix dID = Matrix::Zero(n, 3 * n + contacts.dimension());
      dID.rightCols(contacts.dimension()).setConstant(1e3);  // fully written: stale values must go
      kido::inverseDynamicsDerivatives(robot, data, contacts, s.q, s.v, s.a, s.f, dID);
      EXPECT_MATRIX_NEAR(Vector(data.pin.tau), idWithContacts(robot, contacts, s.q, s.v, s.a, s.f), 1e-12);
      const Matrix fd_q = fdTangent(
          robot, s.q, [&](const Vector& x) { return idWithContacts(robot, contacts, x, s.v, s.a, s.f); });
      const Matrix fd_v =
          fdVector(s.v, [&](const Vector& x) { return idWithContacts(robot, contacts, s.q, x, s.a, s.f); });
      const Matrix fd_a =
          fdVector(s.a, [&](const Vector& x) { return idWithContacts(robot, contacts, s.q, s.v, x, s.f); });
      const Matrix fd_f =
          fdVector(s.f, [&](const Vector& x) { return idWithContacts(robot, contacts, s.q, s.v, s.a, x); });
      EXPECT_MATRIX_NEAR(Matrix(dID.leftCols(n)), fd_q, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dID.middleCols(n, n)), fd_v, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dID.middleCols(2 * n, n)), fd_a, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dID.rightCols(contacts.dimension())), fd_f, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dID.rightCols(contacts.dimension())),
                         Matrix(-pinocchioContactJacobian(robot, contacts, s.q).transpose()), 1e-12);
    }
  }
}

// The Point3D correction of ID_q is not a rounding detail: without it the error is O(|f| |J|).
TEST(ContactInverseDynamics, WorldAxesForcesTurnWithTheFrame) {
  const Robot& robot = *anymal();
  const int n = robot.nv();
  Rng rng(13);
  const ContactSet contacts = makeContacts(robot, anymalFeet(), rng);
  const State s = randomState(robot, contacts, rng);
  kido::RobotData data = robot.createData();
  Matrix dID = Matrix::Zero(n, 3 * n + contacts.dimension());
  kido::inverseDynamicsDerivatives(robot, data, contacts, s.q, s.v, s.a, s.f, dID);
  // pinocchio's derivative with the joint-frame forces held fixed.
  pinocchio::Data d(robot.model());
  pinocchio::forwardKinematics(robot.model(), d, s.q);
  Matrix fixed_q = Matrix::Zero(n, n), dv = Matrix::Zero(n, n), da = Matrix::Zero(n, n);
  pinocchio::computeRNEADerivatives(robot.model(), d, s.q, s.v, s.a, data.contact.fext, fixed_q, dv, da);
  EXPECT_GT(relativeError(Matrix(dID.leftCols(n)), fixed_q), 1e-2);
}

TEST(ContactResidual, ValueMatchesPinocchioFrameQuantities) {
  for (const auto& tc : contactCases()) {
    const Robot& robot = *tc.robot;
    Rng rng(14);
    const ContactSet contacts = makeContacts(robot, tc.contacts, rng);
    for (int trial = 0; trial < 3; ++trial) {
      SCOPED_TRACE(tc.label + ", trial " + std::to_string(trial));
      const State s = randomState(robot, contacts, rng);
      EXPECT_MATRIX_NEAR(residual(robot, contacts, s.q, s.v, s.a), pinocchioResidual(robot, contacts, s, s.a),
                         1e-10);
    }
  }
}

TEST(ContactResidual, DerivativesMatchFiniteDifferences) {
  for (const auto& tc : contactCases()) {
    const Robot& robot = *tc.robot;
    const int n = robot.nv(), nf = static_cast<int>(ContactSet(robot, tc.contacts).dimension());
    Rng rng(15);
    const ContactSet contacts = makeContacts(robot, tc.contacts, rng);
    for (int trial = 0; trial < 2; ++trial) {
      SCOPED_TRACE(tc.label + ", trial " + std::to_string(trial));
      const State s = randomState(robot, contacts, rng);
      kido::RobotData data = robot.createData();
      Vector r = Vector::Constant(nf, 1e3);
      Matrix dr = Matrix::Constant(nf, 3 * n, 1e3);  // every entry written
      kido::contactResidualDerivatives(robot, data, contacts, kGains, s.q, s.v, s.a, r, dr);
      EXPECT_MATRIX_NEAR(r, residual(robot, contacts, s.q, s.v, s.a), 1e-12);
      const Matrix fd_q =
          fdTangent(robot, s.q, [&](const Vector& x) { return residual(robot, contacts, x, s.v, s.a); });
      const Matrix fd_v =
          fdVector(s.v, [&](const Vector& x) { return residual(robot, contacts, s.q, x, s.a); });
      const Matrix fd_a =
          fdVector(s.a, [&](const Vector& x) { return residual(robot, contacts, s.q, s.v, x); });
      EXPECT_MATRIX_NEAR(Matrix(dr.leftCols(n)), fd_q, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dr.middleCols(n, n)), fd_v, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dr.rightCols(n)), fd_a, kFdTol);
      EXPECT_MATRIX_NEAR(Matrix(dr.rightCols(n)), pinocchioContactJacobian(robot, contacts, s.q), 1e-12);
    }
  }
}

// The solver's contact stages skip the kinematics pass, taking it from the ID derivatives at the same point:
// the same residual and Jacobian to round-off.
TEST(ContactResidual, DerivativesAfterInverseDynamicsDerivativesNeedNoKinematicsPass) {
  for (const auto& tc : contactCases()) {
    const Robot& robot = *tc.robot;
    const int n = robot.nv(), nf = static_cast<int>(ContactSet(robot, tc.contacts).dimension());
    Rng rng(16);
    const ContactSet contacts = makeContacts(robot, tc.contacts, rng);
    SCOPED_TRACE(tc.label);
    const State s = randomState(robot, contacts, rng);
    kido::RobotData alone = robot.createData(), after_id = robot.createData();
    Vector r = Vector::Zero(nf), r_after = Vector::Zero(nf);
    Matrix dr = Matrix::Zero(nf, 3 * n), dr_after = Matrix::Zero(nf, 3 * n);
    Matrix dID = Matrix::Zero(n, 3 * n + nf);
    kido::contactResidualDerivatives(robot, alone, contacts, kGains, s.q, s.v, s.a, r, dr);
    kido::inverseDynamicsDerivatives(robot, after_id, contacts, s.q, s.v, s.a, s.f, dID);
    kido::contactResidualDerivatives(robot, after_id, contacts, kGains, s.q, s.v, s.a, r_after, dr_after,
                                     true);
    EXPECT_MATRIX_NEAR(r_after, r, 1e-12 * (1 + r.norm()));
    EXPECT_MATRIX_NEAR(dr_after, dr, 1e-12 * (1 + dr.norm()));
  }
}

// Rigid contacts: M a - J_cᵀ f = τ - h and J_c a = -(J̇ v + k_v J v + k_p err), the KKT system of
// pinocchio's contact dynamics, solved densely here from pinocchio's M, h, J_c and drift.
TEST(ContactDynamics, KktSolutionSatisfiesInverseDynamicsAndBaumgarte) {
  for (const auto& tc : contactCases()) {
    if (!tc.independent) continue;
    const Robot& robot = *tc.robot;
    const int n = robot.nv();
    Rng rng(16);
    const ContactSet contacts = makeContacts(robot, tc.contacts, rng);
    const int nf = contacts.dimension();
    for (int trial = 0; trial < 3; ++trial) {
      SCOPED_TRACE(tc.label + ", trial " + std::to_string(trial));
      State s = randomState(robot, contacts, rng);
      const Vector tau = uniform(rng, n, -30, 30);
      pinocchio::Data d(robot.model());
      pinocchio::crba(robot.model(), d, s.q);
      d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
      const Vector h = pinocchio::nonLinearEffects(robot.model(), d, s.q, s.v);
      const Matrix Jc = pinocchioContactJacobian(robot, contacts, s.q);
      const Vector drift = pinocchioResidual(robot, contacts, s, Vector::Zero(n));
      Matrix K = Matrix::Zero(n + nf, n + nf);
      K.topLeftCorner(n, n) = d.M;
      K.topRightCorner(n, nf) = -Jc.transpose();
      K.bottomLeftCorner(nf, n) = Jc;
      Vector rhs(n + nf);
      rhs << tau - h, -drift;
      const Vector sol = K.fullPivLu().solve(rhs);
      ASSERT_LT((K * sol - rhs).norm(), 1e-8 * std::max(1.0, rhs.norm()));
      s.a = sol.head(n);
      s.f = sol.tail(nf);
      EXPECT_MATRIX_NEAR(idWithContacts(robot, contacts, s.q, s.v, s.a, s.f), tau, 1e-9);
      EXPECT_MATRIX_NEAR(residual(robot, contacts, s.q, s.v, s.a), Vector::Zero(nf), 1e-9);
    }
  }
}

TEST(ContactAccessors, JacobianVelocityAndReferencesFromConfiguration) {
  for (const auto& tc : contactCases()) {
    SCOPED_TRACE(tc.label);
    const Robot& robot = *tc.robot;
    Rng rng(17);
    ContactSet contacts(robot, tc.contacts);
    const State s = randomState(robot, contacts, rng);
    kido::RobotData data = robot.createData();
    robot.computeKinematicsAndJacobians(data, s.q);
    Matrix Jc(contacts.dimension(), robot.nv());
    kido::contactJacobian(robot, data, contacts, Jc);
    EXPECT_MATRIX_NEAR(Jc, pinocchioContactJacobian(robot, contacts, s.q), 1e-12);
    robot.forwardKinematics(data, s.q, s.v);
    Vector vel(contacts.dimension());
    kido::contactVelocity(robot, data, contacts, vel);
    EXPECT_MATRIX_NEAR(vel, Vector(Jc * s.v), 1e-10);
    // Held where they are at q: at rest the residual vanishes.
    contacts.setReferencesFromConfiguration(robot, data, s.q);
    const Vector zero = Vector::Zero(robot.nv());
    EXPECT_MATRIX_NEAR(residual(robot, contacts, s.q, zero, zero), Vector::Zero(contacts.dimension()), 1e-12);
  }
}

TEST(CenterOfMass, JacobianMatchesFiniteDifferences) {
  for (const auto& robot_ptr : {anymal(), talos(), panda()}) {
    const Robot& robot = *robot_ptr;
    SCOPED_TRACE(robot.name());
    Rng rng(18);
    const Vector q = randomManifoldConfiguration(robot, rng);
    kido::RobotData data = robot.createData();
    Matrix Jcom(3, robot.nv());
    robot.centerOfMassJacobian(data, q, Jcom);
    const auto com = [&](const Vector& x) -> Vector {
      kido::RobotData scratch = robot.createData();
      robot.centerOfMass(scratch, x);
      return scratch.pin.com[0];  // (a temporary Vector3 here trips GCC 12's -Warray-bounds on AVX loads)
    };
    EXPECT_MATRIX_NEAR(Jcom, fdTangent(robot, q, com), kFdTol);
    EXPECT_MATRIX_NEAR(Vector(data.pin.com[0]), com(q), 1e-12);
  }
}

TEST(ContactSet, LayoutAndRefusals) {
  const Robot& robot = *talos();
  const ContactSet mixed(
      robot, {{"left_sole_link", ContactType::Surface6D}, {"gripper_left_base_link", ContactType::Point3D}});
  EXPECT_EQ(mixed.size(), 2);
  EXPECT_EQ(mixed.dimension(), 9);
  EXPECT_EQ(mixed[1].offset, 6);
  EXPECT_TRUE(mixed.hasPoint3D());
  EXPECT_TRUE(throwsInvalidArgument([&] { ContactSet(robot, {{"left_sole_lnk", ContactType::Surface6D}}); },
                                    "unknown frame 'left_sole_lnk'"));
  EXPECT_TRUE(throwsInvalidArgument([&] { ContactSet(*anymal(), {{"LF_FOT", ContactType::Point3D}}); },
                                    "did you mean 'LF_FOOT'"));
  EXPECT_TRUE(throwsInvalidArgument([&] { ContactSet(robot, {{"universe", ContactType::Point3D}}); },
                                    "fixed to the universe"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] {
        ContactSet(robot,
                   {{"left_sole_link", ContactType::Point3D}, {"left_sole_link", ContactType::Point3D}});
      },
      "listed twice"));
  // A set resolved against one robot is refused by another; a force of the wrong size too.
  kido::RobotData data = anymal()->createData();
  const Vector q = anymal()->neutralConfiguration(), z = Vector::Zero(anymal()->nv());
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { kido::inverseDynamics(*anymal(), data, mixed, q, z, z, Vector::Zero(9)); }, "built for a robot"));
  const ContactSet feet(*anymal(), anymalFeet());
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { kido::inverseDynamics(*anymal(), data, feet, q, z, z, Vector::Zero(3)); }, "nf = 12"));
}

}  // namespace
