#pragma once
// Problem: horizon T, N stages, initial state (q̄, v̄) of (3), running costs l(y_i) Δτ per stage and the
// terminal cost φ(q_N, v_N). Stateless with respect to the solver: solver workspaces are built from it.

#include <memory>
#include <vector>

#include "kido/ocp/constraint.hpp"
#include "kido/ocp/cost.hpp"

namespace kido {

using CostPtr = std::shared_ptr<const CostTerm>;

class Problem {
 public:
  /// Throws std::invalid_argument unless horizon > 0 (finite) and num_stages >= 1.
  Problem(std::shared_ptr<const Robot> robot, double horizon, int num_stages);

  /// Adds a running cost to every stage 0..N-1.
  void addRunningCost(CostPtr cost);
  /// Adds a running cost to stage i only (0 <= i < N), e.g. for stage-wise references.
  void addRunningCost(CostPtr cost, int stage);
  /// Adds a terminal cost; it may depend on q and v only.
  void addTerminalCost(CostPtr cost);
  void clearCosts();

  /// Adds an inequality g(y) <= 0 to every stage 0..N-1 (joint, velocity, torque, acceleration limits, ...).
  void addRunningConstraint(ConstraintPtr constraint);
  /// Adds it to stage i only (0 <= i < N), e.g. for per-stage bounds.
  void addRunningConstraint(ConstraintPtr constraint, int stage);
  /// Adds an inequality on (q_N, v_N); it must not depend on a or u.
  void addTerminalConstraint(ConstraintPtr constraint);
  void clearConstraints();

  /// Initial state (q̄, v̄) of (3). Throws on wrong sizes or non-finite values.
  void setInitialState(const Vector& q0, const Vector& v0);

  const Robot& robot() const { return *robot_; }
  std::shared_ptr<const Robot> robotPtr() const { return robot_; }
  int numStages() const { return num_stages_; }
  double horizon() const { return horizon_; }
  double timeStep() const { return horizon_ / num_stages_; }  ///< Δτ = T / N
  const Vector& initialConfiguration() const { return q0_; }
  const Vector& initialVelocity() const { return v0_; }
  const std::vector<CostPtr>& runningCosts(int stage) const { return running_costs_[stage]; }
  const std::vector<CostPtr>& terminalCosts() const { return terminal_costs_; }
  const std::vector<ConstraintPtr>& runningConstraints(int stage) const {
    return running_constraints_[stage];
  }
  const std::vector<ConstraintPtr>& terminalConstraints() const { return terminal_constraints_; }
  /// Number of scalar inequalities at stage i (i == N: terminal).
  int numInequalities(int stage) const;
  bool hasInequalities() const;
  bool needsKinematics(int stage) const;  ///< stage == N for the terminal stage
  /// Increases whenever costs or constraints are added or removed, so solvers can rebuild their workspaces.
  unsigned long structureVersion() const { return version_; }

 private:
  void checkCost(const CostPtr& cost) const;
  void checkConstraint(const ConstraintPtr& constraint) const;
  std::shared_ptr<const Robot> robot_;
  double horizon_;
  int num_stages_;
  Vector q0_, v0_;
  std::vector<std::vector<CostPtr>> running_costs_;
  std::vector<CostPtr> terminal_costs_;
  std::vector<std::vector<ConstraintPtr>> running_constraints_;
  std::vector<ConstraintPtr> terminal_constraints_;
  unsigned long version_ = 0;
};

}  // namespace kido
