#include "constrained_riccati_step.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace kido::internal {

namespace {

using Eigen::Lower;
using Eigen::StrictlyLower;
using Eigen::Upper;

// A Cholesky pivot d_j (squared) this small relative to the largest diagonal entry of Q_ww sends the stage to
// the LU: the Schur complement route loses about cond(Q_ww) * eps, the LU of the whole KKT matrix does not
// (the equalities may fix exactly the directions where Q_ww is small, e.g. forces without a cost).
constexpr double kSchurPivotRatio = 1e-8;
// A pivot this small relative to the matrix's largest entry (squared pivot vs diagonal for the Cholesky of
// S) means singular: about 50 eps, where exact rank deficiency lands after rounding. δ must exceed it (times
// |S| or the largest KKT entry) to regularise: the default 1e-9 does up to entries of ~1e5.
constexpr double kSingularPivotRatio = 1e-14;

// A = L Lᵀ in place (lower triangle; the strict upper triangle is not touched). Left-looking, one
// matrix-vector product per column: no set-up and no allocation at these sizes (m <= ~50). Fails (also on
// NaN) unless every squared pivot exceeds min_ratio times A's largest diagonal entry.
template <typename M>
bool choleskyInPlace(M& A, double min_ratio) {
  const Eigen::Index size = A.rows();
  if (size == 0) return true;
  const double max_diagonal = A.diagonal().maxCoeff();
  if (!(max_diagonal > 0)) return false;
  const double floor = min_ratio * max_diagonal;
  for (Eigen::Index j = 0; j < size; ++j) {
    const double d = A(j, j) - A.row(j).head(j).squaredNorm();
    if (!(d > floor)) return false;
    const double ljj = std::sqrt(d);
    A(j, j) = ljj;
    const Eigen::Index below = size - j - 1;
    if (below == 0) continue;
    A.col(j).tail(below).noalias() -= A.bottomLeftCorner(below, j) * A.row(j).head(j).transpose();
    A.col(j).tail(below) *= 1.0 / ljj;
  }
  return true;
}

// Linv = L⁻¹ for the lower-triangular L: column c solves L x = e_c by forward substitution in axpy form
// (x_k final, then x_{k+1..} -= L_{k+1.., k} x_k) down contiguous columns, m³/6 multiply-adds. Every solve
// with L is then a product in Eigen's GEMM kernel: with Eigen's triangular solves (trsm, mostly scalar at
// these sizes) the Schur route took 1.3x the instructions (callgrind, n = 18, nf = 12, c = 18), and with
// Eigen's outer products these loops take 1.4x. (Eigen's triangular products, trmm, would save ~5% of an
// ANYmal MPC update but allocate their blocking workspace on the heap: Allocation.ConstrainedRiccati* fails.)
template <typename M, typename Out>
void lowerTriangularInverse(const M& L, Out& Linv) {
  const Eigen::Index size = L.rows(), ldl = L.outerStride(), ldx = Linv.outerStride();
  const double* l = L.data();
  double* inv = Linv.data();
  for (Eigen::Index c = 0; c < size; ++c) {
    double* x = inv + c * ldx;
    for (Eigen::Index i = 0; i < size; ++i) x[i] = i == c ? 1.0 : 0.0;
    for (Eigen::Index k = c; k < size; ++k) {
      const double* lk = l + k * ldl;
      const double xk = x[k] / lk[k];
      x[k] = xk;
      for (Eigen::Index i = k + 1; i < size; ++i) x[i] -= lk[i] * xk;
    }
  }
}

// Sign of det(KKT) = sign(perm) Π sign(u_jj) for KKT = P⁻¹ L U. By Sylvester's law (Schur complement on the
// -δI block, or on D_w with δ = 0), KKT has inertia (m, c, 0) when Q_ww is positive definite on null(D_w),
// so det has the sign (-1)^c; another sign means an odd number of negative directions. Returns true if the
// sign is (-1)^c. visited: scratch of at least the KKT size.
bool determinantSignMatchesInertia(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, int c,
                                   std::vector<char>& visited) {
  const auto& perm = lu.permutationP().indices();
  const Eigen::Index size = perm.size();
  std::fill(visited.begin(), visited.begin() + size, 0);
  long parity = c;
  for (Eigen::Index start = 0; start < size; ++start) {  // a cycle of length k is k - 1 transpositions
    if (visited[start]) continue;
    for (Eigen::Index j = start; !visited[j]; j = perm[j]) {
      visited[j] = 1;
      if (j != start) ++parity;
    }
  }
  for (Eigen::Index j = 0; j < size; ++j) parity += lu.matrixLU()(j, j) < 0;
  return parity % 2 == 0;
}

}  // namespace

