// Robot construction: URDF parsing, joint locking, model checks.
#include "kido/robot/robot.hpp"

#include <cmath>
#include <fstream>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <sstream>
#include <stdexcept>

namespace kido {

RobotData::RobotData(const pinocchio::Model& model) : pin(model), frame_jacobian(Matrix::Zero(6, model.nv)) {}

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

}  // namespace

Robot::Robot(const pinocchio::Model& model) {
  if (model.njoints <= 1 || model.nv == 0)
    throw std::invalid_argument("kido.Robot: the model has no joints (nv = 0); nothing to control");
  if (model.inertias.size() != static_cast<std::size_t>(model.njoints) ||
      model.lowerPositionLimit.size() != model.nq)
    throw std::invalid_argument("kido.Robot: inconsistent pinocchio model (sizes of its members disagree)");
  model_ = std::make_shared<const pinocchio::Model>(model);
  euclidean_tangent_ = differenceHasIdentityJacobians(*model_);
  vector_space_ = euclidean_tangent_ && model_->nq == model_->nv;
}

Robot Robot::fromUrdfFile(const std::string& path, const std::vector<std::string>& locked_joints,
                          const Vector& locked_configuration) {
  std::ifstream file(path);
  if (!file.good()) throw std::invalid_argument("kido.Robot: cannot open URDF file '" + path + "'");
  pinocchio::Model model;
  try {
    pinocchio::urdf::buildModel(path, model);
  } catch (const std::exception& e) {
    throw std::invalid_argument("kido.Robot: cannot parse URDF file '" + path + "': " + e.what());
  }
  return buildFromParsed(std::move(model), locked_joints, locked_configuration);
}

Robot Robot::fromUrdfString(const std::string& xml, const std::vector<std::string>& locked_joints,
                            const Vector& locked_configuration) {
  pinocchio::Model model;
  try {
    pinocchio::urdf::buildModelFromXML(xml, model);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("kido.Robot: cannot parse URDF string: ") + e.what());
  }
  return buildFromParsed(std::move(model), locked_joints, locked_configuration);
}

Robot Robot::withLockedJoints(const std::vector<std::string>& joints, const Vector& configuration) const {
  const auto ids = jointIdsToLock(*model_, joints);
  Vector q_lock = configuration.size() == 0 ? neutralConfiguration() : configuration;
  checkConfiguration(q_lock, "locked-joint configuration");
  return Robot(pinocchio::buildReducedModel(*model_, ids, q_lock));
}

std::vector<std::string> Robot::jointNames() const {
  return std::vector<std::string>(model_->names.begin() + 1, model_->names.end());
}

void Robot::checkConfiguration(const ConstVectorRef& q, const std::string& what) const {
  if (q.size() != model_->nq) {
    std::ostringstream msg;
    msg << what << ": expected a configuration of size nq = " << model_->nq << ", got size " << q.size();
    throw std::invalid_argument(msg.str());
  }
  if (!q.allFinite()) throw std::invalid_argument(what + ": contains NaN or infinite entries");
}

void Robot::checkTangent(const ConstVectorRef& v, const std::string& what) const {
  if (v.size() != model_->nv) {
    std::ostringstream msg;
    msg << what << ": expected a vector of size nv = " << model_->nv << ", got size " << v.size();
    throw std::invalid_argument(msg.str());
  }
  if (!v.allFinite()) throw std::invalid_argument(what + ": contains NaN or infinite entries");
}

pinocchio::FrameIndex Robot::frameId(const std::string& name) const {
  if (!model_->existFrame(name)) {
    std::ostringstream msg;
    msg << "unknown frame '" << name << "' in robot '" << model_->name << "'; frames are:";
    for (const auto& f : model_->frames) msg << " " << f.name;
    throw std::invalid_argument(msg.str());
  }
  return model_->getFrameId(name);
}

std::vector<std::string> Robot::frameNames() const {
  std::vector<std::string> names;
  for (const auto& f : model_->frames) names.push_back(f.name);
  return names;
}

}  // namespace kido
