// The paper's Fig. 2 robustness experiment (issue 3) with many trials: the benchmark's 7-DOF arm problem
// (costs (28)/(29), T = 1 s, N = 50) from random initial states q̄ ~ U[-1, 1] (clipped into the joint
// limits), v̄ ~ U[-10, 10], solved by kido (full Newton steps; line search; exact Hessian with line search)
// and crocoddyl 3.2.1 FDDP and DDP. Per solver: converged / diverged / stalled, iterations and time to
// converge; per trial and iterate: the solver's optimality measure (JSON; bench/plot_robustness.py plots
// it). Correctness checks (never timing) make the exit status 1 if one fails.
//
// Usage: bench_robustness [--trials 200] [--seed K] [--max-iterations 300] [--json PATH] [--urdf PATH]
//                         [--quick]
#include <algorithm>
#include <cmath>
#include <crocoddyl/config.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <kido/kido.hpp>
#include <pinocchio/config.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "croc_arm.hpp"
#include "json.hpp"
#include "robustness_checks.hpp"
#include "robustness_croc.hpp"
#include "robustness_kido.hpp"
#include "robustness_summary.hpp"

#ifndef KIDO_BENCH_ROBUSTNESS_JSON
#define KIDO_BENCH_ROBUSTNESS_JSON "build/bench/bench_robustness.json"
#endif
#ifndef KIDO_BENCH_DEFAULT_URDF
#define KIDO_BENCH_DEFAULT_URDF ""
#endif
#ifndef KIDO_BENCH_KIDO_VERSION
#define KIDO_BENCH_KIDO_VERSION "unknown"
#endif
#ifndef KIDO_BENCH_BUILD_FLAGS
#define KIDO_BENCH_BUILD_FLAGS "unknown"
#endif

namespace {

using Eigen::VectorXd;

constexpr double kHorizon = 1.0;
constexpr int kStages = 50;
constexpr double kVelocityScale = 10.0;
constexpr double kKktTolerance = 1e-8;
/// Converged kido trajectories against pinocchio::aba + explicit Euler driven by their torques: the
/// one-step defect must stay within its bound from the KKT error (ratio <= 1, robustness_checks.hpp); the
/// open-loop rollout amplifies those <= 1e-8 residuals through the dynamics, so it only guards against
/// gross disagreement.
constexpr double kRolloutTolerance = 1e-4;
/// crocoddyl's and kido's costs at the same trajectory (relative).
constexpr double kCostTolerance = 1e-12;
/// How many trials are cross-checked against the benchmark's CrocArm (croc_arm.cpp) (two more crocoddyl
/// solves each).
constexpr int kCrossCheckTrials = 5;

struct Args {
  bool quick = false;
  int trials = 200;
  bool trials_given = false;
  unsigned seed = 20210530;
  int max_iterations = 300;
  std::string json = KIDO_BENCH_ROBUSTNESS_JSON;
  std::string urdf = KIDO_BENCH_DEFAULT_URDF;
};

[[noreturn]] void usage(const char* prog, int code) {
  std::cerr << "usage: " << prog
            << " [--trials 200] [--seed K] [--max-iterations 300] [--json PATH] [--urdf PATH] [--quick]\n"
               "  --seed K   trial t starts from std::mt19937(K + t) (default 20210530)\n"
               "  --quick    5 trials unless --trials is given; correctness checks only, exit status 1 if\n"
               "             one fails (timings are printed, never checked)\n";
  std::exit(code);
}

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(argv[0], 2);
      return argv[++i];
    };
    if (s == "--quick") {
      a.quick = true;
    } else if (s == "--trials") {
      a.trials = std::stoi(value());
      a.trials_given = true;
    } else if (s == "--seed") {
      a.seed = static_cast<unsigned>(std::stoul(value()));
    } else if (s == "--max-iterations") {
      a.max_iterations = std::stoi(value());
    } else if (s == "--json") {
      a.json = value();
    } else if (s == "--urdf") {
      a.urdf = value();
    } else if (s == "-h" || s == "--help") {
      usage(argv[0], 0);
    } else {
      std::cerr << "unknown option " << s << "\n";
      usage(argv[0], 2);
    }
  }
  if (a.quick && !a.trials_given) a.trials = 5;
  if (a.trials < 1 || a.max_iterations < 1) usage(argv[0], 2);
  if (a.urdf.empty()) {
    std::cerr << "no URDF: pass --urdf path/to/panda.urdf\n";
    std::exit(2);
  }
  return a;
}

