#pragma once
// The paper's IDRR solver (Algorithm 1): Newton iterations on the inverse-dynamics KKT system with the
// torques condensed out, a Riccati recursion on the condensed system and a full or backtracking step.

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "kido/ocp/problem.hpp"
#include "kido/riccati/constrained_riccati.hpp"
#include "kido/riccati/riccati.hpp"
#include "kido/solver/filter.hpp"
#include "kido/solver/solution.hpp"
#include "kido/solver/stage_kkt.hpp"

namespace kido {

/// Infeasible: no trajectory satisfies the constraints (reason() says which and where).
enum class SolverStatus { Converged, MaxIterations, LineSearchFailed, NumericalFailure, Infeasible };
const char* toString(SolverStatus status);

/// How the interior point's barrier ε evolves (only matters for problems with inequalities).
enum class BarrierUpdate {
  Monotone,  ///< Fiacco–McCormick as in Ipopt: decrease ε once its barrier problem is solved to κ_ε ε
  Fixed,     ///< ε = barrier_init throughout (MPC with one Newton step per control period)
  /// Mehrotra's probing at every iteration (Nocedal, Wächter & Waltz 2009): ε = σ sᵀν/m with the centering
  /// σ from the affine-scaling step (one more Riccati solve per iteration).
  Adaptive,
};
const char* toString(BarrierUpdate update);

/// How the line search accepts a step (with line_search = true).
enum class LineSearchMethod {
  /// Armijo on the l1 merit J + barrier + ρ |c|₁, ρ above the largest multiplier.
  Merit,
  /// Wächter & Biegler's filter (Ipopt): a trial is accepted if it reduces the constraint violation θ or
  /// the barrier objective φ enough and no earlier iterate dominates it (Armijo on φ once θ is small). It
  /// keeps the full Newton steps that a merit with a large ρ cuts short near curved constraints (the
  /// Maratos effect).
  Filter,
};
const char* toString(LineSearchMethod method);

struct SolverOptions {
  int max_iterations = 300;     ///< Gauss-Newton converges linearly: a few of the paper's trials need ~200
  double kkt_tolerance = 1e-8;  ///< stop when the l2 norm of the KKT residual is at most this
  int threads = 1;              ///< OpenMP threads for the stage-parallel parts (Algorithm 1, lines 1–3, 7–9)
  bool verbose = false;         ///< print an iteration table to stdout
  bool line_search = true;      ///< backtracking (see line_search_method); false: full Newton steps
  LineSearchMethod line_search_method = LineSearchMethod::Filter;  ///< how a trial is accepted
  double armijo = 1e-4;       ///< sufficient-decrease constant of the line search
  double backtracking = 0.5;  ///< step reduction factor
  double min_step = 1e-8;     ///< the line search fails below this step size
  /// false: the paper's Gauss-Newton Hessian (second derivatives of ID dropped). true: add β^T ∇²ID Δτ
  /// (pinocchio's second-order RNEA derivatives, ~6x the cost of the first-order ones) for fast local
  /// convergence where Gauss-Newton converges slowly; an iteration whose Riccati recursion then meets an
  /// indefinite Q_ww falls back to Gauss-Newton.
  bool exact_hessian = false;
  /// Gauss-Newton converges linearly and sometimes slowly (1 of the 200 Fig. 2 trials needs ~350 iterations).
  /// true: once the KKT error has shrunk by less than slow_contraction per iteration on average over the
  /// last 5 iterations (checked from iteration 10 on), the rest of this solve() uses the exact Hessian, which
  /// converges in a few iterations from there. Off for the paper's pure Gauss-Newton method.
  bool switch_to_exact_hessian = true;
  double slow_contraction = 0.7;  ///< in (0, 1)

