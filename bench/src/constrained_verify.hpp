#pragma once
// Correctness checks of the constrained arm benchmark (never timing): kido converges to KKT <= 1e-8 with
// every bound of its problem satisfied to 1e-8 at every stage and states that pinocchio::aba with explicit
// Euler reproduces from its torques; crocoddyl's result respects its box; the instance is meaningful (the
// unconstrained optimum violates the torque limits from every initial state).

#include <vector>

#include "constrained_results.hpp"

namespace bench {

constexpr double kConstrainedKktTolerance = 1e-8;
constexpr double kBoundTolerance = 1e-8;
/// kido's one-step defect against pinocchio::aba with explicit Euler (the sweep's tolerance).
constexpr double kOneStepTolerance = 1e-8;
/// crocoddyl projects its controls onto the box: any violation is a bug.
constexpr double kBoxTolerance = 1e-12;
/// The unconstrained optimum must exceed the torque limits by at least this (N m) from every calibration
/// state.
constexpr double kMinUnconstrainedExcess = 1e-2;

/// The torque-excess check covers the first `calibration_states` states (those the limits come from).
std::vector<CheckResult> verify(const std::vector<RowResults>& rows, int calibration_states);

}  // namespace bench
