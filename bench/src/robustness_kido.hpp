#pragma once
// kido side of the robustness experiment: the benchmark's arm problem (costs (28)/(29)) and one trial of a
// kido::Solver from the paper's initialisation, reported as a TrialRecord.

#include <kido/kido.hpp>
#include <memory>
#include <string>

#include "arm_problem.hpp"
#include "robustness_trial.hpp"

namespace bench {

/// Sets (q0, v0), initialises the solver as the paper does (q_i = q0, v_i = v0, a_i = u_i = 0,
/// multipliers 0), solves and classifies the outcome: converged = SolverStatus::Converged (KKT error at
/// most options.kkt_tolerance). The solver's solution() is that of this trial afterwards.
TrialRecord runKidoTrial(kido::Problem& problem, kido::Solver& solver, const Eigen::VectorXd& q0,
                         const Eigen::VectorXd& v0);

/// Options as a one-line description, for the JSON.
std::string describe(const kido::SolverOptions& options);

}  // namespace bench
