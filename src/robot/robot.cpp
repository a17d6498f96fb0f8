// Robot construction: URDF parsing, joint locking, model checks (floating base, limits), configuration
// checks, reference configurations, frame lookup.
#include "kido/robot/robot.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <sstream>
#include <stdexcept>

namespace kido {

RobotData::RobotData(const pinocchio::Model& model)
    : pin(model), frame_jacobian(Matrix::Zero(6, model.nv)), contact(model) {}

ContactWorkspace::ContactWorkspace(const pinocchio::Model& model)
    : fext(model.njoints, pinocchio::Force::Zero()),
      J(Matrix::Zero(6, model.nv)),
      v_dq(Matrix::Zero(6, model.nv)),
      a_dq(Matrix::Zero(6, model.nv)),
      a_dv(Matrix::Zero(6, model.nv)),
      a_da(Matrix::Zero(6, model.nv)),
      scratch(Matrix::Zero(6, model.nv)) {}

namespace {

// The Riccati recursion's constant A_i, B_i of (4) need delta's Jacobians to be +-I. That holds exactly
// when every joint's Lie group is abelian (R^n, SO(2)); one random pair of configurations detects any
// other joint (spherical, free-flyer, planar) with probability one.
bool differenceHasIdentityJacobians(const pinocchio::Model& model) {
  if (model.nv == 0) return true;
  const Vector neutral = pinocchio::neutral(model);
  const Vector q0 = pinocchio::integrate(model, neutral, Vector::Constant(model.nv, 0.7));
  const Vector q1 = pinocchio::integrate(model, q0, Vector::LinSpaced(model.nv, -1.3, 0.9));
  Matrix J0 = Matrix::Zero(model.nv, model.nv), J1 = Matrix::Zero(model.nv, model.nv);
  pinocchio::dDifference(model, q0, q1, J0, pinocchio::ARG0);
  pinocchio::dDifference(model, q0, q1, J1, pinocchio::ARG1);
  const Matrix I = Matrix::Identity(model.nv, model.nv);
  return (J0 + I).norm() < 1e-12 && (J1 - I).norm() < 1e-12;
}

// As above for the joints after a free-flyer root (velocity entries 6, ..., nv - 1).
bool jointsAfterBaseHaveIdentityJacobians(const pinocchio::Model& model) {
  const int n = model.nv - 6;
  if (n == 0) return true;
  const Vector neutral = pinocchio::neutral(model);
  const Vector q0 = pinocchio::integrate(model, neutral, Vector::Constant(model.nv, 0.7));
  const Vector q1 = pinocchio::integrate(model, q0, Vector::LinSpaced(model.nv, -1.3, 0.9));
  Matrix J0 = Matrix::Zero(model.nv, model.nv), J1 = Matrix::Zero(model.nv, model.nv);
  pinocchio::dDifference(model, q0, q1, J0, pinocchio::ARG0);
  pinocchio::dDifference(model, q0, q1, J1, pinocchio::ARG1);
  const Matrix I = Matrix::Identity(n, n);
  return (J0.bottomRightCorner(n, n) + I).norm() < 1e-12 && (J1.bottomRightCorner(n, n) - I).norm() < 1e-12;
}

std::vector<pinocchio::JointIndex> jointIdsToLock(const pinocchio::Model& model,
                                                  const std::vector<std::string>& names) {
  std::vector<pinocchio::JointIndex> ids;
  for (const auto& name : names) {
    if (!model.existJointName(name)) {
      std::ostringstream msg;
      msg << "cannot lock joint '" << name << "': the model has no joint of that name (joints:";
      for (std::size_t j = 1; j < model.names.size(); ++j) msg << " " << model.names[j];
      msg << ")";
      throw std::invalid_argument(msg.str());
    }
    ids.push_back(model.getJointId(name));
  }
  return ids;
}

Robot buildFromParsed(pinocchio::Model&& model, const std::vector<std::string>& locked,
                      const Vector& q_lock) {
  Robot robot(model);
  return locked.empty() ? robot : robot.withLockedJoints(locked, q_lock);
}

bool isFreeFlyer(const pinocchio::JointModel& joint) { return joint.shortname() == "JointModelFreeFlyer"; }

// Joints whose motion no single motor produces. kido models underactuation only as a free-flyer root: its
// 6 passive entries lead v and u, which the contact stage's zero-torque equality and the Riccati's 6 x 6
// base blocks rely on.
bool isUnactuatedType(const pinocchio::JointModel& joint) {
  const std::string type = joint.shortname();
  return type == "JointModelFreeFlyer" || type == "JointModelPlanar" || type == "JointModelTranslation";
}

// Does the model's root joint float? Throws on unactuated joints kido cannot represent.
bool detectFloatingBase(const pinocchio::Model& model) {
  const bool floating = isFreeFlyer(model.joints[1]) && model.parents[1] == 0;
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    const bool the_base = floating && j == 1;
    if ((isUnactuatedType(model.joints[j]) && !the_base) || (floating && j > 1 && model.parents[j] == 0)) {
      std::ostringstream msg;
      msg << "kido.Robot: joint '" << model.names[j] << "' (" << model.joints[j].shortname() << ", parent '"
          << model.names[model.parents[j]] << "') is not supported: kido's only unactuated joint is a "
          << "free-flyer root (joint 1, child of the universe, the model's single root joint). Build the "
          << "model with pinocchio's JointModelFreeFlyer as root joint (Robot::fromUrdfFile(..., "
          << "floating_base = true)), or lock this joint";
      throw std::invalid_argument(msg.str());
    }
  }
  return floating;
}

pinocchio::Model parseUrdf(const std::string& source, bool from_file, bool floating_base) {
  pinocchio::Model model;
  try {
    if (from_file && floating_base)
      pinocchio::urdf::buildModel(source, pinocchio::JointModelFreeFlyer(), model);
    else if (from_file)
      pinocchio::urdf::buildModel(source, model);
    else if (floating_base)
      pinocchio::urdf::buildModelFromXML(source, pinocchio::JointModelFreeFlyer(), model);
    else
      pinocchio::urdf::buildModelFromXML(source, model);
  } catch (const std::exception& e) {
    throw std::invalid_argument((from_file ? "kido.Robot: cannot parse URDF file '" + source + "': "
                                           : std::string("kido.Robot: cannot parse URDF string: ")) +
                                e.what());
  }
  return model;
}

}  // namespace

