#pragma once
// The JSON of a sweep run: every figure the table shows and more (per-state iterations, costs, statuses,
// initial states, floor samples' order statistics, machine, versions, load averages). bench/plot_sweep.py
// reads it.

#include <string>
#include <vector>

#include "cases.hpp"
#include "checks.hpp"
#include "goals.hpp"
#include "run_info.hpp"
#include "sweep.hpp"

namespace bench {

struct CaseEntry {
  const Case* c = nullptr;
  std::vector<InitialState> states;
};

/// Returns false if the file cannot be written.
bool writeJson(const std::string& path, const RunInfo& info, const std::vector<CaseEntry>& cases,
               const std::vector<Cell>& cells, const std::vector<CaseChecks>& case_checks,
               const SweepChecks& sweep_checks, const std::vector<Goal>& goals, bool all_ok);

}  // namespace bench
