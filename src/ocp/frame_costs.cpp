#include "kido/ocp/frame_costs.hpp"

#include <pinocchio/spatial/explog.hpp>
#include <stdexcept>

namespace kido {

namespace {
struct FramePlacementCostData : CostData {
  FramePlacementCostData(int nv) : CostData(6, nv), Jlog(Matrix::Zero(6, 6)) {}
  pinocchio::SE3 error;  // M_ref^{-1} M(q)
  Matrix Jlog;
};
}  // namespace

FrameCost::FrameCost(std::string name, const Robot& robot, const std::string& frame, int residual_size,
                     const Vector& weight)
    : CostTerm(std::move(name), StageVariable::q, residual_size, weight),
      frame_name_(frame),
      frame_(robot.frameId(frame)) {}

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
  if (!reference.toHomogeneousMatrix().allFinite())
    throw std::invalid_argument(name_ + " reference: contains NaN or infinite entries");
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

}  // namespace kido