Robot::Robot(const pinocchio::Model& model) {
  if (model.njoints <= 1 || model.nv == 0)
    throw std::invalid_argument("kido.Robot: the model has no joints (nv = 0); nothing to control");
  if (model.inertias.size() != static_cast<std::size_t>(model.njoints) ||
      model.lowerPositionLimit.size() != model.nq)
    throw std::invalid_argument("kido.Robot: inconsistent pinocchio model (sizes of its members disagree)");
  floating_base_ = detectFloatingBase(model);
  model_ = std::make_shared<const pinocchio::Model>(model);
  euclidean_tangent_ = differenceHasIdentityJacobians(*model_);
  vector_space_ = euclidean_tangent_ && model_->nq == model_->nv;
  euclidean_joint_tangent_ =
      floating_base_ ? jointsAfterBaseHaveIdentityJacobians(*model_) : euclidean_tangent_;
  base_then_vector_space_ = floating_base_ && euclidean_joint_tangent_ && model_->nq - 7 == model_->nv - 6;
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model_->njoints); ++j) {
    const auto& joint = model_->joints[j];
    const std::string type = joint.shortname();
    if (type == "JointModelFreeFlyer") quaternions_.push_back({joint.idx_q() + 3, j});
    if (type == "JointModelSpherical") quaternions_.push_back({joint.idx_q(), j});
  }
  setLimits();
}

void Robot::setLimits() {
  const auto& m = *model_;
  lower_position_limit_ = m.lowerPositionLimit;
  upper_position_limit_ = m.upperPositionLimit;
  lower_velocity_limit_ = m.lowerVelocityLimit;
  upper_velocity_limit_ = m.upperVelocityLimit;
  lower_effort_limit_ = m.lowerEffortLimit;
  upper_effort_limit_ = m.upperEffortLimit;
  // pinocchio 4.0's URDF parser stores the URDF's single velocity and effort values in both the lower and
  // the upper vectors (measured: lower = upper = +2.175 on the Panda): a URDF limit is symmetric, so a
  // positive lower bound is read as its magnitude.
  for (Vector* lower : {&lower_velocity_limit_, &lower_effort_limit_})
    for (Eigen::Index j = 0; j < lower->size(); ++j)
      if ((*lower)[j] > 0) (*lower)[j] = -(*lower)[j];
  if (!floating_base_) return;
  const double inf = std::numeric_limits<double>::infinity();
  lower_position_limit_.head(7).setConstant(-inf);
  upper_position_limit_.head(7).setConstant(inf);
  for (Vector* lower : {&lower_velocity_limit_, &lower_effort_limit_}) lower->head(6).setConstant(-inf);
  for (Vector* upper : {&upper_velocity_limit_, &upper_effort_limit_}) upper->head(6).setConstant(inf);
}

Robot Robot::fromUrdfFile(const std::string& path, const std::vector<std::string>& locked_joints,
                          const Vector& locked_configuration, bool floating_base) {
  std::ifstream file(path);
  if (!file.good()) throw std::invalid_argument("kido.Robot: cannot open URDF file '" + path + "'");
  return buildFromParsed(parseUrdf(path, true, floating_base), locked_joints, locked_configuration);
}

Robot Robot::fromUrdfString(const std::string& xml, const std::vector<std::string>& locked_joints,
                            const Vector& locked_configuration, bool floating_base) {
  return buildFromParsed(parseUrdf(xml, false, floating_base), locked_joints, locked_configuration);
}

