// The Baumgarte contact equality of (5), r = acc + k_v vel + k_p err per contact, its Jacobians, and the
// contact Jacobian and velocity accessors.
//
// Derivatives come from pinocchio's LOCAL frame derivatives (getFrameAccelerationDerivatives), exact for a
// frame rigidly attached to its joint. Point3D quantities are the LOCAL ones rotated to world axes, x_w =
// R(q) x_l with R = oR_f; since R(q ⊕ w) ≈ R (I + [J_ang w]×), d(R x_l)/dq = R (dx_l/dq - [x_l]× J_ang).
#include "kido/robot/contact_kinematics.hpp"

#include <cmath>
#include <pinocchio/algorithm/frames-derivatives.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/spatial/explog.hpp>
#include <sstream>
#include <stdexcept>

namespace kido {

namespace {

using Vector3 = Eigen::Vector3d;

void checkRows(const ContactSet& contacts, Eigen::Index rows, const char* what) {
  if (rows == contacts.dimension()) return;
  std::ostringstream msg;
  msg << what << ": the output has " << rows << " rows, the contact set needs nf = " << contacts.dimension();
  throw std::invalid_argument(msg.str());
}

// out.col(j) = x × in.col(j): [x]× in for a 3 x n block, without a temporary.
template <class In, class Out>
void crossColumns(const Vector3& x, const In& in, Out&& out, double scale = 1.0) {
  for (Eigen::Index j = 0; j < in.cols(); ++j) out.col(j) += scale * x.cross(in.col(j));
}

// Contact k's residual rows from the joint velocity and acceleration (LOCAL, in data.v / data.a) and oMi.
void residualRows(const ContactSet::Item& c, const pinocchio::Data& d, const BaumgarteGains& g, VectorRef r) {
  const pinocchio::SE3 oMf = d.oMi[c.joint] * c.placement;
  const pinocchio::Motion vel = c.placement.actInv(d.v[c.joint]);
  const pinocchio::Motion acc = c.placement.actInv(d.a[c.joint]);
  if (c.type == ContactType::Point3D) {
    const Vector3 classical = acc.linear() + vel.angular().cross(vel.linear());
    r.segment<3>(c.offset) = oMf.rotation() * (classical + g.k_v * vel.linear()) +
                             g.k_p * (oMf.translation() - c.reference.translation());
  } else {
    r.segment<6>(c.offset) =
        acc.toVector() + g.k_v * vel.toVector() + g.k_p * pinocchio::log6(c.reference.actInv(oMf)).toVector();
  }
}

}  // namespace

void checkBaumgarteGains(const BaumgarteGains& gains, const char* what) {
  if (gains.k_p >= 0 && gains.k_v >= 0 && std::isfinite(gains.k_p) && std::isfinite(gains.k_v)) return;
  std::ostringstream msg;
  msg << what << ": Baumgarte gains must be finite and >= 0, got kp = " << gains.k_p
      << ", kv = " << gains.k_v;
  throw std::invalid_argument(msg.str());
}

void contactResidual(const Robot& robot, RobotData& data, const ContactSet& contacts,
                     const BaumgarteGains& gains, const ConstVectorRef& q, const ConstVectorRef& v,
                     const ConstVectorRef& a, VectorRef r) {
  contacts.checkRobot(robot, "contactResidual");
  checkRows(contacts, r.size(), "contactResidual");
  pinocchio::forwardKinematics(robot.model(), data.pin, q, v, a);
  for (int k = 0; k < contacts.size(); ++k) residualRows(contacts[k], data.pin, gains, r);
}

void contactResidualDerivatives(const Robot& robot, RobotData& data, const ContactSet& contacts,
                                const BaumgarteGains& gains, const ConstVectorRef& q, const ConstVectorRef& v,
                                const ConstVectorRef& a, VectorRef r, MatrixRef dr, bool kinematics_ready) {
  contacts.checkRobot(robot, "contactResidualDerivatives");
  checkRows(contacts, r.size(), "contactResidualDerivatives");
  checkRows(contacts, dr.rows(), "contactResidualDerivatives");
  const pinocchio::Model& model = robot.model();
  const int n = model.nv;
  if (dr.cols() != 3 * n) throw std::invalid_argument("contactResidualDerivatives: dr must be nf x 3 nv");
  auto& d = data.pin;
  auto& w = data.contact;
  // Also leaves data.v, data.a (LOCAL) and data.oMi at (q, v, a), as forwardKinematics would.
  if (!kinematics_ready) pinocchio::computeForwardKinematicsDerivatives(model, d, q, v, a);
  const double kp = gains.k_p, kv = gains.k_v;
  for (int k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    residualRows(c, d, gains, r);
    // pinocchio writes only the columns of the frame's supporting joints.
    w.v_dq.setZero();
    w.a_dq.setZero();
    w.a_dv.setZero();
    w.a_da.setZero();
    pinocchio::getFrameAccelerationDerivatives(model, d, c.joint, c.placement, pinocchio::LOCAL, w.v_dq,
                                               w.a_dq, w.a_dv, w.a_da);
    const auto& J = w.a_da;  // d(acc)/da = d(vel)/dv = the LOCAL frame Jacobian
    auto r_q = dr.block(c.offset, 0, c.dim, n);
    auto r_v = dr.block(c.offset, n, c.dim, n);
    auto r_a = dr.block(c.offset, 2 * n, c.dim, n);
    const pinocchio::SE3 oMf = d.oMi[c.joint] * c.placement;
    if (c.type == ContactType::Surface6D) {
      // d log6(oMrefᵀ oMf(q ⊕ w)) / dw = Jlog6(oMrefᵀ oMf) J (the frame moves by exp(J w) on the right).
      const Matrix6 Jlog = pinocchio::Jlog6(c.reference.actInv(oMf));
      r_q = w.a_dq + kv * w.v_dq;
      r_q.noalias() += kp * Jlog * J;
      r_v = w.a_dv + kv * J;
      r_a = J;
      continue;
    }
    // Point3D, first in LOCAL axes: x_l = classical_l + k_v v_l with classical_l = a_l + ω × v_l, so
    // d(ω × v_l) = ω × dv_l - v_l × dω; then rotated to world axes (see the top of the file).
    const pinocchio::Motion vel = c.placement.actInv(d.v[c.joint]);
    const pinocchio::Motion acc = c.placement.actInv(d.a[c.joint]);
    const Vector3 omega = vel.angular(), v_lin = vel.linear();
    const Vector3 x_l = acc.linear() + omega.cross(v_lin) + kv * v_lin;
    auto B = w.scratch.topRows<3>();
    const auto R = oMf.rotation();
    // r_q = R (d x_l/dq - [x_l]× J_ang + k_p J_lin): k_p (p - p_ref) has dp/dq = R J_lin.
    B = w.a_dq.topRows<3>() + kv * w.v_dq.topRows<3>() + kp * J.topRows<3>();
    crossColumns(omega, w.v_dq.topRows<3>(), B);
    crossColumns(v_lin, w.v_dq.bottomRows<3>(), B, -1.0);
    crossColumns(x_l, J.bottomRows<3>(), B, -1.0);
    r_q.noalias() = R * B;
    // r_v = R (a_dv + ω × J_lin - v_l × J_ang + k_v J_lin), since d v_l / dv = J_lin, d ω / dv = J_ang.
    B = w.a_dv.topRows<3>() + kv * J.topRows<3>();
    crossColumns(omega, J.topRows<3>(), B);
    crossColumns(v_lin, J.bottomRows<3>(), B, -1.0);
    r_v.noalias() = R * B;
    r_a.noalias() = R * J.topRows<3>();
  }
}

void contactJacobian(const Robot& robot, RobotData& data, const ContactSet& contacts, MatrixRef Jc) {
  contacts.checkRobot(robot, "contactJacobian");
  checkRows(contacts, Jc.rows(), "contactJacobian");
  auto& J = data.contact.J;
  for (int k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    J.setZero();
    const bool point = c.type == ContactType::Point3D;
    pinocchio::getFrameJacobian(robot.model(), data.pin, c.joint, c.placement,
                                point ? pinocchio::LOCAL_WORLD_ALIGNED : pinocchio::LOCAL, J);
    Jc.middleRows(c.offset, c.dim) = J.topRows(c.dim);
  }
}

void contactVelocity(const Robot& robot, const RobotData& data, const ContactSet& contacts, VectorRef out) {
  contacts.checkRobot(robot, "contactVelocity");
  checkRows(contacts, out.size(), "contactVelocity");
  for (int k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    if (c.type == ContactType::Point3D)
      out.segment<3>(c.offset) = pinocchio::getFrameVelocity(robot.model(), data.pin, c.joint, c.placement,
                                                             pinocchio::LOCAL_WORLD_ALIGNED)
                                     .linear();
    else
      out.segment<6>(c.offset) =
          pinocchio::getFrameVelocity(robot.model(), data.pin, c.joint, c.placement, pinocchio::LOCAL)
              .toVector();
  }
}

}  // namespace kido
