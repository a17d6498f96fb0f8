#pragma once
// Costs for legged tasks: the centre of mass and the contact forces (e.g. towards the weight split over the
// active contacts). With the frame costs (a base placement target is a FramePlacementCost on the base
// frame) and the state/torque costs they express the paper's Fig. 3 posture problem.

#include "kido/ocp/cost.hpp"
#include "kido/ocp/problem.hpp"

namespace kido {

/// 0.5 |c(q) - c_ref|²_W, c the centre of mass in the world frame; J = pinocchio's CoM Jacobian.
class CenterOfMassCost : public CostTerm {
 public:
  CenterOfMassCost(const Robot& robot, const Vector& weight, const Vector& reference);
  const Vector& reference() const { return reference_; }
  void setReference(const Vector& reference);
  bool needsKinematics() const override { return true; }

 protected:
  bool hasIdentityJacobian() const override { return false; }
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;
  void residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                        const StagePoint& x) const override;

 private:
  Vector reference_;
};

/// 0.5 |f_k - f_ref|²_W on the force of one declared contact (3 entries for Point3D, in world axes; 6 for
/// Surface6D, force then torque in the contact frame). Adds nothing at stages where the contact is inactive.
class ContactForceCost : public CostTerm {
 public:
  /// Throws std::invalid_argument if the problem has no contact on `frame` or the sizes are wrong.
  ContactForceCost(const Problem& problem, const std::string& frame, const Vector& weight,
                   const Vector& reference);
  int contact() const { return contact_; }
  const std::string& frameName() const { return frame_; }
  const Vector& reference() const { return reference_; }
  void setReference(const Vector& reference);
  std::unique_ptr<CostData> createData(const Robot& robot) const override;
  int variableOffset(int nv, const StagePoint& x) const override;

 protected:
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;

 private:
  int contact_;
  std::string frame_;
  Vector reference_;
};

}  // namespace kido
