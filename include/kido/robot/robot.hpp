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
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Scratch of the contact algorithms (contact_kinematics.hpp). They treat one contact at a time, so its
/// size does not depend on how many contacts are active.
struct ContactWorkspace {
  explicit ContactWorkspace(const pinocchio::Model& model);
  std::vector<pinocchio::Force> fext;  ///< per joint, in the joint's LOCAL frame: pinocchio's RNEA input
  Matrix J, v_dq, a_dq, a_dv, a_da;    ///< 6 x nv: a contact frame's Jacobian and kinematic derivatives
  Matrix scratch;                      ///< 6 x nv
};

/// Workspace of the robot algorithms: pinocchio's Data plus buffers for derivatives.
struct RobotData {
  explicit RobotData(const pinocchio::Model& model);
  pinocchio::Data pin;
  Matrix frame_jacobian;  ///< 6 x nv, scratch for frame Jacobians
  ContactWorkspace contact;
};

/// Throws std::invalid_argument (the message starts with `what`) unless the placement's entries are finite
/// and its 3x3 block is a rotation: |RᵀR - I| <= kRotationTolerance (Frobenius norm), det R > 0.
/// Allocation-free when it passes.
void checkPlacement(const pinocchio::SE3& placement, const char* what);
constexpr double kRotationTolerance = 1e-6;

class Robot {
 public:
  /// Takes a copy of the model (reference configurations included). Throws std::invalid_argument on an
  /// empty or inconsistent model, and on joints kido cannot actuate: an unactuated base must be a single
  /// free-flyer root joint (joint 1, parent the universe); free-flyer, planar or translation joints anywhere
  /// else are refused.
  explicit Robot(const pinocchio::Model& model);

  /// Parses a URDF file. Joints named in locked_joints are fixed at their value in locked_configuration
  /// (neutral configuration if empty). floating_base adds a pinocchio::JointModelFreeFlyer as root joint (as
  /// example-robot-data builds its legged robots). Throws on a bad path, bad XML or unknown joint.
  static Robot fromUrdfFile(const std::string& path, const std::vector<std::string>& locked_joints = {},
                            const Vector& locked_configuration = Vector(), bool floating_base = false);
  static Robot fromUrdfString(const std::string& xml, const std::vector<std::string>& locked_joints = {},
                              const Vector& locked_configuration = Vector(), bool floating_base = false);
  /// A copy of this robot with the named joints fixed (pinocchio::buildReducedModel).
  Robot withLockedJoints(const std::vector<std::string>& joints,
                         const Vector& configuration = Vector()) const;

  int nq() const { return model_->nq; }
  int nv() const { return model_->nv; }
  const pinocchio::Model& model() const { return *model_; }
  /// The model, shared: copies of a Robot share it, so objects built for a robot can remember which it was.
  const std::shared_ptr<const pinocchio::Model>& modelPtr() const { return model_; }
  /// True if `model` is this robot's model or has the same kinematic structure: joints (names, types,
  /// parents, placements, q/v indices) and frames (names, parent joints, placements). Inertias, limits and
  /// reference configurations may differ. Objects that store frame indices or nq (frame and configuration
  /// costs) are valid exactly for such models.
  bool hasSameStructure(const pinocchio::Model& model) const;
  const std::string& name() const { return model_->name; }
  std::vector<std::string> jointNames() const;
  /// True when the manifold difference has identity Jacobians (revolute, prismatic, continuous joints):
  /// then A_i and B_i of (4) are the constant sparse matrices exploited by the Riccati recursion.
  bool hasEuclideanTangent() const { return euclidean_tangent_; }

  // --- floating base ----------------------------------------------------------------------------
  /// True when the root joint is a free-flyer. Its entries come first: q = (base position in the world,
  /// base orientation as a unit quaternion x, y, z, w, joints) with nq = nv + 1; v = (base linear velocity,
  /// base angular velocity, both in the BASE frame as pinocchio defines the free-flyer, joints).
  bool hasFloatingBase() const { return floating_base_; }
  /// Unactuated velocity entries: 6 for a free-flyer root (the first 6 entries of v, a and u), else 0.
  /// Their torques must be zero: an equality (5) of the OCP, not a bound.
  int numPassiveJoints() const { return floating_base_ ? 6 : 0; }
  /// nv - numPassiveJoints(): the trailing entries of u that motors drive.
  int numActuatedJoints() const { return model_->nv - numPassiveJoints(); }
  /// Velocity indices of the actuated joints: numPassiveJoints(), ..., nv - 1.
  std::vector<int> actuatedVelocityIndices() const;
  /// True when every joint except a free-flyer root has identity δ Jacobians (revolute, prismatic,
  /// continuous): then δ's Jacobians are ±I outside the base's 6 x 6 blocks of subtractJacobiansBase.
  /// Equals hasEuclideanTangent() for a fixed base.
  bool hasEuclideanJointTangent() const { return euclidean_joint_tangent_; }
  /// The free-flyer's 6 x 6 blocks of subtractJacobians(q1, q0): d δ_base / d q1_base and d δ_base / d
  /// q0_base (SE(3) log Jacobians; only the first 7 entries of q1, q0 are read). The other diagonal blocks
  /// are +I and -I when hasEuclideanJointTangent(); the off-diagonal blocks are zero. Throws without a
  /// floating base.
  void subtractJacobiansBase(const ConstVectorRef& q1, const ConstVectorRef& q0, Matrix6& d_dq1,
                             Matrix6& d_dq0) const;
  /// The free-flyer's 6 x 6 blocks of integrateJacobians(q, dv) (the rest is I when
  /// hasEuclideanJointTangent()). Throws without a floating base.
  void integrateJacobiansBase(const ConstVectorRef& q, const ConstVectorRef& dv, Matrix6& d_dq,
                              Matrix6& d_ddv) const;

