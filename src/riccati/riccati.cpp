#include "kido/riccati/riccati.hpp"

#include <cmath>

#include "../internal/fixed_size.hpp"

namespace kido {

namespace {

using internal::ConstMapMatrix;
using internal::MapMatrix;
using internal::product;
using internal::times;

// Cholesky factorisation Q_ww = L L^T in place (lower triangle), then Linv = L^{-1} by forward substitution
// on the identity (column c of L^{-1} is zero above row c). Plain loops: with a compile-time size they are
// fully unrolled, and at run-time sizes <= ~40 they beat Eigen's blocked LLT, whose set-up dominates. The
// n reciprocals of L's diagonal (kept on Linv's diagonal) replace every other division.
template <typename M, typename Out>
bool choleskyInverse(M& A, Out& Linv, Eigen::Index n) {
  Linv.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
    if (!(d > 0)) return false;  // also catches NaN
    const double ljj = std::sqrt(d), inv = 1.0 / ljj;
    A(j, j) = ljj;
    Linv(j, j) = inv;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= A(i, k) * A(j, k);
      A(i, j) = s * inv;
    }
  }
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index i = c + 1; i < n; ++i) {
      double s = 0;
      for (Eigen::Index k = c; k < i; ++k) s -= A(i, k) * Linv(k, c);
      Linv(i, c) = s * Linv(i, i);
    }
  }
  return true;
}

/// One backward step; NV is nv at compile time or Eigen::Dynamic, NP = padded(NV) the block stride.
/// Reads only the upper blocks (r <= c) of the stage Hessian. Returns false if Q_ww is not positive definite.
template <int NV>
bool backwardStepImpl(int nv, double dt, const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f,
                      RiccatiWorkspace& work) {
  constexpr int NP = internal::padded(NV);
  const int n = NV == Eigen::Dynamic ? nv : NV;  // compile-time constants where they can be: loops unroll
  const int np = NP == Eigen::Dynamic ? nv : NP;
  constexpr int NX = times(2, NP), NZ = times(3, NP);
  const ConstMapMatrix<NX, NX> Pn(next.P.data(), 2 * np, 2 * np);
  const ConstMapMatrix<NX, 1> pn(next.p.data(), 2 * np);
  const ConstMapMatrix<NZ, NZ> H(s.H.data(), 3 * np, 3 * np);
  const ConstMapMatrix<NZ, 1> h(s.h.data(), 3 * np);
  const ConstMapMatrix<NX, 1> b(s.b.data(), 2 * np);
  MapMatrix<NX, NX> P(f.P.data(), 2 * np, 2 * np);
  MapMatrix<NX, 1> p(f.p.data(), 2 * np), c(work.c.data(), 2 * np);
  MapMatrix<NX, NP> Qxw(work.Qxw.data(), 2 * np, np), Zt(f.Zt.data(), 2 * np, np);
  MapMatrix<NP, NP> Qww(work.Qww.data(), np, np), Linv(f.Linv.data(), np, np);
  MapMatrix<NP, 1> k(f.k.data(), np), qw(work.qw.data(), np), z(f.z.data(), np);
  auto block = [np](auto& M, int r, int col) { return M.template block<NP, NP>(r * np, col * np, np, np); };
  const auto Pqq = block(Pn, 0, 0), Pqv = block(Pn, 0, 1), Pvq = block(Pn, 1, 0), Pvv = block(Pn, 1, 1);

  // c = P b + p: the affine part of the next value function seen through the dynamics.
  c.noalias() = product<NV>(Pn, b);
  c += pn;
  const auto cq = c.template segment<NP>(0, np), cv = c.template segment<NP>(np, np);

  // Q_xx = H_xx + A^T P A, with A^T P A written in blocks (no products with A), formed in P's storage:
  // P = Q_xx - Z^T Z below. Q_xx is symmetric: its (v, q) block is not formed.
  block(P, 0, 0) = block(H, 0, 0) + Pqq;
  block(P, 0, 1) = block(H, 0, 1) + dt * Pqq + Pqv;
  block(P, 1, 1) = block(H, 1, 1) + (dt * dt) * Pqq + dt * (Pqv + Pvq) + Pvv;
  // Q_xw = H_xw + A^T P B = H_xw + [Δτ P_qv; Δτ² P_qv + Δτ P_vv].
  block(Qxw, 0, 0) = block(H, 0, 2) + dt * Pqv;
  block(Qxw, 1, 0) = block(H, 1, 2) + (dt * dt) * Pqv + dt * Pvv;
  // Q_ww = H_ww + B^T P B = H_ww + Δτ² P_vv, with the identity in the padding: the factorisation and the
  // inverse then keep the padding of every product zero.
  Qww = block(H, 2, 2) + (dt * dt) * Pvv;
  for (int j = n; j < np; ++j) Qww(j, j) = 1.0;
  // q_x = h_x + A^T c (in p's storage), q_w = h_w + B^T c.
  p = h.template segment<NX>(0, 2 * np);
  p.template segment<NP>(0, np) += cq;
  p.template segment<NP>(np, np) += dt * cq + cv;
  qw = h.template segment<NP>(2 * np, np) + dt * cv;

  // With Q_ww = L L^T and Z = L^{-1} Q_wx, z = L^{-1} q_w: P = Q_xx - Z^T Z (a symmetric rank-n update,
  // half the work of Q_xx + Q_xw K), p = q_x - Z^T z, k = -L^{-T} z. The gain K = -L^{-T} Z is not formed:
  // the forward pass applies it as -L^{-T} (Z x), two matrix-vector products instead of a matrix product.
  // Z is kept transposed, Z^T = Q_xw L^{-T}, so that Z^T Z runs down its contiguous columns.
  // L^{-1} explicitly: then every solve is a fixed-size matrix product (vectorised), not a substitution.
  if (!choleskyInverse(Qww, Linv, np)) return false;
  z.noalias() = Linv * qw;
  if constexpr (NV == Eigen::Dynamic) {
    // Large robots: triangular and symmetric rank-n products (half the flops of the full ones).
    Zt.noalias() = Qxw * Linv.transpose().template triangularView<Eigen::Upper>();
    P.template selfadjointView<Eigen::Upper>().rankUpdate(Zt, -1.0);
    P.template triangularView<Eigen::StrictlyLower>() = P.transpose();
  } else {
    Zt.noalias() = product<NV>(Qxw, Linv.transpose());
    const auto Ztq = Zt.template topRows<NP>(np), Ztv = Zt.template bottomRows<NP>(np);
    block(P, 0, 0).noalias() -= product<NV>(Ztq, Ztq.transpose());
    block(P, 0, 1).noalias() -= product<NV>(Ztq, Ztv.transpose());
    block(P, 1, 1).noalias() -= product<NV>(Ztv, Ztv.transpose());
    block(P, 1, 0) = block(P, 0, 1).transpose();
  }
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

/// A plain 2n-vector (two n-segments) in the padded layout.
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
  Linv = Eigen::MatrixXd::Zero(np, np);
  Zt = Eigen::MatrixXd::Zero(2 * np, np);
  z = Eigen::VectorXd::Zero(np);
}

