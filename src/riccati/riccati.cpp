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

/// One backward step; NV is nv at compile time or Eigen::Dynamic, NP = padded(NV) the block stride.
/// Returns false if Q_ww is not positive definite.
template <int NV>
bool backwardStepImpl(int nv, double dt, const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f) {
  constexpr int NP = internal::padded(NV);
  const int n = NV == Eigen::Dynamic ? nv : NV;  // compile-time constants where they can be: loops unroll
  const int np = NP == Eigen::Dynamic ? nv : NP;
  constexpr int NX = times(2, NP), NZ = times(3, NP);
  const ConstMapMatrix<NX, NX> Pn(next.P.data(), 2 * np, 2 * np);
  const ConstMapMatrix<NX, 1> pn(next.p.data(), 2 * np);
  const ConstMapMatrix<NZ, NZ> H(s.H.data(), 3 * np, 3 * np);
  const ConstMapMatrix<NZ, 1> h(s.h.data(), 3 * np);
  const ConstMapMatrix<NX, 1> b(s.b.data(), 2 * np);
  MapMatrix<NX, NX> P(f.P.data(), 2 * np, 2 * np), Qxx(f.Qxx.data(), 2 * np, 2 * np);
  MapMatrix<NX, 1> p(f.p.data(), 2 * np), qx(f.qx.data(), 2 * np), c(f.c.data(), 2 * np);
  MapMatrix<NX, NP> Qxw(f.Qxw.data(), 2 * np, np), Zt(f.Zt.data(), 2 * np, np);
  MapMatrix<NP, NP> Qww(f.Qww.data(), np, np), Linv(f.Linv.data(), np, np);
  MapMatrix<NP, 1> k(f.k.data(), np), qw(f.qw.data(), np), z(f.z.data(), np);
  auto block = [np](auto& M, int r, int col) { return M.template block<NP, NP>(r * np, col * np, np, np); };
  const auto Pqq = block(Pn, 0, 0), Pqv = block(Pn, 0, 1), Pvq = block(Pn, 1, 0), Pvv = block(Pn, 1, 1);

  // c = P b + p: the affine part of the next value function seen through the dynamics.
  c.noalias() = product<NV>(Pn, b);
  c += pn;
  const auto cq = c.template segment<NP>(0, np), cv = c.template segment<NP>(np, np);

  // Q_xx = H_xx + A^T P A, with A^T P A written in blocks (no products with A).
  Qxx = H.template block<NX, NX>(0, 0, 2 * np, 2 * np);
  block(Qxx, 0, 0) += Pqq;
  block(Qxx, 0, 1) += dt * Pqq + Pqv;
  block(Qxx, 1, 0) += dt * Pqq + Pvq;
  block(Qxx, 1, 1) += (dt * dt) * Pqq + dt * (Pqv + Pvq) + Pvv;
  // Q_xw = H_xw + A^T P B = H_xw + [Δτ P_qv; Δτ² P_qv + Δτ P_vv].
  Qxw = H.template block<NX, NP>(0, 2 * np, 2 * np, np);
  block(Qxw, 0, 0) += dt * Pqv;
  block(Qxw, 1, 0) += (dt * dt) * Pqv + dt * Pvv;
  // Q_ww = H_ww + B^T P B = H_ww + Δτ² P_vv, with the identity in the padding: the factorisation and the
  // inverse then keep the padding of every product zero.
  Qww = block(H, 2, 2) + (dt * dt) * Pvv;
  for (int j = n; j < np; ++j) Qww(j, j) = 1.0;
  // q_x = h_x + A^T c, q_w = h_w + B^T c.
  qx = h.template segment<NX>(0, 2 * np);
  qx.template segment<NP>(0, np) += cq;
  qx.template segment<NP>(np, np) += dt * cq + cv;
  qw = h.template segment<NP>(2 * np, np) + dt * cv;

  // With Q_ww = L L^T and Z = L^{-1} Q_wx, z = L^{-1} q_w: P = Q_xx - Z^T Z (a symmetric rank-n update,
  // half the work of Q_xx + Q_xw K), p = q_x - Z^T z, k = -L^{-T} z. The gain K = -L^{-T} Z is not formed:
  // the forward pass applies it as -L^{-T} (Z x), two matrix-vector products instead of a matrix product.
  // Z is kept transposed, Z^T = Q_xw L^{-T}, so that Z^T Z runs down its contiguous columns.
  if (!choleskyInPlace(Qww, np)) return false;
  // L^{-1} explicitly: then every solve is a fixed-size matrix product (vectorised), not a substitution.
  invertLower(Qww, Linv, np);
  z.noalias() = Linv * qw;
  // P is symmetric: its (q, q), (q, v) and (v, v) blocks are formed, (v, q) mirrored.
  if constexpr (NV == Eigen::Dynamic) {
    // Large robots: triangular and symmetric rank-n products (half the flops of the full ones).
    Zt.noalias() = Qxw * Linv.transpose().template triangularView<Eigen::Upper>();
    P = Qxx;
    P.template selfadjointView<Eigen::Lower>().rankUpdate(Zt, -1.0);
    P.template triangularView<Eigen::StrictlyUpper>() = P.transpose();
  } else {
    Zt.noalias() = product<NV>(Qxw, Linv.transpose());
    const auto Ztq = Zt.template topRows<NP>(np), Ztv = Zt.template bottomRows<NP>(np);
    block(P, 0, 0) = block(Qxx, 0, 0);
    block(P, 0, 0).noalias() -= product<NV>(Ztq, Ztq.transpose());
    block(P, 0, 1) = block(Qxx, 0, 1);
    block(P, 0, 1).noalias() -= product<NV>(Ztq, Ztv.transpose());
    block(P, 1, 1) = block(Qxx, 1, 1);
    block(P, 1, 1).noalias() -= product<NV>(Ztv, Ztv.transpose());
    block(P, 1, 0) = block(P, 0, 1).transpose();
  }
  p = qx;
  p.noalias() -= product<NV>(Zt, z);
  k.noalias() = -(Linv.transpose() * z);
  return true;
}

