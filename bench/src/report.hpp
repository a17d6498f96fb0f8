#pragma once
// Human-readable output on stdout: per-cell solver table, the Fig. 1 summary with ratios, goals, checks.

#include <vector>

#include "cases.hpp"
#include "checks.hpp"
#include "goals.hpp"
#include "run_info.hpp"
#include "sweep.hpp"

namespace bench {

void printHeader(const RunInfo& info);
void printCell(const Cell& cell);
void printSummary(const std::vector<Cell>& cells);
void printGoals(const std::vector<Goal>& goals);
void printCaseChecks(const CaseChecks& k);
void printSweepChecks(const SweepChecks& k);

}  // namespace bench
