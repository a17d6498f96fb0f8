#include "kido/solver/stage_inequalities.hpp"

#include <algorithm>
#include <cmath>

namespace kido {

StageInequalityData::StageInequalityData(const std::vector<ConstraintPtr>& constraints, int ny) {
  for (const auto& c : constraints) {
    data.push_back(c->createData());
    offset.push_back(m);
    m += c->dimension();
    couples_controls = couples_controls || c->couplesControls();
  }
  g = residual = sigma = nu_constant = Jdy = Vector::Zero(m);
  g_nu = barrier_gradient = barrier_shift = Vector::Zero(m > 0 ? ny : 0);
  inverse_slack = Vector::Zero(m);
}

namespace {
void stackResiduals(const std::vector<ConstraintPtr>& constraints, const Robot& robot, const StagePoint& y,
                    StageInequalityData& d) {
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    constraints[k]->calc(*d.data[k], robot, y);
    d.g.segment(d.offset[k], constraints[k]->dimension()) = d.data[k]->g;
  }
}

// The ε-dependent measures: |scale (s∘ν - ε)|² and -ε scale Σ log s.
void barrierMeasures(const Vector& s, const Vector& nu, double barrier, double scale,
                     StageInequalityData& d) {
  d.barrier_complementarity_squared = 0;
  d.barrier_value = 0;
  for (int k = 0; k < d.m; ++k) {
    const double gap = s[k] * nu[k] - barrier;
    d.barrier_complementarity_squared += scale * scale * gap * gap;
    d.barrier_value -= barrier * scale * std::log(s[k]);
  }
}
}  // namespace

void evaluateInequalities(const std::vector<ConstraintPtr>& constraints, const Robot& robot,
                          const StagePoint& y, const Vector& s, const Vector& nu, double barrier,
                          double scale, StageInequalityData& d, MatrixRef H) {
  if (d.m == 0) return;
  stackResiduals(constraints, robot, y, d);
  d.residual = d.g + s;
  d.sigma = nu.cwiseQuotient(s);
  d.nu_constant = d.sigma.cwiseProduct(d.residual);
  d.nu_constant += barrier * s.cwiseInverse();
  d.g_nu.setZero();
  d.barrier_gradient.setZero();
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const int o = d.offset[k], mk = constraints[k]->dimension();
    constraints[k]->addJacobianTransposeTimes(*d.data[k], nu.segment(o, mk), scale, d.g_nu);
    constraints[k]->addJacobianTransposeTimes(*d.data[k], d.nu_constant.segment(o, mk), scale,
                                              d.barrier_gradient);
    constraints[k]->addWeightedGramian(*d.data[k], d.sigma.segment(o, mk), scale, H);
  }
  const double s2 = scale * scale;
  d.residual_squared = s2 * d.residual.squaredNorm();
  d.residual_l1 = scale * d.residual.lpNorm<1>();
  d.complementarity_squared = 0;
  for (int k = 0; k < d.m; ++k) d.complementarity_squared += s2 * (s[k] * nu[k]) * (s[k] * nu[k]);
  barrierMeasures(s, nu, barrier, scale, d);
  d.max_violation = std::max(0.0, d.g.maxCoeff());
}

void shiftBarrier(const std::vector<ConstraintPtr>& constraints, const Vector& s, const Vector& nu,
                  double barrier, double delta, double scale, StageInequalityData& d) {
  if (d.m == 0) return;
  d.inverse_slack = delta * s.cwiseInverse();
  d.nu_constant += d.inverse_slack;
  d.barrier_shift.setZero();
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const int o = d.offset[k], mk = constraints[k]->dimension();
    constraints[k]->addJacobianTransposeTimes(*d.data[k], d.inverse_slack.segment(o, mk), scale,
                                              d.barrier_shift);
  }
  d.barrier_gradient += d.barrier_shift;
  barrierMeasures(s, nu, barrier + delta, scale, d);
}

void expandInequalities(const std::vector<ConstraintPtr>& constraints, const StagePoint& dy, const Vector& nu,
                        StageInequalityData& d, Vector& ds, Vector& dnu) {
  if (d.m == 0) return;
  for (std::size_t k = 0; k < constraints.size(); ++k)
    constraints[k]->jacobianTimes(*d.data[k], dy, d.Jdy.segment(d.offset[k], constraints[k]->dimension()));
  ds = -d.residual - d.Jdy;
  dnu = d.nu_constant + d.sigma.cwiseProduct(d.Jdy) - nu;
}

void initializeSlacks(const std::vector<ConstraintPtr>& constraints, const Robot& robot, const StagePoint& y,
                      double barrier, StageInequalityData& d, Vector& s, Vector& nu) {
  // s_min keeps the first barrier Hessian σ = ε / s² bounded where the start is on or outside a bound.
  constexpr double kMinSlack = 1e-2;
  s.resize(d.m);
  nu.resize(d.m);
  if (d.m == 0) return;
  stackResiduals(constraints, robot, y, d);
  s = (-d.g).cwiseMax(kMinSlack);
  nu = barrier * s.cwiseInverse();
}

double fractionToBoundary(const Vector& x, const Vector& dx, double tau) {
  double alpha = 1.0;
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (dx[k] < 0) alpha = std::min(alpha, -tau * x[k] / dx[k]);
  return alpha;
}

}  // namespace kido
