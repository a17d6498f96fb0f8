#pragma once
// A benchmark case: one robot plus one problem, built identically for kido and for every crocoddyl solver.
// Today every row is the paper's fixed-base regulation problem (costs (28)/(29)) on a different robot;
// floating-base or contact cases become further rows by adding another factory next to
// makeRegulationCase (their own kido problem and crocoddyl runners), without touching the sweep.

#include <Eigen/Core>
#include <functional>
#include <kido/kido.hpp>
#include <memory>
#include <string>
#include <vector>

#include "croc_runner.hpp"
#include "robots.hpp"

namespace bench {

struct InitialState {
  Eigen::VectorXd q0, v0;
};

struct Case {
  std::string name;     ///< row label, e.g. "panda"
  std::string robot;    ///< RobotSpec::description
  std::string problem;  ///< what is solved, for the table and the JSON
  std::string urdf;
  std::vector<std::string> locked_joints;
  std::string q_ref_rule;  ///< how q_ref was chosen
  std::shared_ptr<kido::Robot> kido_robot;
  Eigen::VectorXd q_ref, u_ref;
  int nv() const { return kido_robot->nv(); }
  const pinocchio::Model& model() const { return kido_robot->model(); }
  /// kido's problem for horizon T with N stages (initial state set later).
  std::function<std::shared_ptr<kido::Problem>(int N, double T)> kidoProblem;
  /// A crocoddyl solver on the same problem.
  std::function<std::unique_ptr<CrocRunner>(CrocMethod, const CrocOptions&)> crocRunner;
};

/// The paper's problem on `spec`'s robot: running Δτ·(½|q−q_ref|² + ½|v|² + ½·1e-3|u−u_ref|²), terminal
/// ½|q_N−q_ref|² + ½|v_N|²; q_ref_j = 0 for even j, π/2 for odd j (velocity index), clipped into the joint
/// limits (the Panda's [0, π/2, 0, π/2, 0, π/2, 0]); u_ref = gravity torque at q_ref.
Case makeRegulationCase(const RobotSpec& spec);

/// `count` initial states, fixed seed: q̄ uniform in [−1, 1] clipped into the limits, v̄ uniform in
/// [−v_scale, v_scale] (the paper's Fig. 2 set-up).
std::vector<InitialState> makeInitialStates(const Case& c, int count, unsigned seed, double v_scale);

}  // namespace bench
