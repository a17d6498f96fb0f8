#pragma once
// Correctness checks of the robustness experiment (never timing): a converged kido solution is a dynamically
// consistent trajectory of pinocchio's forward dynamics, and crocoddyl reports what we plot for it.

#include <kido/kido.hpp>
#include <pinocchio/multibody/model.hpp>
#include <vector>

#include "robustness_croc.hpp"

namespace bench {

/// kido's trajectory against pinocchio's forward dynamics driven by kido's torques u_i, explicit Euler
/// q+ = q ⊕ dt v, v+ = v + dt aba(q, v, u) (inf-norms over q and v, maxima over the stages).
struct DynamicsConsistency {
  double rollout = 0;   ///< |(q_sim, v_sim) - (q_i, v_i)|: one open-loop simulation from (q_0, v_0)
  double one_step = 0;  ///< |Euler step from (q_i, v_i, u_i) - (q_{i+1}, v_{i+1})|: one step per stage
  /// max over i of one-step defect_i / ((1 + |M(q_i)^-1|_2) kkt + 1e-12): at most 1 whenever the trajectory
  /// satisfies (2)-(4) to within the KKT error `kkt`, since defect_i <= |(4)| + |M^-1| |Δτ (ID - u)|.
  double one_step_ratio = 0;
};
DynamicsConsistency dynamicsConsistency(const pinocchio::Model& model, const kido::Solution& solution,
                                        double dt, double kkt);

/// Largest relative difference, over a crocoddyl run's iterations, between solver.get_stop() and
/// |d_0 + d_1 / 2| from solver.get_d(): zero if crocoddyl's stop is the expected full-step decrease.
double stopDefinitionMismatch(const CrocTrialRun& run);

/// kido's solution as crocoddyl's trajectory: xs_i = (q_i, v_i), us_i = u_i.
void toCrocTrajectory(const kido::Solution& s, std::vector<Eigen::VectorXd>& xs,
                      std::vector<Eigen::VectorXd>& us);

}  // namespace bench