void formStageQ(const ConstrainedLQStage& s, double dt, const Eigen::MatrixXd& Pn, const Eigen::VectorXd& pn,
                Eigen::MatrixXd& P, Eigen::VectorXd& p, ConstrainedRiccatiWorkspace& work) {
  const int n = s.n, nb = s.nb, nr = n - nb, nx = 2 * n, m = s.controlDimension();
  const auto Pqq = Pn.topLeftCorner(n, n), Pqv = Pn.topRightCorner(n, n);
  const auto Pvq = Pn.bottomLeftCorner(n, n), Pvv = Pn.bottomRightCorner(n, n);
  Eigen::MatrixXd &T = work.T, &Y = work.Y, &U = work.U;
  // The only products with A: T = P_qq A_qq, Y = P_qq A_qv + P_qv, U = P_vq A_qv + P_vv. Right-multiplying by
  // blockdiag(G, sI) is a product on the first nb columns and a scaling of the others.
  T.rightCols(nr) = Pqq.rightCols(nr);
  T.leftCols(nb).noalias() = Pqq.leftCols(nb) * s.G;
  Y.rightCols(nr) = dt * Pqq.rightCols(nr) + Pqv.rightCols(nr);
  Y.leftCols(nb) = Pqv.leftCols(nb);
  Y.leftCols(nb).noalias() += Pqq.leftCols(nb) * s.F;
  U.rightCols(nr) = dt * Pvq.rightCols(nr) + Pvv.rightCols(nr);
  U.leftCols(nb) = Pvv.leftCols(nb);
  U.leftCols(nb).noalias() += Pvq.leftCols(nb) * s.F;

  // Q_xx = H_xx + AᵀPA = H_xx + [[A_qqᵀ T, A_qqᵀ Y], [., A_qvᵀ Y + U]], formed in P's storage (upper blocks;
  // the (v, q) block is not formed). Left-multiplying by blockdiag(G, sI)ᵀ: first nb rows product, rest
  // scaled.
  const auto Hqq = s.H.topLeftCorner(n, n), Hqv = s.H.block(0, n, n, n), Hvv = s.H.block(n, n, n, n);
  auto Qqq = P.topLeftCorner(n, n), Qqv = P.topRightCorner(n, n), Qvv = P.bottomRightCorner(n, n);
  Qqq.bottomRows(nr) = Hqq.bottomRows(nr) + T.bottomRows(nr);
  Qqq.topRows(nb) = Hqq.topRows(nb);
  Qqq.topRows(nb).noalias() += s.G.transpose() * T.topRows(nb);
  Qqv.bottomRows(nr) = Hqv.bottomRows(nr) + Y.bottomRows(nr);
  Qqv.topRows(nb) = Hqv.topRows(nb);
  Qqv.topRows(nb).noalias() += s.G.transpose() * Y.topRows(nb);
  Qvv.bottomRows(nr) = Hvv.bottomRows(nr) + dt * Y.bottomRows(nr) + U.bottomRows(nr);
  Qvv.topRows(nb) = Hvv.topRows(nb) + U.topRows(nb);
  Qvv.topRows(nb).noalias() += s.F.transpose() * Y.topRows(nb);

  // c = P b + p; q_x = h_x + Aᵀc = h_x + (A_qqᵀ c_q, A_qvᵀ c_q + c_v), in p's storage.
  work.c = pn;
  work.c.noalias() += Pn * s.b;
  const auto cq = work.c.head(n), cv = work.c.tail(n);
  auto qq = p.head(n), qv = p.tail(n);
  qq.tail(nr) = s.h.segment(nb, nr) + cq.tail(nr);
  qq.head(nb) = s.h.head(nb);
  qq.head(nb).noalias() += s.G.transpose() * cq.head(nb);
  qv.tail(nr) = s.h.segment(n + nb, nr) + dt * cq.tail(nr) + cv.tail(nr);
  qv.head(nb) = s.h.segment(n, nb) + cv.head(nb);
  qv.head(nb).noalias() += s.F.transpose() * cq.head(nb);

  // Q_wx = H_wx + BᵀPA: on the Δa rows Δτ (P_vq A_qq, U), the force rows are H's alone (B has no force
  // columns). q_w = h_w + Bᵀc = h_w + (Δτ c_v, 0). H_wx is read as the transpose of H's upper block H_xw.
  auto R = work.rhs.topLeftCorner(m, nx + 1);
  R.leftCols(nx) = s.H.block(0, nx, nx, m).transpose();
  auto Ra = R.topRows(n);
  Ra.middleCols(nb, nr) += dt * Pvq.rightCols(nr);
  Ra.leftCols(nb).noalias() += dt * (Pvq.leftCols(nb) * s.G);
  Ra.middleCols(n, n) += dt * U;
  R.col(nx) = s.h.tail(m);
  R.col(nx).head(n) += dt * cv;
  R = -R;
  work.rhs.block(m, 0, s.c, nx) = -s.Dx;
  work.rhs.block(m, nx, s.c, 1) = -s.d;

  // Q_ww = H_ww + BᵀPB = H_ww + blockdiag(Δτ² P_vv, 0), in full (the LU reads both triangles).
  auto Qww = work.kkt.topLeftCorner(m, m);
  Qww.triangularView<Upper>() = s.H.bottomRightCorner(m, m);
  Qww.topLeftCorner(n, n).triangularView<Upper>() += (dt * dt) * Pvv;
  Qww.triangularView<StrictlyLower>() = Qww.transpose();
}

