// Tables and JSON of the constrained arm benchmark.
#include "constrained_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <kido/kido.hpp>

#include "bench_common.hpp"
#include "json.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;

std::vector<double> pooledTimes(const RowResults& row) {
  std::vector<double> all;
  for (const std::vector<double>& t : row.times) all.insert(all.end(), t.begin(), t.end());
  return all;
}

std::vector<double> perIterationTimes(const RowResults& row) {
  std::vector<double> all;
  for (std::size_t s = 0; s < row.times.size(); ++s)
    for (double t : row.times[s]) all.push_back(t / std::max(row.outcomes[s].iterations, 1));
  return all;
}

BoundViolation worstViolation(const RowResults& row) {
  BoundViolation w;
  for (const SolveOutcome& o : row.outcomes) {
    w.torque = std::max(w.torque, o.violation.torque);
    w.velocity = std::max(w.velocity, o.violation.velocity);
    w.position = std::max(w.position, o.violation.position);
  }
  return w;
}

std::string vec(const VectorXd& v, int precision) {
  std::string out = "[";
  char buf[32];
  for (int j = 0; j < v.size(); ++j) {
    std::snprintf(buf, sizeof buf, "%s%.*f", j ? ", " : "", precision, v[j]);
    out += buf;
  }
  return out + "]";
}

const RowResults* findRow(const std::vector<RowResults>& rows, bool kido, ConstraintSet set) {
  for (const RowResults& r : rows)
    if (r.kido == kido && r.constraints == set) return &r;
  return nullptr;
}

void printSummaryRow(const RowResults& row) {
  int converged = 0, it_min = 1 << 30, it_max = 0;
  std::vector<double> iters;
  for (const SolveOutcome& o : row.outcomes) {
    converged += o.converged ? 1 : 0;
    it_min = std::min(it_min, o.iterations);
    it_max = std::max(it_max, o.iterations);
    iters.push_back(o.iterations);
  }
  const Summary t = summarize(pooledTimes(row)), it = summarize(iters),
                per = summarize(perIterationTimes(row));
  const BoundViolation w = worstViolation(row);
  std::printf("| %s | %d/%zu | %.0f (%d–%d) | %.2f [%.2f–%.2f] (%.2f–%.2f) | %.3f | %.1e | %.1e | %.1e |\n",
              row.name.c_str(), converged, row.outcomes.size(), it.median, it_min, it_max, t.median, t.q1,
              t.q3, t.min, t.max, per.median, w.torque, w.velocity, w.position);
}

void printStateRow(std::size_t s, const std::vector<RowResults>& rows) {
  std::printf("| %zu |", s);
  for (const RowResults& row : rows) {
    const SolveOutcome& o = row.outcomes[s];
    std::printf(" %d%s / %.4f |", o.iterations, o.converged ? "" : " (not conv.)", o.cost);
  }
  const RowResults* torque = findRow(rows, true, ConstraintSet::TorqueOnly);
  const RowResults* croc = findRow(rows, false, ConstraintSet::TorqueOnly);
  if (torque && croc) {
    const double k = torque->outcomes[s].cost, c = croc->outcomes[s].cost;
    std::printf(" %+.2f%% |", 100.0 * (c - k) / k);
  }
  const RowResults* all = findRow(rows, true, ConstraintSet::All);
  const RowResults* none = findRow(rows, true, ConstraintSet::None);
  if (none) std::printf(" %.2f |", none->outcomes[s].violation.torque);
  if (croc) std::printf(" %.3f |", croc->outcomes[s].violation.velocity);
  if (all) std::printf(" %.2e |", all->outcomes[s].barrier);
  std::printf("\n");
}

std::string outcomeJson(const SolveOutcome& o, const std::vector<double>& times) {
  using namespace json;
  return "{\"converged\": " + boolean(o.converged) + ", \"status\": " + str(o.status) +
         ", \"reason\": " + str(o.reason) + ", \"iterations\": " + std::to_string(o.iterations) +
         ", \"cost\": " + num(o.cost) + ", \"measure\": " + num(o.measure) +
         ", \"barrier\": " + num(o.barrier) + ", \"reported_violation\": " + num(o.reported_violation) +
         ", \"violation\": {\"torque\": " + num(o.violation.torque) +
         ", \"velocity\": " + num(o.violation.velocity) + ", \"position\": " + num(o.violation.position) +
         "}, \"one_step_defect\": " + num(o.one_step_defect) +
         ", \"one_step_ratio\": " + num(o.one_step_ratio) + ", \"times_ms\": " + numbers(times) + "}";
}

std::string rowJson(const RowResults& row) {
  using namespace json;
  std::string out = "{\"name\": " + str(row.name) + ", \"description\": " + str(row.description) +
                    ", \"constraints\": " + str(toString(row.constraints)) +
                    ", \"repeatable\": " + boolean(row.repeatable) +
                    ", \"solve_ms\": " + summary(summarize(pooledTimes(row))) +
                    ", \"ms_per_iteration\": " + summary(summarize(perIterationTimes(row))) +
                    ", \"states\": [";
  for (std::size_t s = 0; s < row.outcomes.size(); ++s)
    out += (s ? ",\n      " : "\n      ") + outcomeJson(row.outcomes[s], row.times[s]);
  return out + "]}";
}

