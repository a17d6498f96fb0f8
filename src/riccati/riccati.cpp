#include "kido/riccati/riccati.hpp"

#include <cmath>

#include "../internal/fixed_size.hpp"

namespace kido {

namespace {

using internal::ConstMapMatrix;
using internal::MapMatrix;
using internal::product;
using internal::times;

// Cholesky factorisation of Q_ww in place (lower triangle). Plain loops: with a compile-time size they are
// fully unrolled, and at run-time sizes <= ~40 they beat Eigen's blocked LLT, whose set-up dominates.
template <typename M>
bool choleskyInPlace(M& A, Eigen::Index n) {
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
    if (!(d > 0)) return false;  // also catches NaN
    const double ljj = std::sqrt(d);
    A(j, j) = ljj;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= A(i, k) * A(j, k);
      A(i, j) = s / ljj;
    }
  }
  return true;
}

/// Linv = L^{-1} for L in the lower triangle of `factor`, by forward substitution on the identity; column c
/// of L^{-1} is zero above row c, so each column's substitution starts there.
template <typename L, typename Out>
void invertLower(const L& factor, Out& Linv, Eigen::Index n) {
  Linv.setZero();
  for (Eigen::Index c = 0; c < n; ++c) {
    Linv(c, c) = 1.0 / factor(c, c);
    for (Eigen::Index i = c + 1; i < n; ++i) {
      double s = 0;
      for (Eigen::Index k = c; k < i; ++k) s -= factor(i, k) * Linv(k, c);
      Linv(i, c) = s / factor(i, i);
    }
  }
}

