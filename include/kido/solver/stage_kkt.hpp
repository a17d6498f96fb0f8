#pragma once
// Per-stage KKT evaluation and inverse-dynamics condensing: Algorithm 1, lines 1–3 (evaluateStage) and
// lines 7–9 (expandStage). Every function touches only its own stage's data, so the solver runs them in
// parallel over stages.

#include <array>
#include <memory>
#include <vector>

#include "kido/ocp/problem.hpp"
#include "kido/riccati/riccati.hpp"
#include "kido/solver/solution.hpp"
#include "kido/solver/stage_inequalities.hpp"

namespace kido {

/// All workspace of one stage: cost data, derivatives, KKT residuals (pinocchio's Data is per thread).
struct ContactStageData;

/// The restoration phase's objective in place of the problem's costs (see Solver): the proximity
/// ζ/2 |y ⊖ y_R|² Δτ to the iterate y_R where the phase started, plus ρ Σ p Δτ over the elastic rows of the
/// inequalities (stage_inequalities.hpp). The dynamics (2)–(5) stay hard constraints.
struct RestorationTerms {
  const Solution* reference = nullptr;  ///< y_R
  double proximity = 0;                 ///< ζ
  double penalty = 0;                   ///< ρ
};

struct StageKKTData {
  /// num_forces: nf_i of a contact-path stage, whose layout is (q, v, a, u, f).
  StageKKTData(const Robot& robot, const std::vector<CostPtr>& costs,
               const std::vector<ConstraintPtr>& constraints, bool terminal, int num_forces = 0);
  ~StageKKTData();

  std::vector<std::unique_ptr<CostData>> costs;
  bool needs_kinematics = false;
  bool diagonal_hessian = true;  ///< only the diagonal of H is ever written (diagonal costs, no inequalities)
  /// written_blocks[r][c]: some cost or inequality writes H's variable block (r, c) (StageVariable order);
  /// the others stay zero. The contact path clears only these.
  std::array<std::array<bool, 5>, 5> written_blocks{};
  bool off_diagonal_blocks = false;  ///< written_blocks has an off-diagonal block among (q, v, a, u)

  double cost = 0;               ///< l(y_i) Δτ, or φ(q_N, v_N) on the terminal stage
  Vector g;                      ///< cost gradient over (q, v, a, u) (terminal: (q, v)), Δτ-scaled
  bool hessian_coupled = false;  ///< H has non-zero off-diagonal blocks (exact Hessian, coupling terms)
  Matrix H;    ///< Lagrangian Hessian: Gauss-Newton cost Hessian (block diagonal, each cost depends on one
               ///< variable), plus β^T ∇²ID Δτ in the (q, v, a) block with the exact Hessian
  Matrix dID;  ///< [ID_q, ID_v, ID_a], n x 3n
  Vector id_residual;        ///< ID(q, v, a) - u, of (2)
  Vector state_residual;     ///< (4): (δ(q_i, q_{i+1}) + v_i Δτ, v_i - v_{i+1} + a_i Δτ)
  Vector Lq, Lv, La, Lu;     ///< stationarity residuals (8)–(11)
  Matrix condensing_factor;  ///< ID_ỹ^T W^{1/2} if L_uu = W is diagonal: 3np x n, padded like the LQ stages
  Vector sqrt_weight;        ///< W^{1/2} of the diagonal L_uu
  Matrix Huu_dID;            ///< L_uu ID_ỹ (n x 3n) if L_uu is not diagonal
  Vector gu_plus_Huu_e;      ///< L_u + L_uu (ID - u)
  Vector beta_dt;            ///< β_i Δτ, weights of the exact inverse-dynamics Hessian
  Vector q_difference;       ///< q ⊖ q_R of the restoration phase's proximity term, size n

  StageInequalityData ineq;  ///< slacks/duals of the inequalities (interior point), condensed into H, g

  double primal_squared = 0;  ///< squared norm of this stage's equality-constraint residuals
  double dual_squared = 0;    ///< squared norm of this stage's stationarity residuals
  double constraint_l1 = 0;   ///< l1 norm of the constraint residuals (merit function)

