// The constrained arm benchmark (issue 4): the sweep's Panda (7 DOF), costs (28)/(29), T = 1 s, N = 50, from
// fixed random initial states, with torque limits the unconstrained optimum violates. Rows: kido with torque,
// velocity and position limits; kido with the torque limits only; crocoddyl 3.2.1 BoxFDDP with the same
// torque box (all crocoddyl can express); kido without limits as the reference. Solves are interleaved (for
// each repeat, for each state, every row). Correctness checks (never timing) make the exit status 1 if one
// fails.
//
// Usage: bench_constrained [--quick] [--states K] [--repeats R] [--seed S] [--max-iterations M]
//                          [--json PATH] [--robots-dir DIR]
#include <Eigen/Core>
#include <crocoddyl/config.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <kido/build_info.hpp>
#include <pinocchio/config.hpp>
#include <string>
#include <vector>

#include "constrained_report.hpp"
#include "constrained_verify.hpp"
#include "machine.hpp"

#ifndef KIDO_BENCH_CONSTRAINED_JSON
#define KIDO_BENCH_CONSTRAINED_JSON "build/bench/bench_constrained.json"
#endif
#ifndef KIDO_BENCH_ERD_ROBOTS_DIR
#define KIDO_BENCH_ERD_ROBOTS_DIR ""
#endif
#ifndef KIDO_BENCH_KIDO_VERSION
#define KIDO_BENCH_KIDO_VERSION "unknown"
#endif
#ifndef KIDO_BENCH_BUILD_FLAGS
#define KIDO_BENCH_BUILD_FLAGS "unknown"
#endif

namespace {

struct Args {
  bool quick = false;
  int states = 5, repeats = 20, max_iterations = 300;
  bool states_given = false, repeats_given = false;
  unsigned seed = 20210530;
  std::string json = KIDO_BENCH_CONSTRAINED_JSON;
  std::string robots_dir = KIDO_BENCH_ERD_ROBOTS_DIR;
};

[[noreturn]] void usage(const char* prog, int code) {
  std::cerr << "usage: " << prog
            << " [--quick] [--states 5] [--repeats 20] [--seed 20210530] [--max-iterations 300]\n"
               "       [--json PATH] [--robots-dir DIR]\n"
               "  --quick   2 states, 2 repeats unless given; correctness checks only (exit status 1 if one\n"
               "            fails; timings are printed, never checked)\n";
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
    } else if (s == "--states") {
      a.states = std::stoi(value());
      a.states_given = true;
    } else if (s == "--repeats") {
      a.repeats = std::stoi(value());
      a.repeats_given = true;
    } else if (s == "--seed") {
      a.seed = static_cast<unsigned>(std::stoul(value()));
    } else if (s == "--max-iterations") {
      a.max_iterations = std::stoi(value());
    } else if (s == "--json") {
      a.json = value();
    } else if (s == "--robots-dir") {
      a.robots_dir = value();
    } else if (s == "-h" || s == "--help") {
      usage(argv[0], 0);
    } else {
      std::cerr << "unknown option " << s << "\n";
      usage(argv[0], 2);
    }
  }
  if (a.quick && !a.states_given) a.states = 2;
  if (a.quick && !a.repeats_given) a.repeats = 2;
  if (a.states < 1 || a.repeats < 1 || a.max_iterations < 1) usage(argv[0], 2);
  return a;
}

std::vector<std::unique_ptr<bench::ConstrainedRow>> makeRows(const bench::ConstrainedInstance& in,
                                                             int max_it) {
  std::vector<std::unique_ptr<bench::ConstrainedRow>> rows;
  rows.push_back(bench::makeKidoRow(in, bench::ConstraintSet::All, max_it));
  rows.push_back(bench::makeKidoRow(in, bench::ConstraintSet::TorqueOnly, max_it));
  rows.push_back(bench::makeBoxFddpRow(in, max_it, 0.0));
  rows.push_back(bench::makeBoxFddpRow(in, max_it, 1e-14));
  rows.push_back(bench::makeKidoRow(in, bench::ConstraintSet::None, max_it));
  return rows;
}

std::vector<bench::RowResults> emptyResults(const std::vector<std::unique_ptr<bench::ConstrainedRow>>& rows,
                                            std::size_t states) {
  std::vector<bench::RowResults> results;
  for (const auto& row : rows) {
    bench::RowResults r;
    r.name = row->name();
    r.description = row->description();
    r.kido = row->isKido();
    r.constraints = row->constraints();
    r.times.resize(states);
    results.push_back(std::move(r));
  }
  return results;
}

