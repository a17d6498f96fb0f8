// Inverse dynamics (2) by RNEA and its analytic derivatives; ABA for checking solutions.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea-second-order-derivatives.hpp>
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
  data.pin.M.triangularView<Eigen::StrictlyLower>() =
      data.pin.M.transpose().triangularView<Eigen::StrictlyLower>();
}

void Robot::rneaDerivatives(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                            const ConstVectorRef& a, Matrix& dID) const {
  const int n = model_->nv;
  auto M = dID.rightCols(n);
  pinocchio::computeRNEADerivatives(*model_, data.pin, q, v, a, dID.leftCols(n), dID.middleCols(n, n), M);
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
}

void Robot::addInverseDynamicsHessian(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                                      const ConstVectorRef& a, const ConstVectorRef& w, MatrixRef H) const {
  auto& d = data.pin;
  pinocchio::ComputeRNEASecondOrderDerivatives(*model_, d, q, v, a);
  const int n = model_->nv;
  // Tensor layouts (checked against finite differences in the tests): d2tau_dqdq(k, i, j) = ∂²τ_k/∂q_i∂q_j,
  // d2tau_dvdv likewise, d2tau_dqdv(k, i, j) = ∂²τ_k/∂q_i∂v_j, d2tau_dadq(k, i, j) = ∂²τ_k/∂a_i∂q_j.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      double qq = 0, vv = 0, qv = 0, aq = 0;
      for (int k = 0; k < n; ++k) {
        qq += w[k] * d.d2tau_dqdq(k, i, j);
        vv += w[k] * d.d2tau_dvdv(k, i, j);
        qv += w[k] * d.d2tau_dqdv(k, i, j);
        aq += w[k] * d.d2tau_dadq(k, i, j);
      }
      H(i, j) += qq;
      H(n + i, n + j) += vv;
      H(i, n + j) += qv;
      H(n + j, i) += qv;
      H(2 * n + i, j) += aq;
      H(j, 2 * n + i) += aq;
    }
  }
}

Vector Robot::gravityTorque(const ConstVectorRef& q) const {
  checkConfiguration(q, "gravityTorque(q)");
  pinocchio::Data data(*model_);
  return pinocchio::computeGeneralizedGravity(*model_, data, q);
}

Vector Robot::forwardDynamics(const ConstVectorRef& q, const ConstVectorRef& v,
                              const ConstVectorRef& tau) const {
  checkConfiguration(q, "forwardDynamics(q)");
  checkTangent(v, "forwardDynamics(v)");
  checkTangent(tau, "forwardDynamics(tau)");
  pinocchio::Data data(*model_);
  return pinocchio::aba(*model_, data, q, v, tau);
}

}  // namespace kido
