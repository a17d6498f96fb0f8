#pragma once
// Riccati recursion on the condensed Newton system of a floating-base robot with contacts (issue 10): the LQ
// subproblem left after the condensing (19)-(24), with the condensed equalities C̃ of (23)/(24) kept as
// stage constraints:
//   min  Σ_{i<N} ½ z_iᵀ H_i z_i + h_iᵀ z_i + ½ x_Nᵀ H_N x_N + h_Nᵀ x_N,    z_i = (x_i, w_i),
//   s.t. x_0 = x̄_0,   x_{i+1} = A_i x_i + B_i w_i + b_i,   D_{x,i} x_i + D_{w,i} w_i + d_i = 0,
// with the state x = (Δq, Δv) in R^{2n}, the control w_i = (Δa, Δf_i) in R^{m_i}, m_i = n + nf_i, and c_i
// equalities at stage i. nf_i and c_i (contacts switching along the horizon) are fixed at construction.
//
// Structure (the forward Euler (4) on the configuration manifold, linearised):
//   A_i = [[A_qq, A_qv], [0, I]],  A_qq = blockdiag(G_i, I),  A_qv = blockdiag(F_i, Δτ I),
//   B_i w = (0, Δτ Δa),
// G_i, F_i dense nb x nb (nb = 6 for a free-flyer base: the Jacobians of the manifold difference; nb = 0 for
// a fixed base, where A and B are RiccatiRecursion's). Every product with A and B is written out on the
// blocks of P plus corrections on the first nb rows/columns; B is never formed.
//
// Multipliers (sign convention, checked against a dense KKT solve in test_constrained_riccati): the costates
// π_i and the equality multipliers μ_i are those of the Lagrangian
//   Σ ℓ_i + ℓ_N + Σ π_{i+1}ᵀ(A_i x_i + B_i w_i + b_i - x_{i+1}) + Σ μ_iᵀ(D_x x_i + D_w w_i + d_i)
//   + π_0ᵀ(x̄_0 - x_0),
// so that π_i = P_i x_i + p_i. With the dual regularisation δ > 0 the stage equalities are solved as
// D_x x + D_w w + d = δ μ (the -δI block of the stage KKT system): a perturbation of size δ|μ|.
//
// Unlike RiccatiRecursion: no padded layout and no compile-time sizes (the control size changes per stage).
// Nothing is allocated after construction: Eigen's blocked kernels keep their packing buffers on the stack
// while they stay under 128 KB (every product dimension below ~120; test_allocation runs n = 40 with
// m + c = 94). The recursion is serial; each stage keeps what the forward pass needs (P_i, p_i and the
// affine laws of w_i, μ_i, as matrices or as the factors that give them), the rest of a step lives in one
// shared workspace.

#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

