// The JSON file of a run (bench/plot.py plots it and prints its tables), with the machine and versions.
#include <cmath>
#include <crocoddyl/config.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <pinocchio/config.hpp>
#include <set>
#include <thread>

#include "harness.hpp"

namespace bench {

namespace {

const std::pair<const char*, double Iterate::*> kHistory[] = {
    {"measure", &Iterate::measure},   {"cost", &Iterate::cost}, {"feasibility", &Iterate::feasibility},
    {"gradient", &Iterate::gradient}, {"step", &Iterate::step}, {"regularisation", &Iterate::regularisation},
    {"time_ms", &Iterate::time_ms}};

/// Per solver: order statistics of the times and, per state (its first repeat), what the solve gave.
J seriesJson(const Series& s) {
  std::vector<J> iterations, cost, converged, stop, initial_cost, status, outcome, reason, history;
  std::set<std::string> keys;
  for (const Solve& r : s.solves) {
    iterations.push_back(r.iterations), cost.push_back(r.cost), converged.push_back(r.converged);
    stop.push_back(r.stop), initial_cost.push_back(r.initial_cost), status.push_back(r.status);
    outcome.push_back(r.outcome), reason.push_back(r.reason), history.emplace_back();
    for (const auto& e : r.extra) keys.insert(e.first);
    for (const auto& [key, field] : kHistory) {
      std::vector<double> column;
      for (const Iterate& i : r.history) column.push_back(i.*field);
      history.back().add(key, column);
    }
  }
  J extra;  // the experiment's own figures per state, NaN (null) where a solve has none
  for (const std::string& key : keys) {
    std::vector<double> values;
    for (const Solve& r : s.solves) values.push_back(r.extra.count(key) ? r.extra.at(key) : NAN);
    extra.add(key, values);
  }
  J j = J::object("solver", s.name, "init", s.settings, "tolerance", s.tolerance, "solve_ms",
                  s.summary(false), "iter_ms", s.summary(true), "converged_solve_ms", s.summary(false, true),
                  "iterations", iterations, "cost", cost, "converged", converged, "final_stop_value", stop,
                  "initial_cost", initial_cost, "status", status, "outcome", outcome, "reason", reason,
                  "deterministic", s.deterministic, "times_ms", s.ms, "extra", extra);
  return s.solves.empty() || s.solves.front().history.empty() ? j : j.add("history", history);
}

J machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string cpu = "unknown";
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) cpu = line.substr(line.find(':') + 2);
  return J::object("cpu", cpu, "logical_cpus", std::thread::hardware_concurrency());
}

J versions() {
  const char* source = std::getenv("KIDO_BENCH_SOURCE");  // bench/run.sh: git describe --dirty of the core
  return J::object("kido", KIDO_BENCH_KIDO_VERSION, "kido_source",
                   source ? source : "unknown (not bench/run.sh)", "pinocchio", PINOCCHIO_VERSION,
                   "crocoddyl", CROCODDYL_VERSION, "compiler", __VERSION__, "build_flags",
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

void printMachine() {
  std::printf("machine  : %s\nversions : %s\nload avg : %s (1/5/15 min)\n", machine().text.c_str(),
              versions().text.c_str(), loadAverage().c_str());
}

int finishRun(const std::string& path, J fields, const std::vector<Cell>& cells, const Checks& checks,
              const std::string& load_start) {
  const bool ok = checks.report();
  std::vector<J> out;
  for (const Cell& c : cells) {
    std::vector<J> states, series;
    for (const State& s : c.states) states.push_back(J::object("q0", s.q0, "v0", s.v0));
    for (const Series& s : c.series) series.push_back(seriesJson(s));
    out.push_back(J::object("case", c.name, "nv", c.nv, "N", c.N, "threads", c.threads, "repeats", c.repeats,
                            "floor_ms", c.floor_ms, "floor_rnea_us", c.floor_rnea,
                            "floor_rnea_derivatives_us", c.floor_derivatives, "load_average_start",
                            c.load_start, "load_average_end", c.load_end, "initial_states", states, "solvers",
                            series));
  }
  fields.add("machine", machine().add("load_average_start", load_start, "load_average_end", loadAverage()),
             "versions", versions(), "cells", out, "checks", checks.json(true), "goals", checks.json(false),
             "all_ok", ok);
  std::ofstream file(path);
  if (!(file << fields.text << "\n"))
    return std::fprintf(stderr, "bench: cannot write %s\n", path.c_str()), 2;
  std::printf("\nload avg %s at the start, %s at the end; JSON written to %s\n", load_start.c_str(),
              loadAverage().c_str(), path.c_str());
  if (!ok) std::fprintf(stderr, "bench: correctness check FAILED\n");
  return ok ? 0 : 1;
}

}  // namespace bench