StageSolveStatus solveBySchurComplement(const ConstrainedLQStage& s, double delta,
                                        ConstrainedRiccatiWorkspace& work, ConstrainedRiccatiFactor& f,
                                        bool form_law) {
  // With t = -[Q_wx q_w], r = -[D_x d] (work.rhs): Q_ww w + D_wᵀ μ = t, D_w w - δ μ = r. Eliminating w,
  // S μ = D_w Q_ww⁻¹ t - r with S = D_w Q_ww⁻¹ D_wᵀ + δI, then w = Q_ww⁻¹ (t - D_wᵀ μ). With Q_ww = L Lᵀ,
  // Z = L⁻¹ t and V = L⁻¹ D_wᵀ: S = VᵀV + δI (a rank-m update), D_w Q_ww⁻¹ t = Vᵀ Z, w = L⁻ᵀ (Z - V μ).
  // S is positive definite whenever Q_ww is and D_w has full row rank or δ > 0: no pivoting needed.
  const int m = s.controlDimension(), c = s.c, cols = f.Y.cols();
  auto L = work.L.topLeftCorner(m, m);
  L.triangularView<Lower>() = work.kkt.topLeftCorner(m, m);
  if (!choleskyInPlace(L, kSchurPivotRatio)) return StageSolveStatus::not_solved;
  lowerTriangularInverse(L, f.Linv);
  f.ZV.leftCols(cols).noalias() = f.Linv * work.rhs.topLeftCorner(m, cols);
  if (c > 0) f.ZV.rightCols(c).noalias() = f.Linv * s.Dw.transpose();
  const auto Z = f.ZV.leftCols(cols), V = f.ZV.rightCols(c);
  auto S = work.S.topLeftCorner(c, c);
  S.setZero();
  S.diagonal().setConstant(delta);
  // Without constraints (c = 0) V is an empty block, whose data Eigen sets to null, and Eigen's rank update
  // still forms references into it (UBSan: reference binding to null pointer). The update is a no-op then.
  if (c > 0) S.selfadjointView<Lower>().rankUpdate(V.transpose());
  if (!choleskyInPlace(S, kSingularPivotRatio)) return StageSolveStatus::singular;
  lowerTriangularInverse(S, f.Minv);
  // Y = M⁻¹ (Vᵀ Z - r), S = M Mᵀ (M in S's storage): [K_μ k_μ] = M⁻ᵀ Y.
  auto mu_rhs = work.mu_rhs.topLeftCorner(c, cols);
  mu_rhs = -work.rhs.block(m, 0, c, cols);
  mu_rhs.noalias() += V.transpose() * Z;
  f.Y.noalias() = f.Minv * mu_rhs;
  if (!form_law) return StageSolveStatus::schur;
  auto law_mu = f.law.bottomRows(c), law_w = f.law.topRows(m);
  law_mu.noalias() = f.Minv.transpose() * f.Y;
  // [K_w k_w] = L⁻ᵀ (Z - V [K_μ k_μ]).
  auto w_rhs = work.w_rhs.topLeftCorner(m, cols);
  w_rhs = Z;
  w_rhs.noalias() -= V * law_mu;
  law_w.noalias() = f.Linv.transpose() * w_rhs;
  return StageSolveStatus::schur;
}

