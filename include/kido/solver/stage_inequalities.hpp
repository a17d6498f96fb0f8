#pragma once
// The primal-dual interior point method on one stage's inequalities g(y) <= 0, the paper's (6)/(7)/(12):
// slacks s > 0 with g + s = 0 and duals ν > 0 with s∘ν = ε. Linearising (7) and (12) gives
//   Δs = -(g + s) - J Δy,   ν⁺ = ν + Δν = ε/s + σ∘(g + s) + σ∘(J Δy),   σ = ν/s,
// so Δs and Δν are eliminated stage by stage: the stage Hessian gains scale·J^T diag(σ) J and the condensed
// gradient scale·J^T (ε/s + σ∘(g + s)) (the paper's L̄). With scale = Δτ on running stages, as (6) enters
// the Lagrangian multiplied by Δτ; 1 on the terminal stage.
//
// The restoration phase (Solver) makes the rows elastic: g + s - p = 0 with p > 0 and the penalty ρ Σ p in
// the objective, so the dual ν of a row lies in (0, ρ) and (12) gains p∘(ρ - ν) = ε. Eliminating Δs, Δp, Δν
// as above gives the same form with
//   σ̃ = 1 / (s/ν + p/(ρ - ν)),   ν⁺ = ν + σ̃∘(g + ε/ν - ε/(ρ - ν)) + σ̃∘(J Δy),
//   Δp = ε/(ρ - ν) - p + p/(ρ - ν)∘Δν,   Δs = -(g + s - p) - J Δy + Δp,
// so the Riccati structure is unchanged. `elastic` (p, or null in the main phase) selects the form.

#include <memory>
#include <vector>

#include "kido/ocp/constraint.hpp"

namespace kido {

struct StageInequalityData {
  StageInequalityData(const std::vector<ConstraintPtr>& constraints, int ny);

  std::vector<std::unique_ptr<ConstraintData>> data;  ///< one per constraint
  std::vector<int> offset;                            ///< first row of each constraint in the stacked vectors
  int m = 0;                                          ///< scalar inequalities of the stage
  bool couples_controls = false;                      ///< J^T D J couples u with (q, v, a)

  Vector g;                 ///< stacked g(y)
  Vector residual;          ///< g + s, (7)
  Vector sigma;             ///< ν / s
  Vector nu_constant;       ///< ε/s + σ∘(g + s): ν⁺ = nu_constant + σ∘(J Δy)
  Vector Jdy;               ///< J Δy
  Vector g_nu;              ///< scale·J^T ν (size ny): the inequality term of the stationarity residuals
  Vector barrier_gradient;  ///< scale·J^T nu_constant (size ny): the condensed gradient term
  Vector barrier_shift;     ///< scale·J^T (Δε/s) (size ny), from the last shiftBarrier()
  Vector inverse_slack;     ///< Δε/s, scratch of shiftBarrier()

  double residual_squared = 0;                 ///< |scale (g + s)|², part of the primal residual
  double complementarity_squared = 0;          ///< |scale s∘ν|²: (12) of the original problem (ε = 0)
  double barrier_complementarity_squared = 0;  ///< |scale (s∘ν - ε)|²: (12) of the barrier subproblem
  double barrier_value = 0;                    ///< -ε scale Σ log s, the barrier term of the merit function
  double residual_l1 = 0;                      ///< |scale (g + s)|_1, for the merit function
  double max_violation = 0;                    ///< max(0, max_k g_k): how far y is outside g(y) <= 0
  double violation_l1 = 0;                     ///< scale Σ max(0, g_k): the rows' part of the infeasibility
  double penalty = 0;        ///< ρ of elastic rows (restoration phase); 0 in the main phase
  double penalty_value = 0;  ///< ρ scale Σ p, the elastic rows' term of the restoration objective
  double barrier = 0;        ///< ε of the last evaluation or shift (the elastic expansion needs it)
};

/// g at y, the residuals and the condensed terms for barrier ε; adds scale·J^T diag(σ) J to the stage
/// Hessian H. s and ν must be > 0. With `elastic` (p > 0), the restoration phase's rows with penalty ρ
/// (0 < ν < ρ).
void evaluateInequalities(const std::vector<ConstraintPtr>& constraints, const Robot& robot,
                          const StagePoint& y, const Vector& s, const Vector& nu, double barrier,
                          double scale, StageInequalityData& d, MatrixRef H, const Vector* elastic = nullptr,
                          double penalty = 0);

/// The same evaluation at the same (y, s, ν) for barrier ε + Δε, from the one at ε: only nu_constant,
/// barrier_gradient (by d.barrier_shift = scale·J^T (Δε/s), which the condensed gradient gains too), the
/// barrier complementarity and the barrier value depend on ε. A barrier update then needs no new
/// linearisation of the dynamics or the costs.
void shiftBarrier(const std::vector<ConstraintPtr>& constraints, const Vector& s, const Vector& nu,
                  double barrier, double delta, double scale, StageInequalityData& d,
                  const Vector* elastic = nullptr);

/// Δs and Δν (and Δp of elastic rows) from the primal direction Δy (Algorithm 1's expansion).
void expandInequalities(const std::vector<ConstraintPtr>& constraints, const StagePoint& dy, const Vector& s,
                        const Vector& nu, StageInequalityData& d, Vector& ds, Vector& dnu,
                        const Vector* elastic = nullptr, Vector* dp = nullptr);

/// Slacks, elastic slacks and duals for entering the restoration phase at y: s - p = -g(y) (the rows'
/// residual zero), s p = ε, and ν centred on the complementarity of the larger of s and p, in (0, ρ).
void initializeElasticRows(const StageInequalityData& d, double barrier, double penalty, Vector& s, Vector& p,
                           Vector& nu);

/// Slacks and duals for a start from y: s = max(-g(y), s_min), ν = ε / s, so s, ν > 0 even where y violates
/// the constraints (the residual g + s then starts non-zero: an infeasible start).
void initializeSlacks(const std::vector<ConstraintPtr>& constraints, const Robot& robot, const StagePoint& y,
                      double barrier, StageInequalityData& d, Vector& s, Vector& nu);

/// Largest step α <= 1 with x + α Δx >= (1 - τ) x componentwise (the fraction-to-boundary rule).
double fractionToBoundary(const Vector& x, const Vector& dx, double tau);
/// The same rule for the elastic rows' dual of p, ρ - ν, whose step is -Δν.
double fractionToUpperBound(const Vector& x, const Vector& dx, double upper, double tau);

}  // namespace kido
