#include "arm_problem.hpp"

namespace bench {

using Eigen::VectorXd;

std::shared_ptr<kido::Problem> buildArmProblem(const std::shared_ptr<kido::Robot>& robot,
                                               const VectorXd& q_ref, const VectorXd& u_ref, int num_stages,
                                               double horizon) {
  const VectorXd ones = VectorXd::Ones(robot->nv());
  auto problem = std::make_shared<kido::Problem>(robot, horizon, num_stages);
  problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  problem->addRunningCost(std::make_shared<kido::TorqueCost>(*robot, 1e-3 * ones, u_ref));
  problem->addTerminalCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  return problem;
}

}  // namespace bench
