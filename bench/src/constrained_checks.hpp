#pragma once
// Bound violations of a trajectory against the constrained arm's limits (constrained_setup.hpp), for kido's
// solutions and crocoddyl's trajectories alike.

#include <Eigen/Core>
#include <vector>

#include "constrained_setup.hpp"

namespace bench {

/// Largest violation max(|y_j| - limit_j, 0) (position: below lower or above upper), over the stages where
/// the kido problem with every limit constrains it: torque and velocity at i < N, position at i <= N.
struct BoundViolation {
  double torque = 0, velocity = 0, position = 0;
};

BoundViolation boundViolation(const Limits& limits, const std::vector<Eigen::VectorXd>& q,
                              const std::vector<Eigen::VectorXd>& v, const std::vector<Eigen::VectorXd>& u);

/// crocoddyl's states x_i = (q_i, v_i) split into q and v.
void splitStates(const std::vector<Eigen::VectorXd>& xs, int nq, std::vector<Eigen::VectorXd>& q,
                 std::vector<Eigen::VectorXd>& v);

/// Largest |u_j| - bound_j outside [lower, upper] over the controls (crocoddyl's own box).
double boxViolation(const std::vector<Eigen::VectorXd>& us, const Eigen::VectorXd& lower,
                    const Eigen::VectorXd& upper);

}  // namespace bench
