#pragma once
// Problem: horizon T, N stages, initial state (q̄, v̄) of (3), running costs l(y_i) Δτ per stage and the
// terminal cost φ(q_N, v_N). Stateless with respect to the solver: solver workspaces are built from it.

#include <memory>
#include <string>
#include <vector>

#include "kido/ocp/constraint.hpp"
#include "kido/ocp/contact.hpp"
#include "kido/ocp/cost.hpp"

namespace kido {

using CostPtr = std::shared_ptr<const CostTerm>;
class ContactForceCost;

class Problem {
 public:
  /// The largest N: a horizon's workspaces grow linearly with N (a solver for the Panda needs ~20 kB per
  /// stage), and N beyond this is a mistake rather than a plan (10^5 stages of 1 ms are 100 s).
  static constexpr int kMaxStages = 100000;
  /// The smallest Δτ = T / N: the default Baumgarte gains, k_p = 1 / (4 Δτ)², overflow below ~1e-154 s.
  static constexpr double kMinTimeStep = 1e-150;
  /// Throws std::invalid_argument unless horizon > 0 (finite), 1 <= num_stages <= kMaxStages and
  /// horizon / num_stages >= kMinTimeStep.
  Problem(std::shared_ptr<const Robot> robot, double horizon, int num_stages);

  /// Adds a running cost to every stage 0..N-1. Costs are checked against this problem: a cost of a robot
  /// of another structure (Robot::hasSameStructure) or a ContactForceCost of a contact this problem does not
  /// declare (same index, frame and dimension) throws std::invalid_argument.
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
  /// Adds an inequality on (q_N, v_N); it must not depend on a or u (Inequality::dependsOnControls: an
  /// AffineInequality needs C over (q, v), 2 nv columns).
  void addTerminalConstraint(ConstraintPtr constraint);
  void clearConstraints();

  // --- contacts (floating-base robots; see contact.hpp) --------------------------------------------
  /// Declares a contact on `frame`, active at every running stage; returns its index. The reference is the
  /// frame's placement where the contact holds (Point3D: only its translation is used).
  int addContact(const std::string& frame, ContactType type, const pinocchio::SE3& reference);
  /// Same, with the reference taken as the frame's placement at configuration q.
  int addContact(const std::string& frame, ContactType type, const Vector& q);
  void setContactReference(int contact, const pinocchio::SE3& reference);
  void setContactActive(int stage, const std::string& frame, bool active);
  /// status[k] for every declared contact k (declaration order).
  void setContactStatus(int stage, const std::vector<bool>& status);
  const ContactSchedule& contacts() const { return contacts_; }
  /// Gains of the Baumgarte equalities acc + k_v vel + k_p err = 0; by default from a time constant of
  /// 4 Δτ (kido's forward Euler is stable for k_v Δτ < 2).
  /// Linearised friction cone and unilateral normal force on the contact's force (ContactWrenchCone), at
  /// every stage where it is active. Throws unless μ is finite and > 0.
  void setFrictionCoefficient(const std::string& frame, double friction);
  /// Centre of pressure of a Surface6D contact inside [-X, X] x [-Y, Y] of its frame (needs a friction
  /// coefficient first). Throws on negative or non-finite sizes.
  void setCenterOfPressureLimits(const std::string& frame, double half_length_x, double half_length_y);
  void setBaumgarteGains(double kp, double kv);
  void setBaumgarteTimeConstant(double time_constant);
  const BaumgarteGains& baumgarteGains() const { return baumgarte_; }
  /// True if the stages carry equalities (5): a floating base (zero torque on its 6 passive joints) or a
  /// contact. The solver then uses its contact path (general A_i, stage equalities in the Riccati step).
  bool hasStageEqualities() const { return robot_->hasFloatingBase() || !contacts_.empty(); }
  /// Number of equalities of stage i < N: the passive joints plus every active contact's dimension; 0 at the
  /// terminal stage N (no torques, no forces). Throws unless 0 <= stage <= N.
  int numEqualities(int stage) const;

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
  /// The inequalities of stage i < N: the user's, then the contact cones of its active contacts.
  const std::vector<ConstraintPtr>& runningConstraints(int stage) const { return stage_constraints_[stage]; }
  const std::vector<ConstraintPtr>& terminalConstraints() const { return terminal_constraints_; }
  /// Number of scalar inequalities at stage i (i == N: terminal). Throws unless 0 <= stage <= N.
  int numInequalities(int stage) const;
  /// Number of running costs of stage i; throws unless 0 <= stage < N.
  int numRunningCosts(int stage) const;
  bool hasInequalities() const;
  bool needsKinematics(int stage) const;  ///< stage == N for the terminal stage
  /// Increases whenever costs or constraints are added or removed, so solvers can rebuild their workspaces.
  unsigned long structureVersion() const { return version_; }

 private:
  void checkCost(const CostPtr& cost) const;
  void checkForceCost(const ContactForceCost& cost) const;
  void checkStage(int stage, int last, const char* what) const;  // 0 <= stage <= last
  void checkConstraint(const ConstraintPtr& constraint) const;
  void refreshStageConstraints();
  std::shared_ptr<const Robot> robot_;
  double horizon_;
  int num_stages_;
  Vector q0_, v0_;
  std::vector<std::vector<CostPtr>> running_costs_;
  std::vector<CostPtr> terminal_costs_;
  std::vector<std::vector<ConstraintPtr>> running_constraints_;  // the user's
  std::vector<std::vector<ConstraintPtr>> stage_constraints_;    // the user's and the contact cones
  std::vector<ConstraintPtr> contact_cones_;                     // per contact, null without friction
  std::vector<ConstraintPtr> terminal_constraints_;
  ContactSchedule contacts_;
  BaumgarteGains baumgarte_;
  unsigned long version_ = 0;
};

}  // namespace kido
