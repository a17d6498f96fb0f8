#pragma once
// Model predictive control around the solver (the paper's Fig. 3 set-up): converge once from the measured
// state, then per control period shift the horizon by the elapsed time, warm-start from the previous
// solution and take a fixed number of Newton steps at a fixed barrier. Between updates the Riccati feedback
// of stage 0 gives the torque at the simulator's own rate.
#include <chrono>
#include <functional>
#include <memory>
#include <vector>

#include "kido/mpc/configuration_schedule.hpp"
#include "kido/ocp/state_costs.hpp"
#include "kido/solver/solver.hpp"

namespace kido {

/// How update() moves the previous solution along the horizon before its Newton steps (the horizon's
/// time window, and with it a schedule's references, always moves by the elapsed time).
/// Measured (state on the prediction, 2.5 ms periods, KKT error after the update; docs in BENCHMARKS.md):
/// on ANYmal's posture MPC all three end within 1e-4 of each other; on a fast Panda motion None is best
/// (median 0.024, against 0.050 by whole stages and 0.105 interpolated).
enum class WarmStart {
  /// Not at all: the previous solution as it is. Its only inconsistency is the new initial state, which
  /// (3) is linear in, so the Newton step absorbs it exactly (default).
  None,
  /// By whole stages, once that much time has elapsed (an exact copy of the tail; the remainder below Δτ
  /// stays pending). The duplicated last stage is inconsistent with the dynamics on fast motions.
  WholeStages,
  /// By the elapsed time itself, interpolating between stages (Solver::shiftInTime): interpolation breaks
  /// (2) and (5) to first order in the elapsed time times the inverse dynamics' curvature over a stage.
  Interpolate,
};

struct MPCOptions {
  int iterations = 1;     ///< Newton steps per update() (the paper: 1)
  double barrier = 1e-3;  ///< the fixed ε of the interior point in init() and update()
  int threads = 1;        ///< OpenMP threads of the solver
  WarmStart warm_start = WarmStart::None;
  /// init(): Newton iterations at most, and the KKT tolerance it converges to (of the barrier problem).
  int init_max_iterations = 200;
  double init_kkt_tolerance = 1e-6;
  bool verbose_init = false;  ///< print init()'s iteration table
  /// Throws std::invalid_argument on out-of-range values.
  void check() const;
};

/// What one update() did (no strings: update() allocates nothing).
struct MPCUpdateStats {
  double time = 0;       ///< t of the update
  double kkt_error = 0;  ///< KKT error of the barrier problem at the last linearisation of the update
  double time_ms = 0;    ///< wall time of update() itself
  double step_size = 0;  ///< primal step of the last Newton step (fraction to the boundary)
  bool ok = true;        ///< false: a Riccati recursion failed; the previous control stays in force
};

class MPC {
 public:
  /// The problem's initial state is overwritten by init() and update(); its horizon T and N are the MPC's.
  explicit MPC(std::shared_ptr<Problem> problem, MPCOptions options = {});
  MPC(const MPC&) = delete;
  MPC& operator=(const MPC&) = delete;

  /// Solves to convergence from the measured state (q, v) at time t, from the paper's Fig. 2 start.
  SolverResult init(double t, const Vector& q, const Vector& v);
  /// One control period: move the horizon to start at t (warm start as options().warm_start, references
  /// of a schedule at t + i Δτ), set the measured state, take options().iterations Newton steps. Needs init()
  /// first; t must not go backwards. Throws std::invalid_argument on bad input and then leaves the MPC as it
  /// was.
  const MPCUpdateStats& update(double t, const Vector& q, const Vector& v);

  /// The control law between updates: u = u_0 + K_u (x ⊖ x̂(t)), with x̂(t) the predicted state at time t
  /// (between stages 0 and 1, on the manifold; x_0 at the update's own time) and K_u the torque feedback
  /// of stage 0 (from (19)). u has nv entries (zeros on a floating base's 6). Allocation-free.
  void control(double t, const ConstVectorRef& q, const ConstVectorRef& v, VectorRef u);
  const Vector& torque() const { return solver_->solution().u[0]; }  ///< u_0
  const Matrix& feedbackGain() const { return gain_; }               ///< K_u, nv x 2nv

  /// Configuration targets over time: every ConfigurationCost of the problem's stages follows
  /// schedule(t + i Δτ) (stage i; the terminal cost at t + T). Each stage needs its own cost object.
  void setConfigurationSchedule(ConfigurationSchedule schedule);
  /// The same with targets from a function target(t, q_out) (q_out has nq entries).
  void setConfigurationSchedule(std::function<void(double, VectorRef)> target);

  double time() const { return time_; }
  bool initialized() const { return initialized_; }
  const MPCUpdateStats& lastUpdate() const { return stats_; }
  const MPCOptions& options() const { return options_; }
  Solver& solver() { return *solver_; }
  const Solver& solver() const { return *solver_; }
  Problem& problem() { return *problem_; }
  const std::shared_ptr<Problem>& problemPtr() const { return problem_; }

 private:
  void applyInitOptions(SolverOptions& so) const;  // the MPC's fields of the solver's options for init()
  void checkState(const Vector& q, const Vector& v, const char* what) const;
  void findConfigurationCosts();
  void applySchedule(double t);
  void storeFeedback();
  void shiftWarmStart(double elapsed);

  std::shared_ptr<Problem> problem_;
  MPCOptions options_;
  std::unique_ptr<Solver> solver_;
  std::vector<std::shared_ptr<ConfigurationCost>> posture_costs_;  // N + 1 (null: stage without one)
  ConfigurationSchedule schedule_;
  std::function<void(double, VectorRef)> target_function_;
  Vector target_;  // nq: the target function's output
  Matrix gain_;    // K_u
  Vector x_error_, q_predicted_, v_predicted_, tangent_;
  double time_ = 0;
  double pending_shift_ = 0;  // elapsed time not yet shifted (WarmStart::WholeStages)
  bool initialized_ = false;
  MPCUpdateStats stats_;
};

}  // namespace kido
