#include "kido/ocp/legged_costs.hpp"

#include <pinocchio/algorithm/center-of-mass.hpp>

namespace kido {

CenterOfMassCost::CenterOfMassCost(const Robot& robot, const Vector& weight, const Vector& reference)
    : CostTerm("CenterOfMassCost", StageVariable::q, 3, weight) {
  (void)robot;
  setReference(reference);
}

void CenterOfMassCost::setReference(const Vector& reference) {
  checkVector(reference, 3, name_ + " reference (a position in the world, size 3)");
  reference_ = reference;
}

void CenterOfMassCost::residual(CostData& data, const Robot& robot, RobotData& robot_data,
                                const StagePoint& x) const {
  // The CoM and its Jacobian in one pass (the Jacobian is needed right after, by calcDiff).
  pinocchio::jacobianCenterOfMass(robot.model(), robot_data.pin, x.q, false);
  data.r.noalias() = robot_data.pin.com[0] - reference_;
}

void CenterOfMassCost::residualJacobian(CostData& data, const Robot&, RobotData& robot_data,
                                        const StagePoint&) const {
  data.J = robot_data.pin.Jcom;
}

ContactForceCost::ContactForceCost(const Problem& problem, const std::string& frame, const Vector& weight,
                                   const Vector& reference)
    : CostTerm("ContactForceCost(" + frame + ")", StageVariable::f,
               problem.contacts().contact(problem.contacts().index(frame)).dimension(), weight),
      contact_(problem.contacts().index(frame)),
      frame_(frame) {
  setReference(reference);
}

void ContactForceCost::setReference(const Vector& reference) {
  checkVector(reference, residualSize(), name_ + " reference force");
  reference_ = reference;
}

std::unique_ptr<CostData> ContactForceCost::createData(const Robot&) const {
  auto data = std::make_unique<CostData>(residualSize(), residualSize());
  data->J.setIdentity();
  return data;
}

int ContactForceCost::variableOffset(int nv, const StagePoint& x) const {
  const int offset = x.forceOffset(contact_);
  return offset < 0 ? -1 : 4 * nv + offset;
}

void ContactForceCost::residual(CostData& data, const Robot&, RobotData&, const StagePoint& x) const {
  const int offset = x.forceOffset(contact_);
  if (offset < 0)
    data.r.setZero();
  else
    data.r.noalias() = x.f.segment(offset, residualSize()) - reference_;
}

}  // namespace kido
