#pragma once
// The benchmarks' kido problem: the paper's costs (28)/(29) for any fixed-base robot.

#include <kido/kido.hpp>
#include <memory>

namespace bench {

/// Running 0.5|q - q_ref|^2 + 0.5|v|^2 + 0.5e-3|u - u_ref|^2 (times dt), terminal 0.5|q_N - q_ref|^2 +
/// 0.5|v_N|^2; the same costs as croc_arm.cpp's crocoddyl problem.
std::shared_ptr<kido::Problem> buildArmProblem(const std::shared_ptr<kido::Robot>& robot,
                                               const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
                                               int num_stages, double horizon);

}  // namespace bench
