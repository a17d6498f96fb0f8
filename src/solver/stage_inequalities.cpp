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

// The ε-dependent measures: |scale (s∘ν - ε)|² and -ε scale Σ log s (and the p∘(ρ - ν) rows of elastic rows).
void barrierMeasures(const Vector& s, const Vector& nu, const Vector* p, double barrier, double scale,
                     StageInequalityData& d) {
  d.barrier_complementarity_squared = 0;
  d.barrier_value = 0;
  for (int k = 0; k < d.m; ++k) {
    const double gap = s[k] * nu[k] - barrier;
    d.barrier_complementarity_squared += scale * scale * gap * gap;
    d.barrier_value -= barrier * scale * std::log(s[k]);
    if (!p) continue;
    const double elastic_gap = (*p)[k] * (d.penalty - nu[k]) - barrier;
    d.barrier_complementarity_squared += scale * scale * elastic_gap * elastic_gap;
    d.barrier_value -= barrier * scale * std::log((*p)[k]);
  }
}

// σ and the constant of ν⁺ = nu_constant + σ∘(J Δy): main-phase rows, or elastic ones (see the header).
void condensedDuals(const Vector& s, const Vector& nu, const Vector* p, double barrier,
                    StageInequalityData& d) {
  if (!p) {
    d.residual = d.g + s;
    d.sigma = nu.cwiseQuotient(s);
    d.nu_constant = d.sigma.cwiseProduct(d.residual);
    d.nu_constant += barrier * s.cwiseInverse();
    return;
  }
  for (int k = 0; k < d.m; ++k) {
    const double upper = d.penalty - nu[k];  // the dual of p
    d.residual[k] = d.g[k] + s[k] - (*p)[k];
    d.sigma[k] = 1.0 / (s[k] / nu[k] + (*p)[k] / upper);
    d.nu_constant[k] = nu[k] + d.sigma[k] * (d.g[k] + barrier / nu[k] - barrier / upper);
  }
}
}  // namespace

void evaluateInequalities(const std::vector<ConstraintPtr>& constraints, const Robot& robot,
                          const StagePoint& y, const Vector& s, const Vector& nu, double barrier,
                          double scale, StageInequalityData& d, MatrixRef H, const Vector* elastic,
                          double penalty) {
  if (d.m == 0) return;
  stackResiduals(constraints, robot, y, d);
  d.penalty = elastic ? penalty : 0.0;
  d.barrier = barrier;
  condensedDuals(s, nu, elastic, barrier, d);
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
  d.penalty_value = 0;
  for (int k = 0; k < d.m; ++k) {
    d.complementarity_squared += s2 * (s[k] * nu[k]) * (s[k] * nu[k]);
    if (!elastic) continue;
    const double pz = (*elastic)[k] * (penalty - nu[k]);
    d.complementarity_squared += s2 * pz * pz;
    d.penalty_value += penalty * scale * (*elastic)[k];
  }
  barrierMeasures(s, nu, elastic, barrier, scale, d);
  d.max_violation = std::max(0.0, d.g.maxCoeff());
  d.violation_l1 = scale * d.g.cwiseMax(0.0).sum();
}

void shiftBarrier(const std::vector<ConstraintPtr>& constraints, const Vector& s, const Vector& nu,
                  double barrier, double delta, double scale, StageInequalityData& d, const Vector* elastic) {
  if (d.m == 0) return;
  // ∂ν⁺/∂ε: 1/s on main-phase rows, σ̃ (1/ν - 1/(ρ - ν)) on elastic ones.
  if (elastic)
    for (int k = 0; k < d.m; ++k)
      d.inverse_slack[k] = delta * d.sigma[k] * (1.0 / nu[k] - 1.0 / (d.penalty - nu[k]));
  else
    d.inverse_slack = delta * s.cwiseInverse();
  d.nu_constant += d.inverse_slack;
  d.barrier_shift.setZero();
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const int o = d.offset[k], mk = constraints[k]->dimension();
    constraints[k]->addJacobianTransposeTimes(*d.data[k], d.inverse_slack.segment(o, mk), scale,
                                              d.barrier_shift);
  }
  d.barrier_gradient += d.barrier_shift;
  d.barrier = barrier + delta;
  barrierMeasures(s, nu, elastic, barrier + delta, scale, d);
}

void expandInequalities(const std::vector<ConstraintPtr>& constraints, const StagePoint& dy, const Vector& s,
                        const Vector& nu, StageInequalityData& d, Vector& ds, Vector& dnu,
                        const Vector* elastic, Vector* dp) {
  if (d.m == 0) return;
  for (std::size_t k = 0; k < constraints.size(); ++k)
    constraints[k]->jacobianTimes(*d.data[k], dy, d.Jdy.segment(d.offset[k], constraints[k]->dimension()));
  if (!elastic) {
    dnu = d.nu_constant + d.sigma.cwiseProduct(d.Jdy) - nu;
    ds = -d.residual - d.Jdy;
    return;
  }
  // With c = g + ε/ν - ε/(ρ - ν) + J Δy: Δν = σ̃ c, Δs = ε/ν - s - (s/ν) σ̃ c, Δp = ε/(ρ - ν) - p + (p/(ρ - ν))
  // σ̃ c. Formed this way, not from Δν or from the residual: on a row with ν near ρ, (p/(ρ - ν)) is ~1e7 and
  // would amplify Δν's round-off (relative to ν) into Δp, and Δs = Δp - r - J Δy cancels.
  for (int k = 0; k < d.m; ++k) {
    const double upper = d.penalty - nu[k], p = (*elastic)[k];
    const double c = d.g[k] + d.barrier / nu[k] - d.barrier / upper + d.Jdy[k];
    const double s_weight = d.sigma[k] * s[k] / nu[k], p_weight = d.sigma[k] * p / upper;
    dnu[k] = d.sigma[k] * c;
    ds[k] = d.barrier / nu[k] - s[k] - s_weight * c;
    (*dp)[k] = d.barrier / upper - p + p_weight * c;
  }
}

void initializeElasticRows(const StageInequalityData& d, double barrier, double penalty, Vector& s, Vector& p,
                           Vector& nu) {
  for (int k = 0; k < d.m; ++k) {
    // s - p = -g with s p = ε: the positive roots of t² ± g t - ε = 0.
    const double g = d.g[k], root = std::sqrt(g * g + 4 * barrier);
    s[k] = 0.5 * (root - g);
    p[k] = 0.5 * (root + g);
    // The dual of the larger of s, p is the one its complementarity pins down.
    nu[k] =
        g <= 0 ? std::min(barrier / s[k], 0.5 * penalty) : std::max(penalty - barrier / p[k], 0.5 * penalty);
  }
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

double fractionToUpperBound(const Vector& x, const Vector& dx, double upper, double tau) {
  double alpha = 1.0;
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (dx[k] > 0) alpha = std::min(alpha, tau * (upper - x[k]) / dx[k]);
  return alpha;
}

}  // namespace kido
