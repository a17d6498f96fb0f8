#include "kido/ocp/problem.hpp"

#include "kido/ocp/contact_constraints.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kido {

Problem::Problem(std::shared_ptr<const Robot> robot, double horizon, int num_stages)
    : robot_(std::move(robot)), horizon_(horizon), num_stages_(num_stages) {
  if (!robot_) throw std::invalid_argument("kido.Problem: robot is null");
  if (!std::isfinite(horizon) || horizon <= 0) {
    std::ostringstream msg;
    msg << "kido.Problem: the horizon T must be a finite positive time in seconds, got " << horizon;
    throw std::invalid_argument(msg.str());
  }
  if (num_stages < 1) {
    std::ostringstream msg;
    msg << "kido.Problem: the number of stages N must be >= 1, got " << num_stages;
    throw std::invalid_argument(msg.str());
  }
  running_costs_.resize(num_stages);
  stage_constraints_.resize(num_stages);
  contacts_ = ContactSchedule(num_stages);
  baumgarte_ = baumgarteGainsFromTimeConstant(4 * timeStep());
  running_constraints_.resize(num_stages);
  q0_ = robot_->neutralConfiguration();
  v0_ = Vector::Zero(robot_->nv());
}

void Problem::checkCost(const CostPtr& cost) const {
  if (!cost) throw std::invalid_argument("kido.Problem: cost is null");
  // Costs are built for one robot; a mismatch would read out of bounds.
  const StageVariable var = cost->variable();
  if ((var == StageVariable::v || var == StageVariable::a || var == StageVariable::u) &&
      cost->residualSize() != robot_->nv())
    throw std::invalid_argument("kido.Problem: " + cost->name() + " was built for a robot of another size");
}

void Problem::addRunningCost(CostPtr cost) {
  checkCost(cost);
  for (auto& costs : running_costs_) costs.push_back(cost);
  ++version_;
}

void Problem::addRunningCost(CostPtr cost, int stage) {
  checkCost(cost);
  if (stage < 0 || stage >= num_stages_) {
    std::ostringstream msg;
    msg << "kido.Problem: stage " << stage << " out of range [0, " << num_stages_ - 1 << "]";
    throw std::invalid_argument(msg.str());
  }
  running_costs_[stage].push_back(std::move(cost));
  ++version_;
}

void Problem::addTerminalCost(CostPtr cost) {
  checkCost(cost);
  if (cost->variable() == StageVariable::a || cost->variable() == StageVariable::u ||
      cost->variable() == StageVariable::f)
    throw std::invalid_argument("kido.Problem: " + cost->name() +
                                " depends on a, u or f, which do not exist at the terminal stage");
  terminal_costs_.push_back(std::move(cost));
  ++version_;
}

void Problem::clearCosts() {
  for (auto& costs : running_costs_) costs.clear();
  terminal_costs_.clear();
  ++version_;
}

void Problem::checkConstraint(const ConstraintPtr& constraint) const {
  if (!constraint) throw std::invalid_argument("kido.Problem: constraint is null");
  if (constraint->nv() != robot_->nv())
    throw std::invalid_argument("kido.Problem: " + constraint->name() +
                                " was built for a robot of another size");
}

void Problem::addRunningConstraint(ConstraintPtr constraint) {
  checkConstraint(constraint);
  for (auto& constraints : running_constraints_) constraints.push_back(constraint);
  refreshStageConstraints();
}

void Problem::addRunningConstraint(ConstraintPtr constraint, int stage) {
  checkConstraint(constraint);
  if (stage < 0 || stage >= num_stages_) {
    std::ostringstream msg;
    msg << "kido.Problem: stage " << stage << " out of range [0, " << num_stages_ - 1 << "]";
    throw std::invalid_argument(msg.str());
  }
  running_constraints_[stage].push_back(std::move(constraint));
  refreshStageConstraints();
}

void Problem::addTerminalConstraint(ConstraintPtr constraint) {
  checkConstraint(constraint);
  if (constraint->dependsOnControls())
    throw std::invalid_argument("kido.Problem: " + constraint->name() +
                                " depends on a or u, which do not exist at the terminal stage");
  terminal_constraints_.push_back(std::move(constraint));
  ++version_;
}

void Problem::clearConstraints() {
  for (auto& constraints : running_constraints_) constraints.clear();
  terminal_constraints_.clear();
  refreshStageConstraints();
}

int Problem::numInequalities(int stage) const {
  const auto& constraints = stage == num_stages_ ? terminal_constraints_ : stage_constraints_[stage];
  int m = 0;
  for (const auto& c : constraints) m += c->dimension();
  return m;
}

