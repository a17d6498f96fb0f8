#pragma once
// --profile: loop one solver's solves on one case (1 thread), nothing else in the process worth attributing,
// for perf / callgrind.

#include <string>
#include <vector>

#include "cases.hpp"
#include "sweep.hpp"

namespace bench {

void runProfile(const Case& c, const std::vector<InitialState>& states, const std::string& solver, int N,
                int solves, const SweepSettings& settings);

/// --profile phases: kido's evaluate() and computeDirection() timed separately, at each thread count.
void runPhases(const Case& c, const std::vector<InitialState>& states, int N, const std::vector<int>& threads,
               int repeats, const SweepSettings& settings);

}  // namespace bench