std::string firstLineValue(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return line.substr(line.find_first_not_of(" \t:", key.size()));
  return "unknown";
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return in ? one + " " + five + " " + fifteen : "unknown";
}

/// The correctness checks: each one's worst value against its tolerance.
struct Check {
  std::string name;
  double worst = 0;
  double tolerance = 0;
  bool ok = true;
  void add(double value, bool pass) {
    worst = std::max(worst, std::isfinite(value) ? value : INFINITY);
    ok = ok && pass;
  }
};

struct Checks {
  Check kkt{"converged kido trials: final KKT error <= 1e-8", 0, kKktTolerance};
  Check one_step{"converged kido trials: aba explicit-Euler one-step defect / its bound from the KKT error",
                 0, 1.0};
  Check rollout{"converged kido trials: |(q, v) - aba explicit-Euler rollout of u|_inf", 0,
                kRolloutTolerance};
  Check cost{"crocoddyl cost vs kido cost at the same trajectory (relative)", 0, kCostTolerance};
  Check stop{"crocoddyl get_stop() vs |d_0 + d_1/2| from get_d() (relative)", 0, 1e-12};
  Check crocarm{"robustness_croc vs the benchmark's CrocArm: |cost difference| (+inf if iterations differ)",
                0, 0};
  std::vector<Check*> all() { return {&kkt, &one_step, &rollout, &cost, &stop, &crocarm}; }
};

struct Experiment {
  std::shared_ptr<kido::Robot> robot;
  VectorXd q_ref, u_ref;
  std::shared_ptr<kido::Problem> problem;
  std::vector<std::unique_ptr<kido::Solver>> kido_solvers;
  std::vector<std::unique_ptr<bench::RobustnessCroc>> croc_solvers;
  std::vector<std::unique_ptr<bench::CrocArm>> croc_references;  // croc_arm.cpp's, for the cross-check
  std::vector<bench::SolverRun> runs;                            // kido variants first, then crocoddyl
};

kido::SolverOptions kidoOptions(const Args& args, bool line_search, bool exact_hessian, bool switch_hessian) {
  kido::SolverOptions o;
  o.max_iterations = args.max_iterations;
  o.kkt_tolerance = kKktTolerance;
  o.line_search = line_search;
  o.exact_hessian = exact_hessian;
  o.switch_to_exact_hessian = switch_hessian;
  return o;
}

Experiment setUp(const Args& args) {
  Experiment e;
  e.robot = std::make_shared<kido::Robot>(
      kido::Robot::fromUrdfFile(args.urdf, {"panda_finger_joint1", "panda_finger_joint2"}));
  const int n = e.robot->nv();
  e.q_ref.resize(n);
  e.q_ref << 0, M_PI / 2, 0, M_PI / 2, 0, M_PI / 2, 0;
  e.q_ref = e.q_ref.cwiseMax(e.robot->lowerPositionLimit()).cwiseMin(e.robot->upperPositionLimit());
  e.u_ref = e.robot->gravityTorque(e.q_ref);
  e.problem = bench::buildArmProblem(e.robot, e.q_ref, e.u_ref, kStages, kHorizon);
  const std::string kkt = "KKT error: l2 norm of the KKT residual (kido's SolverResult::history kkt_error)";
  const std::vector<std::pair<std::string, kido::SolverOptions>> variants = {
      {"kido-noLS (full Newton, Gauss-Newton: the paper)", kidoOptions(args, false, false, false)},
      {"kido GN (line search, no Hessian switch)", kidoOptions(args, true, false, false)},
      {"kido (defaults: line search, Hessian switch)", kidoOptions(args, true, false, true)},
      {"kido exact Hessian (line search)", kidoOptions(args, true, true, false)}};
  for (const auto& [name, options] : variants) {
    e.kido_solvers.push_back(std::make_unique<kido::Solver>(e.problem, options));
    e.runs.push_back({name, bench::describe(options), kkt, kKktTolerance, {}});
  }
  for (bench::CrocSolver type : {bench::CrocSolver::FDDP, bench::CrocSolver::DDP}) {
    e.croc_solvers.push_back(std::make_unique<bench::RobustnessCroc>(e.robot->model(), e.q_ref, e.u_ref, type,
                                                                     kStages, kHorizon, args.max_iterations));
    const bench::RobustnessCroc& c = *e.croc_solvers.back();
    e.runs.push_back({bench::toString(type),
                      c.settings(),
                      "stop: crocoddyl's stopping value, |d_0 + d_1/2| = the expected cost decrease of a "
                      "full step from iterate k (its backward pass at iterate k), read in the callback of "
                      "iteration k + 1; converged = solve() true (feasible and stop < th_stop)",
                      c.stopThreshold(),
                      {}});
    bench::CrocOptions co;
    co.num_stages = kStages;
    co.horizon = kHorizon;
    co.threads = 1;
    co.max_iterations = args.max_iterations;
    co.solver = type;
    e.croc_references.push_back(std::make_unique<bench::CrocArm>(e.robot->model(), e.q_ref, e.u_ref, co));
  }
  return e;
}