  // --- interior point (problems with inequality constraints) ------------------------------------
  double barrier_init = 0.1;  ///< ε at the start of solve() (and the fixed ε of BarrierUpdate::Fixed)
  BarrierUpdate barrier_update = BarrierUpdate::Monotone;
  double barrier_kkt_factor = 10;    ///< κ_ε: ε decreases once the barrier problem's KKT error <= κ_ε ε
  double barrier_decrease = 0.2;     ///< κ_μ of ε ← max(ε_min, min(κ_μ ε, ε^θ)), ε_min = kkt_tolerance / 10
  double barrier_superlinear = 1.5;  ///< θ
  double fraction_to_boundary = 0.995;  ///< τ: s and ν keep at least (1 - τ) of their value per step

  // --- contact path (floating base, contacts) --------------------------------------------------
  /// δ of the -δI block of each stage's KKT system [[Q_ww, D̃ᵀ], [D̃, -δI]]: keeps the Riccati step defined
  /// when contact Jacobians lose rank. The step then solves D̃ Δz + d = δ μ (an inexact Newton step; the
  /// KKT error is always evaluated exactly). 0 gives the exact Newton step.
  double contact_regularization = 1e-9;
  /// The largest `threads`: each thread has its own workspace and stack, and more threads than stages
  /// (N + 1) or cores never help.
  static constexpr int kMaxThreads = 256;
  /// Throws std::invalid_argument on out-of-range values.
  void check() const;
};

struct IterationStats {
  int iteration = 0;
  double cost = 0;
  double kkt_error = 0;
  double primal_residual = 0;  ///< l2 norm of (2)–(4)
  double dual_residual = 0;    ///< l2 norm of (8)–(11)
  double step_size = 0;        ///< step taken after this iterate (0 on the last row)
  double time_ms = 0;          ///< wall time since the start of solve()
  bool exact_hessian = false;  ///< the step from this iterate used the exact Hessian
  double barrier = 0;          ///< ε at this iterate (0 without inequalities)
  double step_size_dual = 0;   ///< step of the inequality duals ν (fraction to the boundary)
  double max_violation = 0;    ///< largest violation of an inequality g(y) <= 0 at this iterate
  bool restoration = false;    ///< the iterate belongs to the restoration phase (its objective and KKT error)
};

struct SolverResult {
  SolverStatus status = SolverStatus::MaxIterations;
  std::string reason;
  int iterations = 0;  ///< Newton steps taken
  double kkt_error = 0;
  double cost = 0;
  double primal_residual = 0;
  double dual_residual = 0;
  double solve_time_ms = 0;
  double barrier = 0;        ///< final ε (0 without inequalities)
  double max_violation = 0;  ///< largest violation of an inequality g(y) <= 0 at the result
  int restorations = 0;      ///< times the restoration phase was entered
  /// One row per iterate; solve() reserves min(max_iterations + 1, kReservedHistory) rows up front (its
  /// iterations allocate nothing up to there; a longer solve grows the history).
  std::vector<IterationStats> history;
  static constexpr int kReservedHistory = 1000;
  bool converged() const { return status == SolverStatus::Converged; }
};

class Solver {
 public:
  /// Builds every workspace; the iterate starts at the initial state (see initializeFromInitialState).
  explicit Solver(std::shared_ptr<const Problem> problem, SolverOptions options = {});
  Solver(const Solver&) = delete;  // owns per-stage workspaces; build another Solver instead
  Solver& operator=(const Solver&) = delete;

  /// Newton iterations from the current iterate (warm start: the previous solution, or setInitialGuess).
  /// Converged: the KKT error is at most kkt_tolerance, and so are the inverse dynamics (2) and contact
  /// equalities (5) residual (l2 norm, without the Δτ the KKT error weighs them by) and the largest
  /// inequality violation. solve(), evaluate(), initializeFromInitialState() and setInitialGuess() first
  /// rebuild the workspaces if the problem's costs, constraints or contacts changed since.
  SolverResult solve();
  /// Every q_i = q̄, v_i = v̄, a_i = 0, u_i = 0, multipliers 0 (the paper's Fig. 2 set-up).
  void initializeFromInitialState();
  /// Checks sizes and finiteness; multipliers of the guess are used as given.
  void setInitialGuess(const Solution& guess);
  const Solution& solution() const { return solution_; }
  const Problem& problem() const { return *problem_; }
  SolverOptions& options() { return options_; }
  const SolverOptions& options() const { return options_; }

