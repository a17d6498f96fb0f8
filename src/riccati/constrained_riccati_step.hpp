#pragma once
// The pieces of one backward step of ConstrainedRiccati (not installed: an implementation detail of src/).
//
// Backward step at stage i, with P = P_{i+1}, p = p_{i+1} and c = P b + p:
//   Q_xx = H_xx + AᵀPA,  Q_xw = H_xw + AᵀPB,  Q_ww = H_ww + BᵀPB,  q_x = h_x + Aᵀc,  q_w = h_w + Bᵀc,
// then the stage KKT system, for every x,
//   [[Q_ww, D_wᵀ], [D_w, -δI]] [w; μ] = -[Q_wx x + q_w; D_x x + d]
// gives the affine laws w = K_w x + k_w, μ = K_μ x + k_μ, and the value function of stage i
//   P_i = Q_xx + Q_xw K_w + D_xᵀ K_μ,   p_i = q_x + Q_xw k_w + D_xᵀ k_μ.
// (Minimising over w under the equalities: P_i = Q_xx - [Q_xw D_xᵀ] KKT⁻¹ [Q_wx; D_x], symmetric.)

#include "kido/riccati/constrained_riccati.hpp"

namespace kido::internal {

/// Q_xx (upper blocks) into P and q_x into p (stage i's storage, overwritten later by P_i, p_i), Q_ww (full)
/// into the top-left corner of work.kkt and -[Q_wx q_w; D_x d] into work.rhs. Pn, pn: P_{i+1}, p_{i+1}.
void formStageQ(const ConstrainedLQStage& s, double dt, const Eigen::MatrixXd& Pn, const Eigen::VectorXd& pn,
                Eigen::MatrixXd& P, Eigen::VectorXd& p, ConstrainedRiccatiWorkspace& work);

/// The Schur complement route (Q_ww = L Lᵀ, S = D_w Q_ww⁻¹ D_wᵀ + δI = M Mᵀ): the factors Linv, ZV, Minv, Y
/// into f, and with form_law the explicit laws into f.law. Returns not_solved if Q_ww is not positive
/// definite or too ill-conditioned for this route (the caller then takes the LU).
StageSolveStatus solveBySchurComplement(const ConstrainedLQStage& s, double delta,
                                        ConstrainedRiccatiWorkspace& work, ConstrainedRiccatiFactor& f,
                                        bool form_law);

/// The laws by the LU (partial pivoting) of the whole stage KKT matrix, with lu sized for it.
StageSolveStatus solveByKktLu(const ConstrainedLQStage& s, double delta,
                              Eigen::PartialPivLU<Eigen::MatrixXd>& lu, ConstrainedRiccatiWorkspace& work,
                              Eigen::MatrixXd& law);

/// P_i, p_i from Q_xx, q_x (already in P, p) and the laws; P is symmetrised. Returns not_finite if P_i or a
/// law has a NaN or infinity, else status.
StageSolveStatus updateValueFunction(const ConstrainedLQStage& s, const ConstrainedRiccatiWorkspace& work,
                                     const Eigen::MatrixXd& law, Eigen::MatrixXd& P, Eigen::VectorXd& p,
                                     StageSolveStatus status);

/// P_i, p_i from Q_xx, q_x (already in f.P, f.p) and the Schur factors: P_i = Q_xx - ZᵀZ + YᵀY (x columns).
/// Returns not_finite if P_i, p_i or a factor has a NaN or infinity, else schur.
StageSolveStatus updateValueFunctionBySchur(const ConstrainedLQStage& s, ConstrainedRiccatiFactor& f);

}  // namespace kido::internal
