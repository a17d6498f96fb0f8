#pragma once
// The one crocoddyl adapter: the arm problem (costs (28)/(29)) built with crocoddyl 3.2.1's C++ API, solved
// by any of its solvers behind the harness's Runner interface. No crocoddyl header here.
#include "arm.hpp"

namespace bench {

/// FDDP, DDP and BoxFDDP on the forward-dynamics model (DifferentialActionModelFreeFwdDynamics, controls =
/// torques); Intro on crocoddyl's inverse-dynamics model (DifferentialActionModelFreeInvDynamics, controls =
/// accelerations, the torque cost through ResidualModelJointEffort). Semi-implicit Euler for all.
enum class CrocMethod { FDDP, DDP, BoxFDDP, Intro };

struct CrocSpec {
  const Arm* arm = nullptr;
  int num_stages = 50;  ///< T = 1 s
  int threads = 1;      ///< crocoddyl's default is 2 whatever the machine: always set
  int max_iterations = 100;
  bool record = false;    ///< per-iteration history and the initial guess's cost (a callback reads them)
  VectorXd torque_limit;  ///< BoxFDDP: the box [-limit, limit] on every running node
  double th_stop = 0;     ///< > 0: set; otherwise crocoddyl's default
};

/// The benchmark's initial guess from (q0, v0): every x_i = (q0, v0), u_i = problem.quasiStatic (forward
/// dynamics: the gravity torque at q0; inverse dynamics: zero acceleration).
std::unique_ptr<Runner> makeCroc(const std::string& name, CrocMethod method, const CrocSpec& spec);

/// Largest |a_crocoddyl - pinocchio::aba| over random (q, v, u): crocoddyl's forward dynamics (compiled into
/// libcrocoddyl against its own pinocchio) against pinocchio::aba compiled here. Far above 1e-9: libcrocoddyl
/// and the pinocchio headers disagree on the Model layout (toolchain.md).
double crocAbaMismatch(const pinocchio::Model& model, int samples, unsigned seed);

}  // namespace bench
