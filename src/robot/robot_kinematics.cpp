// Configuration-space operations (the paper's δ and its Jacobians) and frame kinematics.
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include "kido/robot/robot.hpp"

namespace kido {

void Robot::subtract(const ConstVectorRef& q1, const ConstVectorRef& q0, VectorRef out) const {
  // R^n (revolute and prismatic joints): skips pinocchio's per-joint dispatch, called for every stage.
  if (vector_space_)
    out.noalias() = q1 - q0;
  else
    pinocchio::difference(*model_, q0, q1, out);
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
  if (vector_space_)
    out.noalias() = q + dv;
  else
    pinocchio::integrate(*model_, q, dv, out);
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
  Vector out = q;
  pinocchio::normalize(*model_, out);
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

}  // namespace kido