void checkKidoTrial(const Experiment& e, const kido::Solver& solver, bench::TrialRecord& t, Checks& checks) {
  if (t.outcome != bench::Outcome::Converged) return;
  const double kkt = std::max(t.final_measure, t.history.back().measure);
  checks.kkt.add(kkt, kkt <= kKktTolerance);
  const bench::DynamicsConsistency d =
      bench::dynamicsConsistency(e.robot->model(), solver.solution(), e.problem->timeStep(), kkt);
  t.rollout_drift = d.rollout;
  t.one_step_defect = d.one_step;
  checks.one_step.add(d.one_step_ratio, d.one_step_ratio <= 1.0);
  checks.rollout.add(d.rollout, d.rollout <= kRolloutTolerance);
}

/// crocoddyl's cost against kido's at two trajectories: kido's initial guess (q̄, v̄, u = 0; kido's
/// iterate-0 cost) and kido's converged solution.
void checkCosts(Experiment& e, const kido::Solver& solver, const bench::TrialRecord& t, Checks& checks) {
  if (t.outcome != bench::Outcome::Converged) return;
  std::vector<VectorXd> xs, us;
  bench::toCrocTrajectory(solver.solution(), xs, us);
  bench::RobustnessCroc& croc = *e.croc_solvers.front();
  auto compare = [&](double croc_cost, double kido_cost) {
    const double rel = std::abs(croc_cost - kido_cost) / std::max(std::abs(kido_cost), 1e-300);
    checks.cost.add(rel, rel <= kCostTolerance);
  };
  compare(croc.costAt(xs, us), t.final_cost);
  VectorXd x0(t.q0.size() + t.v0.size());
  x0 << t.q0, t.v0;
  xs.assign(xs.size(), x0);
  us.assign(us.size(), VectorXd::Zero(t.q0.size()));
  compare(croc.costAt(xs, us), t.history.front().cost);
}

void crossCheckCrocArm(bench::CrocArm& reference, const bench::TrialRecord& t, Checks& checks) {
  reference.setInitialState(t.q0, t.v0);
  const bench::CrocSolveResult r = reference.solve();
  const bool same = r.iterations == t.iterations && r.converged == (t.outcome == bench::Outcome::Converged);
  const double diff = same ? std::abs(r.cost - t.final_cost) : INFINITY;
  checks.crocarm.add(diff, same && (diff == 0 || !std::isfinite(r.cost)));
}