  // --- one Newton iteration, step by step (tests, MPC) ------------------------------------------
  /// Algorithm 1, lines 1–3 at the current iterate; returns the KKT error.
  double evaluate();
  /// Lines 4–9 after evaluate(): Riccati recursion and expansion. Returns false if some Q_ww is not
  /// positive definite (then reason() says at which stage).
  bool computeDirection();
  const Direction& direction() const { return direction_; }
  const StageKKTData& stageData(int i) const { return *stages_[i]; }
  const RiccatiRecursion& riccati() const { return riccati_; }
  /// True for floating-base robots and problems with contacts: stage equalities (5) and the general A_i.
  bool usesContactPath() const { return contact_path_; }
  const ConstrainedRiccati& constrainedRiccati() const { return *contact_riccati_; }
  double kktError() const { return kkt_error_; }
  /// KKT error of the barrier subproblem (complementarity s∘ν - ε instead of s∘ν).
  double barrierKktError() const { return barrier_kkt_error_; }
  double barrier() const { return barrier_; }
  /// ε for evaluate()/computeDirection() outside solve(). After evaluate() or solve() the evaluation is
  /// updated to it too (its ε terms only, no new linearisation), so computeDirection() may follow directly.
  void setBarrier(double barrier);
  /// Enters the restoration phase at the current iterate, as solve() does when its line search fails:
  /// evaluate() and computeDirection() then work on the restoration problem (tests, diagnostics).
  void startRestoration();
  bool inRestoration() const { return restoration_; }
  double maxViolation() const { return max_violation_; }
  double primalResidual() const { return primal_residual_; }
  double dualResidual() const { return dual_residual_; }
  double cost() const { return cost_; }
  const std::string& reason() const { return reason_; }

  /// Feedback of the LQ subproblem at stage 0 at the last linearisation: Δa_0 = K Δx_0, K is n x 2n.
  /// On the contact path the first n rows of the control law w = (Δa, Δf) = K_w Δx_0 + k_w.
  Matrix accelerationFeedbackGain() const;
  /// Torque feedback Δu_0 = K_u Δx_0 with K_u = [ID_q, ID_v] + M K (from (19)), n x 2n.
  Matrix torqueFeedbackGain() const;
  /// The same into K, which must be n x 2n already (allocation-free: the MPC's path).
  void torqueFeedbackGain(Matrix& K) const;

  // --- receding horizon (src/solver/warm_start.cpp; used by MPC) ---------------------------------
  /// Warm start of a horizon that begins `elapsed` seconds later: stage i takes the current iterate at the
  /// time t_i + elapsed, interpolated linearly between the stages around it (configurations on the
  /// manifold, multipliers, slacks and duals alike) and held at the last stage beyond the horizon. A stage
  /// whose contact sizes differ from its source stages keeps its own values. Allocation-free.
  void shiftInTime(double elapsed);
  /// After computeDirection(): y ← y ⊕ α Δy with the largest step the fraction to the boundary allows, no
  /// line search and no new evaluation (one Newton step per MPC period). Returns α, or 0 (and keeps the
  /// iterate) if the stepped iterate would not be finite.
  double takeStep();