/// One forward step on padded vectors: w_i = k_i - L^{-T} (Z x_i) (= K x_i + k), the costate
/// π_i = P_i x_i + p_i and x_{i+1} = A x_i + B w_i + b_i with A, B of (18) written out.
template <int NV>
void forwardStepImpl(int nv, double dt, const RiccatiFactor& f, const LQStage& s, const Eigen::VectorXd& x,
                     Eigen::VectorXd& Zx_storage, Eigen::VectorXd& w, Eigen::VectorXd& costate,
                     Eigen::VectorXd& x_next) {
  constexpr int NP = internal::padded(NV);
  const int np = NP == Eigen::Dynamic ? nv : NP;
  constexpr int NX = times(2, NP);
  const ConstMapMatrix<NX, 1> xi(x.data(), 2 * np), b(s.b.data(), 2 * np), p(f.p.data(), 2 * np);
  const ConstMapMatrix<NX, NX> P(f.P.data(), 2 * np, 2 * np);
  const ConstMapMatrix<NX, NP> Zt(f.Zt.data(), 2 * np, np);
  const ConstMapMatrix<NP, NP> Linv(f.Linv.data(), np, np);
  const ConstMapMatrix<NP, 1> k(f.k.data(), np);
  MapMatrix<NP, 1> wi(w.data(), np), Zx(Zx_storage.data(), np);
  MapMatrix<NX, 1> pi(costate.data(), 2 * np), xn(x_next.data(), 2 * np);
  Zx.noalias() = product<NV>(Zt.transpose(), xi);
  wi = k;
  wi.noalias() -= product<NV>(Linv.transpose(), Zx);
  pi = p;
  pi.noalias() += product<NV>(P, xi);
  const auto xq = xi.template segment<NP>(0, np), xv = xi.template segment<NP>(np, np);
  xn.template segment<NP>(0, np) = xq + dt * xv + b.template segment<NP>(0, np);
  xn.template segment<NP>(np, np) = xv + dt * wi + b.template segment<NP>(np, np);
}

/// The n-segments of a padded 2np-vector as a plain 2n-vector, and back.
void unpad(const Eigen::VectorXd& padded, int n, int np, Eigen::VectorXd& out) {
  out.head(n) = padded.head(n);
  out.tail(n) = padded.segment(np, n);
}

void pad(const Eigen::VectorXd& in, int n, int np, Eigen::VectorXd& padded) {
  padded.setZero();
  padded.head(n) = in.head(n);
  padded.segment(np, n) = in.tail(n);
}

}  // namespace

int riccatiBlockStride(int n) { return internal::paddedDimension(n); }

