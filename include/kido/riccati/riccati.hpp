#pragma once
// Riccati recursion on the condensed Newton system (after (19)-(24)): an LQR subproblem with state
// x_i = (Δq_i, Δv_i) in R^{2n}, control w_i = Δa_i in R^n and the forward-Euler dynamics (18)
//   x_{i+1} = A x_i + B w_i + b_i,   A = [[I, Δτ I], [0, I]],   B = [[0], [Δτ I]],
// the paper's A_i, B_i for a Euclidean tangent space. Every product with A and B is written out as sums
// and scalings of the blocks of P (Section III-C), so a stage costs one n x n Cholesky and a few n x n
// products. Independent of robots: the stages are filled by the KKT condensing.

#include <Eigen/Core>
#include <vector>

namespace kido {

/// One stage of the LQ subproblem: 0.5 z^T H z + h^T z with z = (x, w), and the dynamics offset b.
struct LQStage {
  explicit LQStage(int n);
  Eigen::MatrixXd H;  ///< 3n x 3n, blocks over (Δq, Δv, Δa)
  Eigen::VectorXd h;  ///< 3n
  Eigen::VectorXd b;  ///< 2n, residual of (4)
};

/// Workspace and result of one backward step.
struct RiccatiFactor {
  explicit RiccatiFactor(int n);
  Eigen::MatrixXd P;         ///< 2n x 2n value-function Hessian
  Eigen::VectorXd p;         ///< 2n value-function gradient
  Eigen::MatrixXd K;         ///< n x 2n feedback gain w = K x + k; formed for stage 0 only (see z, Z)
  Eigen::VectorXd k;         ///< n
  Eigen::MatrixXd Qxx, Qxw;  ///< 2n x 2n, 2n x n
  Eigen::VectorXd qx, qw, c;
  Eigen::MatrixXd Qww;  ///< Q_ww, then its Cholesky factor L in the lower triangle
  bool Qww_positive_definite = false;
  Eigen::MatrixXd Linv;  ///< L^{-1}
  Eigen::MatrixXd Z;     ///< L^{-1} Q_wx, n x 2n
  Eigen::VectorXd z;     ///< L^{-1} q_w
};

class RiccatiRecursion {
 public:
  RiccatiRecursion(int n, int num_stages, double dt);

  int dimension() const { return n_; }
  int numStages() const { return static_cast<int>(stages_.size()); }
  double timeStep() const { return dt_; }
  LQStage& stage(int i) { return stages_[i]; }
  const LQStage& stage(int i) const { return stages_[i]; }
  /// Terminal quadratic 0.5 x^T H_N x + h_N^T x.
  Eigen::MatrixXd& terminalHessian() { return H_N_; }
  Eigen::VectorXd& terminalGradient() { return h_N_; }

  /// Backward pass. Returns the first stage whose Q_ww is not positive definite, or -1 on success.
  int backward();
  /// Forward pass from x_0: fills x_i (i = 0..N), w_i (i < N) and the costates π_i = P_i x_i + p_i, which
  /// are the new multipliers (λ_i, γ_i) of (3)/(4) for a Euclidean tangent space.
  void forward(const Eigen::VectorXd& x0, std::vector<Eigen::VectorXd>& x, std::vector<Eigen::VectorXd>& w,
               std::vector<Eigen::VectorXd>& costate);
  const RiccatiFactor& factor(int i) const { return factors_[i]; }

 private:
  void backwardStep(const LQStage& stage, const RiccatiFactor& next, RiccatiFactor& out) const;
  int n_;
  double dt_;
  std::vector<LQStage> stages_;
  std::vector<RiccatiFactor> factors_;  // N + 1, the last one holds the terminal value function
  Eigen::MatrixXd H_N_;
  Eigen::VectorXd h_N_;
  Eigen::VectorXd forward_scratch_;  // Z_i x_i of the forward pass
};

}  // namespace kido
