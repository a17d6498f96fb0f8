// The inverse dynamics (2) with contact forces, ID = M a + h - J_cᵀ f, and its derivatives, by pinocchio's
// RNEA with external forces (fext: one wrench per joint, in the joint's LOCAL frame).
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <sstream>
#include <stdexcept>

#include "kido/robot/contact_kinematics.hpp"

namespace kido {

namespace {

void checkSizes(const Robot& robot, const ContactSet& contacts, const ConstVectorRef& f, const char* what) {
  contacts.checkRobot(robot, what);
  if (f.size() == contacts.dimension()) return;
  std::ostringstream msg;
  msg << what << ": f has size " << f.size() << ", the contact set needs nf = " << contacts.dimension();
  throw std::invalid_argument(msg.str());
}

// Each f_k as a wrench on its frame's parent joint, in the joint frame (pinocchio's fext). A Surface6D
// wrench is fixed in the contact frame, so in the joint frame too: jMf.act(f_k). A Point3D force has world
// axes and acts at the frame origin: in the joint frame it is oR_jᵀ f_k at jp_f. Needs data.oMi.
void buildExternalForces(const pinocchio::Data& d, const ContactSet& contacts, const ConstVectorRef& f,
                         std::vector<pinocchio::Force>& fext) {
  for (auto& w : fext) w.setZero();
  for (int k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    if (c.type == ContactType::Point3D) {
      const Eigen::Vector3d force = d.oMi[c.joint].rotation().transpose() * f.segment<3>(c.offset);
      fext[c.joint].linear() += force;
      fext[c.joint].angular() += c.placement.translation().cross(force);
    } else {
      fext[c.joint] += c.placement.act(pinocchio::Force(f.segment<3>(c.offset), f.segment<3>(c.offset + 3)));
    }
  }
}

}  // namespace

void inverseDynamics(const Robot& robot, RobotData& data, const ContactSet& contacts, const ConstVectorRef& q,
                     const ConstVectorRef& v, const ConstVectorRef& a, const ConstVectorRef& f) {
  checkSizes(robot, contacts, f, "inverseDynamics");
  const pinocchio::Model& model = robot.model();
  // World-axes forces need the joints' orientations before the RNEA (which works in joint frames only).
  if (contacts.hasPoint3D()) pinocchio::forwardKinematics(model, data.pin, q);
  buildExternalForces(data.pin, contacts, f, data.contact.fext);
  pinocchio::rnea(model, data.pin, q, v, a, data.contact.fext);
}

void inverseDynamicsDerivatives(const Robot& robot, RobotData& data, const ContactSet& contacts,
                                const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& a,
                                const ConstVectorRef& f, MatrixRef dID) {
  checkSizes(robot, contacts, f, "inverseDynamicsDerivatives");
  const pinocchio::Model& model = robot.model();
  const int n = model.nv;
  if (dID.rows() != n || dID.cols() != 3 * n + contacts.dimension())
    throw std::invalid_argument("inverseDynamicsDerivatives: dID must be nv x (3 nv + nf)");
  auto& d = data.pin;
  auto& w = data.contact;
  if (contacts.hasPoint3D()) pinocchio::forwardKinematics(model, d, q);
  buildExternalForces(d, contacts, f, w.fext);
  auto M = dID.middleCols(2 * n, n);
  pinocchio::computeRNEADerivatives(model, d, q, v, a, w.fext, dID.leftCols(n), dID.middleCols(n, n), M);
  // pinocchio 4.0.0's fext overload adds the armature to data.M instead of to its output dtau/da: move it.
  M.diagonal() += model.armature;
  d.M.diagonal() -= model.armature;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();

  // computeRNEADerivatives left data.J (world) and data.oMi at q: the contact Jacobians come for free.
  auto& J = w.J;
  for (int k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    J.setZero();
    if (c.type == ContactType::Surface6D) {
      pinocchio::getFrameJacobian(model, d, c.joint, c.placement, pinocchio::LOCAL, J);
      dID.middleCols(3 * n + c.offset, 6).noalias() = -J.transpose();
      continue;
    }
    pinocchio::getFrameJacobian(model, d, c.joint, c.placement, pinocchio::LOCAL_WORLD_ALIGNED, J);
    dID.middleCols(3 * n + c.offset, 3).noalias() = -J.topRows<3>().transpose();
    // pinocchio holds fext fixed in the joint frame, but a Point3D force is fixed in world axes: in the
    // joint frame it turns with the joint, oR_j(q ⊕ w)ᵀ f ≈ oR_jᵀ (f + f × J_ang w) (LWA Jacobians). The
    // generalised force J_linᵀ (...) thus gains J_linᵀ [f]× J_ang, which ID subtracts.
    const Eigen::Vector3d fk = f.segment<3>(c.offset);
    auto fx_Jang = w.scratch.topRows<3>();
    for (int j = 0; j < n; ++j) fx_Jang.col(j) = fk.cross(J.col(j).tail<3>());
    dID.leftCols(n).noalias() -= J.topRows<3>().transpose() * fx_Jang;
  }
}

}  // namespace kido
