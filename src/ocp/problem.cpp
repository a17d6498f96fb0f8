#include "kido/ocp/problem.hpp"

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
  running_constraints_.resize(num_stages);
  q0_ = robot_->neutralConfiguration();
  v0_ = Vector::Zero(robot_->nv());
}

void Problem::checkCost(const CostPtr& cost) const {
  if (!cost) throw std::invalid_argument("kido.Problem: cost is null");
  // Costs are built for one robot; a mismatch would read out of bounds.
  if (cost->variable() != StageVariable::q && cost->residualSize() != robot_->nv())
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
  if (cost->variable() == StageVariable::a || cost->variable() == StageVariable::u)
    throw std::invalid_argument("kido.Problem: " + cost->name() +
                                " depends on a or u, which do not exist at the terminal stage");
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
  ++version_;
}

void Problem::addRunningConstraint(ConstraintPtr constraint, int stage) {
  checkConstraint(constraint);
  if (stage < 0 || stage >= num_stages_) {
    std::ostringstream msg;
    msg << "kido.Problem: stage " << stage << " out of range [0, " << num_stages_ - 1 << "]";
    throw std::invalid_argument(msg.str());
  }
  running_constraints_[stage].push_back(std::move(constraint));
  ++version_;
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
  ++version_;
}

int Problem::numInequalities(int stage) const {
  const auto& constraints = stage == num_stages_ ? terminal_constraints_ : running_constraints_[stage];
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
  if (q0.size() != robot_->nq() || !q0.allFinite())
    robot_->checkConfiguration(q0, "initial configuration q0");
  if (v0.size() != robot_->nv() || !v0.allFinite()) robot_->checkTangent(v0, "initial velocity v0");
  q0_ = q0;
  v0_ = v0;
}

bool Problem::needsKinematics(int stage) const {
  const auto& costs = stage == num_stages_ ? terminal_costs_ : running_costs_[stage];
  for (const auto& c : costs)
    if (c->needsKinematics()) return true;
  return false;
}

}  // namespace kido
