#pragma once
// Frame costs: position and placement (SE(3)) in the world, and spatial velocity.

#include "kido/ocp/cost.hpp"

namespace kido {

/// What the frame costs share: the frame, and the joint placements and Jacobians they read.
class FrameCost : public CostTerm {
 public:
  const std::string& frameName() const { return frame_name_; }
  bool needsKinematics() const override { return true; }

 protected:
  /// Throws std::invalid_argument if the robot has no frame of that name.
  FrameCost(std::string name, const Robot& robot, const std::string& frame, int residual_size,
            const Vector& weight);
  bool hasIdentityJacobian() const override { return false; }

  std::string frame_name_;
  pinocchio::FrameIndex frame_;
};

/// 0.5 |p_frame(q) - p_ref|²_W, p in the world frame; J = R(q) J_local[linear rows].
class FramePositionCost : public FrameCost {
 public:
  FramePositionCost(const Robot& robot, const std::string& frame, const Vector& weight,
                    const Vector& reference);
  const Vector& reference() const { return reference_; }
  void setReference(const Vector& reference);

 protected:
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;
  void residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                        const StagePoint& x) const override;

 private:
  Vector reference_;
};

/// 0.5 |log6(M_ref^{-1} M_frame(q))|²_W; J = Jlog6(M_ref^{-1} M) J_local. Weight order: linear, angular.
class FramePlacementCost : public FrameCost {
 public:
  FramePlacementCost(const Robot& robot, const std::string& frame, const Vector& weight,
                     const pinocchio::SE3& reference);
  const pinocchio::SE3& reference() const { return reference_; }
  void setReference(const pinocchio::SE3& reference);
  std::unique_ptr<CostData> createData(const Robot& robot) const override;

 protected:
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;
  void residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                        const StagePoint& x) const override;

 private:
  pinocchio::SE3 reference_;
  pinocchio::SE3 reference_inverse_;
};

/// 0.5 |v_frame(q, v) - v_ref|²_W, the frame's spatial velocity (linear, angular) with the frame's own axes
/// (LOCAL) or the world's (LOCAL_WORLD_ALIGNED), e.g. the base of a legged robot. It depends on q and v:
/// J = [∂v_frame/∂q, ∂v_frame/∂v] (pinocchio's frame velocity derivatives), 6 x 2nv over the stage's (q, v).
class FrameVelocityCost : public FrameCost {
 public:
  FrameVelocityCost(const Robot& robot, const std::string& frame, const Vector& weight,
                    const Vector& reference, pinocchio::ReferenceFrame reference_frame = pinocchio::LOCAL);
  const Vector& reference() const { return reference_; }
  void setReference(const Vector& reference);
  pinocchio::ReferenceFrame referenceFrame() const { return reference_frame_; }
  std::unique_ptr<CostData> createData(const Robot& robot) const override;
  unsigned hessianVariables() const override {  // J = [∂v/∂q, ∂v/∂v]
    return variableBit(StageVariable::q) | variableBit(StageVariable::v);
  }

 protected:
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;
  void residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                        const StagePoint& x) const override;

 private:
  Vector reference_;
  pinocchio::ReferenceFrame reference_frame_;
};

}  // namespace kido
