// Configuration-space operations (the paper's δ and its Jacobians, the free-flyer's SE(3) blocks), frame
// kinematics and the centre of mass.
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <stdexcept>

#include "kido/robot/robot.hpp"

namespace kido {

namespace {

// The free-flyer's Lie group: q = (translation, quaternion x y z w), tangent = SE(3) twist in the base frame.
using FreeFlyerGroup = pinocchio::SpecialEuclideanOperationTpl<3, double>;

void requireFloatingBase(bool floating, const char* what) {
  if (!floating) throw std::invalid_argument(std::string(what) + ": the robot has no floating base");
}

}  // namespace

void Robot::subtract(const ConstVectorRef& q1, const ConstVectorRef& q0, VectorRef out) const {
  // R^n (revolute and prismatic joints): skips pinocchio's per-joint dispatch, called for every stage.
  if (vector_space_) {
    out.noalias() = q1 - q0;
  } else if (base_then_vector_space_) {
    // A legged robot: the base's SE(3) log, then plain differences (no per-joint dispatch).
    FreeFlyerGroup().difference(q0.head<7>(), q1.head<7>(), out.head<6>());
    out.tail(model_->nv - 6).noalias() = q1.tail(model_->nq - 7) - q0.tail(model_->nq - 7);
  } else {
    pinocchio::difference(*model_, q0, q1, out);
  }
}

void Robot::subtractJacobiansBase(const ConstVectorRef& q1, const ConstVectorRef& q0, Matrix6& d_dq1,
                                  Matrix6& d_dq0) const {
  requireFloatingBase(floating_base_, "subtractJacobiansBase");
  // δ(q1, q0) = difference(q0, q1): ARG1 is q1, ARG0 is q0.
  FreeFlyerGroup().dDifference<pinocchio::ARG1>(q0.head<7>(), q1.head<7>(), d_dq1);
  FreeFlyerGroup().dDifference<pinocchio::ARG0>(q0.head<7>(), q1.head<7>(), d_dq0);
}

void Robot::integrateJacobiansBase(const ConstVectorRef& q, const ConstVectorRef& dv, Matrix6& d_dq,
                                   Matrix6& d_ddv) const {
  requireFloatingBase(floating_base_, "integrateJacobiansBase");
  FreeFlyerGroup().dIntegrate_dq(q.head<7>(), dv.head<6>(), d_dq);
  FreeFlyerGroup().dIntegrate_dv(q.head<7>(), dv.head<6>(), d_ddv);
}

void Robot::subtractJacobians(const ConstVectorRef& q1, const ConstVectorRef& q0, MatrixRef d_dq1,
                              MatrixRef d_dq0) const {
  // dDifference writes only the joints' diagonal blocks; the rest must be zero, not left as it was.
  d_dq1.setZero();
  d_dq0.setZero();
  pinocchio::dDifference(*model_, q0, q1, d_dq1, pinocchio::ARG1);
  pinocchio::dDifference(*model_, q0, q1, d_dq0, pinocchio::ARG0);
}

void Robot::integrate(const ConstVectorRef& q, const ConstVectorRef& dv, VectorRef out) const {
  if (vector_space_) {
    out.noalias() = q + dv;
  } else if (base_then_vector_space_) {
    FreeFlyerGroup().integrate(q.head<7>(), dv.head<6>(), out.head<7>());
    out.tail(model_->nq - 7).noalias() = q.tail(model_->nq - 7) + dv.tail(model_->nv - 6);
  } else {
    pinocchio::integrate(*model_, q, dv, out);
  }
}

void Robot::integrateJacobians(const ConstVectorRef& q, const ConstVectorRef& dv, MatrixRef d_dq,
                               MatrixRef d_ddv) const {
  // As dDifference, dIntegrate writes only the joints' diagonal blocks.
  d_dq.setZero();
  d_ddv.setZero();
  pinocchio::dIntegrate(*model_, q, dv, d_dq, pinocchio::ARG0);
  pinocchio::dIntegrate(*model_, q, dv, d_ddv, pinocchio::ARG1);
}

Vector Robot::neutralConfiguration() const { return pinocchio::neutral(*model_); }

Vector Robot::randomConfiguration() const {
  // Unbounded joints have infinite limits; sample those in [-pi, pi].
  Vector lower = model_->lowerPositionLimit.cwiseMax(-M_PI);
  Vector upper = model_->upperPositionLimit.cwiseMin(M_PI);
  return pinocchio::randomConfiguration(*model_, lower, upper);
}

Vector Robot::normalize(const ConstVectorRef& q) const {
  if (q.size() != model_->nq || !q.allFinite()) checkConfiguration(q, "normalize(q)");  // throws
  Vector out = q;
  pinocchio::normalize(*model_, out);
  // A zero quaternion or (cos, sin) pair has no direction: pinocchio leaves it as it is (not unit).
  if (!pinocchio::isNormalized(*model_, out, 1e-8))
    throw std::invalid_argument(
        "normalize(q): a quaternion or a continuous joint's (cos, sin) pair of q has no unit direction "
        "(zero, or too large for its norm); give q with moderate nonzero entries there");
  return out;
}

void Robot::framesForwardKinematics(RobotData& data, const ConstVectorRef& q) const {
  pinocchio::framesForwardKinematics(*model_, data.pin, q);
}

void Robot::computeKinematicsAndJacobians(RobotData& data, const ConstVectorRef& q) const {
  pinocchio::computeJointJacobians(*model_, data.pin, q);
  pinocchio::updateFramePlacements(*model_, data.pin);
}

void Robot::frameJacobianLocal(RobotData& data, pinocchio::FrameIndex frame, MatrixRef J) const {
  J.setZero();
  pinocchio::getFrameJacobian(*model_, data.pin, frame, pinocchio::LOCAL, J);
}

void Robot::frameJacobian(RobotData& data, pinocchio::FrameIndex frame, pinocchio::ReferenceFrame rf,
                          MatrixRef J) const {
  J.setZero();
  pinocchio::getFrameJacobian(*model_, data.pin, frame, rf, J);
}

void Robot::forwardKinematics(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v) const {
  pinocchio::forwardKinematics(*model_, data.pin, q, v);
  pinocchio::updateFramePlacements(*model_, data.pin);
}

pinocchio::Motion Robot::frameVelocity(const RobotData& data, pinocchio::FrameIndex frame,
                                       pinocchio::ReferenceFrame rf) const {
  const auto& f = model_->frames[frame];
  return pinocchio::getFrameVelocity(*model_, data.pin, f.parentJoint, f.placement, rf);
}

Eigen::Vector3d Robot::centerOfMass(RobotData& data, const ConstVectorRef& q) const {
  return pinocchio::centerOfMass(*model_, data.pin, q);
}

void Robot::centerOfMassJacobian(RobotData& data, const ConstVectorRef& q, MatrixRef Jcom) const {
  Jcom = pinocchio::jacobianCenterOfMass(*model_, data.pin, q);
}

}  // namespace kido
