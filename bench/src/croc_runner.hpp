#pragma once
// One crocoddyl solver on one case, behind a common interface so the sweep can interleave any of them:
// FDDP and DDP on the forward-dynamics problem (CrocArm) and SolverIntro on crocoddyl's inverse-dynamics
// problem (CrocInvDyn). No crocoddyl header here.

#include <Eigen/Core>
#include <memory>
#include <pinocchio/multibody/model.hpp>
#include <string>
#include <vector>

#include "croc_arm.hpp"

namespace bench {

enum class CrocMethod { FDDP, DDP, IntroInvDyn };

class CrocRunner {
 public:
  virtual ~CrocRunner() = default;
  /// The benchmark's initial guess from (q0, v0): every x_i = (q0, v0); controls from crocoddyl's
  /// quasiStatic (forward dynamics: gravity torque at q0; inverse dynamics: zero acceleration).
  virtual void setInitialState(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) = 0;
  virtual CrocSolveResult solve() = 0;
  virtual std::size_t threads() const = 0;
  virtual double stopThreshold() const = 0;
  /// Total cost crocoddyl assigns to the trajectory q_i, v_i (N + 1), a_i, u_i (N) with u_i = ID(q_i, v_i,
  /// a_i): the forward-dynamics problem takes u as its control, the inverse-dynamics problem takes a.
  virtual double trajectoryCost(const std::vector<Eigen::VectorXd>& q, const std::vector<Eigen::VectorXd>& v,
                                const std::vector<Eigen::VectorXd>& a,
                                const std::vector<Eigen::VectorXd>& u) = 0;
};

/// The paper's costs (28)/(29) on `model` with references q_ref, u_ref; options.solver is ignored (the
/// method says which solver).
std::unique_ptr<CrocRunner> makeCrocRunner(CrocMethod method, const pinocchio::Model& model,
                                           const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
                                           const CrocOptions& options);

/// crocoddyl's inverse-dynamics formulation (DifferentialActionModelFreeInvDynamics, controls = joint
/// accelerations, torque cost through ResidualModelJointEffort) solved by SolverIntro. Defined in
/// croc_invdyn.cpp.
std::unique_ptr<CrocRunner> makeCrocIntroInvDyn(const pinocchio::Model& model, const Eigen::VectorXd& q_ref,
                                                const Eigen::VectorXd& u_ref, const CrocOptions& options);

}  // namespace bench
