#include "report.hpp"

#include <cstdio>
#include <string>

namespace bench {

namespace {

std::string fmt(const Summary& s, int precision) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.*f [%.*f-%.*f] (%.*f-%.*f)", precision, s.median, precision, s.q1,
                precision, s.q3, precision, s.min, precision, s.max);
  return buf;
}

}  // namespace

void printHeader(const RunInfo& info) {
  std::printf(
      "kido benchmark sweep (issue 3, the paper's Fig. 1): kido vs crocoddyl FDDP, DDP and Intro "
      "(inverse dynamics)\n"
      "machine   : %s, %d logical CPUs\n"
      "versions  : kido %s, pinocchio %s (headers), crocoddyl %s (headers), compiler %s\n"
      "build     : %s; Eigen GEMM threads %d\nkido src  : %s\nload avg  : %s (1/5/15 min, at start)\n"
      "mode      : %s; T = %g s; %d initial states (q0 in [-1, 1] clipped to the limits, v0 in [%g, %g]), "
      "seed %u;\n            repeats per cell: %d-%d within a budget of %g s; max %d iterations\n",
      info.cpu.c_str(), info.logical_cpus, info.kido_version.c_str(), info.pinocchio_version.c_str(),
      info.crocoddyl_version.c_str(), info.compiler.c_str(), info.build_flags.c_str(), info.eigen_threads,
      info.kido_source.c_str(), info.load_start.c_str(), info.mode.c_str(), info.settings.horizon,
      info.states, -info.v_scale, info.v_scale, info.settings.seed, info.settings.min_repeats,
      info.settings.max_repeats, info.settings.budget_seconds, info.settings.max_iterations);
  for (const std::string& s : info.skipped) std::printf("skipped   : %s\n", s.c_str());
  std::printf("\n");
}

void printCell(const Cell& cell) {
  std::printf("%s (nv = %d), N = %d, %d thread%s: %d repeats x %zu states, floor %.4f ms, load %s -> %s\n",
              cell.case_name.c_str(), cell.nv, cell.N, cell.threads, cell.threads > 1 ? "s" : "",
              cell.repeats, cell.records.front().converged.size(), cell.floorMs(), cell.load_start.c_str(),
              cell.load_end.c_str());
  std::printf("  %-13s %-7s %-40s %-40s %11s %5s\n", "solver", "iters", "solve ms: median [IQR] (min-max)",
              "iter ms: median [IQR] (min-max)", "median cost", "conv");
  for (const Record& r : cell.records) {
    char iters[32], conv[16];
    std::snprintf(iters, sizeof iters, "%d-%d", r.minIterations(), r.maxIterations());
    std::snprintf(conv, sizeof conv, "%d/%zu", r.convergedCount(), r.converged.size());
    std::printf("  %-13s %-7s %-40s %-40s %11.5g %5s%s\n", r.solver.c_str(), iters,
                fmt(r.solveSummary(), 3).c_str(), fmt(r.iterSummary(), 4).c_str(), summarize(r.cost).median,
                conv, r.deterministic ? "" : " *");
  }
  for (const Record& r : cell.records)
    for (std::size_t st = 0; st < r.status.size(); ++st)
      if (!r.converged[st])
        std::printf("    not converged: %s state %zu: %s after %d iterations, %s %.3g, cost %.6g\n",
                    r.solver.c_str(), st, r.status[st].c_str(), r.iterations[st],
                    r.solver.rfind("kido", 0) == 0 ? "KKT error" : "stop", r.final_stop[st], r.cost[st]);
  std::printf("\n");
}

