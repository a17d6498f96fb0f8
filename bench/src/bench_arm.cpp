// kido vs crocoddyl 3.2.1 (FDDP, DDP) on the paper's 7-DOF arm-reaching problem (Fig. 1/2 set-up, costs
// (28)/(29)), in one process: time per full solve and per Newton iteration, iterations, final cost, the
// dynamics floor N·(t_RNEA + t_dRNEA), and correctness checks. Human-readable table on stdout, JSON file.
//
// Usage: bench_arm [--quick] [--json PATH | PATH] [--urdf PATH] [--repeats R] [--states S] [--seed K]
//                  [--max-iterations M] [--v-scale V] [--horizons 50,100] [--threads 1,2]
//                  [--profile SOLVER [--profile-N N] [--profile-solves K]]
#include <cmath>
#include <crocoddyl/config.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <kido/kido.hpp>
#include <map>
#include <memory>
#include <pinocchio/config.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.hpp"
#include "croc_arm.hpp"
#include "dynamics_floor.hpp"

#ifndef KIDO_BENCH_DEFAULT_JSON
#define KIDO_BENCH_DEFAULT_JSON "build/bench/bench_arm.json"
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

using bench::Clock;
using bench::Summary;
using Eigen::VectorXd;

struct Args {
  bool quick = false;
  std::string json = KIDO_BENCH_DEFAULT_JSON;
  std::string urdf = KIDO_BENCH_DEFAULT_URDF;
  int repeats = 30;
  int states = 5;
  unsigned seed = 20210530;
  int max_iterations = 100;
  double v_scale = 10.0;  ///< v̄ uniform in [-v_scale, v_scale] (the paper: 10)
  std::string profile;    ///< kido | kido-noLS | fddp | ddp: only loop that solver's solves (for profilers)
  int profile_N = 50;
  int profile_solves = 200;
  std::vector<int> horizons = {50, 100};
  std::vector<int> threads = {1, 2};
};

std::vector<int> parseIntList(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoi(item));
  return out;
}

[[noreturn]] void usage(const char* prog, int code) {
  std::cerr
      << "usage: " << prog
      << " [--quick] [--json PATH | PATH] [--urdf PATH] [--repeats R] [--states S] [--seed K]"
         " [--max-iterations M] [--v-scale V]\n"
         "          [--horizons 50,100] [--threads 1,2]\n"
         "          [--profile kido|kido-noLS|fddp|ddp [--profile-N N] [--profile-solves K]]\n"
         "  --quick    1 repeat, few samples (for tests); exit status 1 if a correctness check fails\n"
         "  --v-scale  initial velocities uniform in [-V, V] (default 10, as in the paper)\n"
         "  --profile  only run K solves (default 200, 1 thread, cycling the initial states) of one solver,\n"
         "             for perf/callgrind; no table, no JSON\n";
  std::exit(code);
}

Args parseArgs(int argc, char** argv) {
  Args a;
  bool repeats_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(argv[0], 2);
      return argv[++i];
    };
    if (s == "--quick") {
      a.quick = true;
    } else if (s == "--json") {
      a.json = value();
    } else if (s == "--urdf") {
      a.urdf = value();
    } else if (s == "--repeats") {
      a.repeats = std::stoi(value());
      repeats_given = true;
    } else if (s == "--states") {
      a.states = std::stoi(value());
    } else if (s == "--seed") {
      a.seed = static_cast<unsigned>(std::stoul(value()));
    } else if (s == "--max-iterations") {
      a.max_iterations = std::stoi(value());
    } else if (s == "--v-scale") {
      a.v_scale = std::stod(value());
    } else if (s == "--profile") {
      a.profile = value();
    } else if (s == "--profile-N") {
      a.profile_N = std::stoi(value());
    } else if (s == "--profile-solves") {
      a.profile_solves = std::stoi(value());
    } else if (s == "--horizons") {
      a.horizons = parseIntList(value());
    } else if (s == "--threads") {
      a.threads = parseIntList(value());
    } else if (s == "-h" || s == "--help") {
      usage(argv[0], 0);
    } else if (!s.empty() && s[0] != '-') {
      a.json = s;
    } else {
      std::cerr << "unknown option " << s << "\n";
      usage(argv[0], 2);
    }
  }
  if (a.quick && !repeats_given) a.repeats = 1;
  if (a.repeats < 1 || a.states < 1 || a.max_iterations < 1 || a.profile_N < 1 || a.profile_solves < 1 ||
      a.horizons.empty() || a.threads.empty())
    usage(argv[0], 2);
  for (int x : a.horizons)
    if (x < 1) usage(argv[0], 2);
  for (int x : a.threads)
    if (x < 1) usage(argv[0], 2);
  if (!a.profile.empty() && a.profile != "kido" && a.profile != "kido-noLS" && a.profile != "fddp" &&
      a.profile != "ddp")
    usage(argv[0], 2);
  if (a.urdf.empty()) {
    std::cerr << "no URDF: pass --urdf path/to/panda.urdf\n";
    std::exit(2);
  }
  return a;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  }
  return "unknown";
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return in ? one + " " + five + " " + fifteen : "unknown";
}