StageSolveStatus solveByKktLu(const ConstrainedLQStage& s, double delta,
                              Eigen::PartialPivLU<Eigen::MatrixXd>& lu, ConstrainedRiccatiWorkspace& work,
                              Eigen::MatrixXd& law) {
  // The whole symmetric indefinite KKT matrix; Q_ww may be singular, only positive definite on null(D_w).
  // (Eigen has no Bunch-Kaufman LDLᵀ; its LDLT needs a semidefinite matrix.) lu was built with this size, so
  // compute() copies into its storage without reallocating.
  const int m = s.controlDimension(), c = s.c, size = m + c;
  auto kkt = work.kkt.topLeftCorner(size, size);
  kkt.block(m, 0, c, m) = s.Dw;
  kkt.block(0, m, m, c) = s.Dw.transpose();
  kkt.bottomRightCorner(c, c) = -delta * Eigen::MatrixXd::Identity(c, c);
  const double scale = kkt.cwiseAbs().maxCoeff();
  if (!std::isfinite(scale)) return StageSolveStatus::not_finite;
  lu.compute(kkt);
  if (!(lu.matrixLU().diagonal().cwiseAbs().minCoeff() > kSingularPivotRatio * scale))
    return StageSolveStatus::singular;
  if (!determinantSignMatchesInertia(lu, c, work.visited)) return StageSolveStatus::not_convex;
  law = lu.solve(work.rhs.topLeftCorner(size, law.cols()));
  return StageSolveStatus::kkt_lu;
}

StageSolveStatus updateValueFunction(const ConstrainedLQStage& s, const ConstrainedRiccatiWorkspace& work,
                                     const Eigen::MatrixXd& law, Eigen::MatrixXd& P, Eigen::VectorXd& p,
                                     StageSolveStatus status) {
  // P_i = Q_xx + [Q_xw D_xᵀ] [K_w; K_μ] = Q_xx - rhs_xᵀ K with rhs_x = -[Q_wx; D_x], one product of which
  // only the upper triangle is computed (P_i is symmetric: KKT⁻¹ is), then mirrored.
  const int nx = 2 * s.n, size = s.controlDimension() + s.c;
  const auto rhs_x = work.rhs.topLeftCorner(size, nx);
  P.triangularView<Upper>() -= rhs_x.transpose() * law.leftCols(nx);
  P.triangularView<StrictlyLower>() = P.transpose();
  p.noalias() -= rhs_x.transpose() * law.col(nx);
  if (!P.allFinite() || !p.allFinite() || !law.allFinite()) return StageSolveStatus::not_finite;
  return status;
}

StageSolveStatus updateValueFunctionBySchur(const ConstrainedLQStage& s, ConstrainedRiccatiFactor& f) {
  // P_i = Q_xx - rhs_xᵀ KKT⁻¹ rhs_x, and for the saddle-point matrix the quadratic form of (t, r) is
  // tᵀ Q_ww⁻¹ t - (D_w Q_ww⁻¹ t - r)ᵀ S⁻¹ (D_w Q_ww⁻¹ t - r) = ZᵀZ - YᵀY: two symmetric rank updates on the
  // factors, with no law needed. p_i likewise from the last column.
  const int nx = 2 * s.n, c = s.c;
  const auto Zx = f.ZV.leftCols(nx), Yx = f.Y.leftCols(nx);
  const auto z1 = f.ZV.col(nx), y1 = f.Y.col(nx);
  f.P.selfadjointView<Upper>().rankUpdate(Zx.transpose(), -1.0);
  f.p.noalias() -= Zx.transpose() * z1;
  if (c > 0) {  // (see solveBySchurComplement on empty blocks)
    f.P.selfadjointView<Upper>().rankUpdate(Yx.transpose(), 1.0);
    f.p.noalias() += Yx.transpose() * y1;
  }
  f.P.triangularView<StrictlyLower>() = f.P.transpose();
  if (!f.P.allFinite() || !f.p.allFinite() || !f.ZV.allFinite() || !f.Y.allFinite() ||
      (f.explicit_law && !f.law.allFinite()))
    return StageSolveStatus::not_finite;
  return StageSolveStatus::schur;
}

}  // namespace kido::internal