void runTrial(Experiment& e, const Args& args, int trial, Checks& checks) {
  const unsigned seed = args.seed + static_cast<unsigned>(trial);
  VectorXd q0, v0;
  bench::drawInitialState(seed, e.robot->lowerPositionLimit(), e.robot->upperPositionLimit(), kVelocityScale,
                          q0, v0);
  auto stamp = [&](bench::TrialRecord t) {
    t.trial = trial;
    t.seed = seed;
    t.q0 = q0;
    t.v0 = v0;
    return t;
  };
  for (std::size_t k = 0; k < e.kido_solvers.size(); ++k) {
    kido::Solver& solver = *e.kido_solvers[k];
    e.runs[k].trials.push_back(stamp(bench::runKidoTrial(*e.problem, solver, q0, v0)));
    checkKidoTrial(e, solver, e.runs[k].trials.back(), checks);
    if (k == 0) checkCosts(e, solver, e.runs[k].trials.back(), checks);
  }
  for (std::size_t c = 0; c < e.croc_solvers.size(); ++c) {
    const bench::CrocTrialRun run = e.croc_solvers[c]->solve(q0, v0);
    const double stop_mismatch = bench::stopDefinitionMismatch(run);
    checks.stop.add(stop_mismatch, stop_mismatch <= checks.stop.tolerance);
    bench::SolverRun& out = e.runs[e.kido_solvers.size() + c];
    out.trials.push_back(stamp(bench::toTrialRecord(run, args.max_iterations)));
    if (trial < kCrossCheckTrials) crossCheckCrocArm(*e.croc_references[c], out.trials.back(), checks);
  }
}

std::string fmtSummary(const bench::Summary& s, int precision) {
  if (s.count == 0) return "-";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.*f [%.*f-%.*f] (%.*f-%.*f)", precision, s.median, precision, s.q1,
                precision, s.q3, precision, s.min, precision, s.max);
  return buf;
}

void printTable(const Experiment& e) {
  std::printf("\n%-48s %9s %8s %7s  %-30s  %-36s\n", "solver", "converged", "diverged", "stalled",
              "iterations (converged)", "time ms (converged)");
  for (const bench::SolverRun& run : e.runs) {
    const bench::SolverSummary s = bench::summarize(run);
    std::printf("%-48s %5d/%-3zu %8d %7d  %-30s  %-36s\n", run.name.c_str(), s.converged, run.trials.size(),
                s.diverged, s.stalled, fmtSummary(s.iterations, 0).c_str(), fmtSummary(s.time_ms, 2).c_str());
  }
  std::printf("(median [interquartile range] (min-max))\n");
}

void printKidoFailures(const Experiment& e) {
  for (std::size_t k = 0; k < e.kido_solvers.size(); ++k)
    for (const bench::TrialRecord& t : e.runs[k].trials)
      if (t.outcome != bench::Outcome::Converged)
        std::printf("kido failure: %s, trial %d (seed %u): %s, %s after %d iterations, last KKT %.3e: %s\n",
                    e.runs[k].name.c_str(), t.trial, t.seed, bench::toString(t.outcome), t.status.c_str(),
                    t.iterations, t.final_measure, t.reason.c_str());
}

bool printChecks(Checks& checks) {
  bool ok = true;
  std::printf("\nchecks:\n");
  for (const Check* c : checks.all()) {
    std::printf("  %-4s %s: worst %.3e (tolerance %.1e)\n", c->ok ? "ok" : "FAIL", c->name.c_str(), c->worst,
                c->tolerance);
    ok = ok && c->ok;
  }
  return ok;
}

std::string machineJson(const std::string& load_start) {
  std::ostringstream o;
  const char* source = std::getenv("KIDO_BENCH_SOURCE");
  o << "{\"cpu\": " << bench::json::str(firstLineValue("/proc/cpuinfo", "model name"))
    << ", \"logical_cpus\": " << std::thread::hardware_concurrency()
    << ", \"load_average_start\": " << bench::json::str(load_start)
    << ", \"load_average_end\": " << bench::json::str(loadAverage())
    << ", \"kido_version\": " << bench::json::str(KIDO_BENCH_KIDO_VERSION)
    << ", \"kido_source\": " << bench::json::str(source ? source : "unknown")
    << ", \"pinocchio\": " << bench::json::str(PINOCCHIO_VERSION)
    << ", \"crocoddyl\": " << bench::json::str(CROCODDYL_VERSION)
    << ", \"compiler\": " << bench::json::str(__VERSION__) << ", \"build\": "
    << bench::json::str(std::string(KIDO_BENCH_BUILD_FLAGS) + "; kido SIMD " + kido::simdInstructionSet())
    << "}";
  return o.str();
}

