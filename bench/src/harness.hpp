#pragma once
// The harness: a solver is a Runner (kido's or crocoddyl's); a cell runs runners over the same states,
// interleaved, with warm-up, a time budget and the dynamics floor; Checks set the exit status; one JSON file.
#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <kido/kido.hpp>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace bench {

using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start);
std::string strf(const char* format, ...) __attribute__((format(printf, 1, 2)));  ///< printf to a string

struct Summary {  ///< median, quartiles, range (linear interpolation between order statistics)
  std::size_t count = 0;
  double median = 0, q1 = 0, q3 = 0, min = 0, max = 0;
};
Summary summarize(std::vector<double> values);

/// A JSON value, rendered as it is built: numbers (non-finite: null), strings, booleans, arrays of anything
/// convertible, objects J().add("key", value, "key", value, ...).
struct J {
  std::string text = "{}";
  J() = default;  ///< an empty object
  J(const char* s) : J(std::string(s)) {}
  J(const std::string& s);
  J(bool b) : text(b ? "true" : "false") {}
  template <class T, std::enable_if_t<std::is_arithmetic_v<T>, int> = 0>
  J(T x) : text(number(static_cast<double>(x))) {}
  J(const Summary& s);
  J(const VectorXd& v) : J(std::vector<double>(v.data(), v.data() + v.size())) {}
  template <class T>
  J(const std::vector<T>& v) : text("[") {
    for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + J(v[i]).text;
    text += "]";
  }
  J& add() { return *this; }
  template <class V, class... Rest>
  J& add(const std::string& key, const V& value, const Rest&... rest) {
    text.insert(text.size() - 1, (text.size() > 2 ? ", " : "") + J(key).text + ": " + J(value).text);
    return add(rest...);
  }
  static std::string number(double x);
};

struct Iterate {                  ///< one iterate of a solve (0: the initial guess), as the solver reports it
  double measure, cost, time_ms;  ///< measure: kido's KKT error, crocoddyl's stop value
};
struct Solve {    ///< one solve, as every solver reports it
  double ms = 0;  ///< wall time of the solver's solve() alone
  int iterations = 0;
  double cost = 0, initial_cost = NAN, stop = 0;  ///< stop: kido's KKT error, crocoddyl's stopping value
  bool converged = false, threw = false, healthy = true;  ///< healthy: finite, no numerical failure
  std::string status, reason, outcome;                    ///< outcome: converged, diverged or stalled
  std::vector<Iterate> history;                           ///< if the runner records it
  std::map<std::string, double> extra;                    ///< the experiment's own figures, into the JSON
};
struct State {
  VectorXd q0, v0;
};

class Runner {
 public:
  virtual ~Runner() = default;
  virtual Solve solve(const State& x) = 0;
  /// q, v (N + 1) and u (N) of the last solve (crocoddyl's inverse dynamics: a instead of u).
  virtual kido::Solution trajectory() const = 0;
  virtual double cost(const kido::Solution& trajectory) = 0;  ///< of a trajectory with q, v, a and u
  std::string name;
  double tolerance = 0;  ///< its convergence threshold on Solve::stop
  int threads = 1;       ///< as the solver itself reports it
};

/// Per-call times (us) of RNEA and its derivatives on 64 random states, one pinocchio::Data (hot caches): the
/// floor of an inverse-dynamics iteration is N (t_RNEA + t_dRNEA). In problem.cpp.
struct Floor {
  Floor(const pinocchio::Model& model, unsigned seed);
  void sample(int batches, int calls_per_batch);
  const pinocchio::Model& model;
  pinocchio::Data data;
  std::vector<VectorXd> q, v, a;
  std::vector<double> rnea_us, derivatives_us;
  std::size_t next = 0;
  double sink = 0;  ///< keeps the calls observable to the optimiser
};

struct Timing {        ///< repeats = budget / (time of the first repeat), clamped to [min, max]
  bool warmup = true;  ///< one untimed solve of every runner from the first state
  int min_repeats = 1, max_repeats = 1;
  double budget_s = 0;
  int floor_batches = 0;  ///< per repeat, 50 calls each
};
struct Series {  ///< one runner over a cell's states
  std::string name;
  double tolerance = 0;
  std::vector<Solve> solves;            ///< per state: the first timed repeat
  std::vector<std::vector<double>> ms;  ///< per state, per repeat
  bool deterministic = true;            ///< iterations, cost and status the same in every repeat
  Summary summary(bool per_iteration, bool converged_only = false) const;  ///< of the solve times
};
struct Cell {
  std::string name;  ///< the case (robot)
  int nv = 0, N = 0, threads = 1;
  std::vector<State> states;
  std::vector<Series> series{};  ///< one per runner, in their order
  int repeats = 0;
  std::string load_start{}, load_end{};
  Summary floor_rnea{}, floor_derivatives{};
  double floor_ms = NAN;  ///< N (median t_RNEA + median t_dRNEA)
  const Series& of(const std::string& runner) const;
};
using Runners = std::vector<std::unique_ptr<Runner>>;
/// Called after every recorded solve (the first repeat), before the next solve: checks read its trajectory.
using AfterSolve = std::function<void(const Runner& runner, std::size_t k, std::size_t state, Solve& solve)>;
/// For each repeat, for each state, every runner in turn; the floor (if any) sampled before each repeat; then
/// printCell: a line per runner (outcomes, iterations and solve times when converged, the extras' maxima).
Cell runCell(Cell cell, const Runners& runners, const Timing& timing, Floor* floor = nullptr,
             const AfterSolve& after = {});