/// One backward step; NV is nv at compile time or Eigen::Dynamic. Returns false if Q_ww is not positive
/// definite.
template <int NV>
bool backwardStepImpl(int nv, double dt, const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f) {
  const int n = NV == Eigen::Dynamic ? nv : NV;  // a compile-time constant where it can be: loops unroll
  constexpr int NX = times(2, NV), NZ = times(3, NV);
  const ConstMapMatrix<NX, NX> Pn(next.P.data(), 2 * n, 2 * n);
  const ConstMapMatrix<NX, 1> pn(next.p.data(), 2 * n);
  const ConstMapMatrix<NZ, NZ> H(s.H.data(), 3 * n, 3 * n);
  const ConstMapMatrix<NZ, 1> h(s.h.data(), 3 * n);
  const ConstMapMatrix<NX, 1> b(s.b.data(), 2 * n);
  MapMatrix<NX, NX> P(f.P.data(), 2 * n, 2 * n), Qxx(f.Qxx.data(), 2 * n, 2 * n);
  MapMatrix<NX, 1> p(f.p.data(), 2 * n), qx(f.qx.data(), 2 * n), c(f.c.data(), 2 * n);
  MapMatrix<NX, NV> Qxw(f.Qxw.data(), 2 * n, n);
  MapMatrix<NV, NX> Z(f.Z.data(), n, 2 * n);
  MapMatrix<NV, NV> Qww(f.Qww.data(), n, n), Linv(f.Linv.data(), n, n);
  MapMatrix<NV, 1> k(f.k.data(), n), qw(f.qw.data(), n), z(f.z.data(), n);
  auto block = [n](auto& M, int r, int col) { return M.template block<NV, NV>(r * n, col * n, n, n); };
  const auto Pqq = block(Pn, 0, 0), Pqv = block(Pn, 0, 1), Pvq = block(Pn, 1, 0), Pvv = block(Pn, 1, 1);

  // c = P b + p: the affine part of the next value function seen through the dynamics.
  c.noalias() = product<NV>(Pn, b);
  c += pn;
  const auto cq = c.template segment<NV>(0, n), cv = c.template segment<NV>(n, n);

  // Q_xx = H_xx + A^T P A, with A^T P A written in blocks (no products with A).
  Qxx = H.template block<NX, NX>(0, 0, 2 * n, 2 * n);
  block(Qxx, 0, 0) += Pqq;
  block(Qxx, 0, 1) += dt * Pqq + Pqv;
  block(Qxx, 1, 0) += dt * Pqq + Pvq;
  block(Qxx, 1, 1) += (dt * dt) * Pqq + dt * (Pqv + Pvq) + Pvv;
  // Q_xw = H_xw + A^T P B = H_xw + [Δτ P_qv; Δτ² P_qv + Δτ P_vv].
  Qxw = H.template block<NX, NV>(0, 2 * n, 2 * n, n);
  block(Qxw, 0, 0) += dt * Pqv;
  block(Qxw, 1, 0) += (dt * dt) * Pqv + dt * Pvv;
  // Q_ww = H_ww + B^T P B = H_ww + Δτ² P_vv.
  Qww = block(H, 2, 2) + (dt * dt) * Pvv;
  // q_x = h_x + A^T c, q_w = h_w + B^T c.
  qx = h.template segment<NX>(0, 2 * n);
  qx.template segment<NV>(0, n) += cq;
  qx.template segment<NV>(n, n) += dt * cq + cv;
  qw = h.template segment<NV>(2 * n, n) + dt * cv;

  // With Q_ww = L L^T and Z = L^{-1} Q_wx, z = L^{-1} q_w: P = Q_xx - Z^T Z (a symmetric rank-n update,
  // half the work of Q_xx + Q_xw K), p = q_x - Z^T z, k = -L^{-T} z. The gain K = -L^{-T} Z is not formed:
  // the forward pass applies it as -L^{-T} (Z x), two matrix-vector products instead of a matrix product.
  if (!choleskyInPlace(Qww, n)) return false;
  // L^{-1} explicitly: then every solve is a fixed-size matrix product (vectorised), not a substitution.
  invertLower(Qww, Linv, n);
  Z.noalias() = product<NV>(Linv, Qxw.transpose());
  z.noalias() = Linv * qw;
  // P is symmetric: its (q, q), (q, v) and (v, v) blocks are formed, (v, q) mirrored.
  if constexpr (NV == Eigen::Dynamic) {
    // Large robots: a symmetric rank-n update of the lower triangle (half the flops of the full product),
    // mirrored.
    P = Qxx;
    P.template selfadjointView<Eigen::Lower>().rankUpdate(Z.transpose(), -1.0);
    P.template triangularView<Eigen::StrictlyUpper>() = P.transpose();
  } else {
    const auto Zq = Z.template leftCols<NV>(n), Zv = Z.template rightCols<NV>(n);
    block(P, 0, 0) = block(Qxx, 0, 0);
    block(P, 0, 0).noalias() -= product<NV>(Zq.transpose(), Zq);
    block(P, 0, 1) = block(Qxx, 0, 1);
    block(P, 0, 1).noalias() -= product<NV>(Zq.transpose(), Zv);
    block(P, 1, 1) = block(Qxx, 1, 1);
    block(P, 1, 1).noalias() -= product<NV>(Zv.transpose(), Zv);
    block(P, 1, 0) = block(P, 0, 1).transpose();
  }
  p = qx;
  p.noalias() -= product<NV>(Z.transpose(), z);
  k.noalias() = -(Linv.transpose() * z);
  return true;
}