void writeJson(const Args& args, const Experiment& e, Checks& checks, const std::string& load_start,
               bool all_ok) {
  std::ofstream js(args.json);
  js << "{\n  \"benchmark\": \"robustness (paper Fig. 2)\",\n  \"mode\": "
     << (args.quick ? "\"quick\"" : "\"full\"") << ",\n  \"machine\": " << machineJson(load_start)
     << ",\n  \"problem\": "
     << bench::json::str(
            "panda, fingers locked (7 DOF); running dt*(0.5|q-q_ref|^2 + 0.5|v|^2 + "
            "0.5e-3|u-u_ref|^2), terminal 0.5|q_N-q_ref|^2 + 0.5|v_N|^2; q_ref = [0, pi/2, 0, "
            "pi/2, 0, pi/2, 0] clipped into the limits, u_ref = gravity(q_ref); T = 1, N = 50")
     << ",\n  \"initial_states\": "
     << bench::json::str(
            "trial t: mt19937(seed + t); q0 = 7 draws U[-1, 1] clipped into the joint limits, "
            "then v0 = 7 draws U[-10, 10]")
     << ",\n  \"seed\": " << args.seed << ", \"trials\": " << args.trials
     << ", \"max_iterations\": " << args.max_iterations << ",\n  \"outcomes\": "
     << bench::json::str(
            "converged: the solver's own test (kido: KKT <= 1e-8; crocoddyl: solve() true). "
            "diverged: exception, non-finite values (history or returned trajectory), a "
            "numerical failure reported by kido, or final cost > 1e3 x the initial guess's. "
            "stalled: any other non-converged end (iteration cap, line search failure, "
            "crocoddyl's regularisation at reg_max)")
     << ",\n  \"checks\": {";
  bool first = true;
  for (const Check* c : checks.all()) {
    js << (first ? "" : ", ") << bench::json::str(c->name) << ": {\"worst\": " << bench::json::num(c->worst)
       << ", \"tolerance\": " << bench::json::num(c->tolerance) << ", \"ok\": " << (c->ok ? "true" : "false")
       << "}";
    first = false;
  }
  js << "}, \"all_ok\": " << (all_ok ? "true" : "false") << ",\n  \"solvers\": [";
  for (std::size_t i = 0; i < e.runs.size(); ++i)
    js << (i ? "," : "") << "\n    " << bench::jsonSolverRun(e.runs[i]);
  js << "\n  ]\n}\n";
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  const std::string load_start = loadAverage();
  std::cout << "kido robustness (paper Fig. 2): 7-DOF arm (panda, fingers locked), costs (28)/(29), T = "
            << kHorizon << " s, N = " << kStages << "\n"
            << "machine   : " << firstLineValue("/proc/cpuinfo", "model name") << ", "
            << std::thread::hardware_concurrency() << " logical CPUs, load avg " << load_start << "\n"
            << "versions  : kido " << KIDO_BENCH_KIDO_VERSION << ", pinocchio " << PINOCCHIO_VERSION
            << ", crocoddyl " << CROCODDYL_VERSION << "\n"
            << "mode      : " << (args.quick ? "quick" : "full") << ", " << args.trials << " trials (seeds "
            << args.seed << " + t), max " << args.max_iterations << " iterations, 1 thread\n";
  Experiment e = setUp(args);
  Checks checks;
  for (int trial = 0; trial < args.trials; ++trial) {
    runTrial(e, args, trial, checks);
    if ((trial + 1) % 20 == 0 || trial + 1 == args.trials)
      std::cerr << "trials done: " << trial + 1 << "/" << args.trials << std::endl;
  }
  printTable(e);
  printKidoFailures(e);
  const bool all_ok = printChecks(checks);
  writeJson(args, e, checks, load_start, all_ok);
  std::printf("\nJSON written to %s\n", args.json.c_str());
  if (!all_ok) {
    std::fprintf(stderr, "bench_robustness: correctness check FAILED\n");
    return 1;
  }
  return 0;
}