  std::unique_ptr<ContactStageData> contact;  ///< the contact path's extra data (null on the fixed-base path)
};

/// true if the n x n block is diagonal with entries >= 0 (every torque cost so far: then its square root
/// exists and the condensed Hessian is a Gram matrix).
template <typename M>
bool isNonNegativeDiagonal(const M& A, int n) {
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < n; ++r)
      if (r == c ? !(A(r, c) >= 0) : A(r, c) != 0) return false;
  return true;
}

/// Sum of the stage's cost terms at x times scale, with their gradient and Gauss-Newton Hessian written to
/// data.g and data.H (cleared first; num_variables: 4 on running stages, 2 on the terminal one).
double evaluateStageCosts(const std::vector<CostPtr>& terms, const Robot& robot, RobotData& robot_data,
                          const StagePoint& x, double scale, int num_variables, StageKKTData& data);

/// The restoration objective's proximity term at y (StagePoint of `reference`'s stage i), in place of
/// evaluateStageCosts (same outputs: value, data.g, the diagonal of data.H).
double evaluateProximity(const Robot& robot, const StagePoint& y, const StagePoint& reference, double zeta,
                         double scale, int num_variables, StageKKTData& data);

/// The state equation's residual (4) of stage i < N into data.state_residual: δ(q_i, q_{i+1}) + v_i Δτ and
/// v_i - v_{i+1} + a_i Δτ.
void stateEquationResidual(const Robot& robot, const Solution& s, int i, double dt, StageKKTData& data);

/// Stage i < N: ID and its derivatives, cost value/gradient/Hessian, KKT residuals (2), (4), (9)–(11),
/// and the condensed Hessian (21) and gradient (22) written into the LQ stage together with b_i of (18).
/// With exact_hessian, the Lagrangian Hessian also gets the inverse-dynamics term β_i^T ∇²ID Δτ that the
/// paper's Gauss-Newton approximation drops.
/// barrier: the interior point's ε for the inequalities of the stage (if any).
/// robot_data: pinocchio's workspace, used only during the call (the solver keeps one per thread, not one
/// per stage: a single Data stays in cache, while one per stage would be streamed from memory).
/// restoration: the restoration phase's objective replaces the costs (null in the main phase).
void evaluateStage(const Problem& problem, int i, const Solution& s, RobotData& robot_data,
                   StageKKTData& data, LQStage& lq, bool exact_hessian = false, double barrier = 0,
                   const RestorationTerms* restoration = nullptr);

/// The evaluation of stage i < N (or the terminal stage) at the same iterate for barrier ε + Δε, from the one
/// at ε: the inequalities' ε terms and the condensed gradient, nothing else depends on ε.
void shiftStageBarrier(const Problem& problem, int i, const Solution& s, StageKKTData& data, LQStage& lq,
                       double barrier, double delta);
void shiftTerminalBarrier(const Problem& problem, const Solution& s, StageKKTData& data, LQTerminal& terminal,
                          double barrier, double delta);

/// Terminal stage: φ, its derivatives and (8); the terminal cost H_N, h_N of the LQ subproblem.
void evaluateTerminal(const Problem& problem, const Solution& s, RobotData& robot_data, StageKKTData& data,
                      LQTerminal& terminal, double barrier = 0,
                      const RestorationTerms* restoration = nullptr);

/// Recovers Δu_i from (19), the new β_i from (16), and Δs_i, Δν_i once Δq_i, Δv_i, Δa_i are known.
void expandStage(const Problem& problem, int i, const Solution& s, StageKKTData& data, Direction& d);
/// Δs_N, Δν_N of the terminal inequalities.
void expandTerminal(const Problem& problem, const Solution& s, StageKKTData& data, Direction& d);

/// Residual of the initial-state constraint (3) and Δx_0 that satisfies its linearisation (17).
void initialStateResidual(const Problem& problem, const Solution& s, Vector& residual);

}  // namespace kido