  // --- reference configurations -----------------------------------------------------------------
  /// Names of model().referenceConfigurations (example-robot-data's Python loaders fill them from the SRDF:
  /// "standing" for quadrupeds, "half_sitting" for Talos), sorted.
  std::vector<std::string> referenceConfigurationNames() const;
  /// The named reference configuration, normalised (unit quaternions). Throws std::invalid_argument listing
  /// the known names if unknown.
  Vector referenceConfiguration(const std::string& name) const;
  /// Adds the SRDF's group states as reference configurations (pinocchio::srdf::loadReferenceConfigurations).
  /// This Robot gets its own copy of the model: earlier copies of the Robot keep theirs.
  void loadReferenceConfigurations(const std::string& srdf_path);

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
  /// Position (size nq), velocity and torque (size nv) limits from the model (URDF: lower = -upper for
  /// velocity and torque). The free-flyer's entries (7 of q, 6 of v and u) are -inf/+inf whatever the model
  /// holds (pinocchio's URDF parser stores +-DBL_MAX there, example-robot-data's loaders +-1 for sampling):
  /// the base is unbounded, a quaternion is constrained by its norm, not by a box, and the base torque is
  /// zero by an equality. So these are bounds on the actuated joints only; kido's box constraints skip
  /// infinite entries.
  const Vector& lowerPositionLimit() const { return lower_position_limit_; }
  const Vector& upperPositionLimit() const { return upper_position_limit_; }
  const Vector& lowerVelocityLimit() const { return lower_velocity_limit_; }
  const Vector& upperVelocityLimit() const { return upper_velocity_limit_; }
  const Vector& lowerEffortLimit() const { return lower_effort_limit_; }
  const Vector& upperEffortLimit() const { return upper_effort_limit_; }
  /// Normalises q (unit quaternions, unit complex numbers of continuous joints).
  Vector normalize(const ConstVectorRef& q) const;
  /// Largest | |quaternion| - 1 | over the free-flyer and spherical joints of q (0 without quaternions).
  /// Allocation-free, for hot paths that want the check of checkConfiguration without its message.
  double quaternionNormError(const ConstVectorRef& q) const;
  /// Tolerance of checkConfiguration on | |quaternion| - 1 |. A quaternion off by e rotates vectors by a
  /// matrix off orthogonal by ~2e (pinocchio does not renormalise): 1e-6 accepts single-precision sources
  /// (float32 estimators, ~1e-7) and refuses anything a caller forgot to normalise.
  static constexpr double kQuaternionNormTolerance = 1e-6;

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
  /// 6 x nv Jacobian of a frame in reference frame rf (LOCAL, WORLD or LOCAL_WORLD_ALIGNED), after
  /// computeKinematicsAndJacobians.
  void frameJacobian(RobotData& data, pinocchio::FrameIndex frame, pinocchio::ReferenceFrame rf,
                     MatrixRef J) const;
  /// Joint placements and velocities at (q, v), and frame placements (data.pin.oMf).
  void forwardKinematics(RobotData& data, const ConstVectorRef& q, const ConstVectorRef& v) const;
  /// Spatial velocity (linear, angular) of a frame in rf, after forwardKinematics(data, q, v).
  pinocchio::Motion frameVelocity(const RobotData& data, pinocchio::FrameIndex frame,
                                  pinocchio::ReferenceFrame rf) const;
  /// Centre of mass in the world (data.pin.com[0]).
  Eigen::Vector3d centerOfMass(RobotData& data, const ConstVectorRef& q) const;
  /// Centre of mass and its 3 x nv Jacobian in world axes (d com(q ⊕ w) / dw at w = 0) into Jcom.
  void centerOfMassJacobian(RobotData& data, const ConstVectorRef& q, MatrixRef Jcom) const;

  /// Checks a configuration: size, finiteness and, for free-flyer and spherical joints, a unit quaternion
  /// (| |quat| - 1 | <= kQuaternionNormTolerance; the message names the joint and the norm and says to call
  /// normalize(q)). Throws std::invalid_argument starting with `what`.
  void checkConfiguration(const ConstVectorRef& q, const std::string& what) const;
  void checkTangent(const ConstVectorRef& v, const std::string& what) const;

 private:
  void setLimits();

  std::shared_ptr<const pinocchio::Model> model_;
  bool euclidean_tangent_ = true;
  bool vector_space_ = true;  // Euclidean tangent and nq == nv: q1 ⊖ q0 = q1 - q0, q ⊕ v = q + v
  bool floating_base_ = false;
  bool euclidean_joint_tangent_ = true;
  bool base_then_vector_space_ = false;  // free-flyer root, then a vector space: SE(3) block + plain sums
  struct QuaternionBlock {
    int idx_q;  // first of the 4 entries (x, y, z, w)
    pinocchio::JointIndex joint;
  };
  std::vector<QuaternionBlock> quaternions_;
  Vector lower_position_limit_, upper_position_limit_, lower_velocity_limit_, upper_velocity_limit_,
      lower_effort_limit_, upper_effort_limit_;
};

}  // namespace kido
