#pragma once
// Costs on the stage variables themselves: configuration (through the manifold difference), velocity,
// acceleration and torque. Each holds its own reference, so references can differ per stage.

#include "kido/ocp/cost.hpp"

namespace kido {

/// 0.5 |q ⊖ q_ref|²_W, with ⊖ the paper's δ(q, q_ref).
class ConfigurationCost : public CostTerm {
 public:
  ConfigurationCost(const Robot& robot, const Vector& weight, const Vector& reference);
  const Vector& reference() const { return reference_; }
  void setReference(const Vector& reference);
  std::unique_ptr<CostData> createData(const Robot& robot) const override;

 protected:
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;
  /// For a Euclidean tangent (revolute, prismatic, continuous joints) d(q ⊖ q_ref)/dq = I.
  bool hasIdentityJacobian() const override { return identity_jacobian_; }
  void residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                        const StagePoint& x) const override;

 private:
  int nq_;
  bool identity_jacobian_;
  Vector reference_;
};

/// 0.5 |x - x_ref|²_W for x one of v, a, u (vector-space variables: identity Jacobian).
class TangentCost : public CostTerm {
 public:
  TangentCost(std::string name, StageVariable variable, const Robot& robot, const Vector& weight,
              const Vector& reference);
  const Vector& reference() const { return reference_; }
  void setReference(const Vector& reference);

 protected:
  void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                const StagePoint& x) const override;

 private:
  Vector reference_;
};

class VelocityCost : public TangentCost {
 public:
  /// reference defaults to zero.
  VelocityCost(const Robot& robot, const Vector& weight, const Vector& reference = Vector());
};

class AccelerationCost : public TangentCost {
 public:
  AccelerationCost(const Robot& robot, const Vector& weight, const Vector& reference = Vector());
};

/// 0.5 |u - u_ref|²_W; u_ref is typically the gravity torque at the target (Robot::gravityTorque).
class TorqueCost : public TangentCost {
 public:
  TorqueCost(const Robot& robot, const Vector& weight, const Vector& reference = Vector());
};

}  // namespace kido