void printSummary(const std::vector<Cell>& cells) {
  std::printf(
      "Fig. 1 summary: median ms per iteration (solve time / iterations, per solve); floor = N (t_RNEA + "
      "t_dRNEA),\nsingle-threaded, sampled between the cell's solves. (* = iterations or cost differed "
      "between "
      "repeats)\n");
  std::printf("%-7s %3s %4s %3s %8s %8s %9s %8s %8s %8s %9s %9s %9s\n", "robot", "nv", "N", "thr", "floor",
              "kido", "kido-noLS", "FDDP", "DDP", "Intro", "kido/FDDP", "kido/flr", "kido/Intr");
  for (const Cell& c : cells) {
    const double k = c.record("kido").iterSummary().median;
    const double f = c.record("FDDP").iterSummary().median,
                 in = c.record("Intro-invdyn").iterSummary().median;
    std::printf("%-7s %3d %4d %3d %8.4f %8.4f %9.4f %8.4f %8.4f %8.4f %8.2fx %8.2fx %8.2fx\n",
                c.case_name.c_str(), c.nv, c.N, c.threads, c.floorMs(), k,
                c.record("kido-noLS").iterSummary().median, f, c.record("DDP").iterSummary().median, in,
                k / f, k / c.floorMs(), k / in);
  }
  std::printf("\n");
}

void printGoals(const std::vector<Goal>& goals) {
  std::printf("Goals (issue 3; timing is reported, never asserted):\n");
  for (const Goal& g : goals) {
    std::printf("  %-4s %s:", g.items.empty() ? "n/a" : (g.met() ? "MET" : "NOT"), g.text.c_str());
    for (const GoalItem& i : g.items)
      std::printf(" %s N=%d %.2f%s", i.case_name.c_str(), i.N, i.value, i.met ? "" : "(!)");
    std::printf("\n");
  }
  std::printf("\n");
}

void printCaseChecks(const CaseChecks& k) {
  std::printf("check %-7s: crocoddyl forward dynamics vs pinocchio::aba max |da| = %.2e (%s, tol %.0e)\n",
              k.case_name.c_str(), k.aba_mismatch, k.aba_ok ? "ok" : "FAILED", kAbaTolerance);
  std::printf(
      "check %-7s: one common trajectory's cost: kido %.12g, crocoddyl fwd-dyn %.12g, crocoddyl inv-dyn "
      "%.12g, max rel. gap %.2e (%s, tol %.0e)\n",
      k.case_name.c_str(), k.cost_kido, k.cost_croc_fwd, k.cost_croc_inv, k.cost_rel_gap,
      k.cost_ok ? "ok" : "FAILED", kCostTolerance);
  for (const DynamicsReplay& r : k.replays)
    std::printf(
        "check %-7s: kido's torques through pinocchio::aba + explicit Euler, N=%d (%s in %d it., KKT %.1e): "
        "one-step defect %.2e (tol %.0e), open-loop rollout %.2e (tol %.0e)\n",
        k.case_name.c_str(), r.N, r.converged ? "converged" : "NOT converged", r.iterations, r.kkt_error,
        r.step_defect, kStepDefectTolerance, r.rollout_error, kRolloutTolerance);
  std::printf("check %-7s: %s\n", k.case_name.c_str(), k.ok() ? "ok" : "FAILED");
}

void printSweepChecks(const SweepChecks& k) {
  auto gap = [](double g) {
    char buf[32];
    if (g < 0) return std::string("n/a");
    std::snprintf(buf, sizeof buf, "%.2f%%", 100 * g);
    return std::string(buf);
  };
  std::printf("check sweep  : every kido solve converged: %s\n", k.kido_converged ? "ok" : "FAILED");
  std::printf(
      "check sweep  : kido vs FDDP final cost over %d converged pairs: %s; worst gap N=50 %s (tol %.2f%%), "
      "other N %s (explicit vs semi-implicit Euler: optima differ by O(dt))\n",
      k.compared, k.cost_vs_fddp_ok ? "ok" : "FAILED", gap(k.worst_gap_n50).c_str(),
      100 * fddpCostTolerance(50), gap(k.worst_gap_other).c_str());
  for (const std::string& f : k.failures) std::printf("  %s\n", f.c_str());
  for (const std::string& n : k.notes) std::printf("  note: %s\n", n.c_str());
}

}  // namespace bench
