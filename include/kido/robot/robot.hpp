#pragma once
// Robot: a stateless wrapper of a pinocchio::Model with the few rigid-body algorithms kido needs.
// All workspace lives in RobotData (createData()), so one Robot serves every stage and thread.

#include <Eigen/Core>
#include <memory>
#include <pinocchio/multibody.hpp>
#include <string>
#include <vector>

namespace kido {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;
using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

/// Workspace of the robot algorithms: pinocchio's Data plus buffers for derivatives.
struct RobotData {
  explicit RobotData(const pinocchio::Model& model);
  pinocchio::Data pin;
  Matrix frame_jacobian;  ///< 6 x nv, scratch for frame Jacobians
};

class Robot {
 public:
  /// Takes a copy of the model. Throws std::invalid_argument on an empty or inconsistent model.
  explicit Robot(const pinocchio::Model& model);

  /// Parses a URDF file (fixed base). Joints named in locked_joints are fixed at their value in
  /// locked_configuration (neutral configuration if empty). Throws on a bad path, bad XML or unknown joint.
  static Robot fromUrdfFile(const std::string& path, const std::vector<std::string>& locked_joints = {},
                            const Vector& locked_configuration = Vector());
  static Robot fromUrdfString(const std::string& xml, const std::vector<std::string>& locked_joints = {},
                              const Vector& locked_configuration = Vector());
  /// A copy of this robot with the named joints fixed (pinocchio::buildReducedModel).
  Robot withLockedJoints(const std::vector<std::string>& joints,
                         const Vector& configuration = Vector()) const;

  int nq() const { return model_->nq; }
  int nv() const { return model_->nv; }
  const pinocchio::Model& model() const { return *model_; }
  const std::string& name() const { return model_->name; }
  std::vector<std::string> jointNames() const;
  /// True when the manifold difference has identity Jacobians (revolute, prismatic, continuous joints):
  /// then A_i and B_i of (4) are the constant sparse matrices exploited by the Riccati recursion.
  bool hasEuclideanTangent() const { return euclidean_tangent_; }

  RobotData createData() const { return RobotData(*model_); }

  // --- dynamics ---------------------------------------------------------------------------------
  /// ID(q, v, a) of (2) by RNEA, written to data.pin.tau.
  void rnea(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& a) const;
  /// ID and its partial derivatives: data.pin.tau, dtau_dq, dtau_dv and M = dtau_da (full symmetric).
  void rneaDerivatives(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                       const ConstVectorRef& a) const;
  /// ID into data.pin.tau and [ID_q, ID_v, ID_a] (M full symmetric) straight into dID, n x 3n, without
  /// pinocchio's intermediate matrices. Entries outside the kinematic tree's sparsity are never written:
  /// zero dID once when allocating it.
  void rneaDerivatives(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                       const ConstVectorRef& a, Matrix& dID) const;
  /// Adds sum_k w_k ∇²ID_k(q, v, a) to H, the 3n x 3n Hessian over (q, v, a) (ID is linear in a, so the
  /// (a, a) block gets nothing). Uses pinocchio's second-order RNEA derivatives.
  void addInverseDynamicsHessian(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v,
                                 const ConstVectorRef& a, const ConstVectorRef& w, MatrixRef H) const;
  Vector gravityTorque(const ConstVectorRef& q) const;
  /// Forward dynamics (ABA), used by tests and simulations to check the inverse-dynamics solution.
  Vector forwardDynamics(const ConstVectorRef& q, const ConstVectorRef& v, const ConstVectorRef& tau) const;

  // --- configuration space ----------------------------------------------------------------------
  /// delta(q1, q0) = q1 "minus" q0 in the tangent space (the paper's δ; pinocchio's difference(q0, q1)).
  void subtract(const ConstVectorRef& q1, const ConstVectorRef& q0, VectorRef out) const;
  /// Jacobians of subtract(q1, q0) with respect to q1 and q0.
  void subtractJacobians(const ConstVectorRef& q1, const ConstVectorRef& q0, MatrixRef d_dq1,
                         MatrixRef d_dq0) const;
  void integrate(const ConstVectorRef& q, const ConstVectorRef& dv, VectorRef out) const;
  /// Jacobians of integrate(q, dv) with respect to q (in the tangent space) and dv.
  void integrateJacobians(const ConstVectorRef& q, const ConstVectorRef& dv, MatrixRef d_dq,
                          MatrixRef d_ddv) const;
  Vector neutralConfiguration() const;
  Vector randomConfiguration() const;
  Vector lowerPositionLimit() const { return model_->lowerPositionLimit; }
  Vector upperPositionLimit() const { return model_->upperPositionLimit; }
  /// Velocity and torque limits from the URDF (pinocchio 4: lower = -upper for URDF models).
  Vector lowerVelocityLimit() const { return model_->lowerVelocityLimit; }
  Vector upperVelocityLimit() const { return model_->upperVelocityLimit; }
  Vector lowerEffortLimit() const { return model_->lowerEffortLimit; }
  Vector upperEffortLimit() const { return model_->upperEffortLimit; }
  /// Normalises q (unit quaternions, unit complex numbers of continuous joints).
  Vector normalize(const ConstVectorRef& q) const;

  // --- frames -----------------------------------------------------------------------------------
  /// Frame index by name; throws std::invalid_argument listing nothing if unknown.
  pinocchio::FrameIndex frameId(const std::string& name) const;
  std::vector<std::string> frameNames() const;
  /// Joint placements and frame placements at q (data.pin.oMf).
  void framesForwardKinematics(RobotData& data, const ConstVectorRef& q) const;
  /// framesForwardKinematics plus joint Jacobians, so frameJacobian can be read afterwards.
  void computeKinematicsAndJacobians(RobotData& data, const ConstVectorRef& q) const;
  /// 6 x nv Jacobian of a frame in the LOCAL frame, after computeKinematicsAndJacobians.
  void frameJacobianLocal(RobotData& data, pinocchio::FrameIndex frame, MatrixRef J) const;

  /// Checks a configuration / tangent vector: size and finiteness. Throws std::invalid_argument with `what`.
  void checkConfiguration(const ConstVectorRef& q, const std::string& what) const;
  void checkTangent(const ConstVectorRef& v, const std::string& what) const;

 private:
  std::shared_ptr<const pinocchio::Model> model_;
  bool euclidean_tangent_ = true;
  bool vector_space_ = true;  // Euclidean tangent and nq == nv: q1 ⊖ q0 = q1 - q0, q ⊕ v = q + v
};

}  // namespace kido