LQStage::LQStage(int n_)
    : n(n_),
      np(riccatiBlockStride(n_)),
      H(Eigen::MatrixXd::Zero(3 * np, 3 * np)),
      h(Eigen::VectorXd::Zero(3 * np)),
      b(Eigen::VectorXd::Zero(2 * np)) {}

LQTerminal::LQTerminal(int n_)
    : n(n_),
      np(riccatiBlockStride(n_)),
      H(Eigen::MatrixXd::Zero(2 * np, 2 * np)),
      h(Eigen::VectorXd::Zero(2 * np)) {}

RiccatiFactor::RiccatiFactor(int n) {
  const int np = riccatiBlockStride(n);
  P = Eigen::MatrixXd::Zero(2 * np, 2 * np);
  p = Eigen::VectorXd::Zero(2 * np);
  K = Eigen::MatrixXd::Zero(n, 2 * n);
  k = Eigen::VectorXd::Zero(np);
  Qxx = Eigen::MatrixXd::Zero(2 * np, 2 * np);
  Qxw = Eigen::MatrixXd::Zero(2 * np, np);
  qx = Eigen::VectorXd::Zero(2 * np);
  qw = Eigen::VectorXd::Zero(np);
  c = Eigen::VectorXd::Zero(2 * np);
  Qww = Eigen::MatrixXd::Zero(np, np);
  Linv = Eigen::MatrixXd::Zero(np, np);
  Zt = Eigen::MatrixXd::Zero(2 * np, np);
  z = Eigen::VectorXd::Zero(np);
}

RiccatiRecursion::RiccatiRecursion(int n, int num_stages, double dt)
    : n_(n),
      np_(riccatiBlockStride(n)),
      dt_(dt),
      stages_(num_stages, LQStage(n)),
      factors_(num_stages + 1, RiccatiFactor(n)),
      terminal_(n),
      x_cur_(Eigen::VectorXd::Zero(2 * np_)),
      x_next_(Eigen::VectorXd::Zero(2 * np_)),
      Zx_(Eigen::VectorXd::Zero(np_)),
      w_cur_(Eigen::VectorXd::Zero(np_)),
      costate_cur_(Eigen::VectorXd::Zero(2 * np_)),
      K_padded_(Eigen::MatrixXd::Zero(np_, 2 * np_)) {}

int RiccatiRecursion::backward() {
  const int N = numStages();
  factors_[N].P = terminal_.H;
  factors_[N].p = terminal_.h;
  for (int i = N - 1; i >= 0; --i) {
    backwardStep(stages_[i], factors_[i + 1], factors_[i]);
    if (!factors_[i].Qww_positive_definite) return i;
  }
  // The one gain users read (the MPC feedback at the current state): K_0 = -L_0^{-T} Z_0, unpadded.
  RiccatiFactor& f0 = factors_[0];
  K_padded_.noalias() = f0.Linv.transpose() * f0.Zt.transpose();
  f0.K.leftCols(n_) = -K_padded_.topLeftCorner(n_, n_);
  f0.K.rightCols(n_) = -K_padded_.block(0, np_, n_, n_);
  return -1;
}

void RiccatiRecursion::backwardStep(const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f) const {
  f.Qww_positive_definite = internal::dispatchNv(
      n_, [&](auto nv) { return backwardStepImpl<decltype(nv)::value>(n_, dt_, s, next, f); });
}

void RiccatiRecursion::forward(const Eigen::VectorXd& x0, std::vector<Eigen::VectorXd>& x,
                               std::vector<Eigen::VectorXd>& w, std::vector<Eigen::VectorXd>& costate) {
  const int N = numStages();
  pad(x0, n_, np_, x_cur_);
  x_next_.setZero();
  x[0] = x0;
  internal::dispatchNv(n_, [&](auto nv) {
    for (int i = 0; i < N; ++i) {
      forwardStepImpl<decltype(nv)::value>(n_, dt_, factors_[i], stages_[i], x_cur_, Zx_, w_cur_,
                                           costate_cur_, x_next_);
      w[i] = w_cur_.head(n_);
      unpad(costate_cur_, n_, np_, costate[i]);
      unpad(x_next_, n_, np_, x[i + 1]);
      x_cur_.swap(x_next_);
    }
  });
  costate_cur_ = factors_[N].p;
  costate_cur_.noalias() += factors_[N].P * x_cur_;
  unpad(costate_cur_, n_, np_, costate[N]);
}

}  // namespace kido
