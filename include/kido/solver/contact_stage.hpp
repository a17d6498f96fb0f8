#pragma once
// The solver's contact path: one stage of a floating-base robot with contacts (the paper's Section III),
// Algorithm 1 lines 1–3 (evaluateContactStage) and 7–9 (expandContactStage).
//
// Stage variables y_i = (q, v, a, u, f) in that layout (ny = 4n + nf_i); the torques are condensed out by
// (19)–(24), which leaves the LQ subproblem in x = (Δq, Δv) and w = (Δa, Δf) with the stage equalities
// (5): zero torque on the passive joints, S_p u = 0, and the Baumgarte equality of every active contact,
// r(q, v, a) = 0. Both enter the Lagrangian multiplied by Δτ, as (2) does. In the condensed system they read
//   D z + d = 0,   D = [S_p ID_z; r_z],   d = [S_p ID; r],   z = (q, v, a, f),
// with multiplier Δτ μ (the Riccati step works with the unscaled D).
//
// The free-flyer: δ(q_i, q_{i+1}) has Jacobians J1 = ∂δ/∂q_i, J2 = ∂δ/∂q_{i+1} equal to ±I except in the
// base's 6 x 6 block. The linearised (4), J1 Δq_i + J2 Δq_{i+1} + Δτ Δv_i + r_q = 0, is solved for Δq_{i+1}:
//   A_qq = -J2⁻¹ J1,  A_qv = -Δτ J2⁻¹,  b_q = -J2⁻¹ r_q   (identity blocks outside the base),
// and the Riccati costate of that row is π_q = -J2ᵀ λ, so λ = -J2⁻ᵀ π_q (λ = π_q on a vector space).

#include <Eigen/Core>
#include <vector>

#include "kido/ocp/problem.hpp"
#include "kido/riccati/constrained_riccati.hpp"
#include "kido/robot/contact_kinematics.hpp"
#include "kido/solver/solution.hpp"

namespace kido {

struct StageKKTData;
struct RestorationTerms;

/// What a contact-path stage holds beyond StageKKTData (sizes fixed by the stage's active contacts).
struct ContactStageData {
  /// stage == N builds the terminal stage (no forces, no equalities).
  ContactStageData(const Problem& problem, int stage);

  int n = 0, nf = 0, num_passive = 0, nc = 0;  ///< nc = num_passive + nf equalities
  ContactSet contacts;                         ///< the stage's active contacts, resolved on the robot
  Matrix dID;                                  ///< [ID_q, ID_v, ID_a, ID_f], n x (3n + nf)
  Vector equality;                             ///< C(y) = [S_p u; r], the residual of (5)
  Matrix baumgarte_jacobian;                   ///< [r_q, r_v, r_a], nf x 3n
  Matrix6 J1_base, J2_base;                    ///< base blocks of ∂δ(q_i, q_{i+1})/∂q_i and /∂q_{i+1}
  Matrix6 J2_incoming;  ///< base block of ∂δ(q_{i-1}, q_i)/∂q_i (∂δ(q̄, q_0)/∂q_0)
  Vector Lf;            ///< stationarity with respect to f
  // Condensing workspace.
  Matrix Huu_dID;     ///< L_uu^½ ID_z if L_uu is diagonal, else L_uu ID_z; n x (3n + nf)
  Vector gu_tilde;    ///< L_u (cost and barrier) + L_uu (ID - u)
  Vector du_scratch;  ///< expansion scratch, n
};

/// Stage i < N on the contact path: evaluates everything at s and writes the condensed LQ stage.
void evaluateContactStage(const Problem& problem, int i, const Solution& s, RobotData& robot_data,
                          StageKKTData& data, ConstrainedLQStage& lq, double barrier,
                          const RestorationTerms* restoration = nullptr);
/// Terminal stage on the contact path (general δ Jacobians in (8)).
void evaluateContactTerminal(const Problem& problem, const Solution& s, RobotData& robot_data,
                             StageKKTData& data, ConstrainedLQTerminal& terminal, double barrier,
                             const RestorationTerms* restoration = nullptr);
/// The contact-path evaluation at the same iterate for barrier ε + Δε (see shiftStageBarrier).
void shiftContactStageBarrier(const Problem& problem, int i, const Solution& s, StageKKTData& data,
                              ConstrainedLQStage& lq, double barrier, double delta);
void shiftContactTerminalBarrier(const Problem& problem, const Solution& s, StageKKTData& data,
                                 ConstrainedLQTerminal& terminal, double barrier, double delta);
/// Δx_0 of (17) on the manifold, Δq_0 = -J2⁻¹ δ(q̄, q_0), Δv_0 = v̄ - v_0; `residual` gets (3) itself.
void contactInitialState(const Problem& problem, const Solution& s, StageKKTData& stage0, Vector& residual,
                         Vector& x0);
/// Δu from (19), β⁺ from (16), μ⁺ = (Δτ μ)/Δτ, λ⁺ = -J2⁻ᵀ π_q, Δs and Δν, once the LQ direction is known.
void expandContactStage(const Problem& problem, int i, const Solution& s, StageKKTData& data, Direction& d);
void expandContactTerminal(const Problem& problem, const Solution& s, StageKKTData& data, Direction& d);

}  // namespace kido
