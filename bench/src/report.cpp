// What a run shows: a line per solver and cell on stdout, the checks, and the JSON file (bench/plot.py plots
// it).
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

std::string fmt(const Summary& s, int digits) {
  return s.count ? strf("%.*f [%.*f-%.*f] (%.*f-%.*f)", digits, s.median, digits, s.q1, digits, s.q3, digits,
                        s.min, digits, s.max)
                 : "-";
}

}  // namespace

void printCell(const Cell& c) {
  std::printf("\n%s (%d DOF), N = %d, %d thread(s): %d repeat(s) x %zu state(s), load %s -> %s",
              c.name.c_str(), c.nv, c.N, c.threads, c.repeats, c.states.size(), c.load_start.c_str(),
              c.load_end.c_str());
  std::printf(std::isfinite(c.floor_ms) ? ", floor %.4f ms\n" : "\n", c.floor_ms);
  for (const Series& s : c.series) {
    int n[3] = {0, 0, 0};
    std::vector<double> iterations;
    std::map<std::string, double> worst;
    for (const Solve& r : s.solves) {
      ++n[r.outcome == "converged" ? 0 : r.outcome == "diverged" ? 1 : 2];
      if (r.converged) iterations.push_back(r.iterations);
      for (const auto& [key, x] : r.extra)
        worst[key] = std::max(worst.count(key) ? worst[key] : -INFINITY, x);
    }
    std::printf(
        "  %s%s: converged %d/%zu, diverged %d, stalled %d; converged: iterations %s, solve ms %s; %.4f ms "
        "per iteration (median)",
        s.name.c_str(), s.deterministic ? "" : " (not the same in every repeat)", n[0], s.solves.size(), n[1],
        n[2], fmt(summarize(iterations), 0).c_str(), fmt(s.summary(false, true), 2).c_str(),
        s.summary(true).median);
    for (const auto& [key, x] : worst) std::printf("; max %s %.2e", key.c_str(), x);
    std::printf("\n");
    for (std::size_t i = 0; i < s.solves.size(); ++i)
      if (const Solve& r = s.solves[i]; !r.converged)
        std::printf("    %s, state %zu: %s after %d iterations, stop %.3e, cost %.6g: %s\n",
                    r.outcome.c_str(), i, r.status.c_str(), r.iterations, r.stop, r.cost, r.reason.c_str());
  }
}

namespace {

/// Per solver: the times' order statistics and, per state (its first repeat), what the solve gave.
J json(const Series& s) {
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

void printMachine(const std::string& title) {
  std::printf("%s\nmachine  : %s\nversions : %s\nload avg : %s (1/5/15 min)\n", title.c_str(),
              machine().text.c_str(), versions().text.c_str(), loadAverage().c_str());
}

int finishRun(const std::string& path, J fields, const std::vector<Cell>& cells, const Checks& checks,
              const std::string& load_start) {
  const bool ok = checks.report();
  std::vector<J> out, checked;
  for (const Checks::Check& c : checks.list)
    checked.push_back(
        J::object("name", c.name, "worst", c.worst, "tolerance", c.tolerance, "ok", c.ok, "notes", c.notes));
  for (const Cell& c : cells) {
    std::vector<J> states, series;
    for (const State& s : c.states) states.push_back(J::object("q0", s.q0, "v0", s.v0));
    for (const Series& s : c.series) series.push_back(json(s));
    out.push_back(J::object("case", c.name, "nv", c.nv, "N", c.N, "threads", c.threads, "repeats", c.repeats,
                            "floor_ms", c.floor_ms, "floor_rnea_us", c.floor_rnea,
                            "floor_rnea_derivatives_us", c.floor_derivatives, "load_average_start",
                            c.load_start, "load_average_end", c.load_end, "initial_states", states, "solvers",
                            series));
  }
  fields.add("machine", machine().add("load_average_start", load_start, "load_average_end", loadAverage()),
             "versions", versions(), "cells", out, "checks", checked, "all_ok", ok);
  std::ofstream file(path);
  if (!(file << fields.text << "\n"))
    return std::fprintf(stderr, "bench: cannot write %s\n", path.c_str()), 2;
  std::printf("\nload avg %s at the start, %s at the end; JSON written to %s\n", load_start.c_str(),
              loadAverage().c_str(), path.c_str());
  if (!ok) std::fprintf(stderr, "bench: correctness check FAILED\n");
  return ok ? 0 : 1;
}

}  // namespace bench
