// What a run shows: a line per solver and cell on stdout, the checks, and the JSON file for bench/plot.py.
#include <cmath>
#include <crocoddyl/config.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <pinocchio/config.hpp>
#include <thread>

#include "harness.hpp"

namespace bench {

void printCell(const Cell& c) {
  std::printf(
      "\n%s (%d DOF), N = %d, %d thread(s): %d repeat(s) x %zu state(s), load %s -> %s, floor %.4f ms\n",
      c.name.c_str(), c.nv, c.N, c.threads, c.repeats, c.states.size(), c.load_start.c_str(),
      c.load_end.c_str(), c.floor_ms);
  for (const Series& s : c.series) {
    std::map<std::string, int> outcomes;
    std::vector<double> iterations;
    for (const Solve& r : s.solves)
      ++outcomes[r.outcome], r.converged ? iterations.push_back(r.iterations) : void();
    const Summary it = summarize(iterations);
    std::printf(
        "  %s: %d/%zu converged (%d diverged), iterations %.0f [%.0f-%.0f], %.4f ms per iteration%s\n",
        s.name.c_str(), outcomes["converged"], s.solves.size(), outcomes["diverged"], it.median, it.min,
        it.max, s.summary(true).median, s.deterministic ? "" : " (repeats differ)");
    for (std::size_t i = 0; i < s.solves.size(); ++i)
      if (const Solve& r = s.solves[i]; !r.converged)
        std::printf("    state %zu %s: %s after %d iterations: %s\n", i, r.outcome.c_str(), r.status.c_str(),
                    r.iterations, r.reason.c_str());
  }
}

namespace {

J machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string cpu = "unknown";
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) cpu = line.substr(line.find(':') + 2);
  return J().add("cpu", cpu, "logical_cpus", std::thread::hardware_concurrency());
}

J versions() {
  const char* source = std::getenv("KIDO_BENCH_SOURCE");  // bench/run.sh: git describe --dirty of the core
  return J().add("kido", KIDO_BENCH_KIDO_VERSION, "kido_source",
                 source ? source : "unknown (not bench/run.sh)", "pinocchio", PINOCCHIO_VERSION, "crocoddyl",
                 CROCODDYL_VERSION, "compiler", __VERSION__, "build_flags",
                 std::string(KIDO_BENCH_BUILD_FLAGS) + "; kido SIMD " + kido::simdInstructionSet(),
                 "eigen_nb_threads", Eigen::nbThreads());
}

}  // namespace

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return in ? one + " " + five + " " + fifteen : "unknown";
}

void printMachine(const std::string& title) {
  std::printf("%s\nmachine  : %s\nversions : %s\nload avg : %s (1/5/15 min)\n", title.c_str(),
              machine().text.c_str(), versions().text.c_str(), loadAverage().c_str());
}

int Experiment::finish(J fields) const {
  const bool ok = checks.report();
  std::vector<J> out, checked;
  for (const Checks::Check& c : checks.list)
    checked.push_back(
        J().add("name", c.name, "worst", c.worst, "tolerance", c.tolerance, "ok", c.ok, "notes", c.notes));
  for (const Cell& c : cells) {
    std::vector<J> states, series;
    for (const State& s : c.states) states.push_back(J().add("q0", s.q0, "v0", s.v0));
    for (const Series& s : c.series) {  // the times' order statistics and, per state, its first repeat
      std::vector<J> solves;
      for (std::size_t k = 0; k < s.solves.size(); ++k) {
        const Solve& r = s.solves[k];
        std::vector<double> measure, cost, ms;
        for (const Iterate& i : r.history)
          measure.push_back(i.measure), cost.push_back(i.cost), ms.push_back(i.time_ms);
        J extra;
        for (const auto& [key, x] : r.extra) extra.add(key, x);
        solves.push_back(J().add("iterations", r.iterations, "cost", r.cost, "converged", r.converged, "stop",
                                 r.stop, "initial_cost", r.initial_cost, "status", r.status, "outcome",
                                 r.outcome, "reason", r.reason, "times_ms", s.ms[k], "extra", extra,
                                 "history", J().add("measure", measure, "cost", cost, "time_ms", ms)));
      }
      series.push_back(J().add("solver", s.name, "tolerance", s.tolerance, "solve_ms", s.summary(false),
                               "iter_ms", s.summary(true), "converged_solve_ms", s.summary(false, true),
                               "deterministic", s.deterministic, "solves", solves));
    }
    out.push_back(J().add("case", c.name, "nv", c.nv, "N", c.N, "threads", c.threads, "repeats", c.repeats,
                          "floor_ms", c.floor_ms, "floor_rnea_us", c.floor_rnea, "floor_rnea_derivatives_us",
                          c.floor_derivatives, "load_average_start", c.load_start, "load_average_end",
                          c.load_end, "initial_states", states, "solvers", series));
  }
  fields.add("machine", machine().add("load_average_start", load_start, "load_average_end", loadAverage()),
             "versions", versions(), "cells", out, "checks", checked, "all_ok", ok);
  std::ofstream file(json);
  if (!(file << fields.text << "\n"))
    return std::fprintf(stderr, "bench: cannot write %s\n", json.c_str()), 2;
  std::printf("\nload avg %s at the start, %s at the end; JSON written to %s\n", load_start.c_str(),
              loadAverage().c_str(), json.c_str());
  if (!ok) std::fprintf(stderr, "bench: correctness check FAILED\n");
  return ok ? 0 : 1;
}

}  // namespace bench