 private:
  void rebuildIfProblemChanged();
  double unscaledPrimalResidual() const;  // (2) and (5) without their Δτ scaling
  void reserveRobotData();                // one pinocchio Data per thread of options_.threads
  void evaluateAt(const Solution& s, bool exact_hessian);
  void rebuildContactPath();
  void resizeContactVariables(Solution& s) const;
  void initializeContactForces();
  bool computeContactDirection();
  bool gaussNewtonDirection();  // fallback of the exact Hessian: re-linearise without β^T ∇²ID
  bool contractsSlowly(const std::vector<IterationStats>& history) const;
  void initializeSlacks();
  bool slacksValid() const;
  bool initialStateViolatesFixedRows();
  void updateBarrier();
  void probeBarrier();
  void shiftBarrier(double barrier);  // to a new ε at the evaluated iterate
  void sumStageMeasures();            // KKT errors, cost, merit terms from the stages
  void fractionToBoundary();
  bool safeguardDuals();
  bool describeNonFinite(const char* what);  // reason_ = which stage and measure are not finite
  // --- restoration phase (entered when the line search fails) ---
  double infeasibility() const;  // θ: l1 norm of (2)–(5) and of the inequality violations max(0, g)
  void enterRestoration();
  void leaveRestoration();
  bool restorationSucceeded() const;
  double maxConstraintViolation() const;  // |c|∞ of (2)–(5) and the inequalities' violation
  bool stalls(const std::vector<IterationStats>& history) const;  // the main phase crawls: restoration
  void describeInfeasibility();  // reason_ = the constraint family and stages that stay violated
  double merit(double rho) const;
  double meritDirectionalDerivative(double rho) const;
  double lineSearch(double& rho);
  double meritPenalty(double rho) const;  // ρ raised above the direction's largest multiplier
  bool filterAccepts(double theta, double phi, double theta0, double phi0, double alpha, double slope,
                     bool& objective_step) const;
  void resetFilter();

  std::shared_ptr<const Problem> problem_;
  SolverOptions options_;
  unsigned long structure_version_ = 0;
  Solution solution_, trial_;
  Direction direction_;
  std::vector<std::unique_ptr<StageKKTData>> stages_;  // N + 1, the last is the terminal stage
  // pinocchio's workspace, one per thread. A deque, so that elements are built in place and never move when
  // options().threads grows: pinocchio::Data declares its copy constructor (so has no move constructor),
  // moving a RobotData copies it, and that copy reads the uninitialised m_info of the Data's never-computed
  // Eigen::LLT members (undefined behaviour, reported by UBSan).
  std::deque<RobotData> robot_data_;
  RiccatiRecursion riccati_;
  bool contact_path_ = false;
  std::unique_ptr<ConstrainedRiccati> contact_riccati_;  // the contact path's LQ back-end
  Vector initial_x0_;                                    // Δx_0 of (17) (the contact path's manifold form)
  Vector initial_residual_;
  Vector scratch_;
  bool exact_hessian_active_ = false;  // options_.exact_hessian, or switched on by slow contraction
  bool evaluated_ = false;  // the stages hold the evaluation at solution_ (evaluate() or solve() ran)
  double barrier_ = 0, barrier_kkt_error_ = 0, barrier_cost_ = 0, max_violation_ = 0;
  double max_step_primal_ = 1, max_step_dual_ = 1;  // fraction-to-boundary limits of the last direction
  bool nonfinite_trials_only_ = false;  // every trial of the last line search had non-finite values
  bool restoration_ = false;            // the iterate is in the restoration phase
  int restorations_ = 0;                // entries into it during this solve()
  RestorationTerms restoration_terms_;  // its objective (reference: restoration_reference_)
  Solution restoration_reference_;      // y_R, the iterate where the phase started
  double restoration_entry_infeasibility_ = 0, main_barrier_ = 0;
  // Filter line search: the filter and θ's bounds θ_min, θ_max (from θ where the filter was reset).
  Filter filter_;
  double theta_min_ = 0, theta_max_ = 0;
  double kkt_error_ = 0, primal_residual_ = 0, dual_residual_ = 0, cost_ = 0, constraint_l1_ = 0;
  std::string reason_;
};

}  // namespace kido
