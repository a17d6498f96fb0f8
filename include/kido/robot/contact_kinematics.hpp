#pragma once
// Robot-level contact algorithms: the inverse dynamics (2) with contact forces and its derivatives, the
// Baumgarte contact equality of (5) and its Jacobians, contact Jacobians and velocities.
//
// Frames (ContactType): a Point3D contact's force, residual, Jacobian and velocity are 3D, in world axes at
// the frame origin (LOCAL_WORLD_ALIGNED); a Surface6D contact's are 6D (linear, angular) in the frame's
// LOCAL frame. Contact k owns rows contacts[k].offset .. + dim - 1 of f and of every stacked output.
//
// Derivatives with respect to q are in the tangent space: d g(q ⊕ w) / dw at w = 0, as everywhere in kido.
// All workspace lives in RobotData (data.pin, data.contact): nothing allocates once it is built. Each
// function computes the kinematics it needs itself, so calls may come in any order.

#include "kido/robot/contact.hpp"

namespace kido {

/// ID(q, v, a, f) = M(q) a + h(q, v) - Σ_k J_k(q)ᵀ f_k, J_k the contact frame's Jacobian in the frame of f_k
/// (RNEA with external forces), into data.pin.tau.
void inverseDynamics(const Robot& robot, RobotData& data, const ContactSet& contacts, const ConstVectorRef& q,
                     const ConstVectorRef& v, const ConstVectorRef& a, const ConstVectorRef& f);

/// ID into data.pin.tau and [ID_q, ID_v, ID_a, ID_f] into dID (nv x (3 nv + nf)), with ID_a = M (full
/// symmetric, armature included) and ID_f = -J_cᵀ. ID_q includes the turning of world-axes (Point3D) forces
/// with the frame. As Robot::rneaDerivatives(data, q, v, a, dID): entries of the first 3 nv columns outside
/// the kinematic tree's sparsity are never written (zero dID once); the ID_f columns are all written.
void inverseDynamicsDerivatives(const Robot& robot, RobotData& data, const ContactSet& contacts,
                                const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& a,
                                const ConstVectorRef& f, MatrixRef dID);

/// Gains of the Baumgarte stabilisation (see formulation.md "Baumgarte gains": pick them from Δτ).
struct BaumgarteGains {
  double k_p = 0;  ///< on the position error, 1/s²
  double k_v = 0;  ///< on the velocity, 1/s
};
/// Throws std::invalid_argument (the message starts with `what`) unless both gains are finite and >= 0.
void checkBaumgarteGains(const BaumgarteGains& gains, const char* what);

/// The contact equalities of (5), stacked like f: r_k = acc_k + k_v vel_k + k_p err_k with
///  - Point3D (world axes): acc = classical acceleration of the frame origin (the spatial acceleration's
///    linear part + ω × v, the real acceleration of the point), vel = its linear velocity,
///    err = p(q) - p_ref (world position);
///  - Surface6D (LOCAL): acc = spatial acceleration, vel = spatial velocity, err = log6(oMrefᵀ oMf(q)).
/// r = 0 with rigid contacts keeps them where the references say, with errors decaying by the gains.
void contactResidual(const Robot& robot, RobotData& data, const ContactSet& contacts,
                     const BaumgarteGains& gains, const ConstVectorRef& q, const ConstVectorRef& v,
                     const ConstVectorRef& a, VectorRef r);

/// The residual into r and [r_q, r_v, r_a] into dr (nf x 3 nv; every entry written), r_a = J_c.
/// kinematics_ready: data already holds the first-order kinematics at this (q, v, a), as
/// inverseDynamicsDerivatives at the same q, v, a leaves them (pinocchio's RNEA derivatives compute oMi,
/// v, a, J, dJ, ov and oa exactly as computeForwardKinematicsDerivatives does): that pass is skipped.
void contactResidualDerivatives(const Robot& robot, RobotData& data, const ContactSet& contacts,
                                const BaumgarteGains& gains, const ConstVectorRef& q, const ConstVectorRef& v,
                                const ConstVectorRef& a, VectorRef r, MatrixRef dr,
                                bool kinematics_ready = false);

/// The stacked contact Jacobian J_c (nf x nv; contact k's rows in its force frame), after
/// robot.computeKinematicsAndJacobians(data, q). J_cᵀ f is the generalised force of the contact forces.
void contactJacobian(const Robot& robot, RobotData& data, const ContactSet& contacts, MatrixRef Jc);

/// The stacked contact velocities J_c v (nf; Point3D: linear velocity in world axes, Surface6D: spatial
/// velocity in LOCAL), after robot.forwardKinematics(data, q, v).
void contactVelocity(const Robot& robot, const RobotData& data, const ContactSet& contacts, VectorRef out);

}  // namespace kido
