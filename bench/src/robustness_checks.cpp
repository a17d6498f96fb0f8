// Correctness checks of the robustness experiment.
#include "robustness_checks.hpp"

#include <algorithm>
#include <cmath>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

namespace bench {

using Eigen::VectorXd;

double simulationMismatch(const pinocchio::Model& model, const kido::Solution& s, double dt) {
  pinocchio::Data data(model);
  VectorXd q = s.q.front(), v = s.v.front();
  double worst = 0;
  for (int i = 0; i < s.numStages(); ++i) {
    const VectorXd a = pinocchio::aba(model, data, q, v, s.u[i]);
    const VectorXd q_next = pinocchio::integrate(model, q, (dt * v).eval());
    v += dt * a;
    q = q_next;
    const double err =
        std::max((q - s.q[i + 1]).lpNorm<Eigen::Infinity>(), (v - s.v[i + 1]).lpNorm<Eigen::Infinity>());
    worst = std::isfinite(err) ? std::max(worst, err) : INFINITY;
  }
  return worst;
}

double stopDefinitionMismatch(const CrocTrialRun& run) {
  double worst = 0;
  for (const CrocCallbackRecord& c : run.callbacks) {
    const double scale = std::max({std::abs(c.stop), std::abs(c.expected), 1e-300});
    const double rel = std::abs(c.stop - c.expected) / scale;
    worst = std::isfinite(rel) ? std::max(worst, rel) : worst;
  }
  return worst;
}

void toCrocTrajectory(const kido::Solution& s, std::vector<VectorXd>& xs, std::vector<VectorXd>& us) {
  xs.clear();
  for (std::size_t i = 0; i < s.q.size(); ++i) {
    VectorXd x(s.q[i].size() + s.v[i].size());
    x << s.q[i], s.v[i];
    xs.push_back(x);
  }
  us = s.u;
}

}  // namespace bench
