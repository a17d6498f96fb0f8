#include "kido/ocp/state_costs.hpp"

namespace kido {

namespace {
Vector zeroIfEmpty(const Vector& v, int size) { return v.size() == 0 ? Vector::Zero(size) : v; }

struct ConfigurationCostData : CostData {
  explicit ConfigurationCostData(int nv) : CostData(nv, nv), d_dref(Matrix::Zero(nv, nv)) {}
  Matrix d_dref;  // d(q ⊖ q_ref)/dq_ref: computed alongside d/dq by subtractJacobians, not needed
};
}  // namespace

ConfigurationCost::ConfigurationCost(const Robot& robot, const Vector& weight, const Vector& reference)
    : CostTerm("ConfigurationCost", StageVariable::q, robot.nv(), weight),
      nq_(robot.nq()),
      identity_jacobian_(robot.hasEuclideanTangent()) {
  robot_model_ = robot.modelPtr();  // q ⊖ q_ref is this model's difference
  setReference(reference);
}

void ConfigurationCost::setReference(const Vector& reference) {
  // An MPC schedule sets references every period: build the message (heap) only for a bad reference.
  if (reference.size() != nq_ || !reference.allFinite())
    checkVector(reference, nq_, name_ + " reference (a configuration, size nq)");
  reference_ = reference;
}

void ConfigurationCost::residual(CostData& data, const Robot& robot, RobotData&, const StagePoint& x) const {
  robot.subtract(x.q, reference_, data.r);  // R^n: a plain difference (Robot's vector-space fast path)
}

std::unique_ptr<CostData> ConfigurationCost::createData(const Robot& robot) const {
  auto data = std::make_unique<ConfigurationCostData>(robot.nv());
  if (identity_jacobian_) data->J.setIdentity();  // calcDiff then skips residualJacobian
  return data;
}

void ConfigurationCost::residualJacobian(CostData& data, const Robot& robot, RobotData&,
                                         const StagePoint& x) const {
  // d(q ⊖ q_ref)/dq. The Jacobian with respect to q_ref goes to an nv x nv scratch of the cost's data (it
  // used to go to the 6 x nv frame_jacobian, overrunning it for nv > 6).
  robot.subtractJacobians(x.q, reference_, data.J, static_cast<ConfigurationCostData&>(data).d_dref);
}

TangentCost::TangentCost(std::string name, StageVariable variable, const Robot& robot, const Vector& weight,
                         const Vector& reference)
    : CostTerm(std::move(name), variable, robot.nv(), weight) {
  setReference(zeroIfEmpty(reference, robot.nv()));
}

void TangentCost::setReference(const Vector& reference) {
  checkVector(reference, residualSize(), name_ + " reference");
  reference_ = reference;
}

void TangentCost::residual(CostData& data, const Robot&, RobotData&, const StagePoint& x) const {
  switch (variable_) {
    case StageVariable::v:
      data.r.noalias() = x.v - reference_;
      break;
    case StageVariable::a:
      data.r.noalias() = x.a - reference_;
      break;
    case StageVariable::u:
      data.r.noalias() = x.u - reference_;
      break;
    case StageVariable::q:
    case StageVariable::f:
      break;  // not constructible: configurations go through ConfigurationCost, forces ContactForceCost
  }
}

VelocityCost::VelocityCost(const Robot& robot, const Vector& weight, const Vector& reference)
    : TangentCost("VelocityCost", StageVariable::v, robot, weight, reference) {}

AccelerationCost::AccelerationCost(const Robot& robot, const Vector& weight, const Vector& reference)
    : TangentCost("AccelerationCost", StageVariable::a, robot, weight, reference) {}

TorqueCost::TorqueCost(const Robot& robot, const Vector& weight, const Vector& reference)
    : TangentCost("TorqueCost", StageVariable::u, robot, weight, reference) {}

}  // namespace kido