void printCell(const Cell& cell);

/// Correctness checks, never timing (bench/plot.py reports the speed goals); a failure makes the exit
/// status 1.
class Checks {
 public:
  struct Check {
    std::string name;
    double tolerance, worst;  ///< worst: the largest value added
    bool ok;                  ///< every value passed
    std::vector<std::string> notes;
  };
  void add(const std::string& name, double tolerance, double value, bool pass, const std::string& note = "");
  void atMost(const std::string& name, double tolerance, double value, const std::string& note = "") {
    add(name, tolerance, value, value <= tolerance, note);
  }
  void require(const std::string& name, bool pass, const std::string& note = "") {  ///< 1 = a miss
    add(name, 0, !pass, pass, note);
  }
  bool report() const;  ///< prints them; true if all passed
  std::vector<Check> list;
};

/// The command line: --flags and --name value pairs; finish() rejects what no experiment read.
class Options {
 public:
  Options(int argc, char** argv) : args_(argv + 1, argv + argc), used_(args_.size(), false) {}
  bool flag(const std::string& name);
  /// --name's value, else `fallback`: a string, a number (int: a count >= 1) or a comma-separated list.
  template <class T>
  T get(const std::string& name, const T& fallback) {
    const std::size_t i = find(name);
    if (i >= args_.size()) return fallback;
    if (i + 1 == args_.size()) throw std::invalid_argument("--" + name + " needs a value");
    used_[i + 1] = true;
    T out{};
    parse(name, args_[i + 1], out);
    return out;
  }
  void finish() const;

 private:
  static void parse(const std::string&, const std::string& s, std::string& out) { out = s; }
  static void parse(const std::string&, const std::string& s, double& out) { out = std::stod(s); }
  static void parse(const std::string&, const std::string& s, unsigned& out) { out = std::stoul(s); }
  static void parse(const std::string& name, const std::string& s, int& out);
  template <class T>
  static void parse(const std::string& name, const std::string& s, std::vector<T>& out) {
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, ',');) parse(name, item, out.emplace_back());
    if (out.empty()) throw std::invalid_argument("--" + name + " needs a value");
  }
  std::size_t find(const std::string& name);  ///< the index of --name (marked read), or the size
  std::vector<std::string> args_;
  std::vector<bool> used_;
};

std::string loadAverage();
void printMachine(const std::string& title);  ///< the header of every run: title, machine, versions, load

/// What every experiment has: the common options, its checks and cells, and the JSON file.
struct Experiment {
  /// Reads --quick, --seed, --max-iterations (default `max_iterations`), --robots-dir and --json (default
  /// bench_<name>[_quick].json).
  Experiment(Options& o, const std::string& name, int default_iterations);
  const char* mode() const { return quick ? "quick" : "full"; }
  /// `timing` from --repeats (default `repeats`; quick: 1), --min-repeats 3 and --budget 8 (s per cell); a
  /// warm-up solve of every runner and 5 floor batches per repeat (quick: none, 2).
  void readTiming(Options& o, int repeats);
  /// The cells `horizons` x `threads` of `name` from `states`, each of make(N, threads)'s runners with the
  /// dynamics floor of `model`; then the check that every runner ran the cell's threads.
  void grid(const std::string& name, const pinocchio::Model& model, const std::vector<State>& states,
            const std::function<Runners(int N, int threads)>& make, const AfterSolve& after = {});
  /// Prints the checks and writes the JSON: `fields`, machine, versions, cells, checks. The exit status: 0,
  /// 1 if a check failed, 2 if the file cannot be written.
  int finish(J fields) const;

  bool quick = false;
  unsigned seed = 0;
  int max_iterations = 0;
  std::string robots_dir, json, load_start = loadAverage();
  std::vector<int> horizons, threads;  ///< grid()'s cells
  Timing timing;
  Checks checks;
  std::vector<Cell> cells;
};

}  // namespace bench