bool Problem::hasInequalities() const {
  for (int i = 0; i <= num_stages_; ++i)
    if (numInequalities(i) > 0) return true;
  return false;
}

void Problem::setInitialState(const Vector& q0, const Vector& v0) {
  // Called every MPC period: build the checks' message strings (heap) only when a check fails.
  if (q0.size() != robot_->nq() || !q0.allFinite() ||
      robot_->quaternionNormError(q0) > Robot::kQuaternionNormTolerance)
    robot_->checkConfiguration(q0, "initial configuration q0");
  if (v0.size() != robot_->nv() || !v0.allFinite()) robot_->checkTangent(v0, "initial velocity v0");
  q0_ = q0;
  v0_ = v0;
}

int Problem::addContact(const std::string& frame, ContactType type, const pinocchio::SE3& reference) {
  const int k = contacts_.add(*robot_, frame, type, reference);
  contact_cones_.push_back(nullptr);
  refreshStageConstraints();
  return k;
}

int Problem::addContact(const std::string& frame, ContactType type, const Vector& q) {
  robot_->checkConfiguration(q, "configuration of contact '" + frame + "'");
  RobotData data = robot_->createData();
  robot_->framesForwardKinematics(data, q);
  pinocchio::SE3 reference = data.pin.oMf[robot_->frameId(frame)];
  // A point contact holds a position; its reference rotation is the contact surface's frame (the friction
  // cone's normal is its z axis), not the foot frame's orientation: horizontal ground.
  if (type == ContactType::Point3D) reference.rotation().setIdentity();
  return addContact(frame, type, reference);
}

void Problem::setContactReference(int contact, const pinocchio::SE3& reference) {
  if (contact < 0 || contact >= contacts_.size())
    throw std::invalid_argument("kido.Problem: setContactReference: contact index out of range");
  if (!reference.translation().allFinite() || !reference.rotation().allFinite())
    throw std::invalid_argument("kido.Problem: contact reference contains NaN or infinite entries");
  contacts_.contact(contact).reference = reference;  // values only: no structure change
}

void Problem::setContactActive(int stage, const std::string& frame, bool active) {
  contacts_.setActive(stage, contacts_.index(frame), active);
  refreshStageConstraints();
}

void Problem::setContactStatus(int stage, const std::vector<bool>& status) {
  contacts_.setStatus(stage, status);
  refreshStageConstraints();
}

void Problem::setFrictionCoefficient(const std::string& frame, double friction) {
  const int k = contacts_.index(frame);
  contacts_.contact(k).friction = friction;
  const ContactDeclaration& c = contacts_.contact(k);
  contact_cones_[k] =
      std::make_shared<ContactWrenchCone>(*robot_, k, c, friction, c.cop_half_length_x, c.cop_half_length_y);
  refreshStageConstraints();
}

void Problem::setCenterOfPressureLimits(const std::string& frame, double half_x, double half_y) {
  const int k = contacts_.index(frame);
  const ContactDeclaration& c = contacts_.contact(k);
  if (!(c.friction > 0))
    throw std::invalid_argument("kido.Problem: set the friction coefficient of contact '" + frame +
                                "' before its centre-of-pressure limits");
  contact_cones_[k] = std::make_shared<ContactWrenchCone>(*robot_, k, c, c.friction, half_x, half_y);
  contacts_.contact(k).cop_half_length_x = half_x;
  contacts_.contact(k).cop_half_length_y = half_y;
  refreshStageConstraints();
}

void Problem::refreshStageConstraints() {
  for (int i = 0; i < num_stages_; ++i) {
    stage_constraints_[i] = running_constraints_[i];
    for (int k : contacts_.activeContacts(i))
      if (contact_cones_[k]) stage_constraints_[i].push_back(contact_cones_[k]);
  }
  ++version_;
}

void Problem::setBaumgarteGains(double kp, double kv) {
  if (!(kp >= 0) || !(kv >= 0) || !std::isfinite(kp) || !std::isfinite(kv)) {
    std::ostringstream msg;
    msg << "kido.Problem: Baumgarte gains must be finite and >= 0, got kp = " << kp << ", kv = " << kv;
    throw std::invalid_argument(msg.str());
  }
  baumgarte_.k_p = kp;
  baumgarte_.k_v = kv;
}

void Problem::setBaumgarteTimeConstant(double time_constant) {
  baumgarte_ = baumgarteGainsFromTimeConstant(time_constant);
}

bool Problem::needsKinematics(int stage) const {
  const auto& costs = stage == num_stages_ ? terminal_costs_ : running_costs_[stage];
  for (const auto& c : costs)
    if (c->needsKinematics()) return true;
  return false;
}

}  // namespace kido
