#pragma once
// kido side of the robustness experiment: the benchmark's arm problem (costs (28)/(29)) and one trial of a
// kido::Solver from the paper's initialisation, reported as a TrialRecord.

#include <kido/kido.hpp>
#include <memory>
#include <string>

#include "robustness_trial.hpp"

namespace bench {

/// The benchmark's arm problem (bench_arm.cpp before the sweep, croc_arm.cpp): running 0.5|q - q_ref|^2 +
/// 0.5|v|^2 + 0.5e-3|u - u_ref|^2 (times dt), terminal 0.5|q_N - q_ref|^2 + 0.5|v_N|^2.
std::shared_ptr<kido::Problem> buildArmProblem(const std::shared_ptr<kido::Robot>& robot,
                                               const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
                                               int num_stages, double horizon);

/// Sets (q0, v0), initialises the solver as the paper does (q_i = q0, v_i = v0, a_i = u_i = 0,
/// multipliers 0), solves and classifies the outcome: converged = SolverStatus::Converged (KKT error at
/// most options.kkt_tolerance). The solver's solution() is that of this trial afterwards.
TrialRecord runKidoTrial(kido::Problem& problem, kido::Solver& solver, const Eigen::VectorXd& q0,
                         const Eigen::VectorXd& v0);

/// Options as a one-line description, for the JSON.
std::string describe(const kido::SolverOptions& options);

}  // namespace bench
