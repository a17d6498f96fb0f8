#pragma once
// Correctness checks of the sweep, per case (never timing): every solver is given the same costs, crocoddyl's
// forward dynamics are pinocchio's, and kido's solution obeys pinocchio's forward dynamics under kido's
// explicit Euler discretisation. Plus checks over the sweep's own solves (kido converged; its optimum is
// within O(Δτ) of FDDP's).

#include <string>
#include <vector>

#include "cases.hpp"
#include "sweep.hpp"

namespace bench {

/// kido's solution at one horizon, replayed through pinocchio::aba.
struct DynamicsReplay {
  int N = 0;
  bool converged = false;
  int iterations = 0;
  double kkt_error = 0;
  /// max_i of |q_{i+1} − (q_i ⊕ Δτ v_i)|∞ and |v_{i+1} − (v_i + Δτ aba(q_i, v_i, u_i))|∞ along kido's states
  double step_defect = 0;
  /// open-loop simulation from (q̄, v̄) with kido's torques: max_i |x_sim,i − x_kido,i|∞
  double rollout_error = 0;
};

struct CaseChecks {
  std::string case_name;
  double aba_mismatch = 0;  ///< max |a_crocoddyl − pinocchio::aba| over random states
  /// Cost of one common trajectory (q_i, v_i, a_i, u_i = ID(q_i, v_i, a_i)) as each solver's problem sees it
  double cost_kido = 0, cost_croc_fwd = 0, cost_croc_inv = 0, cost_rel_gap = 0;
  std::vector<DynamicsReplay> replays;
  bool aba_ok = false, cost_ok = false, dynamics_ok = false;
  bool ok() const { return aba_ok && cost_ok && dynamics_ok; }
};

inline constexpr double kAbaTolerance = 1e-9;
inline constexpr double kCostTolerance = 1e-10;  ///< relative
inline constexpr double kStepDefectTolerance = 1e-8;
/// The open-loop rollout amplifies the ~1e-14 one-step defects through N steps of the (unstable) dynamics:
/// ~1e-11 on the 7-DOF arm, ~2e-6 on the 32-DOF Talos at N = 100. This bound only catches gross errors;
/// the one-step defect is the sharp check.
inline constexpr double kRolloutTolerance = 1e-4;

CaseChecks runCaseChecks(const Case& c, const InitialState& state, const std::vector<int>& horizons,
                         const SweepSettings& settings);

/// Checks on the sweep's solves: every kido solve converged (kido-noLS misses are notes), and kido's final
/// cost is within the O(Δτ) discretisation gap (7.5% · 50 / N) of FDDP's where FDDP converged.
struct SweepChecks {
  bool kido_converged = true;
  bool cost_vs_fddp_ok = true;
  int compared = 0;
  double worst_gap_n50 = -1, worst_gap_other = -1;  ///< -1: no such pair
  std::vector<std::string> failures;
  std::vector<std::string> notes;  ///< kido-noLS solves that hit max_iterations
};
inline double fddpCostTolerance(int N) { return 0.075 * 50.0 / N; }
SweepChecks checkSweep(const std::vector<Cell>& cells);

}  // namespace bench