namespace kido {

/// The sizes of one stage: nf contact-force components and c equality constraints.
struct ConstrainedStageSize {
  int nf = 0;
  int c = 0;
};

/// One stage of the LQ subproblem. Sizes are fixed: assign only same-size data. H is symmetric and only its
/// upper triangle (row <= column) is read.
struct ConstrainedLQStage {
  ConstrainedLQStage(int n, int nb, ConstrainedStageSize size);
  int n, nb, nf, c;
  int controlDimension() const { return n + nf; }
  Eigen::MatrixXd H;   ///< (2n + m) x (2n + m) over (Δq, Δv, Δa, Δf)
  Eigen::VectorXd h;   ///< 2n + m
  Eigen::VectorXd b;   ///< 2n, offset of the dynamics
  Eigen::MatrixXd Dx;  ///< c x 2n
  Eigen::MatrixXd Dw;  ///< c x m
  Eigen::VectorXd d;   ///< c
  /// nb x nb, the dense top-left blocks of A_qq (the rest of A_qq is I) and of A_qv (the rest is Δτ I). The
  /// solver's stages start as a vector space, G = I and F = Δτ I.
  Eigen::MatrixXd G, F;
};

/// The terminal cost ½ xᵀ H x + hᵀ x; only the upper triangle of H is read.
struct ConstrainedLQTerminal {
  explicit ConstrainedLQTerminal(int n);
  Eigen::MatrixXd H;  ///< 2n x 2n
  Eigen::VectorXd h;  ///< 2n
};

/// How a stage's KKT system was solved, or why it could not be.
enum class StageSolveStatus {
  not_solved,  ///< not reached (a later stage failed) or backward() not called
  schur,       ///< Q_ww Cholesky + Schur complement of the constraints (Cholesky)
  kkt_lu,      ///< LU with partial pivoting of the whole stage KKT matrix
  singular,    ///< the stage KKT matrix is singular (e.g. rank-deficient D_w and δ = 0)
  not_convex,  ///< Q_ww is not positive definite on the null space of D_w (detected: an odd number of
               ///< negative directions, from the sign of the KKT determinant)
  not_finite   ///< NaN or infinity in the stage data or the result
};
const char* toString(StageSolveStatus status);

/// Measured (callgrind, backward + forward per stage, n = 18, nb = 6, N = 20, nf = 12): with c = 18 the Schur
/// route runs 361k instructions and the KKT LU 475k; with c = 12, 307k and 422k. So the Schur route is taken
/// wherever it applies, the LU where Q_ww is singular (e.g. no cost on the forces) or ill-conditioned.
enum class StageFactorization {
  automatic,  ///< Schur complement when Q_ww is (well-conditioned) positive definite, else the KKT LU
  kkt_lu      ///< always the LU of the whole stage KKT matrix
};

struct ConstrainedRiccatiOptions {
  /// δ >= 0 of the -δI block. It keeps a stage solvable when D_w loses rank (duplicated contacts, a singular
  /// leg) and costs a residual δ|μ| in the equalities. Measured (n = 18, free-flyer, N = 20, random data with
  /// |μ| ~ 4-7): with full-rank D_w, δ = 1e-9 moves x, w by 1.5e-10 and μ by 3.6e-10 relative to δ = 0 (the
  /// change scales with δ down to 1e-12); with duplicated rows the residual is δ|μ| to 3 digits, and μ's
  /// split between the duplicates is determined to ~eps/δ. δ = 0 with a rank-deficient D_w is reported as
  /// singular.
  double dual_regularization = 1e-9;
  StageFactorization factorization = StageFactorization::automatic;
};

/// What the backward pass leaves for the forward pass at stage i (read-only for users).
///
/// The affine laws w = K_w x + k_w, μ = K_μ x + k_μ are formed explicitly (law) only where they are needed
/// as matrices: at stage 0 (the MPC feedback gain) and on stages solved by the KKT LU. The other stages
/// keep the Schur route's factors and the forward pass applies them to its x_i: forming K_w costs
/// m²(2n + 1) + mc(2n + 1) + c²(2n + 1) multiply-adds per stage (65k of 162k on a quadruped, m = 30, c = 18),
/// applying the factors to one x a few thousand.
struct ConstrainedRiccatiFactor {
  ConstrainedRiccatiFactor(int n, int m, int c);
  int m, c;
  Eigen::MatrixXd P;    ///< 2n x 2n value-function Hessian (symmetric)
  Eigen::VectorXd p;    ///< 2n value-function gradient
  Eigen::MatrixXd law;  ///< (m + c) x (2n + 1) = [K_w k_w; K_μ k_μ], valid where explicit_law
  bool explicit_law = false;
  /// The Schur route's factors (status schur): Linv = L⁻¹ with Q_ww = L Lᵀ (m x m, lower), ZV = L⁻¹ [t D_wᵀ]
  /// = [Z V] (m x (2n + 1 + c), t = -[Q_wx q_w]), Minv = M⁻¹ with S = M Mᵀ (c x c, lower) and
  /// Y = M⁻¹ (Vᵀ Z - r) (c x (2n + 1), r = -[D_x d]). Then μ = M⁻ᵀ Y x̃, w = L⁻ᵀ (Z x̃ - V μ), x̃ = (x, 1).
  Eigen::MatrixXd Linv, ZV, Minv, Y;
  StageSolveStatus status = StageSolveStatus::not_solved;
  auto Kw() const { return law.topLeftCorner(m, law.cols() - 1); }
  auto kw() const { return law.col(law.cols() - 1).head(m); }
  auto Kmu() const { return law.bottomLeftCorner(c, law.cols() - 1); }
  auto kmu() const { return law.col(law.cols() - 1).tail(c); }
};

/// The shared workspace of one backward step, sized for the largest stage.
struct ConstrainedRiccatiWorkspace {
  ConstrainedRiccatiWorkspace(int n, int max_m, int max_c, int max_kkt);
  Eigen::MatrixXd T, Y, U;    ///< n x n: P_qq A_qq, P_qq A_qv + P_qv, P_vq A_qv + P_vv
  Eigen::VectorXd c;          ///< 2n: P_{i+1} b_i + p_{i+1}
  Eigen::MatrixXd kkt;        ///< [[Q_ww, D_wᵀ], [D_w, -δI]]
  Eigen::MatrixXd rhs;        ///< -[Q_wx q_w; D_x d], (m + c) x (2n + 1)
  Eigen::MatrixXd L;          ///< Cholesky factor of Q_ww (m x m, lower; its inverse goes to the factor)
  Eigen::MatrixXd S;          ///< Cholesky factor M of the Schur complement (c x c, lower)
  Eigen::MatrixXd mu_rhs;     ///< c x (2n + 1): Vᵀ Z - r
  Eigen::MatrixXd w_rhs;      ///< m x (2n + 1): Z - V [K_μ k_μ] (stage 0)
  Eigen::VectorXd w_x, mu_x;  ///< max m, max c: the forward pass's Z x̃ - V μ and Y x̃
  std::vector<Eigen::PartialPivLU<Eigen::MatrixXd>> lu;  ///< one per distinct stage KKT size
  std::vector<char> visited;                             ///< permutation parity scratch
};

class ConstrainedRiccati {
 public:
  /// n: nv; nb: size of the dense base blocks (0 or 6); dt: Δτ; sizes: (nf_i, c_i) for i = 0..N-1.
  ConstrainedRiccati(int n, int nb, double dt, const std::vector<ConstrainedStageSize>& sizes,
                     const ConstrainedRiccatiOptions& options = {});