std::string instanceJson(const ConstrainedInstance& in) {
  using namespace json;
  const ConstrainedSettings& s = in.settings;
  const Limits& l = in.limits;
  std::string out =
      "{\"urdf\": " + str(in.urdf) + ", \"nv\": " + std::to_string(in.robot->nv()) +
      ", \"N\": " + std::to_string(s.num_stages) + ", \"T\": " + num(s.horizon) +
      ", \"seed\": " + std::to_string(s.seed) + ", \"v_scale\": " + num(s.v_scale) +
      ", \"position_margin\": " + num(s.position_margin) +
      ", \"torque_fraction\": " + num(s.torque_fraction) + ", \"gravity_margin\": " + num(s.gravity_margin) +
      ", \"velocity_fraction\": " + num(s.velocity_fraction) +
      ", \"velocity_margin\": " + num(s.velocity_margin) + ", \"q_ref\": " + numbers(in.q_ref) +
      ", \"u_ref\": " + numbers(in.u_ref) + ",\n    \"limits\": {\"torque\": " + numbers(l.torque) +
      ", \"velocity\": " + numbers(l.velocity) + ", \"position_lower\": " + numbers(l.position_lower) +
      ", \"position_upper\": " + numbers(l.position_upper) +
      ", \"unconstrained_peak_torque\": " + numbers(l.unconstrained_peak_torque) +
      ", \"gravity_peak\": " + numbers(l.gravity_peak) +
      ", \"unconstrained_peak_velocity\": " + numbers(l.unconstrained_peak_velocity) +
      "},\n    \"initial_states\": [";
  for (std::size_t k = 0; k < in.states.size(); ++k)
    out += std::string(k ? ", " : "") + "{\"q0\": " + numbers(in.states[k].q0) +
           ", \"v0\": " + numbers(in.states[k].v0) + "}";
  return out + "]}";
}

}  // namespace

void printLimits(const ConstrainedInstance& in) {
  const Limits& l = in.limits;
  std::printf("unconstrained peak |u| : %s\n", vec(l.unconstrained_peak_torque, 2).c_str());
  std::printf("max gravity |g(q)|     : %s\n", vec(l.gravity_peak, 2).c_str());
  std::printf("torque limits (+/-)    : %s\n", vec(l.torque, 2).c_str());
  std::printf("unconstrained peak |v| : %s\n", vec(l.unconstrained_peak_velocity, 3).c_str());
  std::printf("velocity limits (+/-)  : %s\n", vec(l.velocity, 3).c_str());
  std::printf("position limits        : URDF, lower %s\n                         upper %s\n",
              vec(l.position_lower, 4).c_str(), vec(l.position_upper, 4).c_str());
}

void printTables(const ConstrainedInstance& in, const std::vector<RowResults>& rows) {
  std::printf(
      "\n| row | converged | iterations, median (min–max) | solve ms, median [IQR] (min–max) | "
      "ms/iteration | max torque viol. | max velocity viol. | max position viol. |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const RowResults& row : rows) printSummaryRow(row);
  std::printf("\nper state: iterations / final cost\n\n| state |");
  for (const RowResults& row : rows) std::printf(" %s |", row.name.c_str());
  std::printf(
      " BoxFDDP cost vs kido torque-only | unconstrained torque excess | BoxFDDP velocity viol. | "
      "kido all-limits final barrier |\n|---|");
  for (std::size_t k = 0; k < rows.size() + 4; ++k) std::printf("---|");
  std::printf("\n");
  for (std::size_t s = 0; s < in.states.size(); ++s) printStateRow(s, rows);
}

bool printChecks(const std::vector<CheckResult>& checks) {
  bool ok = true;
  std::printf("\nchecks:\n");
  for (const CheckResult& c : checks) {
    std::printf("  %-4s %s: worst %.3e (tolerance %.1e)\n", c.ok ? "ok" : "FAIL", c.name.c_str(), c.worst,
                c.tolerance);
    ok = ok && c.ok;
  }
  return ok;
}

void writeJson(const std::string& path, const ConstrainedInstance& in, const RunContext& ctx,
               const std::vector<RowResults>& rows, const std::vector<CheckResult>& checks) {
  using namespace json;
  std::ofstream js(path);
  bool all_ok = true;
  js << "{\n  \"benchmark\": \"constrained arm (issue 4)\",\n  \"mode\": "
     << str(ctx.quick ? "quick" : "full") << ",\n  \"machine\": {\"cpu\": " << str(ctx.cpu)
     << ", \"logical_cpus\": " << ctx.logical_cpus << ", \"load_average_start\": " << str(ctx.load_start)
     << ", \"load_average_end\": " << str(ctx.load_end) << ", \"kido_source\": " << str(ctx.kido_source)
     << ", \"versions\": " << str(ctx.versions) << ", \"build\": " << str(ctx.build)
     << "},\n  \"repeats\": " << ctx.repeats << ", \"max_iterations\": " << ctx.max_iterations
     << ",\n  \"instance\": " << instanceJson(in) << ",\n  \"checks\": [";
  for (std::size_t k = 0; k < checks.size(); ++k) {
    const CheckResult& c = checks[k];
    all_ok = all_ok && c.ok;
    js << (k ? ", " : "") << "{\"name\": " << str(c.name) << ", \"worst\": " << num(c.worst)
       << ", \"tolerance\": " << num(c.tolerance) << ", \"ok\": " << boolean(c.ok) << "}";
  }
  js << "], \"all_ok\": " << boolean(all_ok) << ",\n  \"rows\": [";
  for (std::size_t r = 0; r < rows.size(); ++r) js << (r ? ",\n    " : "\n    ") << rowJson(rows[r]);
  js << "\n  ]\n}\n";
}

}  // namespace bench
