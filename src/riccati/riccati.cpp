#include "kido/riccati/riccati.hpp"

#include <cmath>

namespace kido {

namespace {

// Cholesky factorisation and solves for the n x n Q_ww. Plain loops: at n <= ~40 they beat Eigen's
// blocked LLT and triangular solves, whose set-up dominates at these sizes (profiled with callgrind).
bool choleskyInPlace(Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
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

/// Solves L X = B in place, L in the lower triangle of `factor`.
template <typename Rhs>
void forwardSubstitution(const Eigen::MatrixXd& factor, Rhs& B) {
  const Eigen::Index n = factor.rows();
  for (Eigen::Index c = 0; c < B.cols(); ++c)
    for (Eigen::Index i = 0; i < n; ++i) {
      double s = B(i, c);
      for (Eigen::Index k = 0; k < i; ++k) s -= factor(i, k) * B(k, c);
      B(i, c) = s / factor(i, i);
    }
}

/// Solves L^T X = B in place.
template <typename Rhs>
void backSubstitution(const Eigen::MatrixXd& factor, Rhs& B) {
  const Eigen::Index n = factor.rows();
  for (Eigen::Index c = 0; c < B.cols(); ++c)
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      double s = B(i, c);
      for (Eigen::Index k = i + 1; k < n; ++k) s -= factor(k, i) * B(k, c);
      B(i, c) = s / factor(i, i);
    }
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
      Z(Eigen::MatrixXd::Zero(n, 2 * n)),
      z(Eigen::VectorXd::Zero(n)) {}

RiccatiRecursion::RiccatiRecursion(int n, int num_stages, double dt)
    : n_(n),
      dt_(dt),
      stages_(num_stages, LQStage(n)),
      factors_(num_stages + 1, RiccatiFactor(n)),
      H_N_(Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      h_N_(Eigen::VectorXd::Zero(2 * n)) {}

int RiccatiRecursion::backward() {
  const int N = numStages();
  factors_[N].P = H_N_;
  factors_[N].p = h_N_;
  for (int i = N - 1; i >= 0; --i) {
    backwardStep(stages_[i], factors_[i + 1], factors_[i]);
    if (!factors_[i].Qww_positive_definite) return i;
  }
  return -1;
}

void RiccatiRecursion::backwardStep(const LQStage& s, const RiccatiFactor& next, RiccatiFactor& f) const {
  const int n = n_;
  const double dt = dt_;
  const auto Pqq = next.P.topLeftCorner(n, n);
  const auto Pqv = next.P.topRightCorner(n, n);
  const auto Pvq = next.P.bottomLeftCorner(n, n);
  const auto Pvv = next.P.bottomRightCorner(n, n);

  // c = P b + p: the affine part of the next value function seen through the dynamics.
  f.c.noalias() = next.P * s.b;
  f.c += next.p;
  const auto cq = f.c.head(n);
  const auto cv = f.c.tail(n);

  // Q_xx = H_xx + A^T P A, with A^T P A written in blocks (no products with A).
  f.Qxx = s.H.topLeftCorner(2 * n, 2 * n);
  f.Qxx.topLeftCorner(n, n) += Pqq;
  f.Qxx.topRightCorner(n, n) += dt * Pqq + Pqv;
  f.Qxx.bottomLeftCorner(n, n) += dt * Pqq + Pvq;
  f.Qxx.bottomRightCorner(n, n) += (dt * dt) * Pqq + dt * (Pqv + Pvq) + Pvv;
  // Q_xw = H_xw + A^T P B = H_xw + [Δτ P_qv; Δτ² P_qv + Δτ P_vv].
  f.Qxw = s.H.topRightCorner(2 * n, n);
  f.Qxw.topRows(n) += dt * Pqv;
  f.Qxw.bottomRows(n) += (dt * dt) * Pqv + dt * Pvv;
  // Q_ww = H_ww + B^T P B = H_ww + Δτ² P_vv.
  f.Qww = s.H.bottomRightCorner(n, n);
  f.Qww += (dt * dt) * Pvv;
  // q_x = h_x + A^T c, q_w = h_w + B^T c.
  f.qx = s.h.head(2 * n);
  f.qx.head(n) += cq;
  f.qx.tail(n) += dt * cq + cv;
  f.qw = s.h.tail(n);
  f.qw += dt * cv;

  // With Q_ww = L L^T and Z = L^{-1} Q_wx, z = L^{-1} q_w: P = Q_xx - Z^T Z (a symmetric rank-n update,
  // half the work of Q_xx + Q_xw K), p = q_x - Z^T z, K = -L^{-T} Z, k = -L^{-T} z.
  f.Qww_positive_definite = choleskyInPlace(f.Qww);
  if (!f.Qww_positive_definite) return;
  f.Z = f.Qxw.transpose();
  forwardSubstitution(f.Qww, f.Z);
  f.z = f.qw;
  forwardSubstitution(f.Qww, f.z);
  for (int j = 0; j < 2 * n; ++j)
    for (int i = j; i < 2 * n; ++i) f.P(i, j) = f.P(j, i) = f.Qxx(i, j) - f.Z.col(i).dot(f.Z.col(j));
  f.p = f.qx;
  f.p.noalias() -= f.Z.transpose() * f.z;
  f.K = -f.Z;
  backSubstitution(f.Qww, f.K);
  f.k = -f.z;
  backSubstitution(f.Qww, f.k);
}

void RiccatiRecursion::forward(const Eigen::VectorXd& x0, std::vector<Eigen::VectorXd>& x,
                               std::vector<Eigen::VectorXd>& w, std::vector<Eigen::VectorXd>& costate) const {
  const int n = n_;
  const int N = numStages();
  x[0] = x0;
  for (int i = 0; i < N; ++i) {
    const RiccatiFactor& f = factors_[i];
    w[i] = f.k;
    w[i].noalias() += f.K * x[i];
    costate[i] = f.p;
    costate[i].noalias() += f.P * x[i];
    // x_{i+1} = A x_i + B w_i + b_i
    x[i + 1].head(n) = x[i].head(n) + dt_ * x[i].tail(n) + stages_[i].b.head(n);
    x[i + 1].tail(n) = x[i].tail(n) + dt_ * w[i] + stages_[i].b.tail(n);
  }
  costate[N] = factors_[N].p;
  costate[N].noalias() += factors_[N].P * x[N];
}

}  // namespace kido