void record(bench::RowResults& r, std::size_t state, const bench::SolveOutcome& o) {
  if (r.outcomes.size() == state) {
    r.outcomes.push_back(o);
  } else {
    const bench::SolveOutcome& first = r.outcomes[state];
    r.repeatable = r.repeatable && first.iterations == o.iterations && first.status == o.status;
  }
  r.times[state].push_back(o.time_ms);
}

/// One untimed warm-up solve per row, then `repeats` rounds of every (state, row), interleaved.
std::vector<bench::RowResults> run(const bench::ConstrainedInstance& in, int repeats, int max_iterations) {
  auto rows = makeRows(in, max_iterations);
  std::vector<bench::RowResults> results = emptyResults(rows, in.states.size());
  for (auto& row : rows) row->solve(in.states.front());
  for (int rep = 0; rep < repeats; ++rep)
    for (std::size_t s = 0; s < in.states.size(); ++s)
      for (std::size_t k = 0; k < rows.size(); ++k) record(results[k], s, rows[k]->solve(in.states[s]));
  return results;
}

bench::RunContext context(const Args& args) {
  bench::RunContext c;
  c.quick = args.quick;
  c.repeats = args.repeats;
  c.max_iterations = args.max_iterations;
  c.cpu = bench::cpuModel();
  c.logical_cpus = bench::cpuCount();
  c.load_start = bench::loadAverage();
  const char* source = std::getenv("KIDO_BENCH_SOURCE");
  c.kido_source = source ? source : "unknown";
  c.versions = std::string("kido ") + KIDO_BENCH_KIDO_VERSION + ", pinocchio " + PINOCCHIO_VERSION +
               ", crocoddyl " + CROCODDYL_VERSION;
  c.build =
      std::string(__VERSION__) + "; " + KIDO_BENCH_BUILD_FLAGS + "; kido SIMD " + kido::simdInstructionSet();
  return c;
}

void printHeader(const Args& args, const bench::RunContext& c, const bench::ConstrainedInstance& in) {
  std::printf(
      "kido constrained arm (issue 4): panda (7 DOF, fingers locked), costs (28)/(29), T = %g s, N = %d\n"
      "machine  : %s, %d logical CPUs, load avg %s\nversions : %s\nmode     : %s, %zu states (seed %u), "
      "%d repeats, max %d iterations, 1 thread\nurdf     : %s\n",
      in.settings.horizon, in.settings.num_stages, c.cpu.c_str(), c.logical_cpus, c.load_start.c_str(),
      c.versions.c_str(), args.quick ? "quick" : "full", in.states.size(), args.seed, args.repeats,
      args.max_iterations, in.urdf.c_str());
}

void printFailures(const std::vector<bench::RowResults>& rows, const bench::ConstrainedInstance& in) {
  for (const bench::RowResults& r : rows)
    for (std::size_t s = 0; s < r.outcomes.size(); ++s) {
      const bench::SolveOutcome& o = r.outcomes[s];
      if (o.converged) continue;
      std::printf("not converged: %s, state %zu (q0 = [", r.name.c_str(), s);
      for (int j = 0; j < in.states[s].q0.size(); ++j)
        std::printf("%s%.4f", j ? ", " : "", in.states[s].q0[j]);
      std::printf("], v0 = [");
      for (int j = 0; j < in.states[s].v0.size(); ++j)
        std::printf("%s%.4f", j ? ", " : "", in.states[s].v0[j]);
      std::printf("]): status %s after %d iterations, last measure %.3e, barrier %.2e: %s\n",
                  o.status.c_str(), o.iterations, o.measure, o.barrier, o.reason.c_str());
    }
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  Eigen::setNbThreads(1);  // as the sweep: no hidden OpenMP GEMM team behind the solvers' 1 thread
  bench::RunContext ctx = context(args);
  try {
    bench::ConstrainedSettings settings;
    settings.states = args.states;
    settings.seed = args.seed;
    bench::ConstrainedInstance in = bench::makeInstance(args.robots_dir, settings);
    printHeader(args, ctx, in);
    bench::calibrateLimits(in);
    bench::printLimits(in);
    const std::vector<bench::RowResults> rows = run(in, args.repeats, args.max_iterations);
    ctx.load_end = bench::loadAverage();
    bench::printTables(in, rows);
    printFailures(rows, in);
    const std::vector<bench::CheckResult> checks = bench::verify(rows, in.settings.calibration_states);
    const bool ok = bench::printChecks(checks);
    bench::writeJson(args.json, in, ctx, rows, checks);
    std::printf("\nload avg at the end %s; JSON written to %s\n", ctx.load_end.c_str(), args.json.c_str());
    if (!ok) std::fprintf(stderr, "bench_constrained: correctness check FAILED\n");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_constrained: %s\n", e.what());
    return 2;
  }
}
