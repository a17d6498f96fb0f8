#include "goals.hpp"

namespace bench {

std::vector<Goal> evaluateGoals(const std::vector<Cell>& cells) {
  Goal fddp{"kido_vs_fddp", "kido time per iteration <= 0.35x FDDP's, every robot and N, 1 thread", 0.35, {}};
  Goal floor{"kido_vs_floor_7dof_n50",
             "kido time per iteration <= 1.5x the floor, 7 DOF, N = 50, 1 thread",
             1.5,
             {}};
  Goal threads{
      "two_threads_faster_n100", "kido on 2 threads faster than on 1 (ratio 2/1 < 1), N = 100", 1.0, {}};
  for (const Cell& c : cells) {
    const double kido = c.record("kido").iterSummary().median;
    if (c.threads == 1) {
      const double r = kido / c.record("FDDP").iterSummary().median;
      fddp.items.push_back({c.case_name, c.N, r, r <= fddp.bound});
      if (c.nv == 7 && c.N == 50) {
        const double f = kido / c.floorMs();
        floor.items.push_back({c.case_name, c.N, f, f <= floor.bound});
      }
    }
    if (c.N == 100 && c.threads == 2) {
      for (const Cell& one : cells) {
        if (one.case_name == c.case_name && one.N == 100 && one.threads == 1) {
          const double r = kido / one.record("kido").iterSummary().median;
          threads.items.push_back({c.case_name, c.N, r, r < threads.bound});
        }
      }
    }
  }
  return {fddp, floor, threads};
}

}  // namespace bench