int cpuCount() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  int n = 0;
  while (std::getline(in, line))
    if (line.rfind("processor", 0) == 0) ++n;
  return n > 0 ? n : static_cast<int>(std::thread::hardware_concurrency());
}

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string jsonNumber(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}

std::string jsonSummary(const Summary& s) {
  std::ostringstream o;
  o << "{\"count\": " << s.count << ", \"median\": " << jsonNumber(s.median)
    << ", \"q1\": " << jsonNumber(s.q1) << ", \"q3\": " << jsonNumber(s.q3)
    << ", \"min\": " << jsonNumber(s.min) << ", \"max\": " << jsonNumber(s.max) << "}";
  return o.str();
}

template <typename T>
std::string jsonArray(const std::vector<T>& v) {
  std::ostringstream o;
  o << "[";
  for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << jsonNumber(static_cast<double>(v[i]));
  o << "]";
  return o.str();
}

/// Everything measured for one (solver, N, threads).
struct Record {
  std::string solver;
  int N = 0, threads = 0;
  std::string init;
  std::vector<double> solve_ms, iter_ms;  // one entry per timed solve (repeats x states)
  std::vector<int> iterations;            // per initial state (first timed repeat)
  std::vector<double> cost;               // per initial state
  std::vector<int> converged;             // per initial state
  std::vector<double> final_stop;         // per state: kido KKT error, crocoddyl stop criterion
  std::vector<std::string> status;        // per state: kido's SolverStatus, crocoddyl's solve() result
  bool deterministic = true;              // same iterations and cost in every repeat
  Summary primitive_total_us;             // one iteration's primitives at a converged trajectory
  std::map<std::string, Summary> primitive_parts_us;
  Summary floor_rnea_us, floor_drnea_us;  // the floor sampled between this configuration's solves
  double floorPerStageUs() const { return floor_rnea_us.median + floor_drnea_us.median; }
  Summary solveSummary() const { return bench::summarize(solve_ms); }
  Summary iterSummary() const { return bench::summarize(iter_ms); }
  int convergedCount() const {
    int c = 0;
    for (int x : converged) c += x;
    return c;
  }
};

void recordRun(Record& rec, int repeat, int state, double ms, int iters, double cost, bool converged,
               double stop, const std::string& status) {
  rec.solve_ms.push_back(ms);
  rec.iter_ms.push_back(iters > 0 ? ms / iters : ms);
  if (repeat == 0) {
    rec.iterations[state] = iters;
    rec.cost[state] = cost;
    rec.converged[state] = converged ? 1 : 0;
    rec.final_stop[state] = stop;
    rec.status[state] = status;
  } else if (rec.iterations[state] != iters || rec.cost[state] != cost) {
    rec.deterministic = false;
  }
}

/// The paper's arm problem for kido: costs (28)/(29) with Qq = Qv = I, Qu = 1e-3 I.
std::shared_ptr<kido::Problem> buildKidoProblem(const std::shared_ptr<kido::Robot>& robot,
                                                const VectorXd& q_ref, const VectorXd& u_ref, int N,
                                                double T) {
  const int n = robot->nv();
  const VectorXd ones = VectorXd::Ones(n);
  auto problem = std::make_shared<kido::Problem>(robot, T, N);
  problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  problem->addRunningCost(std::make_shared<kido::TorqueCost>(*robot, 1e-3 * ones, u_ref));
  problem->addTerminalCost(std::make_shared<kido::ConfigurationCost>(*robot, ones, q_ref));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, ones));
  return problem;
}

double usBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

