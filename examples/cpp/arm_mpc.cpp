// C++ API example: a real-time MPC loop on a 7-DOF arm. The MPC runs at 400 Hz (one Newton iteration per
// 2.5 ms period, torque limits by the interior point) and the policy u = u_0 + K (x ⊖ x̂) at the plant's
// 1 kHz; the plant here is pinocchio's forward dynamics (a real robot or a simulator in practice). After
// init(), update() and control() allocate no heap memory: this loop is what a real-time thread runs.
// Usage: arm_mpc <path/to/panda.urdf>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <kido/kido.hpp>
#include <memory>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " <panda.urdf>\n";
    return 2;
  }
  auto robot = std::make_shared<kido::Robot>(
      kido::Robot::fromUrdfFile(argv[1], {"panda_finger_joint1", "panda_finger_joint2"}));
  const int n = robot->nv(), N = 20;
  kido::Vector q_start(n), q_goal(n);
  q_start << 0, -0.8, 0, -2.4, 0, 1.6, 0.8;
  q_goal << 0.6, -0.3, 0.2, -1.8, 0.3, 1.9, 0.4;

  // One ConfigurationCost per stage, so that a schedule can move each stage's target on its own.
  auto problem = std::make_shared<kido::Problem>(robot, 0.5, N);
  problem->setInitialState(q_start, kido::Vector::Zero(n));
  for (int i = 0; i < N; ++i)
    problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(*robot, kido::Vector::Ones(n), q_start),
                            i);
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, kido::Vector::Constant(n, 0.1)));
  problem->addRunningCost(std::make_shared<kido::TorqueCost>(*robot, kido::Vector::Constant(n, 1e-3),
                                                             robot->gravityTorque(q_goal)));
  problem->addTerminalCost(
      std::make_shared<kido::ConfigurationCost>(*robot, kido::Vector::Constant(n, 10.0), q_start));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, kido::Vector::Ones(n)));
  problem->addRunningConstraint(std::make_shared<kido::TorqueLimits>(*robot));

  kido::MPC mpc(problem);  // MPCOptions: 1 iteration per update, fixed barrier 1e-3, 1 thread
  kido::ConfigurationSchedule schedule;
  schedule.add(*robot, 0.0, q_start);
  schedule.add(*robot, 0.5, q_goal);  // the goal from t = 0.5 s on; the horizon sees it coming
  mpc.setConfigurationSchedule(schedule);

  kido::Vector q = q_start, v = kido::Vector::Zero(n), u(n);
  const kido::SolverResult init = mpc.init(0.0, q, v);
  std::cout << "init: " << kido::toString(init.status) << " in " << init.iterations << " iterations\n";
  if (!init.converged()) return 1;

  const double plant_dt = 0.001, period = 0.0025;
  std::vector<double> update_ms;
  update_ms.reserve(2000);
  double t = 0, next_update = 0, max_torque_use = 0;
  while (t < 2.0) {
    if (t >= next_update - 1e-12) {  // the real-time part: measured state in, nothing allocated
      const auto start = std::chrono::steady_clock::now();
      const kido::MPCUpdateStats& stats = mpc.update(t, q, v);
      update_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      if (!stats.ok) std::cerr << "update at t = " << t << " failed: " << mpc.solver().reason() << "\n";
      next_update += period;
    }
    mpc.control(t, q, v, u);
    for (int j = 0; j < n; ++j)
      max_torque_use = std::max(max_torque_use, std::abs(u[j]) / robot->upperEffortLimit()[j]);
    const kido::Vector a = robot->forwardDynamics(q, v, u);  // the plant (allocates; not the controller)
    kido::Vector q_next(robot->nq());
    robot->integrate(q, plant_dt * v, q_next);
    q = q_next;
    v += plant_dt * a;
    t += plant_dt;
  }
  std::sort(update_ms.begin(), update_ms.end());
  kido::Vector error(n);
  robot->subtract(q, q_goal, error);
  std::cout << update_ms.size() << " updates, median " << update_ms[update_ms.size() / 2] << " ms, max "
            << update_ms.back() << " ms; |q - q_goal| at t = 2 s: " << error.norm() << " rad; peak |u|/limit "
            << max_torque_use << "\n";
  return error.norm() < 0.05 && max_torque_use <= 1.0 + 1e-9 ? 0 : 1;
}
