// Counts, order statistics and JSON of the robustness experiment.
#include "robustness_summary.hpp"

#include <cmath>
#include <sstream>

#include "json.hpp"

namespace bench {

SolverSummary summarize(const SolverRun& run) {
  SolverSummary s;
  std::vector<double> iterations, times;
  for (const TrialRecord& t : run.trials) {
    if (t.outcome == Outcome::Converged) {
      ++s.converged;
      iterations.push_back(t.iterations);
      times.push_back(t.time_ms);
    } else if (t.outcome == Outcome::Diverged) {
      ++s.diverged;
    } else {
      ++s.stalled;
    }
  }
  s.iterations = summarize(std::move(iterations));
  s.time_ms = summarize(std::move(times));
  return s;
}

namespace {

template <typename Get>
std::string column(const std::vector<IterationRecord>& h, Get get) {
  std::ostringstream o;
  o << "[";
  for (std::size_t k = 0; k < h.size(); ++k) o << (k ? ", " : "") << json::num(get(h[k]));
  o << "]";
  return o.str();
}

std::string vectorJson(const Eigen::VectorXd& v) {
  std::ostringstream o;
  o << "[";
  for (Eigen::Index j = 0; j < v.size(); ++j) o << (j ? ", " : "") << json::num(v[j]);
  o << "]";
  return o.str();
}

}  // namespace

std::string jsonTrial(const TrialRecord& t) {
  const auto& h = t.history;
  std::ostringstream o;
  o << "{\"trial\": " << t.trial << ", \"seed\": " << t.seed << ", \"q0\": " << vectorJson(t.q0)
    << ", \"v0\": " << vectorJson(t.v0) << ", \"outcome\": " << json::str(toString(t.outcome))
    << ", \"status\": " << json::str(t.status) << ", \"reason\": " << json::str(t.reason)
    << ", \"iterations\": " << t.iterations << ", \"time_ms\": " << json::num(t.time_ms)
    << ", \"final_measure\": " << json::num(t.final_measure)
    << ", \"initial_cost\": " << json::num(t.initial_cost) << ", \"final_cost\": " << json::num(t.final_cost)
    << ", \"rollout_drift\": " << json::num(t.rollout_drift)
    << ", \"one_step_defect\": " << json::num(t.one_step_defect)
    << ",\n       \"history\": {\"iteration\": " << column(h, [](const auto& r) { return r.iteration; })
    << ", \"measure\": " << column(h, [](const auto& r) { return r.measure; })
    << ", \"cost\": " << column(h, [](const auto& r) { return r.cost; })
    << ", \"feasibility\": " << column(h, [](const auto& r) { return r.feasibility; })
    << ", \"gradient\": " << column(h, [](const auto& r) { return r.gradient; })
    << ", \"step\": " << column(h, [](const auto& r) { return r.step; })
    << ", \"regularisation\": " << column(h, [](const auto& r) { return r.regularisation; })
    << ", \"time_ms\": " << column(h, [](const auto& r) { return r.time_ms; }) << "}}";
  return o.str();
}

std::string jsonSolverRun(const SolverRun& run) {
  const SolverSummary s = summarize(run);
  std::ostringstream o;
  o << "{\"name\": " << json::str(run.name) << ", \"settings\": " << json::str(run.settings)
    << ", \"measure\": " << json::str(run.measure) << ", \"tolerance\": " << json::num(run.tolerance)
    << ",\n     \"converged\": " << s.converged << ", \"diverged\": " << s.diverged
    << ", \"stalled\": " << s.stalled << ", \"iterations_converged\": " << json::summary(s.iterations)
    << ", \"time_ms_converged\": " << json::summary(s.time_ms) << ",\n     \"trials\": [";
  for (std::size_t i = 0; i < run.trials.size(); ++i)
    o << (i ? "," : "") << "\n      " << jsonTrial(run.trials[i]);
  o << "]}";
  return o.str();
}

}  // namespace bench
