#pragma once
// crocoddyl 3.2.1 side of the robustness experiment: the benchmark's arm problem (same models, weights and
// initial guess as croc_arm.cpp, built here again so that the solver can carry a per-iteration callback;
// bench_robustness --quick checks that both give identical solves) solved by FDDP or DDP with crocoddyl's
// defaults, recording crocoddyl's own optimality measure at every iteration. The pimpl keeps crocoddyl's
// headers out of the driver.

#include <Eigen/Core>
#include <memory>
#include <pinocchio/multibody/model.hpp>
#include <string>
#include <vector>

#include "croc_arm.hpp"
#include "robustness_trial.hpp"

namespace bench {

/// What crocoddyl's callback sees after iteration j + 1, i.e. about iterate j (the backward pass of
/// iteration j + 1 ran at iterate j; its step then produced iterate j + 1).
struct CrocCallbackRecord {
  double stop = 0;        ///< solver.get_stop(): crocoddyl's stopping value
  double expected = 0;    ///< |d_0 + d_1 / 2| from solver.get_d(): the expected cost decrease of a full step
                          ///< (what crocoddyl 3.2.1's stoppingCriteria() computes; checked against stop)
  double qu_norm = 0;     ///< sqrt(sum over the nodes of |Q_u|^2) from solver.get_Qu(): the gradient norm
  double ffeas = 0;       ///< solver.get_ffeas(): dynamics gaps at iterate j
  double cost_after = 0;  ///< solver.get_cost(): cost of iterate j + 1
  double steplength = 0;  ///< solver.get_steplength()
  double preg = 0;        ///< solver.get_preg(): regularisation of that backward pass
  double time_ms = 0;
};

struct CrocTrialRun {
  bool converged = false;  ///< solve()'s return value: crocoddyl's own stopping test
  bool threw = false;
  std::string error;
  int iterations = 0;  ///< callbacks, one per iteration
  double time_ms = 0;  ///< wall time of solve()
  double initial_cost = 0;
  double final_cost = 0;
  double final_stop = 0;
  bool trajectory_finite = true;
  std::vector<CrocCallbackRecord> callbacks;
};

class RobustnessCroc {
 public:
  RobustnessCroc(const pinocchio::Model& model, const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
                 CrocSolver type, int num_stages, double horizon, int max_iterations);
  ~RobustnessCroc();
  RobustnessCroc(const RobustnessCroc&) = delete;
  RobustnessCroc& operator=(const RobustnessCroc&) = delete;

  /// From the benchmark's guess: x_i = (q0, v0) for every node, u_i = problem.quasiStatic(x_i).
  CrocTrialRun solve(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);
  /// Total cost of crocoddyl's problem at (xs, us) (ShootingProblem::calc, x0 = xs[0]).
  double costAt(const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& us);
  double stopThreshold() const;
  /// What was set and what was left at crocoddyl's defaults, for the JSON.
  std::string settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The generic trial record of a crocoddyl run: iterate j's measure is the stop value of the callback of
/// iteration j + 1, its cost that of the previous callback (j = 0: the initial guess's cost).
TrialRecord toTrialRecord(const CrocTrialRun& run, int max_iterations);

}  // namespace bench
