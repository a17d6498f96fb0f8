#pragma once
// crocoddyl 3.2.1's side of the constrained arm benchmark: the sweep's forward-dynamics problem (costs
// (28)/(29), semi-implicit Euler) with the torque box set on the running differential action model, solved
// by SolverBoxFDDP, which enforces the box by projecting the controls (box-QP in the backward pass,
// clamping in the rollout). It cannot express velocity or position limits. The pimpl keeps crocoddyl's
// headers out of the driver.

#include <Eigen/Core>
#include <memory>
#include <pinocchio/multibody/model.hpp>
#include <string>
#include <vector>

namespace bench {

struct BoxFddpResult {
  bool converged = false;  ///< solve()'s return value (feasible and stop < th_stop)
  bool threw = false;
  std::string error;
  int iterations = 0;  ///< callbacks, one per iteration
  double time_ms = 0;  ///< wall time of solve() only
  double cost = 0;
  double stop = 0;
};

class BoxFddpArm {
 public:
  /// Torque box [-torque_limit, torque_limit] on every running node; th_stop <= 0 keeps crocoddyl's default.
  BoxFddpArm(const pinocchio::Model& model, const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
             const Eigen::VectorXd& torque_limit, int num_stages, double horizon, int max_iterations,
             double th_stop);
  ~BoxFddpArm();
  BoxFddpArm(const BoxFddpArm&) = delete;
  BoxFddpArm& operator=(const BoxFddpArm&) = delete;

  /// From the sweep's guess: every x_i = (q0, v0), u_i = problem.quasiStatic(x_i).
  BoxFddpResult solve(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);
  const std::vector<Eigen::VectorXd>& states() const;
  const std::vector<Eigen::VectorXd>& controls() const;
  /// Control bounds as the integrated running model holds them (what BoxFDDP projects onto).
  Eigen::VectorXd lowerBound() const;
  Eigen::VectorXd upperBound() const;
  /// Settings, for the JSON.
  std::string settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bench
