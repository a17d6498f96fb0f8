#pragma once
// Riccati recursion on the condensed Newton system (after (19)-(24)): an LQR subproblem with state
// x_i = (Δq_i, Δv_i) in R^{2n}, control w_i = Δa_i in R^n and the forward-Euler dynamics (18)
//   x_{i+1} = A x_i + B w_i + b_i,   A = [[I, Δτ I], [0, I]],   B = [[0], [Δτ I]],
// the paper's A_i, B_i for a Euclidean tangent space. Every product with A and B is written out as sums
// and scalings of the blocks of P (Section III-C), so a stage costs one n x n Cholesky and a few n x n
// products. Independent of robots: the stages are filled by the KKT condensing.
//
// Padded layout: every matrix and vector here is made of n x n blocks (n-segments) placed at multiples of a
// stride np >= n, with zeros in between. np is n rounded up to whole SIMD packets for the sizes kido
// compiles kernels for (AVX: 7 -> 8, 14 -> 16; SSE2: 7 -> 8), n otherwise: then each block column is whole
// packets and the products vectorise fully. The accessors below give the n x n blocks; the padding must stay
// zero.

#include <Eigen/Core>
#include <vector>

namespace kido {

/// The block stride np of the padded layout for nv = n.
int riccatiBlockStride(int n);

/// One stage of the LQ subproblem: 0.5 z^T H z + h^T z with z = (x, w), and the dynamics offset b. H is
/// symmetric and only its upper blocks (r <= c) are read.
struct LQStage {
  explicit LQStage(int n);
  int n, np;          ///< dimension and block stride
  Eigen::MatrixXd H;  ///< 3np x 3np, blocks over (Δq, Δv, Δa)
  Eigen::VectorXd h;  ///< 3np
  Eigen::VectorXd b;  ///< 2np, residual of (4)
  /// Segment r in {0: q, 1: v} of b. (The condensing writes H and h through fixed-size views.)
  auto offsetSegment(int r) { return b.segment(r * np, n); }
};

/// The terminal cost 0.5 x^T H x + h^T x of the LQ subproblem, in the padded layout.
struct LQTerminal {
  explicit LQTerminal(int n);
  int n, np;
  Eigen::MatrixXd H;  ///< 2np x 2np
  Eigen::VectorXd h;  ///< 2np
  auto hessianBlock(int r, int c) { return H.block(r * np, c * np, n, n); }
  auto gradientSegment(int r) { return h.segment(r * np, n); }
};

/// Workspace and result of one backward step (padded layout, except K).
struct RiccatiFactor {
  explicit RiccatiFactor(int n);
  Eigen::MatrixXd P;  ///< 2np x 2np value-function Hessian
  Eigen::VectorXd p;  ///< 2np value-function gradient
  Eigen::MatrixXd K;  ///< n x 2n feedback gain w = K x + k, not padded; formed for stage 0 only
  Eigen::VectorXd k;  ///< np
  bool Qww_positive_definite = false;
  Eigen::MatrixXd Linv;  ///< L^{-1}
  Eigen::MatrixXd Zt;    ///< Z^T = Q_xw L^{-T}, 2np x np (Z = L^{-1} Q_wx)
  Eigen::VectorXd z;     ///< L^{-1} q_w
};

/// What one backward step needs only while it runs (the step is serial: one workspace for all stages).
struct RiccatiWorkspace {
  explicit RiccatiWorkspace(int n);
  Eigen::MatrixXd Qxw;  ///< 2np x np
  Eigen::MatrixXd Qww;  ///< Q_ww (identity in the padding), then its Cholesky factor L in the lower triangle
  Eigen::VectorXd qw, c;
};

class RiccatiRecursion {
 public:
  RiccatiRecursion(int n, int num_stages, double dt);

  int dimension() const { return n_; }
  int numStages() const { return static_cast<int>(stages_.size()); }
  double timeStep() const { return dt_; }
  LQStage& stage(int i) { return stages_[i]; }
  const LQStage& stage(int i) const { return stages_[i]; }
  LQTerminal& terminal() { return terminal_; }

  /// Backward pass. Returns the first stage whose Q_ww is not positive definite, or -1 on success.
  int backward();
  /// Forward pass from x_0 = (x_q, x_v) (size 2n): the states x_i = (x_q[i], x_v[i]) (i = 0..N), the controls
  /// w_i (i < N) and the costates π_i = P_i x_i + p_i = (costate_q[i], costate_v[i]), which are the new
  /// multipliers (λ_i, γ_i) of (3)/(4) for a Euclidean tangent space. The outputs are plain n-vectors.
  void forward(const Eigen::VectorXd& x0, std::vector<Eigen::VectorXd>& x_q,
               std::vector<Eigen::VectorXd>& x_v, std::vector<Eigen::VectorXd>& w,
               std::vector<Eigen::VectorXd>& costate_q, std::vector<Eigen::VectorXd>& costate_v);
  const RiccatiFactor& factor(int i) const { return factors_[i]; }

 private:
  void backwardStep(const LQStage& stage, const RiccatiFactor& next, RiccatiFactor& out);
  int n_, np_;
  double dt_;
  std::vector<LQStage> stages_;
  std::vector<RiccatiFactor> factors_;  // N + 1, the last one holds the terminal value function
  LQTerminal terminal_;
  RiccatiWorkspace work_;
  // Forward-pass scratch (padded): the current and next state, Z_i x_i, w_i, π_i.
  Eigen::VectorXd x_cur_, x_next_, Zx_, w_cur_, costate_cur_;
  Eigen::MatrixXd K_padded_;  // np x 2np, K_0 before it is unpadded
};

}  // namespace kido