std::string fmtSummary(const Summary& s, int precision) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.*f [%.*f-%.*f] (%.*f-%.*f)", precision, s.median, precision, s.q1,
                precision, s.q3, precision, s.min, precision, s.max);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  const double T = 1.0;
  const std::vector<int> horizons = args.horizons;
  const std::vector<int> thread_counts = args.threads;
  const int primitive_samples = args.quick ? 20 : 300;
  const int floor_samples = args.quick ? 20 : 200, floor_batch = args.quick ? 50 : 200;

  // --- machine and versions ------------------------------------------------------------------------
  const std::string cpu = cpuModel();
  const std::string load_start = loadAverage();
  // bench/run.sh exports the repository state the core was built from (git describe --dirty).
  const char* source_env = std::getenv("KIDO_BENCH_SOURCE");
  const std::string kido_source = source_env ? source_env : "unknown (not run through bench/run.sh)";
  const int cpus = cpuCount();
  std::cout << "kido benchmark: 7-DOF arm reaching (panda, fingers locked), paper's costs (28)/(29), T = "
            << T << " s\n"
            << "machine   : " << cpu << ", " << cpus << " logical CPUs\n"
            << "versions  : kido " << KIDO_BENCH_KIDO_VERSION << ", pinocchio " << PINOCCHIO_VERSION
            << " (headers), crocoddyl " << CROCODDYL_VERSION << " (headers), compiler " << __VERSION__ << "\n"
            << "build     : " << KIDO_BENCH_BUILD_FLAGS << "\n"
            << "kido src  : " << kido_source << "\n"
            << "load avg  : " << load_start << " (1/5/15 min, at start)\n"
            << "mode      : " << (args.quick ? "quick" : "full") << ", " << args.repeats << " repeats x "
            << args.states << " initial states (q0 in [-1, 1] clipped to the limits, v0 in [" << -args.v_scale
            << ", " << args.v_scale << "]), seed " << args.seed << "\n\n";

  // --- model, references, initial states -----------------------------------------------------------
  auto robot = std::make_shared<kido::Robot>(
      kido::Robot::fromUrdfFile(args.urdf, {"panda_finger_joint1", "panda_finger_joint2"}));
  const int n = robot->nv();
  if (n != 7) {
    std::cerr << "expected a 7-DOF arm, got nv = " << n << "\n";
    return 2;
  }
  VectorXd q_ref(n);
  q_ref << 0, M_PI / 2, 0, M_PI / 2, 0, M_PI / 2, 0;
  q_ref = q_ref.cwiseMax(robot->lowerPositionLimit()).cwiseMin(robot->upperPositionLimit());
  const VectorXd u_ref = robot->gravityTorque(q_ref);
  std::mt19937 rng(args.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<VectorXd> q0s, v0s;
  for (int s = 0; s < args.states; ++s) {
    VectorXd q(n), v(n);
    for (int j = 0; j < n; ++j) q[j] = unit(rng);
    for (int j = 0; j < n; ++j) v[j] = args.v_scale * unit(rng);
    q0s.push_back(q.cwiseMax(robot->lowerPositionLimit()).cwiseMin(robot->upperPositionLimit()));
    v0s.push_back(v);
  }

  if (!args.profile.empty()) {
    // Profiling mode: one solver, one thread, nothing else in the process worth attributing.
    const int N = args.profile_N;
    auto problem = buildKidoProblem(robot, q_ref, u_ref, N, T);
    kido::SolverOptions opt;
    opt.max_iterations = args.max_iterations;
    opt.line_search = args.profile != "kido-noLS";
    kido::Solver solver(problem, opt);
    bench::CrocOptions co;
    co.num_stages = N;
    co.horizon = T;
    co.max_iterations = args.max_iterations;
    co.solver = args.profile == "ddp" ? bench::CrocSolver::DDP : bench::CrocSolver::FDDP;
    std::unique_ptr<bench::CrocArm> croc;
    if (args.profile == "fddp" || args.profile == "ddp")
      croc = std::make_unique<bench::CrocArm>(robot->model(), q_ref, u_ref, co);
    long total_iterations = 0;
    const auto start = Clock::now();
    for (int k = 0; k < args.profile_solves; ++k) {
      const int st = k % args.states;
      if (croc) {
        croc->setInitialState(q0s[st], v0s[st]);
        total_iterations += croc->solve().iterations;
      } else {
        problem->setInitialState(q0s[st], v0s[st]);
        solver.initializeFromInitialState();
        total_iterations += solver.solve().iterations;
      }
    }
    const double ms = bench::millisecondsSince(start);
    std::printf("profile %s N=%d: %d solves, %ld iterations, %.3f ms per iteration\n", args.profile.c_str(),
                N, args.profile_solves, total_iterations, ms / std::max(1L, total_iterations));
    return 0;
  }

  // --- check: crocoddyl's compiled forward dynamics against pinocchio::aba ----------------------------
  const double aba_mismatch = bench::crocoddylAbaMismatch(robot->model(), 100, args.seed + 1);
  const bool aba_ok = aba_mismatch <= 1e-9;
  std::printf(
      "check     : crocoddyl forward dynamics vs pinocchio::aba, max |da| over 100 random states = %.2e "
      "(%s, tolerance 1e-9)\n",
      aba_mismatch, aba_ok ? "ok" : "FAILED: libcrocoddyl and the pinocchio headers disagree");

  // --- dynamics floor ------------------------------------------------------------------------------
  const bench::DynamicsTimings dyn =
      bench::timeDynamics(robot->model(), floor_samples, floor_batch, args.seed + 2);
  std::printf(
      "dynamics  : per call, median [IQR] us: RNEA %.3f [%.3f-%.3f], dRNEA %.3f [%.3f-%.3f], ABA %.3f "
      "[%.3f-%.3f], dABA %.3f [%.3f-%.3f]\n",
      dyn.rnea.median, dyn.rnea.q1, dyn.rnea.q3, dyn.rnea_derivatives.median, dyn.rnea_derivatives.q1,
      dyn.rnea_derivatives.q3, dyn.aba.median, dyn.aba.q1, dyn.aba.q3, dyn.aba_derivatives.median,
      dyn.aba_derivatives.q1, dyn.aba_derivatives.q3);
  // The floor used for the ratios: RNEA and dRNEA sampled between the solves of each configuration
  // (FloorSampler), so machine noise hits it like the solver timings it is divided into; the dedicated
  // measurement above is printed for reference. Pooled samples of all configurations:
  std::vector<double> pooled_rnea_us, pooled_drnea_us;
  std::map<int, Summary> stage_pair_us;  // RNEA + dRNEA per stage with one Data per stage, per N
  for (int N : horizons)
    stage_pair_us[N] = bench::timeRneaPairPerStage(robot->model(), N, args.quick ? 20 : 400, args.seed + 3);
  std::printf(
      "dynamics  : RNEA + dRNEA per stage with one pinocchio::Data per stage (solver-like working set):");
  for (const auto& [N, s] : stage_pair_us) std::printf(" N=%d %.3f us [%.3f-%.3f]", N, s.median, s.q1, s.q3);
  std::printf("\n\n");

  // --- the runs ------------------------------------------------------------------------------------
  std::vector<Record> records;
  double th_stop = 0;
  bool croc_threads_ok = true;
  for (int N : horizons) {
    for (int threads : thread_counts) {
      std::cerr << "running N = " << N << ", threads = " << threads << " ..." << std::endl;
      auto problem = buildKidoProblem(robot, q_ref, u_ref, N, T);
      kido::SolverOptions ls_on, ls_off;
      ls_on.threads = ls_off.threads = threads;
      ls_on.max_iterations = ls_off.max_iterations = args.max_iterations;
      ls_off.line_search = false;
      kido::Solver kido_ls(problem, ls_on), kido_full(problem, ls_off);
      bench::CrocOptions co;
      co.num_stages = N;
      co.horizon = T;
      co.threads = threads;
      co.max_iterations = args.max_iterations;
      co.solver = bench::CrocSolver::FDDP;
      bench::CrocArm fddp(robot->model(), q_ref, u_ref, co);
      co.solver = bench::CrocSolver::DDP;
      bench::CrocArm ddp(robot->model(), q_ref, u_ref, co);
      th_stop = fddp.stopThreshold();
      croc_threads_ok = croc_threads_ok && fddp.threads() == static_cast<std::size_t>(threads) &&
                        ddp.threads() == static_cast<std::size_t>(threads);

      const int S = args.states;
      auto makeRecord = [&](const std::string& name, const std::string& init) {
        Record r;
        r.solver = name;
        r.N = N;
        r.threads = threads;
        r.init = init;
        r.iterations.assign(S, 0);
        r.cost.assign(S, 0);
        r.converged.assign(S, 0);
        r.final_stop.assign(S, 0);
        r.status.assign(S, "");
        return r;
      };
      const std::string kido_init = "q_i = q0, v_i = v0, a_i = 0, u_i = ID(q0, v0, 0), multipliers 0";
      const std::string croc_init = "xs_i = (q0, v0) for all i (infeasible), us_i = problem.quasiStatic(x0)";
      Record r_ls = makeRecord("kido", kido_init), r_full = makeRecord("kido-noLS", kido_init);
      Record r_fddp = makeRecord("crocoddyl-FDDP", croc_init), r_ddp = makeRecord("crocoddyl-DDP", croc_init);

      auto runKido = [&](kido::Solver& solver, Record& rec, int repeat, int s, bool record) {
        problem->setInitialState(q0s[s], v0s[s]);
        solver.initializeFromInitialState();
        const auto start = Clock::now();
        const kido::SolverResult res = solver.solve();
        const double ms = bench::millisecondsSince(start);
        if (record)
          recordRun(rec, repeat, s, ms, res.iterations, res.cost, res.converged(), res.kkt_error,
                    kido::toString(res.status));
      };
      auto runCroc = [&](bench::CrocArm& croc, Record& rec, int repeat, int s, bool record) {
        croc.setInitialState(q0s[s], v0s[s]);
        const bench::CrocSolveResult res = croc.solve();
        if (record)
          recordRun(rec, repeat, s, res.time_ms, res.iterations, res.cost, res.converged, res.stop,
                    res.converged ? "converged" : "not_converged");
      };
      // Warm-up (untimed) in full mode, then interleave solvers so that machine noise hits all alike.
      const int warmup = args.quick ? 0 : 1;
      bench::FloorSampler config_floor(robot->model(), args.seed + 4);
      for (int repeat = -warmup; repeat < args.repeats; ++repeat) {
        const bool record = repeat >= 0;
        // Single-threaded floor. After a 2-thread solve the OpenMP worker spins on the other CPU for a while
        // before it sleeps: let it settle first.
        if (record) {
          if (threads > 1) std::this_thread::sleep_for(std::chrono::milliseconds(3));
          config_floor.sample(args.quick ? 2 : 5, 50);
        }
        for (int s = 0; s < S; ++s) {
          runKido(kido_ls, r_ls, repeat, s, record);
          runKido(kido_full, r_full, repeat, s, record);
          runCroc(fddp, r_fddp, repeat, s, record);
          runCroc(ddp, r_ddp, repeat, s, record);
        }
      }

      // Iteration primitives at a converged trajectory (kido: its own solution; crocoddyl, FDDP and DDP
      // alike: FDDP's solution) from the first initial state FDDP solved: a fixed-work measurement, no
      // convergence or line search involved. Sampled round-robin over the four solvers, like the solves, in
      // blocks of one discarded warm-up sample (the other solvers' data have left the caches) and kBlock
      // recorded ones.
      int ref_state = 0;
      while (ref_state + 1 < S && !r_fddp.converged[ref_state]) ++ref_state;
      runKido(kido_ls, r_ls, 0, ref_state, false);
      runKido(kido_full, r_full, 0, ref_state, false);
      runCroc(fddp, r_fddp, 0, ref_state, false);
      const std::vector<VectorXd> xs_ref = fddp.states(), us_ref = fddp.controls();
      bool croc_primitives_ok = true;
      try {
        fddp.prepareIteration(xs_ref, us_ref);
        ddp.prepareIteration(xs_ref, us_ref);
      } catch (const std::exception& e) {
        std::cerr << "crocoddyl iteration primitives: set-up failed (" << e.what() << ")\n";
        croc_primitives_ok = false;
      }
      std::map<Record*, std::map<std::string, std::vector<double>>> parts;
      std::map<Record*, std::vector<double>> totals;
      constexpr int kBlock = 4;
      for (int round = 0; round < (primitive_samples + kBlock - 1) / kBlock; ++round) {
        for (Record* rec : {&r_ls, &r_full}) {
          kido::Solver& solver = rec == &r_ls ? kido_ls : kido_full;
          for (int j = 0; j <= kBlock; ++j) {
            const auto t0 = Clock::now();
            solver.evaluate();
            const auto t1 = Clock::now();
            if (!solver.computeDirection())
              throw std::runtime_error("kido computeDirection failed: " + solver.reason());
            const auto t2 = Clock::now();
            if (j == 0) continue;
            parts[rec]["evaluate"].push_back(usBetween(t0, t1));
            parts[rec]["computeDirection"].push_back(usBetween(t1, t2));
            totals[rec].push_back(usBetween(t0, t2));
          }
        }
        for (Record* rec : {&r_fddp, &r_ddp}) {
          bench::CrocArm& croc = rec == &r_fddp ? fddp : ddp;
          for (int j = 0; j <= kBlock && croc_primitives_ok; ++j) {
            try {
              const bench::CrocIterationSample c = croc.sampleIteration();
              if (j == 0) continue;
              parts[rec]["calcDiff"].push_back(c.calc_diff);
              parts[rec]["backwardPass"].push_back(c.backward);
              parts[rec]["forwardPass"].push_back(c.forward);
              totals[rec].push_back(c.calc_diff + c.backward + c.forward);
            } catch (const std::exception& e) {
              std::cerr << rec->solver << ": iteration primitives failed (" << e.what() << ")\n";
              croc_primitives_ok = false;
            }
          }
        }
      }
      for (Record* rec : {&r_ls, &r_full, &r_fddp, &r_ddp}) {
        for (const auto& [name, values] : parts[rec])
          rec->primitive_parts_us[name] = bench::summarize(values);
        rec->primitive_total_us = bench::summarize(totals[rec]);
        if (totals[rec].empty() || (!croc_primitives_ok && (rec == &r_fddp || rec == &r_ddp)))
          rec->primitive_total_us.median = NAN;
      }
      pooled_rnea_us.insert(pooled_rnea_us.end(), config_floor.rneaSamples().begin(),
                            config_floor.rneaSamples().end());
      pooled_drnea_us.insert(pooled_drnea_us.end(), config_floor.rneaDerivativesSamples().begin(),
                             config_floor.rneaDerivativesSamples().end());
      for (Record* rec : {&r_ls, &r_full, &r_fddp, &r_ddp}) {
        rec->floor_rnea_us = config_floor.rnea();
        rec->floor_drnea_us = config_floor.rneaDerivatives();
        records.push_back(*rec);
      }
    }
  }

  // --- table ---------------------------------------------------------------------------------------
  std::printf(
      "Per (solver, N, threads): %d timed solves (%d repeats x %d initial states). Times in ms: median "
      "[IQR] (min-max).\n'iter ms' = solve time / iterations, per solve. 'prim. iter' = median time of one "
      "iteration's primitives\nat a fixed iterate (kido: evaluate + computeDirection; crocoddyl: calcDiff + "
      "backwardPass + forwardPass(1)).\n\n",
      args.repeats * args.states, args.repeats, args.states);
  std::printf("%-15s %4s %3s  %-7s  %-38s  %-38s  %10s  %11s  %5s\n", "solver", "N", "thr", "iters",
              "solve ms", "iter ms", "prim. iter", "median cost", "conv");
  for (const Record& r : records) {
    int it_min = 1 << 30, it_max = 0;
    for (int it : r.iterations) {
      it_min = std::min(it_min, it);
      it_max = std::max(it_max, it);
    }
    const double median_cost = bench::summarize(r.cost).median;
    char iters[32];
    std::snprintf(iters, sizeof iters, "%d-%d", it_min, it_max);
    char conv[16];
    std::snprintf(conv, sizeof conv, "%d/%d", r.convergedCount(), static_cast<int>(r.converged.size()));
    std::printf("%-15s %4d %3d  %-7s  %-38s  %-38s  %10.3f  %11.5g  %5s%s\n", r.solver.c_str(), r.N,
                r.threads, iters, fmtSummary(r.solveSummary(), 3).c_str(),
                fmtSummary(r.iterSummary(), 4).c_str(), r.primitive_total_us.median / 1e3, median_cost, conv,
                r.deterministic ? "" : " *");
  }
  std::printf("(* = iterations or cost differed between repeats; iters = min-max over initial states)\n");
  for (const Record& r : records) {
    for (std::size_t st = 0; st < r.status.size(); ++st) {
      if (r.converged[st]) continue;
      std::printf("  not converged: %s N=%d thr=%d state %zu: %s after %d iterations, %s = %.3g, cost %.6g\n",
                  r.solver.c_str(), r.N, r.threads, st, r.status[st].c_str(), r.iterations[st],
                  r.solver.rfind("kido", 0) == 0 ? "KKT error" : "stop criterion", r.final_stop[st],
                  r.cost[st]);
    }
  }
  std::printf("\n");

  // --- ratios and goals ----------------------------------------------------------------------------
  auto find = [&](const std::string& solver, int N, int threads) -> const Record& {
    for (const Record& r : records)
      if (r.solver == solver && r.N == N && r.threads == threads) return r;
    throw std::logic_error("missing record " + solver);
  };
  const Summary floor_rnea = bench::summarize(pooled_rnea_us),
                floor_drnea = bench::summarize(pooled_drnea_us);
  const double floor_per_stage_us = floor_rnea.median + floor_drnea.median;
  std::printf(
      "Dynamics floor sampled between the solves (%zu samples of 50 calls each, all configurations): RNEA "
      "%.3f us "
      "[%.3f-%.3f], dRNEA %.3f us [%.3f-%.3f]\n",
      floor_rnea.count, floor_rnea.median, floor_rnea.q1, floor_rnea.q3, floor_drnea.median, floor_drnea.q1,
      floor_drnea.q3);
  std::printf(
      "Dynamics floor = N * (t_RNEA + t_dRNEA), single-threaded, from the samples taken during each row's "
      "own "
      "solves\n(pooled: N * %.3f us). Goals: kido iteration <= 0.5x FDDP's, <= 2x the floor.\n",
      floor_per_stage_us);
  std::printf("%4s %3s  %9s  %-10s  %9s  %8s  %11s  %10s  %13s  %s\n", "N", "thr", "floor ms", "kido",
              "iter ms", "/ floor", "/ FDDP iter", "/ DDP iter", "/ floor(N Data)",
              "prim: /floor, /FDDP prim");
  std::ostringstream ratios_json;
  ratios_json << "[";
  bool first_ratio = true;
  for (int N : horizons) {
    for (int threads : thread_counts) {
      const double floor_ms = N * find("kido", N, threads).floorPerStageUs() / 1e3;
      const Record& f = find("crocoddyl-FDDP", N, threads);
      const Record& d = find("crocoddyl-DDP", N, threads);
      for (const char* name : {"kido", "kido-noLS"}) {
        const Record& k = find(name, N, threads);
        const double it = k.iterSummary().median;
        const double r_floor = it / floor_ms, r_fddp = it / f.iterSummary().median,
                     r_ddp = it / d.iterSummary().median;
        const double p_floor = k.primitive_total_us.median / 1e3 / floor_ms,
                     p_fddp = k.primitive_total_us.median / f.primitive_total_us.median;
        const double r_floor_multi = it / (N * stage_pair_us[N].median / 1e3);
        std::printf(
            "%4d %3d  %9.3f  %-10s  %9.4f  %7.2fx  %10.2fx  %9.2fx  %12.2fx   %.2fx, %.2fx   goals: FDDP %s, "
            "floor %s\n",
            N, threads, floor_ms, name, it, r_floor, r_fddp, r_ddp, r_floor_multi, p_floor, p_fddp,
            r_fddp <= 0.5 ? "met" : "NOT met", r_floor <= 2.0 ? "met" : "NOT met");
        ratios_json << (first_ratio ? "" : ",") << "\n    {\"solver\": \"" << name << "\", \"N\": " << N
                    << ", \"threads\": " << threads << ", \"floor_ms\": " << jsonNumber(floor_ms)
                    << ", \"iter_ms_median\": " << jsonNumber(it)
                    << ", \"iter_over_floor\": " << jsonNumber(r_floor)
                    << ", \"iter_over_fddp_iter\": " << jsonNumber(r_fddp)
                    << ", \"iter_over_ddp_iter\": " << jsonNumber(r_ddp)
                    << ", \"iter_over_floor_one_data_per_stage\": " << jsonNumber(r_floor_multi)
                    << ", \"primitive_iter_over_floor\": " << jsonNumber(p_floor)
                    << ", \"primitive_iter_over_fddp_primitive_iter\": " << jsonNumber(p_fddp)
                    << ", \"goal_half_of_fddp_met\": " << (r_fddp <= 0.5 ? "true" : "false")
                    << ", \"goal_twice_floor_met\": " << (r_floor <= 2.0 ? "true" : "false") << "}";
        first_ratio = false;
      }
    }
  }
  ratios_json << "\n  ]";
  std::printf(
      "(floor is a single-thread figure also for thr = 2; the ideal 2-thread floor is half of it)\n\n");

  // --- correctness checks --------------------------------------------------------------------------
  // The optima differ by O(dt) (explicit vs semi-implicit Euler), so the tolerance scales with 1/N:
  // 7.5% at N = 50, 3.75% at N = 100.
  auto costTolerance = [](int N) { return 0.075 * 50.0 / N; };
  bool kido_ok = true, cost_ok = true;
  int compared = 0;
  std::map<int, double> worst_gap;  // per N
  for (const Record& r : records) {
    if (r.solver.rfind("kido", 0) != 0) continue;
    if (r.convergedCount() != static_cast<int>(r.converged.size())) kido_ok = false;
    const Record& f = find("crocoddyl-FDDP", r.N, r.threads);
    for (std::size_t st = 0; st < r.cost.size(); ++st) {
      if (!f.converged[st]) continue;
      const double gap = std::abs(r.cost[st] - f.cost[st]) / std::abs(f.cost[st]);
      worst_gap[r.N] = std::max(worst_gap[r.N], gap);
      if (!(gap <= costTolerance(r.N))) cost_ok = false;
      ++compared;
    }
  }
  cost_ok = cost_ok && compared > 0;
  std::printf("check     : every kido solve converged (KKT <= 1e-8): %s\n", kido_ok ? "ok" : "FAILED");
  std::printf(
      "check     : kido vs FDDP final cost over %d pairs where FDDP converged: %s; worst relative gap",
      compared, cost_ok ? "ok" : "FAILED");
  for (const auto& [N, gap] : worst_gap)
    std::printf(" N=%d: %.2f%% (tol %.2f%%)", N, 100 * gap, 100 * costTolerance(N));
  std::printf(
      "\n            (kido discretises with explicit Euler, crocoddyl with semi-implicit Euler: the optima "
      "differ by O(dt))\n");
  std::printf(
      "check     : crocoddyl problem.nthreads as requested: %s; crocoddyl th_stop = %g (default, not "
      "changed)\n",
      croc_threads_ok ? "ok" : "FAILED", th_stop);
  const std::string load_end = loadAverage();
  std::printf("load avg  : %s at start, %s at end (2 threads on a loaded 2-CPU machine are unreliable)\n",
              load_start.c_str(), load_end.c_str());
  const bool all_ok = aba_ok && kido_ok && cost_ok && croc_threads_ok;

  // --- JSON ----------------------------------------------------------------------------------------
  std::ofstream js(args.json);
  if (!js) {
    std::cerr << "cannot write " << args.json << "\n";
    return 2;
  }
  js << "{\n  \"benchmark\": \"arm_reaching_panda7\",\n  \"mode\": \"" << (args.quick ? "quick" : "full")
     << "\",\n  \"machine\": {\"cpu\": \"" << jsonEscape(cpu) << "\", \"logical_cpus\": " << cpus
     << ", \"load_average_start\": \"" << load_start << "\", \"load_average_end\": \"" << load_end
     << "\"},\n  \"versions\": {\"kido\": \"" << KIDO_BENCH_KIDO_VERSION << "\", \"kido_source\": \""
     << jsonEscape(kido_source) << "\", \"pinocchio\": \"" << PINOCCHIO_VERSION << "\", \"crocoddyl\": \""
     << CROCODDYL_VERSION << "\", \"compiler\": \"" << jsonEscape(__VERSION__) << "\", \"build_flags\": \""
     << jsonEscape(KIDO_BENCH_BUILD_FLAGS) << "\"},\n"
     << "  \"problem\": {\"robot\": \"panda, panda_finger_joint1/2 locked\", \"nv\": " << n
     << ", \"T\": " << T << ", \"horizons\": " << jsonArray(horizons)
     << ", \"threads\": " << jsonArray(thread_counts)
     << ", \"q_ref\": " << jsonArray(std::vector<double>(q_ref.data(), q_ref.data() + n))
     << ", \"u_ref\": " << jsonArray(std::vector<double>(u_ref.data(), u_ref.data() + n))
     << ", \"running_cost\": \"dt * (0.5|q-q_ref|^2 + 0.5|v|^2 + 0.5*1e-3|u-u_ref|^2)\""
     << ", \"terminal_cost\": \"0.5|q-q_ref|^2 + 0.5|v|^2\""
     << ", \"discretisation\": {\"kido\": \"explicit (forward) Euler\", \"crocoddyl\": \"semi-implicit Euler "
        "(IntegratedActionModelEuler)\"}"
     << ", \"seed\": " << args.seed << ", \"v_scale\": " << jsonNumber(args.v_scale)
     << ", \"initial_states\": [";
  for (int s = 0; s < args.states; ++s)
    js << (s ? ", " : "") << "{\"q0\": " << jsonArray(std::vector<double>(q0s[s].data(), q0s[s].data() + n))
       << ", \"v0\": " << jsonArray(std::vector<double>(v0s[s].data(), v0s[s].data() + n)) << "}";
  js << "]},\n  \"settings\": {\"repeats\": " << args.repeats << ", \"states\": " << args.states
     << ", \"max_iterations\": " << args.max_iterations
     << ", \"kido_kkt_tolerance\": 1e-8, \"crocoddyl_th_stop\": " << jsonNumber(th_stop)
     << ", \"primitive_samples\": " << primitive_samples << "},\n"
     << "  \"dynamics_us\": {\"rnea\": " << jsonSummary(dyn.rnea)
     << ", \"rnea_derivatives\": " << jsonSummary(dyn.rnea_derivatives)
     << ", \"aba\": " << jsonSummary(dyn.aba) << ", \"aba_derivatives\": " << jsonSummary(dyn.aba_derivatives)
     << ", \"floor_rnea_sampled_between_solves\": " << jsonSummary(floor_rnea)
     << ", \"floor_rnea_derivatives_sampled_between_solves\": " << jsonSummary(floor_drnea)
     << ", \"floor_per_stage_us\": " << jsonNumber(floor_per_stage_us)
     << ", \"rnea_plus_derivatives_per_stage_one_data_per_stage\": {";
  for (auto it = stage_pair_us.begin(); it != stage_pair_us.end(); ++it)
    js << (it == stage_pair_us.begin() ? "" : ", ") << "\"" << it->first << "\": " << jsonSummary(it->second);
  js << "}},\n  \"results\": [";
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    js << (i ? "," : "") << "\n    {\"solver\": \"" << r.solver << "\", \"N\": " << r.N
       << ", \"threads\": " << r.threads << ", \"init\": \"" << jsonEscape(r.init)
       << "\", \"solve_ms\": " << jsonSummary(r.solveSummary())
       << ", \"iter_ms\": " << jsonSummary(r.iterSummary()) << ", \"iterations\": " << jsonArray(r.iterations)
       << ", \"cost\": " << jsonArray(r.cost) << ", \"converged\": " << jsonArray(r.converged)
       << ", \"final_stop_value\": " << jsonArray(r.final_stop) << ", \"status\": [";
    for (std::size_t st = 0; st < r.status.size(); ++st)
      js << (st ? ", " : "") << "\"" << r.status[st] << "\"";
    js << "]"
       << ", \"deterministic\": " << (r.deterministic ? "true" : "false")
       << ", \"floor_rnea_us\": " << jsonSummary(r.floor_rnea_us)
       << ", \"floor_rnea_derivatives_us\": " << jsonSummary(r.floor_drnea_us)
       << ", \"primitive_iter_us\": " << jsonSummary(r.primitive_total_us) << ", \"primitive_parts_us\": {";
    bool first = true;
    for (const auto& [part, s] : r.primitive_parts_us) {
      js << (first ? "" : ", ") << "\"" << part << "\": " << jsonSummary(s);
      first = false;
    }
    js << "}}";
  }
  js << "\n  ],\n  \"ratios\": " << ratios_json.str()
     << ",\n  \"checks\": {\"crocoddyl_aba_max_error\": " << jsonNumber(aba_mismatch)
     << ", \"crocoddyl_aba_ok\": " << (aba_ok ? "true" : "false")
     << ", \"kido_all_converged\": " << (kido_ok ? "true" : "false")
     << ", \"kido_fddp_worst_relative_cost_gap\": {";
  {
    bool first = true;
    for (const auto& [N, gap] : worst_gap) {
      js << (first ? "" : ", ") << "\"" << N << "\": {\"gap\": " << jsonNumber(gap)
         << ", \"tolerance\": " << jsonNumber(costTolerance(N)) << "}";
      first = false;
    }
  }
  js << "}, \"cost_ok\": " << (cost_ok ? "true" : "false")
     << ", \"crocoddyl_threads_ok\": " << (croc_threads_ok ? "true" : "false")
     << ", \"all_ok\": " << (all_ok ? "true" : "false") << "}\n}\n";
  js.close();
  std::printf("\nJSON written to %s\n", args.json.c_str());
  if (!all_ok) {
    std::fprintf(stderr, "bench_arm: correctness check FAILED\n");
    return 1;
  }
  return 0;
}
