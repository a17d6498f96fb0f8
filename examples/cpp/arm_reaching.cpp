// C++ API example: the paper's Fig. 2 reaching problem on a 7-DOF arm, solved by kido's IDRR solver.
// Usage: arm_reaching <path/to/panda.urdf>
#include <cmath>
#include <iostream>
#include <kido/kido.hpp>
#include <memory>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <panda.urdf>\n";
    return 2;
  }
  auto robot = std::make_shared<kido::Robot>(
      kido::Robot::fromUrdfFile(argv[1], {"panda_finger_joint1", "panda_finger_joint2"}));
  const int n = robot->nv();

  // q_ref = [0, π/2, 0, π/2, 0, π/2, 0] clipped into the joint range; u_ref = gravity torque at q_ref.
  kido::Vector q_ref(n);
  q_ref << 0, M_PI / 2, 0, M_PI / 2, 0, M_PI / 2, 0;
  q_ref = q_ref.cwiseMax(robot->lowerPositionLimit()).cwiseMin(robot->upperPositionLimit());
  const kido::Vector u_ref = robot->gravityTorque(q_ref);
  const kido::Vector ones = kido::Vector::Ones(n);

  auto problem = std::make_shared<kido::Problem>(robot, 1.0, 50);
  problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  problem->addRunningCost(std::make_shared<kido::TorqueCost>(*robot, 1e-3 * ones, u_ref));
  problem->addTerminalCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  kido::Vector q0 = kido::Vector::LinSpaced(n, -0.8, 0.8), v0 = kido::Vector::LinSpaced(n, 5.0, -5.0);
  problem->setInitialState(q0, v0);

  kido::SolverOptions options;
  options.verbose = true;
  kido::Solver solver(problem, options);
  const kido::SolverResult result = solver.solve();
  std::cout << "torque feedback gain at stage 0 (" << n << " x " << 2 * n << "), first row:\n"
            << solver.torqueFeedbackGain().row(0) << "\n";
  return result.converged() ? 0 : 1;
}