  int dimension() const { return n_; }
  int baseDimension() const { return nb_; }
  int numStages() const { return static_cast<int>(stages_.size()); }
  double timeStep() const { return dt_; }
  ConstrainedRiccatiOptions& options() { return options_; }
  ConstrainedLQStage& stage(int i) { return stages_[i]; }
  const ConstrainedLQStage& stage(int i) const { return stages_[i]; }
  ConstrainedLQTerminal& terminal() { return terminal_; }

  /// Backward pass: P_N = H_N, p_N = h_N, then stages N-1..0. Returns the first stage that failed (the
  /// highest index; factor(i).status says why) or -1. Throws std::invalid_argument if a stage's data was
  /// resized.
  int backward();
  /// Forward pass from x_0 (size 2n) after a successful backward(): states, controls, multipliers.
  void forward(const Eigen::VectorXd& x0);

  const ConstrainedRiccatiFactor& factor(int i) const { return factors_[i]; }
  /// The MPC feedback at the current state: w_0 = K_w x_0 + k_w, μ_0 = K_μ x_0 + k_μ.
  auto feedbackGainW() const { return factors_[0].Kw(); }
  auto feedbackGainMu() const { return factors_[0].Kmu(); }
  const Eigen::VectorXd& state(int i) const { return x_[i]; }        ///< x_i, i = 0..N
  const Eigen::VectorXd& control(int i) const { return w_[i]; }      ///< w_i, i < N
  const Eigen::VectorXd& multiplier(int i) const { return mu_[i]; }  ///< μ_i, i < N
  const Eigen::VectorXd& costate(int i) const { return pi_[i]; }     ///< π_i = P_i x_i + p_i, i = 0..N

 private:
  StageSolveStatus backwardStep(int i);
  void stageLaws(int i, const Eigen::VectorXd& x);  // w_i, μ_i at x_i (explicit law or Schur factors)
  void checkSizes() const;
  int n_, nb_;
  double dt_;
  ConstrainedRiccatiOptions options_;
  std::vector<ConstrainedLQStage> stages_;
  ConstrainedLQTerminal terminal_;
  std::vector<ConstrainedRiccatiFactor> factors_;  // N + 1, the last one holds the terminal value function
  std::vector<int> lu_index_;                      // stage -> its LU in work_.lu
  ConstrainedRiccatiWorkspace work_;
  std::vector<Eigen::VectorXd> x_, w_, mu_, pi_;
};

}  // namespace kido
