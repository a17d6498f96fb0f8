#pragma once
// The speed goals of issue 3, evaluated on the measured cells (medians of the time per iteration):
//   fddp : kido ≤ 0.35× FDDP for every robot and N, 1 thread
//   floor: kido ≤ 1.5× the dynamics floor for the 7-DOF robots at N = 50, 1 thread
//   threads: kido on 2 threads faster than on 1 for every robot at N = 100

#include <string>
#include <vector>

#include "sweep.hpp"

namespace bench {

struct GoalItem {
  std::string case_name;
  int N = 0;
  double value = 0;  ///< the ratio compared with the bound
  bool met = false;
};

struct Goal {
  std::string name, text;
  double bound = 0;
  std::vector<GoalItem> items;  ///< empty when the sweep had no cell the goal talks about
  bool met() const {
    if (items.empty()) return false;
    for (const GoalItem& i : items)
      if (!i.met) return false;
    return true;
  }
};

std::vector<Goal> evaluateGoals(const std::vector<Cell>& cells);

}  // namespace bench