/// One forward step: w_i = k_i - L^{-T} (Z x_i) (= K x_i + k), the costate π_i = P_i x_i + p_i and
/// x_{i+1} = A x_i + B w_i + b_i with A, B of (18) written out.
template <int NV>
void forwardStepImpl(int nv, double dt, const RiccatiFactor& f, const LQStage& s, const Eigen::VectorXd& x,
                     Eigen::VectorXd& Zx_storage, Eigen::VectorXd& w, Eigen::VectorXd& costate,
                     Eigen::VectorXd& x_next) {
  const int n = NV == Eigen::Dynamic ? nv : NV;
  constexpr int NX = times(2, NV);
  const ConstMapMatrix<NX, 1> xi(x.data(), 2 * n), b(s.b.data(), 2 * n), p(f.p.data(), 2 * n);
  const ConstMapMatrix<NX, NX> P(f.P.data(), 2 * n, 2 * n);
  const ConstMapMatrix<NV, NX> Z(f.Z.data(), n, 2 * n);
  const ConstMapMatrix<NV, NV> Linv(f.Linv.data(), n, n);
  const ConstMapMatrix<NV, 1> k(f.k.data(), n);
  MapMatrix<NV, 1> wi(w.data(), n);
  MapMatrix<NX, 1> pi(costate.data(), 2 * n), xn(x_next.data(), 2 * n);
  MapMatrix<NV, 1> Zx(Zx_storage.data(), n);
  Zx.noalias() = product<NV>(Z, xi);
  wi = k;
  wi.noalias() -= product<NV>(Linv.transpose(), Zx);
  pi = p;
  pi.noalias() += product<NV>(P, xi);
  const auto xq = xi.template segment<NV>(0, n), xv = xi.template segment<NV>(n, n);
  xn.template segment<NV>(0, n) = xq + dt * xv + b.template segment<NV>(0, n);
  xn.template segment<NV>(n, n) = xv + dt * wi + b.template segment<NV>(n, n);
}

}  // namespace

LQStage::LQStage(int n)
    : H(Eigen::MatrixXd::Zero(3 * n, 3 * n)),
      h(Eigen::VectorXd::Zero(3 * n)),
      b(Eigen::VectorXd::Zero(2 * n)) {}

RiccatiFactor::RiccatiFactor(int n)
    : P(Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      p(Eigen::VectorXd::Zero(2 * n)),
      K(Eigen::MatrixXd::Zero(n, 2 * n)),
      k(Eigen::VectorXd::Zero(n)),
      Qxx(Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      Qxw(Eigen::MatrixXd::Zero(2 * n, n)),
      qx(Eigen::VectorXd::Zero(2 * n)),
      qw(Eigen::VectorXd::Zero(n)),
      c(Eigen::VectorXd::Zero(2 * n)),
      Qww(Eigen::MatrixXd::Zero(n, n)),
      Linv(Eigen::MatrixXd::Zero(n, n)),
      Z(Eigen::MatrixXd::Zero(n, 2 * n)),
      z(Eigen::VectorXd::Zero(n)) {}

RiccatiRecursion::RiccatiRecursion(int n, int num_stages, double dt)
    : n_(n),
      dt_(dt),
      stages_(num_stages, LQStage(n)),
      factors_(num_stages + 1, RiccatiFactor(n)),
      H_N_(Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      h_N_(Eigen::VectorXd::Zero(2 * n)),
      forward_scratch_(Eigen::VectorXd::Zero(n)) {}

int RiccatiRecursion::backward() {
  const int N = numStages();
  factors_[N].P = H_N_;
  factors_[N].p = h_N_;
  for (int i = N - 1; i >= 0; --i) {
    backwardStep(stages_[i], factors_[i + 1], factors_[i]);
    if (!factors_[i].Qww_positive_definite) return i;
  }
  // The one gain users read (the MPC feedback at the current state): K_0 = -L_0^{-T} Z_0.
  RiccatiFactor& f0 = factors_[0];
  f0.K.noalias() = f0.Linv.transpose() * f0.Z;
  f0.K = -f0.K;
  return -1;
}

void RiccatiRecursion::backwardStep(const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f) const {
  f.Qww_positive_definite = internal::dispatchNv(
      n_, [&](auto nv) { return backwardStepImpl<decltype(nv)::value>(n_, dt_, s, next, f); });
}

void RiccatiRecursion::forward(const Eigen::VectorXd& x0, std::vector<Eigen::VectorXd>& x,
                               std::vector<Eigen::VectorXd>& w, std::vector<Eigen::VectorXd>& costate) {
  const int N = numStages();
  x[0] = x0;
  internal::dispatchNv(n_, [&](auto nv) {
    for (int i = 0; i < N; ++i)
      forwardStepImpl<decltype(nv)::value>(n_, dt_, factors_[i], stages_[i], x[i], forward_scratch_, w[i],
                                           costate[i], x[i + 1]);
  });
  costate[N] = factors_[N].p;
  costate[N].noalias() += factors_[N].P * x[N];
}

}  // namespace kido
