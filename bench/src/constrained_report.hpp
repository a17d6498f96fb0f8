#pragma once
// The constrained arm benchmark's output: markdown tables on stdout (per row; per initial state) and the
// JSON file with everything (instance, limits, per-state outcomes and times, checks, machine).

#include <string>
#include <vector>

#include "constrained_results.hpp"

namespace bench {

void printLimits(const ConstrainedInstance& instance);
void printTables(const ConstrainedInstance& instance, const std::vector<RowResults>& rows);
/// Returns true if every check passed.
bool printChecks(const std::vector<CheckResult>& checks);
void writeJson(const std::string& path, const ConstrainedInstance& instance, const RunContext& context,
               const std::vector<RowResults>& rows, const std::vector<CheckResult>& checks);

}  // namespace bench
