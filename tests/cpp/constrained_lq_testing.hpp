#pragma once
// Random equality-constrained LQ problems for the ConstrainedRiccati tests (test_constrained_riccati and the
// allocation test), their explicit dynamics matrices, and the dense KKT reference of the whole problem.

#include <random>
#include <vector>

#include "kido/riccati/constrained_riccati.hpp"

namespace kido_test {

using LQMatrix = Eigen::MatrixXd;
using LQVector = Eigen::VectorXd;

/// Which random LQ problem: sizes, and the cost on the forces.
struct LQSpec {
  int n = 7;
  int nb = 0;
  double dt = 0.05;
  std::vector<kido::ConstrainedStageSize> sizes;  ///< (nf_i, c_i), N = sizes.size()
  /// Zero Hessian rows/columns for the forces (Q_ww singular): needs c_i >= nf_i so that the constrained
  /// problem stays strictly convex (random D_w then has force columns of full column rank).
  bool singular_force_cost = false;
};

/// The first N entries of a repeated pattern of stage sizes.
inline std::vector<kido::ConstrainedStageSize> cycleSizes(
    const std::vector<kido::ConstrainedStageSize>& pattern, int N) {
  std::vector<kido::ConstrainedStageSize> sizes;
  for (int i = 0; i < N; ++i) sizes.push_back(pattern[i % pattern.size()]);
  return sizes;
}

/// K⁻¹ B by Gaussian elimination with partial pivoting, unblocked: rank-1 updates and triangular solves with
/// one right-hand side at a time, never Eigen's blocked GEMM kernels. Those pack their operands into buffers
/// aligned to EIGEN_MAX_ALIGN_BYTES, 16 here (kido pins it for the pinocchio wheels), but store them with
/// 32-byte aligned AVX instructions: a buffer on the heap (over EIGEN_STACK_ALLOCATION_LIMIT = 128 KB, as for
/// the ~1000-unknown reference systems here, or any buffer of Eigen's OpenMP-parallel GEMM) faults about
/// every other time. (gcc aligns alloca to 32 bytes under AVX: kido's small products keep theirs on the
/// stack.)
inline LQMatrix denseSolve(LQMatrix K, LQMatrix B) {
  const Eigen::Index size = K.rows();
  for (Eigen::Index k = 0; k < size; ++k) {
    Eigen::Index pivot;
    K.col(k).tail(size - k).cwiseAbs().maxCoeff(&pivot);
    K.row(k).swap(K.row(k + pivot));
    B.row(k).swap(B.row(k + pivot));
    const Eigen::Index rest = size - k - 1;
    K.col(k).tail(rest) /= K(k, k);
    K.bottomRightCorner(rest, rest).noalias() -= K.col(k).tail(rest) * K.row(k).tail(rest);
    B.bottomRows(rest).noalias() -= K.col(k).tail(rest) * B.row(k);
  }
  for (Eigen::Index j = 0; j < B.cols(); ++j) K.triangularView<Eigen::Upper>().solveInPlace(B.col(j));
  return B;
}

/// Entries uniform in [-1, 1].
inline LQMatrix randomMatrix(std::mt19937& rng, int rows, int cols) {
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  LQMatrix M(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) M(i, j) = dist(rng);
  return M;
}

/// A symmetric positive definite matrix with eigenvalues in about [0.1, 3].
inline LQMatrix randomSpd(std::mt19937& rng, int size) {
  const LQMatrix R = randomMatrix(rng, size, size);
  // A coefficient-wise product, not Eigen's GEMM: see denseSolve().
  return R.transpose().lazyProduct(R) / size + 0.1 * LQMatrix::Identity(size, size);
}

struct RandomLQ {
  LQSpec spec;
  std::vector<kido::ConstrainedLQStage> stages;
  kido::ConstrainedLQTerminal terminal;
  LQVector x0;
  explicit RandomLQ(const LQSpec& s) : spec(s), terminal(s.n) {}
  int N() const { return static_cast<int>(stages.size()); }
};

inline RandomLQ randomLQ(const LQSpec& spec, std::mt19937& rng) {
  RandomLQ lq(spec);
  const int n = spec.n, nx = 2 * n;
  for (const auto& size : spec.sizes) {
    kido::ConstrainedLQStage s(n, spec.nb, size);
    const int m = s.controlDimension(), nz = nx + m;
    s.H = randomSpd(rng, nz);
    if (spec.singular_force_cost) {
      s.H.middleRows(nx + n, size.nf).setZero();
      s.H.middleCols(nx + n, size.nf).setZero();
    }
    s.h = randomMatrix(rng, nz, 1);
    s.b = 0.1 * randomMatrix(rng, nx, 1);
    s.Dx = randomMatrix(rng, size.c, nx);
    s.Dw = randomMatrix(rng, size.c, m);
    s.d = randomMatrix(rng, size.c, 1);
    s.G = LQMatrix::Identity(spec.nb, spec.nb) + 0.3 * randomMatrix(rng, spec.nb, spec.nb);
    s.F = spec.dt * (LQMatrix::Identity(spec.nb, spec.nb) + 0.3 * randomMatrix(rng, spec.nb, spec.nb));
    lq.stages.push_back(s);
  }
  lq.terminal.H = randomSpd(rng, nx);
  lq.terminal.h = randomMatrix(rng, nx, 1);
  lq.x0 = randomMatrix(rng, nx, 1);
  return lq;
}

/// A solver sized for lq (options as given) with lq's data copied in.
inline kido::ConstrainedRiccati makeSolver(const RandomLQ& lq,
                                           const kido::ConstrainedRiccatiOptions& options = {}) {
  kido::ConstrainedRiccati solver(lq.spec.n, lq.spec.nb, lq.spec.dt, lq.spec.sizes, options);
  for (int i = 0; i < lq.N(); ++i) solver.stage(i) = lq.stages[i];
  solver.terminal() = lq.terminal;
  return solver;
}

/// A_i = [[blockdiag(G, I), blockdiag(F, Δτ I)], [0, I]], explicitly.
inline LQMatrix stateMatrix(const kido::ConstrainedLQStage& s, double dt) {
  const int n = s.n, nb = s.nb;
  LQMatrix A = LQMatrix::Identity(2 * n, 2 * n);
  A.block(0, n, n, n).diagonal().setConstant(dt);
  A.topLeftCorner(nb, nb) = s.G;
  A.block(0, n, nb, nb) = s.F;
  return A;
}

/// B_i = [[0, 0], [Δτ I, 0]], explicitly.
inline LQMatrix controlMatrix(const kido::ConstrainedLQStage& s, double dt) {
  LQMatrix B = LQMatrix::Zero(2 * s.n, s.controlDimension());
  B.bottomLeftCorner(s.n, s.n).diagonal().setConstant(dt);
  return B;
}

/// Offsets of the unknowns of the whole LQ problem: x_0..x_N, w_0..w_{N-1}, then the multipliers
/// π_0..π_N, μ_0..μ_{N-1}.
struct DenseLayout {
  std::vector<int> x, w, pi, mu;
  int primal = 0, size = 0;
  explicit DenseLayout(const RandomLQ& lq) {
    const int nx = 2 * lq.spec.n, N = lq.N();
    for (int i = 0; i <= N; ++i) x.push_back(size), size += nx;
    for (int i = 0; i < N; ++i) w.push_back(size), size += lq.stages[i].controlDimension();
    primal = size;
    for (int i = 0; i <= N; ++i) pi.push_back(size), size += nx;
    for (int i = 0; i < N; ++i) mu.push_back(size), size += lq.stages[i].c;
  }
};

/// The KKT system of the Lagrangian of the header comment, [[H, Cᵀ], [C, -Δ]] [z; λ] = -[h; c]: the rows of
/// λ = (π, μ) are x̄_0 - x_0, A_i x_i + B_i w_i + b_i - x_{i+1} and D_x x_i + D_w w_i + d_i (minus δ μ_i).
inline void denseKkt(const RandomLQ& lq, double delta, LQMatrix& K, LQVector& rhs) {
  const DenseLayout at(lq);
  const int nx = 2 * lq.spec.n, N = lq.N();
  K = LQMatrix::Zero(at.size, at.size);
  rhs = LQVector::Zero(at.size);
  auto symmetric = [&](int r, int c, const LQMatrix& M) {  // constraint block and its transpose
    K.block(r, c, M.rows(), M.cols()) += M;
    K.block(c, r, M.cols(), M.rows()) += M.transpose();
  };
  symmetric(at.pi[0], at.x[0], -LQMatrix::Identity(nx, nx));
  rhs.segment(at.pi[0], nx) = -lq.x0;
  for (int i = 0; i < N; ++i) {
    const auto& s = lq.stages[i];
    const int m = s.controlDimension();
    K.block(at.x[i], at.x[i], nx, nx) = s.H.topLeftCorner(nx, nx);
    K.block(at.x[i], at.w[i], nx, m) = s.H.topRightCorner(nx, m);
    K.block(at.w[i], at.x[i], m, nx) = s.H.bottomLeftCorner(m, nx);
    K.block(at.w[i], at.w[i], m, m) = s.H.bottomRightCorner(m, m);
    rhs.segment(at.x[i], nx) = -s.h.head(nx);
    rhs.segment(at.w[i], m) = -s.h.tail(m);
    symmetric(at.pi[i + 1], at.x[i], stateMatrix(s, lq.spec.dt));
    symmetric(at.pi[i + 1], at.w[i], controlMatrix(s, lq.spec.dt));
    symmetric(at.pi[i + 1], at.x[i + 1], -LQMatrix::Identity(nx, nx));
    rhs.segment(at.pi[i + 1], nx) = -s.b;
    symmetric(at.mu[i], at.x[i], s.Dx);
    symmetric(at.mu[i], at.w[i], s.Dw);
    K.block(at.mu[i], at.mu[i], s.c, s.c) = -delta * LQMatrix::Identity(s.c, s.c);
    rhs.segment(at.mu[i], s.c) = -s.d;
  }
  K.block(at.x[N], at.x[N], nx, nx) = lq.terminal.H;
  rhs.segment(at.x[N], nx) = -lq.terminal.h;
}

/// The recursion's solution (after forward()) in the dense layout.
inline LQVector stacked(const RandomLQ& lq, const kido::ConstrainedRiccati& r) {
  const DenseLayout at(lq);
  LQVector z(at.size);
  for (int i = 0; i <= lq.N(); ++i) {
    z.segment(at.x[i], 2 * lq.spec.n) = r.state(i);
    z.segment(at.pi[i], 2 * lq.spec.n) = r.costate(i);
    if (i == lq.N()) break;
    z.segment(at.w[i], r.control(i).size()) = r.control(i);
    z.segment(at.mu[i], r.multiplier(i).size()) = r.multiplier(i);
  }
  return z;
}

}  // namespace kido_test