Robot Robot::withLockedJoints(const std::vector<std::string>& joints, const Vector& configuration) const {
  const auto ids = jointIdsToLock(*model_, joints);
  Vector q_lock = configuration.size() == 0 ? neutralConfiguration() : configuration;
  checkConfiguration(q_lock, "locked-joint configuration");
  return Robot(pinocchio::buildReducedModel(*model_, ids, q_lock));
}

void checkPlacement(const pinocchio::SE3& placement, const char* what) {
  const Eigen::Matrix3d& R = placement.rotation();
  if (!R.allFinite() || !placement.translation().allFinite())
    throw std::invalid_argument(std::string(what) + ": contains NaN or infinite entries");
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > kRotationTolerance || !(R.determinant() > 0))
    throw std::invalid_argument(std::string(what) +
                                ": the 3x3 block is not a rotation matrix (orthonormal with determinant +1)");
}

bool Robot::hasSameStructure(const pinocchio::Model& other) const {
  const pinocchio::Model& m = *model_;
  if (&other == &m) return true;
  if (other.nq != m.nq || other.nv != m.nv || other.njoints != m.njoints || other.nframes != m.nframes ||
      other.names != m.names || other.parents != m.parents || other.idx_qs != m.idx_qs ||
      other.idx_vs != m.idx_vs)
    return false;
  for (int j = 0; j < m.njoints; ++j)
    if (other.joints[j].shortname() != m.joints[j].shortname() ||
        !other.jointPlacements[j].isApprox(m.jointPlacements[j], 1e-12))
      return false;
  for (int k = 0; k < m.nframes; ++k) {
    const pinocchio::Frame &a = m.frames[k], &b = other.frames[k];
    if (a.name != b.name || a.parentJoint != b.parentJoint || !a.placement.isApprox(b.placement, 1e-12))
      return false;
  }
  return true;
}

std::vector<std::string> Robot::jointNames() const {
  return std::vector<std::string>(model_->names.begin() + 1, model_->names.end());
}

std::vector<int> Robot::actuatedVelocityIndices() const {
  std::vector<int> indices;
  for (int k = numPassiveJoints(); k < model_->nv; ++k) indices.push_back(k);
  return indices;
}

double Robot::quaternionNormError(const ConstVectorRef& q) const {
  double worst = 0;
  for (const auto& block : quaternions_)
    worst = std::max(worst, std::abs(q.segment<4>(block.idx_q).norm() - 1));
  return worst;
}

void Robot::checkConfiguration(const ConstVectorRef& q, const std::string& what) const {
  if (q.size() != model_->nq) {
    std::ostringstream msg;
    msg << what << ": expected a configuration of size nq = " << model_->nq << ", got size " << q.size();
    throw std::invalid_argument(msg.str());
  }
  if (!q.allFinite()) throw std::invalid_argument(what + ": contains NaN or infinite entries");
  for (const auto& block : quaternions_) {
    const double norm = q.segment<4>(block.idx_q).norm();
    if (std::abs(norm - 1) <= kQuaternionNormTolerance) continue;
    std::ostringstream msg;
    msg.precision(12);
    msg << what << ": the quaternion of joint '" << model_->names[block.joint] << "' (q[" << block.idx_q
        << ":" << block.idx_q + 4 << "], x y z w) has norm " << norm << ", not 1 (tolerance "
        << kQuaternionNormTolerance << "); call normalize(q) first";
    throw std::invalid_argument(msg.str());
  }
}

std::vector<std::string> Robot::referenceConfigurationNames() const {
  std::vector<std::string> names;
  for (const auto& entry : model_->referenceConfigurations) names.push_back(entry.first);
  return names;  // std::map: sorted
}

Vector Robot::referenceConfiguration(const std::string& name) const {
  const auto it = model_->referenceConfigurations.find(name);
  if (it == model_->referenceConfigurations.end()) {
    std::ostringstream msg;
    msg << "robot '" << model_->name << "' has no reference configuration '" << name << "'; ";
    if (model_->referenceConfigurations.empty())
      msg << "it has none (load an SRDF with loadReferenceConfigurations)";
    else
      msg << "known:";
    for (const auto& entry : model_->referenceConfigurations) msg << " " << entry.first;
    throw std::invalid_argument(msg.str());
  }
  if (it->second.size() != model_->nq)
    throw std::invalid_argument("reference configuration '" + name + "' has the wrong size");
  return normalize(it->second);
}

void Robot::checkTangent(const ConstVectorRef& v, const std::string& what) const {
  if (v.size() != model_->nv) {
    std::ostringstream msg;
    msg << what << ": expected a vector of size nv = " << model_->nv << ", got size " << v.size();
    throw std::invalid_argument(msg.str());
  }
  if (!v.allFinite()) throw std::invalid_argument(what + ": contains NaN or infinite entries");
}

}  // namespace kido