RiccatiWorkspace::RiccatiWorkspace(int n) {
  const int np = riccatiBlockStride(n);
  Qxw = Eigen::MatrixXd::Zero(2 * np, np);
  Qww = Eigen::MatrixXd::Zero(np, np);
  qw = Eigen::VectorXd::Zero(np);
  c = Eigen::VectorXd::Zero(2 * np);
}

RiccatiRecursion::RiccatiRecursion(int n, int num_stages, double dt)
    : n_(n),
      np_(riccatiBlockStride(n)),
      dt_(dt),
      stages_(num_stages, LQStage(n)),
      factors_(num_stages + 1, RiccatiFactor(n)),
      terminal_(n),
      work_(n),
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

void RiccatiRecursion::backwardStep(const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f) {
  f.Qww_positive_definite = internal::dispatchNv(
      n_, [&](auto nv) { return backwardStepImpl<decltype(nv)::value>(n_, dt_, s, next, f, work_); });
}

void RiccatiRecursion::forward(const Eigen::VectorXd& x0, std::vector<Eigen::VectorXd>& x_q,
                               std::vector<Eigen::VectorXd>& x_v, std::vector<Eigen::VectorXd>& w,
                               std::vector<Eigen::VectorXd>& costate_q,
                               std::vector<Eigen::VectorXd>& costate_v) {
  const int N = numStages();
  pad(x0, n_, np_, x_cur_);  // every step then writes all of x_next_, padding included
  // The state and costate of stage i, unpadded.
  auto store = [&](int i, const Eigen::VectorXd& x, const Eigen::VectorXd& costate) {
    x_q[i] = x.head(n_);
    x_v[i] = x.segment(np_, n_);
    costate_q[i] = costate.head(n_);
    costate_v[i] = costate.segment(np_, n_);
  };
  internal::dispatchNv(n_, [&](auto nv) {
    for (int i = 0; i < N; ++i) {
      forwardStepImpl<decltype(nv)::value>(n_, dt_, factors_[i], stages_[i], x_cur_, Zx_, w_cur_,
                                           costate_cur_, x_next_);
      w[i] = w_cur_.head(n_);
      store(i, x_cur_, costate_cur_);
      x_cur_.swap(x_next_);
    }
  });
  costate_cur_ = factors_[N].p;
  costate_cur_.noalias() += factors_[N].P * x_cur_;
  store(N, x_cur_, costate_cur_);
}

}  // namespace kido
