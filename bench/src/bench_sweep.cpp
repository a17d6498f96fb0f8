// The Fig. 1 speed sweep of issue 3: kido (with and without line search) against crocoddyl 3.2.1's FDDP, DDP
// and Intro (crocoddyl's inverse-dynamics formulation) on fixed-base robots of 7, 14 and 32 DOF, N = 50/100,
// 1/2 threads, with the dynamics floor N·(t_RNEA + t_dRNEA) of each robot; correctness checks per robot.
// Table on stdout, JSON file (plotted by bench/plot_sweep.py). Usage: bench_sweep --help.
#include <Eigen/Core>
#include <crocoddyl/config.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <kido/build_info.hpp>
#include <pinocchio/config.hpp>

#include "args.hpp"
#include "cases.hpp"
#include "checks.hpp"
#include "goals.hpp"
#include "json_report.hpp"
#include "machine.hpp"
#include "profile_mode.hpp"
#include "report.hpp"
#include "robots.hpp"
#include "sweep.hpp"

#ifndef KIDO_BENCH_KIDO_VERSION
#define KIDO_BENCH_KIDO_VERSION "unknown"
#endif
#ifndef KIDO_BENCH_BUILD_FLAGS
#define KIDO_BENCH_BUILD_FLAGS "unknown"
#endif

int main(int argc, char** argv) {
  using namespace bench;
  const Args args = parseArgs(argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress visible when piped to a file
  // Eigen built with OpenMP (kido links it) runs large matrix products (m·n·k above ~1e5, i.e. the 32-DOF
  // Riccati and crocoddyl backward-pass products) on omp_get_max_threads() threads, behind the solvers'
  // thread settings: "1 thread" would use 2, and under load the hidden team's barriers cost 10x. Pin it to
  // one thread, so the thread count of a cell is the solvers' own (stage-parallel) threads. Eigen's
  // setting is a function-local static of an inline function, shared with libkido and libcrocoddyl.
  Eigen::setNbThreads(1);

  RunInfo info;
  info.mode = args.quick ? "quick" : "full";
  info.cpu = cpuModel();
  info.logical_cpus = cpuCount();
  info.load_start = loadAverage();
  info.kido_version = KIDO_BENCH_KIDO_VERSION;
  // bench/run.sh exports the repository state the core was built from (git describe --dirty).
  const char* source = std::getenv("KIDO_BENCH_SOURCE");
  info.kido_source = source ? source : "unknown (not run through bench/run.sh)";
  info.pinocchio_version = PINOCCHIO_VERSION;
  info.crocoddyl_version = CROCODDYL_VERSION;
  info.compiler = __VERSION__;
  info.build_flags = std::string(KIDO_BENCH_BUILD_FLAGS) + "; kido SIMD " + kido::simdInstructionSet();
  info.eigen_threads = Eigen::nbThreads();
  info.horizons = args.horizons;
  info.threads = args.threads;
  info.states = args.states;
  info.v_scale = args.v_scale;
  SweepSettings& settings = info.settings;
  settings.max_iterations = args.max_iterations;
  settings.max_repeats = args.max_repeats;
  settings.min_repeats = args.min_repeats;
  settings.budget_seconds = args.budget_seconds;
  settings.warmup = !args.quick;
  settings.floor_batches = args.quick ? 2 : 5;
  settings.seed = args.seed;

  // --- cases -------------------------------------------------------------------------------------
  std::vector<Case> cases;
  for (const RobotSpec& spec : knownRobots(args.robots_dir, args.iiwa_urdf)) {
    bool wanted = false;
    for (const std::string& r : args.robots) wanted = wanted || r == spec.name;
    if (!wanted) continue;
    if (spec.urdf.empty()) {
      info.skipped.push_back(spec.name + ": " + spec.missing_note);
      continue;
    }
    try {
      cases.push_back(makeRegulationCase(spec));
    } catch (const std::exception& e) {
      std::cerr << "bench_sweep: cannot build " << spec.name << ": " << e.what() << "\n";
      return 2;
    }
  }
  if (cases.empty()) {
    std::cerr << "bench_sweep: no robot to run (see --robots, --robots-dir)\n";
    for (const std::string& s : info.skipped) std::cerr << "  skipped " << s << "\n";
    return 2;
  }
  std::vector<CaseEntry> entries;
  for (const Case& c : cases)
    entries.push_back({&c, makeInitialStates(c, args.states, args.seed, args.v_scale)});

  if (args.profile == "phases") {
    runPhases(cases.front(), entries.front().states, args.profile_N, args.threads, args.profile_solves,
              settings);
    return 0;
  }
  if (!args.profile.empty()) {
    runProfile(cases.front(), entries.front().states, args.profile, args.profile_N, args.profile_solves,
               settings);
    return 0;
  }

  printHeader(info);
  for (const CaseEntry& e : entries)
    std::printf("robot %-7s: %d DOF, %s\n", e.c->name.c_str(), e.c->nv(), e.c->robot.c_str());
  std::printf("\n");

  // --- correctness checks per case (cheap; before the timings) ----------------------------------
  std::vector<CaseChecks> case_checks;
  for (const CaseEntry& e : entries) {
    case_checks.push_back(runCaseChecks(*e.c, e.states.front(), args.check_horizons, settings));
    printCaseChecks(case_checks.back());
  }
  std::printf("\n");

  // --- the sweep ---------------------------------------------------------------------------------
  std::vector<Cell> cells;
  for (const CaseEntry& e : entries) {
    for (int N : args.horizons) {
      for (int threads : args.threads) {
        std::cerr << "running " << e.c->name << " N = " << N << ", threads = " << threads << " ..."
                  << std::endl;
        cells.push_back(runCell(*e.c, e.states, N, threads, settings));
        printCell(cells.back());
        std::fflush(stdout);
      }
    }
  }
  printSummary(cells);
  const std::vector<Goal> goals = evaluateGoals(cells);
  printGoals(goals);

  const SweepChecks sweep_checks = checkSweep(cells);
  printSweepChecks(sweep_checks);
  bool all_ok = sweep_checks.kido_converged && sweep_checks.cost_vs_fddp_ok;
  for (const CaseChecks& k : case_checks) all_ok = all_ok && k.ok();
  for (const Cell& c : cells) {
    if (!c.croc_threads_ok) {
      std::printf("check sweep  : crocoddyl thread count differs from the requested one in %s N=%d thr=%d\n",
                  c.case_name.c_str(), c.N, c.threads);
      all_ok = false;
    }
  }
  info.load_end = loadAverage();
  std::printf("load avg  : %s at start, %s at end (2 threads on a loaded 2-CPU machine are unreliable)\n",
              info.load_start.c_str(), info.load_end.c_str());

  if (!writeJson(args.json, info, entries, cells, case_checks, sweep_checks, goals, all_ok)) {
    std::cerr << "bench_sweep: cannot write " << args.json << "\n";
    return 2;
  }
  std::printf("JSON written to %s\n", args.json.c_str());
  if (!all_ok) {
    std::fprintf(stderr, "bench_sweep: correctness check FAILED\n");
    return 1;
  }
  return 0;
}
