// Correctness checks of the robustness experiment.
#include "robustness_checks.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

namespace bench {

using Eigen::VectorXd;

namespace {

struct EulerStep {
  VectorXd q, v;
};

EulerStep eulerStep(const pinocchio::Model& model, pinocchio::Data& data, const VectorXd& q,
                    const VectorXd& v, const VectorXd& u, double dt) {
  const VectorXd a = pinocchio::aba(model, data, q, v, u);
  return {pinocchio::integrate(model, q, (dt * v).eval()), v + dt * a};
}

double distance(const EulerStep& x, const VectorXd& q, const VectorXd& v) {
  const double d = std::max((x.q - q).lpNorm<Eigen::Infinity>(), (x.v - v).lpNorm<Eigen::Infinity>());
  return std::isfinite(d) ? d : INFINITY;
}

/// Spectral norm of M(q)^-1.
double inverseInertiaNorm(const pinocchio::Model& model, pinocchio::Data& data, const VectorXd& q) {
  pinocchio::computeMinverse(model, data, q);
  Eigen::MatrixXd minv = data.Minv;
  minv.triangularView<Eigen::StrictlyLower>() = minv.transpose().triangularView<Eigen::StrictlyLower>();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(minv, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .cwiseAbs()
      .maxCoeff();
}

}  // namespace

DynamicsConsistency dynamicsConsistency(const pinocchio::Model& model, const kido::Solution& s, double dt,
                                        double kkt) {
  pinocchio::Data data(model);
  DynamicsConsistency c;
  EulerStep sim{s.q.front(), s.v.front()};
  for (int i = 0; i < s.numStages(); ++i) {
    sim = eulerStep(model, data, sim.q, sim.v, s.u[i], dt);
    c.rollout = std::max(c.rollout, distance(sim, s.q[i + 1], s.v[i + 1]));
    const double defect =
        distance(eulerStep(model, data, s.q[i], s.v[i], s.u[i], dt), s.q[i + 1], s.v[i + 1]);
    c.one_step = std::max(c.one_step, defect);
    const double bound = (1.0 + inverseInertiaNorm(model, data, s.q[i])) * kkt + 1e-12;
    c.one_step_ratio = std::max(c.one_step_ratio, defect / bound);
  }
  return c;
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
