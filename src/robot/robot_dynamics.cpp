// Inverse dynamics (2) by RNEA and its analytic derivatives; ABA for checking solutions.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "kido/robot/robot.hpp"

namespace kido {

void Robot::rnea(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                 const ConstVectorRef& a) const {
  pinocchio::rnea(*model_, data.pin, q, v, a);
}

void Robot::rneaDerivatives(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                            const ConstVectorRef& a) const {
  // On branched models pinocchio leaves entries outside the kinematic-tree sparsity untouched.
  data.pin.dtau_dq.setZero();
  data.pin.dtau_dv.setZero();
  data.pin.M.setZero();
  pinocchio::computeRNEADerivatives(*model_, data.pin, q, v, a);
  // pinocchio fills only the upper triangle of M = dtau/da.
  data.pin.M.triangularView<Eigen::StrictlyLower>() = data.pin.M.transpose().triangularView<Eigen::StrictlyLower>();
}

Vector Robot::gravityTorque(const ConstVectorRef& q) const {
  checkConfiguration(q, "gravityTorque(q)");
  pinocchio::Data data(*model_);
  return pinocchio::computeGeneralizedGravity(*model_, data, q);
}

Vector Robot::forwardDynamics(const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& tau) const {
  checkConfiguration(q, "forwardDynamics(q)");
  checkTangent(v, "forwardDynamics(v)");
  checkTangent(tau, "forwardDynamics(tau)");
  pinocchio::Data data(*model_);
  return pinocchio::aba(*model_, data, q, v, tau);
}

}  // namespace kido
