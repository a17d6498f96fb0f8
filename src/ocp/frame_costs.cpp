#include "kido/ocp/frame_costs.hpp"

#include <pinocchio/algorithm/frames-derivatives.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/spatial/explog.hpp>
#include <stdexcept>

namespace kido {

namespace {
struct FramePlacementCostData : CostData {
  FramePlacementCostData(int nv) : CostData(6, nv), Jlog(Matrix::Zero(6, 6)) {}
  pinocchio::SE3 error;  // M_ref^{-1} M(q)
  Matrix Jlog;
};
struct FrameVelocityCostData : CostData {
  FrameVelocityCostData(int nv)
      : CostData(6, 2 * nv), zero_acceleration(Vector::Zero(nv)), local(Matrix::Zero(6, 2 * nv)) {}
  Vector zero_acceleration;  // the kinematics derivatives need an acceleration; the velocity's do not use it
  Matrix local;              // [∂v/∂q, ∂v/∂v] of the velocity in the frame's own axes
  Eigen::Matrix<double, 6, 1> local_velocity;
};
}  // namespace

FrameCost::FrameCost(std::string name, const Robot& robot, const std::string& frame, int residual_size,
                     const Vector& weight)
    : CostTerm(std::move(name), StageVariable::q, residual_size, weight),
      frame_name_(frame),
      frame_(robot.frameId(frame)) {
  robot_model_ = robot.modelPtr();  // frame_ indexes this model's frames
}

FramePositionCost::FramePositionCost(const Robot& robot, const std::string& frame, const Vector& weight,
                                     const Vector& reference)
    : FrameCost("FramePositionCost", robot, frame, 3, weight) {
  setReference(reference);
}

void FramePositionCost::setReference(const Vector& reference) {
  checkVector(reference, 3, name_ + " reference (a position in the world, size 3)");
  reference_ = reference;
}

void FramePositionCost::residual(CostData& data, const Robot&, RobotData& robot_data,
                                 const StagePoint&) const {
  data.r.noalias() = robot_data.pin.oMf[frame_].translation() - reference_;
}

void FramePositionCost::residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                                         const StagePoint&) const {
  robot.frameJacobianLocal(robot_data, frame_, robot_data.frame_jacobian);
  data.J.noalias() = robot_data.pin.oMf[frame_].rotation() * robot_data.frame_jacobian.topRows(3);
}

FramePlacementCost::FramePlacementCost(const Robot& robot, const std::string& frame, const Vector& weight,
                                       const pinocchio::SE3& reference)
    : FrameCost("FramePlacementCost", robot, frame, 6, weight) {
  setReference(reference);
}

void FramePlacementCost::setReference(const pinocchio::SE3& reference) {
  checkPlacement(reference, "FramePlacementCost reference");
  reference_ = reference;
  reference_inverse_ = reference.inverse();
}

std::unique_ptr<CostData> FramePlacementCost::createData(const Robot& robot) const {
  return std::make_unique<FramePlacementCostData>(robot.nv());
}

void FramePlacementCost::residual(CostData& data, const Robot&, RobotData& robot_data,
                                  const StagePoint&) const {
  auto& d = static_cast<FramePlacementCostData&>(data);
  d.error = reference_inverse_ * robot_data.pin.oMf[frame_];
  d.r = pinocchio::log6(d.error).toVector();
}

void FramePlacementCost::residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                                          const StagePoint&) const {
  auto& d = static_cast<FramePlacementCostData&>(data);
  pinocchio::Jlog6(d.error, d.Jlog);
  robot.frameJacobianLocal(robot_data, frame_, robot_data.frame_jacobian);
  d.J.noalias() = d.Jlog * robot_data.frame_jacobian;
}

FrameVelocityCost::FrameVelocityCost(const Robot& robot, const std::string& frame, const Vector& weight,
                                     const Vector& reference, pinocchio::ReferenceFrame reference_frame)
    : FrameCost("FrameVelocityCost", robot, frame, 6, weight), reference_frame_(reference_frame) {
  if (reference_frame != pinocchio::LOCAL && reference_frame != pinocchio::LOCAL_WORLD_ALIGNED)
    throw std::invalid_argument(name_ + ": the reference frame must be LOCAL or LOCAL_WORLD_ALIGNED");
  setReference(reference);
}

void FrameVelocityCost::setReference(const Vector& reference) {
  checkVector(reference, 6, name_ + " reference (a spatial velocity: linear, angular; size 6)");
  reference_ = reference;
}

std::unique_ptr<CostData> FrameVelocityCost::createData(const Robot& robot) const {
  return std::make_unique<FrameVelocityCostData>(robot.nv());
}

void FrameVelocityCost::residual(CostData& data, const Robot& robot, RobotData& robot_data,
                                 const StagePoint& x) const {
  // The stage's kinematics are of q alone; the joint velocities are computed here.
  pinocchio::forwardKinematics(robot.model(), robot_data.pin, x.q, x.v);
  data.r = pinocchio::getFrameVelocity(robot.model(), robot_data.pin, frame_, reference_frame_).toVector() -
           reference_;
}

void FrameVelocityCost::residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                                         const StagePoint& x) const {
  auto& d = static_cast<FrameVelocityCostData&>(data);
  const int n = robot.nv();
  const pinocchio::Model& model = robot.model();
  pinocchio::computeForwardKinematicsDerivatives(model, robot_data.pin, x.q, x.v, d.zero_acceleration);
  // pinocchio writes only some columns (the frame's supporting joints), and the world-axes branch below
  // changes d.local in place: without clearing, its Jacobian would accumulate over calls.
  d.local.setZero();
  auto dv_dq = d.local.leftCols(n);
  auto dv_dv = d.local.rightCols(n);
  pinocchio::getFrameVelocityDerivatives(model, robot_data.pin, frame_, pinocchio::LOCAL, dv_dq, dv_dv);
  if (reference_frame_ == pinocchio::LOCAL) {
    d.J = d.local;
    return;
  }
  // World axes: v_w = R v_l with R = R(q). Along a tangent step w, R(q ⊕ w) = R exp([J_ω w]×) to first
  // order, with J_ω the frame's angular Jacobian in its own axes (= ∂ω_l/∂v), so
  // ∂v_w/∂q = R (∂v_l/∂q - [v_l]× J_ω) per 3-row block, and ∂v_w/∂v = R ∂v_l/∂v.
  // Column by column on 3-vectors (GCC 12 warns falsely on Eigen's packet loads in 3 x 3 by 3 x n products).
  const Eigen::Matrix3d& R = robot_data.pin.oMf[frame_].rotation();
  d.local_velocity = pinocchio::getFrameVelocity(model, robot_data.pin, frame_, pinocchio::LOCAL).toVector();
  const Eigen::Vector3d v_lin = d.local_velocity.head<3>(), omega = d.local_velocity.tail<3>();
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d J_omega = d.local.col(n + j).tail<3>();  // column j of ∂ω_l/∂v
    d.local.col(j).head<3>() -= v_lin.cross(J_omega);
    d.local.col(j).tail<3>() -= omega.cross(J_omega);
  }
  for (int j = 0; j < 2 * n; ++j) {
    d.J.col(j).head<3>() = R * d.local.col(j).head<3>();
    d.J.col(j).tail<3>() = R * d.local.col(j).tail<3>();
  }
}

}  // namespace kido
