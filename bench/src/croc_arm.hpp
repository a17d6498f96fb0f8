#pragma once
// The arm-reaching problem of the benchmark, built with crocoddyl 3.2.1's C++ API: forward dynamics
// (DifferentialActionModelFreeFwdDynamics) integrated by IntegratedActionModelEuler (semi-implicit Euler),
// state and control residual costs with weighted quadratic activations, solved by FDDP or DDP.
// The pimpl keeps crocoddyl's headers out of the driver's translation unit.

#include <Eigen/Core>
#include <memory>
#include <pinocchio/multibody/model.hpp>
#include <string>
#include <vector>

#include "bench_common.hpp"

namespace bench {

enum class CrocSolver { FDDP, DDP };
const char* toString(CrocSolver type);

struct CrocOptions {
  int num_stages = 50;
  double horizon = 1.0;
  int threads = 1;
  int max_iterations = 100;
  CrocSolver solver = CrocSolver::FDDP;
};

struct CrocSolveResult {
  double time_ms = 0;  ///< wall time of solver.solve() only
  int iterations = 0;  ///< iterations crocoddyl ran (callback invocations, one per iteration)
  double cost = 0;     ///< total cost at the returned trajectory
  double stop = 0;     ///< crocoddyl's stopping-criterion value at return
  bool converged = false;
};

/// One crocoddyl iteration's primitives, microseconds.
struct CrocIterationSample {
  double calc_diff = 0, backward = 0, forward = 0;
};

class CrocArm {
 public:
  /// Weights as in the paper's (28)/(29): Qq = Qv = I, Qu = 1e-3 I, terminal Qq = Qv = I.
  CrocArm(const pinocchio::Model& model, const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
          const CrocOptions& options);
  ~CrocArm();
  CrocArm(const CrocArm&) = delete;
  CrocArm& operator=(const CrocArm&) = delete;

  /// Initial guess of the benchmark: every x_i = (q0, v0), u_i = quasiStatic(x_i) (crocoddyl's own
  /// gravity-compensation guess, computed at v = 0). Call before solve().
  void setInitialState(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);
  /// Solves from the initial guess of the last setInitialState().
  CrocSolveResult solve();
  /// Fixes the trajectory (xs, us) for sampleIteration(). Use a converged trajectory: from a poor guess the
  /// full-step rollout may diverge (crocoddyl throws; its own line search catches that).
  void prepareIteration(const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& us);
  /// One iteration's work at that trajectory, primitive by primitive: problem.calcDiff, backwardPass and
  /// forwardPass(1) (the rollout, which includes calc of every node).
  CrocIterationSample sampleIteration();
  double stopThreshold() const;
  std::size_t threads() const;
  /// Total cost crocoddyl assigns to (xs, us) (problem.calc): sum of dt * running cost plus terminal cost.
  double trajectoryCost(const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& us);
  /// State and control trajectories of the last solve.
  const std::vector<Eigen::VectorXd>& states() const;
  const std::vector<Eigen::VectorXd>& controls() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Largest |a_crocoddyl - a_pinocchio::aba| over `samples` random (q, v, u): crocoddyl's forward dynamics
/// (compiled into libcrocoddyl against its own pinocchio) against pinocchio::aba compiled here.
/// A value far above 1e-9 means libcrocoddyl and the pinocchio headers disagree on the Model layout.
double crocoddylAbaMismatch(const pinocchio::Model& model, int samples, unsigned seed);

}  // namespace bench
