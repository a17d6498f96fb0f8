#pragma once
// The primal-dual iterate of the paper's Algorithm 1 and a Newton direction.

#include <vector>

#include "kido/robot/robot.hpp"

namespace kido {

/// Primal variables y_i = (q_i, v_i, a_i, u_i, f_i) and multipliers: λ_i, γ_i of (3)/(4) (i = 0..N), β_i of
/// (2) and μ_i of the equalities (5) (i < N). f_i stacks the forces of the contacts active at stage i and μ_i
/// has one entry per passive joint then per active contact component; both are empty for a fixed-base robot
/// without contacts.
struct Solution {
  Solution() = default;
  Solution(int nq, int nv, int num_stages);
  int numStages() const { return static_cast<int>(a.size()); }
  std::vector<Vector> q, v;           ///< N + 1
  std::vector<Vector> a, u;           ///< N
  std::vector<Vector> beta;           ///< N
  std::vector<Vector> lambda, gamma;  ///< N + 1
  std::vector<Vector> s, nu;          ///< N + 1: slacks and duals of the inequalities (7), (12); size m_i
  std::vector<Vector> f, mu;          ///< N: contact forces (size nf_i) and equality multipliers (size c_i)
  /// N + 1: elastic slacks of the restoration phase (g + s - p = 0, p > 0), size m_i; used only there.
  std::vector<Vector> p;
};

/// Newton direction of the primal variables and the new multipliers (full values, not increments: with a
/// Gauss-Newton Hessian the KKT system is linear in the multipliers, so the Riccati costates are the new
/// multipliers directly).
struct Direction {
  Direction() = default;
  Direction(int nv, int num_stages);
  std::vector<Vector> dq, dv;         ///< N + 1
  std::vector<Vector> da, du;         ///< N
  std::vector<Vector> beta;           ///< N
  std::vector<Vector> lambda, gamma;  ///< N + 1
  std::vector<Vector> ds, dnu;        ///< N + 1: increments of the slacks and duals
  std::vector<Vector> df;             ///< N: increments of the contact forces
  std::vector<Vector> mu;             ///< N: new equality multipliers
  std::vector<Vector> dp;             ///< N + 1: increments of the elastic slacks (restoration phase)
};

/// Throws std::invalid_argument unless the solution has N stages of the robot's sizes with finite entries.
void checkSolution(const Solution& s, const Robot& robot, int num_stages);

/// y ← y ⊕ α Δy for the primal variables (integrate on the configuration manifold) and the slacks,
/// μ ← μ + α (μ⁺ − μ) for the equality multipliers (Algorithm 1, lines 11–16) and ν ← ν + α_dual Δν for the
/// inequality duals (the interior point's separate dual step); the elastic slacks p too if `elastic`.
/// `scratch` (size nv) keeps it allocation-free.
void applyStep(const Robot& robot, const Solution& from, const Direction& d, double alpha, double alpha_dual,
               Solution& to, Vector& scratch, bool elastic = false);

}  // namespace kido
