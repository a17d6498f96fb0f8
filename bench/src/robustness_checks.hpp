#pragma once
// Correctness checks of the robustness experiment (never timing): a converged kido solution is a dynamically
// consistent trajectory of pinocchio's forward dynamics, and crocoddyl reports what we plot for it.

#include <kido/kido.hpp>
#include <pinocchio/multibody/model.hpp>
#include <vector>

#include "robustness_croc.hpp"

namespace bench {

/// Simulates kido's torques u_i from (q_0, v_0) with pinocchio::aba and explicit Euler,
/// q+ = q ⊕ dt v, v+ = v + dt aba(q, v, u), and returns the largest |q_sim - q_i|, |v_sim - v_i| (inf-norm)
/// over the horizon.
double simulationMismatch(const pinocchio::Model& model, const kido::Solution& solution, double dt);

/// Largest relative difference, over a crocoddyl run's iterations, between solver.get_stop() and
/// |d_0 + d_1 / 2| from solver.get_d(): zero if crocoddyl's stop is the expected full-step decrease.
double stopDefinitionMismatch(const CrocTrialRun& run);

/// kido's solution as crocoddyl's trajectory: xs_i = (q_i, v_i), us_i = u_i.
void toCrocTrajectory(const kido::Solution& s, std::vector<Eigen::VectorXd>& xs,
                      std::vector<Eigen::VectorXd>& us);

}  // namespace bench
