#pragma once
// One trial of the robustness experiment (the paper's Fig. 2) as every solver reports it: the outcome
// (converged / diverged / stalled), the solver's own status and a per-iterate history of its optimality
// measure. Free of pinocchio and crocoddyl headers.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace bench {

/// One iterate k of a solve (k = 0 is the initial guess).
struct IterationRecord {
  int iteration = 0;
  double measure = 0;         ///< kido: KKT error (l2); crocoddyl: its stop value (robustness_croc.hpp)
  double cost = 0;            ///< cost at iterate k
  double feasibility = 0;     ///< kido: l2 norm of (2)-(4); crocoddyl: ffeas (its dynamics gaps, l-inf)
  double gradient = 0;        ///< kido: l2 norm of (8)-(11); crocoddyl: |Q_u| (l2 over the nodes)
  double step = 0;            ///< step length taken from iterate k (0 if none)
  double regularisation = 0;  ///< crocoddyl: preg of the backward pass at iterate k; kido: 0 (none)
  double time_ms = 0;         ///< wall time since the start of the solve when this record was written
};

enum class Outcome { Converged, Diverged, Stalled };
const char* toString(Outcome outcome);

struct TrialRecord {
  int trial = 0;
  unsigned seed = 0;  ///< the trial's own seed: q̄, v̄ come from std::mt19937(seed)
  Eigen::VectorXd q0, v0;
  Outcome outcome = Outcome::Stalled;
  std::string status;  ///< the solver's own status (kido: SolverStatus; crocoddyl: see robustness_croc.hpp)
  std::string reason;  ///< why it was classified as it was
  int iterations = 0;  ///< steps taken (crocoddyl: iterations it ran, one callback each)
  double time_ms = 0;  ///< wall time of the solve call
  double final_measure = 0;
  double initial_cost = 0, final_cost = 0;
  /// Converged kido trials: robustness_checks.hpp's DynamicsConsistency of the solution; NaN otherwise.
  double rollout_drift = NAN, one_step_defect = NAN;
  std::vector<IterationRecord> history;
};

/// The cost blow-up of the divergence test: final cost above this multiple of the initial guess's cost.
constexpr double kCostBlowUpFactor = 1e3;

/// Sets outcome and reason of a trial that did not converge: Diverged if `threw`, if `healthy` is false
/// (non-finite values in the history or the returned trajectory, or a numerical failure the solver
/// reports) or if the final cost exceeds kCostBlowUpFactor x the initial cost; otherwise Stalled with
/// `stall_reason`.
void classifyFailure(TrialRecord& t, bool threw, bool healthy, const std::string& stall_reason);

/// True if every measure and cost in the history and the final cost and measure are finite.
bool historyFinite(const TrialRecord& t);

/// The initial state of trial `trial` of base seed `seed`: rng = mt19937(seed + trial), 7 draws of q̄
/// uniform in [-1, 1] then 7 of v̄ uniform in [-v_scale, v_scale]; q̄ clipped into [lower, upper].
void drawInitialState(unsigned seed, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                      double v_scale, Eigen::VectorXd& q0, Eigen::VectorXd& v0);

}  // namespace bench
