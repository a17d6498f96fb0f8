#include "harness.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <thread>

namespace bench {

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string strf(const char* format, ...) {
  char buf[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

Summary summarize(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  auto quantile = [&](double p) {
    const double pos = p * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(pos), hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  return {v.size(), quantile(0.5), quantile(0.25), quantile(0.75), v.front(), v.back()};
}

J::J(const std::string& s) : text("\"") {
  for (char c : s)
    text += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c >= 0 && c < 32 ? ' ' : c);
  text += "\"";
}
J::J(const Summary& s) {
  add("count", s.count, "median", s.median, "q1", s.q1, "q3", s.q3, "min", s.min, "max", s.max);
}
std::string J::number(double x) {
  std::ostringstream o;
  o.precision(10);
  o << x;
  return std::isfinite(x) ? o.str() : "null";
}

const Series& Cell::of(const std::string& runner) const {
  return *std::find_if(series.begin(), series.end(), [&](const Series& s) { return s.name == runner; });
}

Summary Series::summary(bool per_iteration, bool converged_only) const {
  std::vector<double> out;
  for (std::size_t i = 0; i < ms.size(); ++i)
    for (double t : ms[i])
      if (!converged_only || solves[i].converged)
        out.push_back(per_iteration ? t / std::max(1, solves[i].iterations) : t);
  return summarize(out);
}

namespace {

/// converged; diverged: an exception, non-finite values, a numerical failure, or a final cost above 1e3 x the
/// initial guess's; stalled: any other end (for the reason the runner gave).
void classify(Solve& s) {
  for (const Iterate& i : s.history)
    s.healthy = s.healthy && std::isfinite(i.measure) && std::isfinite(i.cost);
  s.healthy = s.healthy && std::isfinite(s.cost) && std::isfinite(s.stop);
  const bool blow_up = s.cost > 1e3 * s.initial_cost;
  s.outcome = s.converged ? "converged" : s.threw || !s.healthy || blow_up ? "diverged" : "stalled";
  if (s.converged) return;
  if (s.threw)
    s.reason = "exception: " + s.reason;
  else if (!s.healthy)
    s.reason = "non-finite values or numerical failure (" + s.status + ": " + s.reason + ")";
  else if (blow_up)
    s.reason = strf("cost blow-up: final cost %g > 1000 x initial cost %g", s.cost, s.initial_cost);
}

}  // namespace

Cell runCell(Cell cell, const Runners& runners, const Timing& t, Floor* floor, const AfterSolve& after) {
  for (const auto& r : runners) cell.series.push_back({r->name, r->tolerance, {}, {}, true});
  cell.load_start = loadAverage();
  auto round = [&](int repeat) {
    for (std::size_t s = 0; s < cell.states.size(); ++s)
      for (std::size_t k = 0; k < runners.size(); ++k) {
        Solve r = runners[k]->solve(cell.states[s]);
        Series& out = cell.series[k];
        if (repeat == 0) {
          classify(r);
          if (after) after(*runners[k], k, s, r);
          out.solves.push_back(r);
          out.ms.emplace_back();
        }
        const Solve& first = out.solves[s];
        out.deterministic &=
            first.iterations == r.iterations && first.cost == r.cost && first.status == r.status;
        out.ms[s].push_back(r.ms);
      }
  };
  auto sampleFloor = [&] {
    if (!floor) return;
    // After a 2-thread solve the OpenMP worker spins on the other CPU for a while: let it settle first.
    if (cell.threads > 1) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    floor->sample(t.floor_batches, 50);
  };
  if (t.warmup)
    for (const auto& r : runners) r->solve(cell.states.front());
  sampleFloor();
  const auto start = Clock::now();
  round(0);
  const double round_s = msSince(start) / 1e3;
  cell.repeats = round_s > 0 ? static_cast<int>(std::ceil(t.budget_s / round_s)) : t.max_repeats;
  cell.repeats = std::max(1, std::min(t.max_repeats, std::max(t.min_repeats, cell.repeats)));
  for (int repeat = 1; repeat < cell.repeats; ++repeat) {
    sampleFloor();
    round(repeat);
  }
  if (floor) {
    cell.floor_rnea = summarize(floor->rnea_us), cell.floor_derivatives = summarize(floor->derivatives_us);
    cell.floor_ms = cell.N * (cell.floor_rnea.median + cell.floor_derivatives.median) / 1e3;
  }
  cell.load_end = loadAverage();
  printCell(cell);
  return cell;
}

void Checks::add(const std::string& name, double tolerance, double value, bool pass,
                 const std::string& note) {
  auto it = std::find_if(list.begin(), list.end(), [&](const Check& c) { return c.name == name; });
  if (it == list.end()) it = list.insert(list.end(), {name, tolerance, -INFINITY, true, {}});
  it->worst = std::max(it->worst, std::isnan(value) ? INFINITY : value);
  it->ok = it->ok && pass;
  if (!note.empty()) it->notes.push_back(note);
}

bool Checks::report() const {
  std::printf("\nchecks (never timing; a failure makes the exit status 1):\n");
  for (const Check& c : list) {
    std::printf("  %-4s %s: worst %.3e (tolerance %.1e)\n", c.ok ? "ok" : "FAIL", c.name.c_str(), c.worst,
                c.tolerance);
    for (const std::string& n : c.notes) std::printf("         %s\n", n.c_str());
  }
  return std::all_of(list.begin(), list.end(), [](const Check& c) { return c.ok; });
}

std::size_t Options::find(const std::string& name) {
  const std::size_t i = std::find(args_.begin(), args_.end(), "--" + name) - args_.begin();
  if (i < args_.size()) used_[i] = true;
  return i;
}
bool Options::flag(const std::string& name) { return find(name) < args_.size(); }
void Options::parse(const std::string& name, const std::string& s, int& out) {
  out = std::stoi(s);
  if (out < 1) throw std::invalid_argument("--" + name + " takes counts >= 1");
}
void Options::finish() const {
  for (std::size_t i = 0; i < args_.size(); ++i)
    if (!used_[i]) throw std::invalid_argument("unknown or misplaced argument " + args_[i]);
}

Experiment::Experiment(Options& o, const std::string& name, int default_iterations) {
  quick = o.flag("quick"), seed = o.get("seed", 20210530u);
  max_iterations = o.get("max-iterations", default_iterations);
  robots_dir = o.get<std::string>("robots-dir", KIDO_BENCH_ERD_ROBOTS_DIR);
  json =
      o.get("json", std::string(KIDO_BENCH_OUT_DIR) + "/bench_" + name + (quick ? "_quick" : "") + ".json");
}

void Experiment::readTiming(Options& o, int repeats) {
  Timing& t = timing;
  t.max_repeats = o.get("repeats", quick ? 1 : repeats);
  t.min_repeats = std::min(o.get("min-repeats", 3), t.max_repeats);
  t.budget_s = o.get("budget", 8.0), t.warmup = !quick, t.floor_batches = quick ? 2 : 5;
}

void Experiment::grid(const std::string& name, const pinocchio::Model& model,
                      const std::vector<State>& states,
                      const std::function<Runners(int N, int threads)>& make, const AfterSolve& after) {
  for (int N : horizons)
    for (int t : threads) {
      const Runners runners = make(N, t);
      Floor floor(model, seed + 4);
      cells.push_back(runCell({name, model.nv, N, t, states}, runners, timing, &floor, after));
      for (const auto& r : runners)
        checks.add("every solver runs the requested thread count (|difference|)", 0, std::abs(r->threads - t),
                   r->threads == t);
    }
}

}  // namespace bench
