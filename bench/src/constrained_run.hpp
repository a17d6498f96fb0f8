#pragma once
// The rows of the constrained arm benchmark (kido with a constraint set, crocoddyl BoxFDDP) behind one
// interface, and what one solve of a row from one initial state gives: status, iterations, cost, bound
// violations of the result and, for kido, its dynamic consistency with pinocchio::aba.

#include <memory>
#include <string>
#include <vector>

#include "constrained_checks.hpp"
#include "constrained_croc.hpp"
#include "constrained_setup.hpp"

namespace bench {

struct SolveOutcome {
  bool converged = false;
  std::string status, reason;
  int iterations = 0;
  double time_ms = 0;  ///< wall time of solve() only
  double cost = 0;
  double measure = 0;             ///< kido: final KKT error; crocoddyl: its stop value
  double barrier = 0;             ///< kido: final barrier ε
  double reported_violation = 0;  ///< kido: SolverResult::max_violation; crocoddyl: violation of its own box
  BoundViolation violation;       ///< against every limit of the instance
  double one_step_defect = NAN;   ///< kido: |aba explicit-Euler step - next state|_inf, max over stages
  double one_step_ratio = NAN;    ///< kido: that defect over its bound from the KKT error (<= 1)
};

class ConstrainedRow {
 public:
  virtual ~ConstrainedRow() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  virtual bool isKido() const = 0;
  /// The bounds this row's problem imposes, for the checks: torque only, or all.
  virtual ConstraintSet constraints() const = 0;
  /// One solve from the row's own initial guess at `state`.
  virtual SolveOutcome solve(const InitialStateQV& state) = 0;
};

/// kido::Solver (defaults, kkt_tolerance 1e-8, 1 thread) on makeKidoProblem(instance, set), initialised
/// as in the paper (q_i = q̄, v_i = v̄, a_i = u_i = 0, multipliers 0).
std::unique_ptr<ConstrainedRow> makeKidoRow(const ConstrainedInstance& instance, ConstraintSet set,
                                            int max_iterations);
/// crocoddyl SolverBoxFDDP with the torque box (constrained_croc.hpp); th_stop <= 0: crocoddyl's default.
std::unique_ptr<ConstrainedRow> makeBoxFddpRow(const ConstrainedInstance& instance, int max_iterations,
                                               double th_stop);

}  // namespace bench
