#pragma once
// The verbose iteration table, in the style of Ipopt's.

#include "kido/solver/solver.hpp"

namespace kido {

void printIterationHeader(const Problem& problem, const SolverOptions& options);
void printIterationRow(const IterationStats& stats);
void printIterationSummary(const SolverResult& result);

}  // namespace kido
