#include "kido/ocp/problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "kido/ocp/contact_constraints.hpp"
#include "kido/ocp/legged_costs.hpp"

namespace kido {

Problem::Problem(std::shared_ptr<const Robot> robot, double horizon, int num_stages)
    : robot_(std::move(robot)), horizon_(horizon), num_stages_(num_stages) {
  if (!robot_) throw std::invalid_argument("kido.Problem: robot is null");
  if (!std::isfinite(horizon) || horizon <= 0) {
    std::ostringstream msg;
    msg << "kido.Problem: the horizon T must be a finite positive time in seconds, got " << horizon;
    throw std::invalid_argument(msg.str());
  }
  if (num_stages < 1 || num_stages > kMaxStages) {
    std::ostringstream msg;
    msg << "kido.Problem: the number of stages N must be "
        << (num_stages < 1 ? ">= 1" : "at most " + std::to_string(kMaxStages) + " (Problem.max_stages)")
        << ", got " << num_stages;
    throw std::invalid_argument(msg.str());
  }
  if (!(timeStep() >= kMinTimeStep)) {
    std::ostringstream msg;
    msg << "kido.Problem: the time step T / N = " << timeStep() << " s (horizon T = " << horizon
        << " s, N = " << num_stages << ") is below " << kMinTimeStep
        << " s (Problem.min_time_step); use a longer horizon T or fewer stages";
    throw std::invalid_argument(msg.str());
  }
  running_costs_.resize(num_stages);
  stage_constraints_.resize(num_stages);
  contacts_ = ContactSchedule(num_stages);
  // Time constant 4 Δτ, by its rate 1 / (4 Δτ): a huge Δτ gives gains 0, where 4 Δτ itself would overflow.
  const double rate = 0.25 / timeStep();
  baumgarte_ = BaumgarteGains{rate * rate, 2 * rate};
  running_constraints_.resize(num_stages);
  q0_ = robot_->neutralConfiguration();
  v0_ = Vector::Zero(robot_->nv());
}

void Problem::checkStage(int stage, int last, const char* what) const {
  if (stage >= 0 && stage <= last) return;
  std::ostringstream msg;
  msg << "kido.Problem: " << what << ": stage " << stage << " out of range [0, " << last << "]";
  if (last == num_stages_) msg << " (" << num_stages_ << ": the terminal stage)";
  throw std::invalid_argument(msg.str());
}

void Problem::checkCost(const CostPtr& cost) const {
  if (!cost) throw std::invalid_argument("kido.Problem: cost is null");
  // Costs are built for one robot; a mismatch would read out of bounds.
  const StageVariable var = cost->variable();
  if ((var == StageVariable::v || var == StageVariable::a || var == StageVariable::u) &&
      cost->residualSize() != robot_->nv())
    throw std::invalid_argument("kido.Problem: " + cost->name() + " was built for a robot of another size");
  // Frame and configuration costs hold frame indices and nq of their robot: same nv is not enough.
  if (cost->robotModel() && !robot_->hasSameStructure(*cost->robotModel()))
    throw std::invalid_argument("kido.Problem: " + cost->name() + " was built for robot '" +
                                cost->robotModel()->name + "', whose joints or frames differ from those of " +
                                "this problem's robot '" + robot_->name() + "'; build it with this robot");
  if (const auto* force = dynamic_cast<const ContactForceCost*>(cost.get())) checkForceCost(*force);
}

void Problem::checkForceCost(const ContactForceCost& cost) const {
  // The cost reads f at its contact's offset: it must be this problem's contact, with its dimension.
  const int k = cost.contact();
  const bool ours = k < contacts_.size() && contacts_.contact(k).frame_name == cost.frameName() &&
                    contacts_.contact(k).dimension() == cost.residualSize();
  if (!ours)
    throw std::invalid_argument("kido.Problem: " + cost.name() + " was built for a contact (" +
                                std::to_string(cost.residualSize()) + "-D, on frame '" + cost.frameName() +
                                "') that this problem does not declare; build it with this problem after "
                                "add_contact");
}

int Problem::numRunningCosts(int stage) const {
  checkStage(stage, num_stages_ - 1, "numRunningCosts");
  return static_cast<int>(running_costs_[stage].size());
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
    throw std::invalid_argument(
        "kido.Problem: " + constraint->name() +
        " depends on a or u (an AffineInequality: C has their columns), which do not "
        "exist at the terminal stage; a terminal AffineInequality needs C over (q, v), "
        "2 nv columns");
  terminal_constraints_.push_back(std::move(constraint));
  ++version_;
}

void Problem::clearConstraints() {
  for (auto& constraints : running_constraints_) constraints.clear();
  terminal_constraints_.clear();
  refreshStageConstraints();
}

int Problem::numInequalities(int stage) const {
  checkStage(stage, num_stages_, "numInequalities");
  const auto& constraints = stage == num_stages_ ? terminal_constraints_ : stage_constraints_[stage];
  int m = 0;
  for (const auto& c : constraints) m += c->dimension();
  return m;
}

int Problem::numEqualities(int stage) const {
  checkStage(stage, num_stages_, "numEqualities");
  return stage == num_stages_ ? 0 : robot_->numPassiveJoints() + contacts_.numForces(stage);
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
  if (contact < 0 || contact >= contacts_.size()) {
    std::ostringstream msg;
    msg << "kido.Problem: setContactReference: contact index " << contact << " out of range [0, "
        << contacts_.size() - 1 << "]";
    throw std::invalid_argument(msg.str());
  }
  checkPlacement(reference, "kido.Problem: contact reference");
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
  const ContactDeclaration& c = contacts_.contact(k);
  // The cone validates μ: store it only once the cone is built, so a rejected value changes nothing.
  contact_cones_[k] =
      std::make_shared<ContactWrenchCone>(*robot_, k, c, friction, c.cop_half_length_x, c.cop_half_length_y);
  contacts_.contact(k).friction = friction;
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
  checkBaumgarteGains({kp, kv}, "kido.Problem");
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
