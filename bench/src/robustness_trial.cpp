// Outcome classification and initial states of the robustness experiment.
#include "robustness_trial.hpp"

#include <cmath>
#include <random>
#include <sstream>

namespace bench {

const char* toString(Outcome outcome) {
  switch (outcome) {
    case Outcome::Converged:
      return "converged";
    case Outcome::Diverged:
      return "diverged";
    case Outcome::Stalled:
      return "stalled";
  }
  return "unknown";
}

bool historyFinite(const TrialRecord& t) {
  if (!std::isfinite(t.final_cost) || !std::isfinite(t.final_measure)) return false;
  for (const IterationRecord& r : t.history)
    if (!std::isfinite(r.measure) || !std::isfinite(r.cost)) return false;
  return true;
}

void classifyFailure(TrialRecord& t, bool threw, bool healthy, const std::string& stall_reason) {
  std::ostringstream why;
  if (threw) {
    t.outcome = Outcome::Diverged;
    why << "exception: " << t.reason;
  } else if (!healthy) {
    t.outcome = Outcome::Diverged;
    why << "non-finite values or numerical failure (" << t.status << ": " << t.reason << ")";
  } else if (t.final_cost > kCostBlowUpFactor * t.initial_cost) {
    t.outcome = Outcome::Diverged;
    why << "cost blow-up: final cost " << t.final_cost << " > " << kCostBlowUpFactor << " x initial cost "
        << t.initial_cost;
  } else {
    t.outcome = Outcome::Stalled;
    why << stall_reason;
  }
  t.reason = why.str();
}

void drawInitialState(unsigned seed, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                      double v_scale, Eigen::VectorXd& q0, Eigen::VectorXd& v0) {
  const Eigen::Index n = lower.size();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  q0.resize(n);
  v0.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) q0[j] = unit(rng);
  for (Eigen::Index j = 0; j < n; ++j) v0[j] = v_scale * unit(rng);
  q0 = q0.cwiseMax(lower).cwiseMin(upper);
}

}  // namespace bench
