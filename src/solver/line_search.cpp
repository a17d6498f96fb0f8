// The line search (Algorithm 1's step size): Armijo backtracking on an l1 merit function, or Wächter &
// Biegler's filter as in Ipopt (SolverOptions::line_search_method).
#include <algorithm>
#include <cmath>
#include <limits>

#include "kido/solver/solver.hpp"
#include "restoration.hpp"

namespace kido {

using namespace internal;  // kRestorationPenalty

namespace {
// Ipopt's filter constants: the sufficient decrease of θ and φ (γ_θ, γ_φ), the switching condition
// α (-∇φ·Δy)^{s_φ} > δ θ^{s_θ} between the two, and θ_max, θ_min relative to the start's θ.
constexpr double kFilterGammaTheta = 1e-5, kFilterGammaPhi = 1e-8;
constexpr double kFilterDelta = 1.0, kFilterSTheta = 1.1, kFilterSPhi = 2.3;
constexpr double kFilterThetaMax = 1e4, kFilterThetaMin = 1e-4;
}  // namespace

void Solver::resetFilter() {
  filter_.clear();
  const double scale = std::max(1.0, constraint_l1_);
  theta_max_ = kFilterThetaMax * scale;
  theta_min_ = kFilterThetaMin * scale;
}

bool Solver::filterAccepts(double theta, double phi, double theta0, double phi0, double alpha, double slope,
                           bool& objective_step) const {
  // (θ, φ) of the trial against the iterate's (θ0, φ0). Where θ is small and the direction promises enough
  // decrease of φ (the switching condition) the step must decrease φ (Armijo): an "objective step", which
  // does not augment the filter. Elsewhere it must reduce θ or φ by a margin.
  if (!(theta <= theta_max_) || filter_.dominates(theta, phi)) return false;
  const bool switching =
      slope < 0 && alpha * std::pow(-slope, kFilterSPhi) > kFilterDelta * std::pow(theta0, kFilterSTheta);
  const bool armijo = phi <= phi0 + options_.armijo * alpha * slope;
  objective_step = switching && armijo;
  if (theta0 <= theta_min_ && switching) return armijo;
  return theta <= (1 - kFilterGammaTheta) * theta0 || phi <= phi0 - kFilterGammaPhi * theta0;
}

double Solver::merit(double rho) const { return cost_ + barrier_cost_ + rho * constraint_l1_; }

double Solver::meritDirectionalDerivative(double rho) const {
  // D φ = ∇J·Δy - ρ |c|_1, since the Newton step satisfies the linearised constraints.
  const int n = problem_->robot().nv(), N = problem_->numStages();
  double slope = 0;
  for (int i = 0; i <= N; ++i) {
    const Vector& g = stages_[i]->g;
    slope += g.segment(0, n).dot(direction_.dq[i]) + g.segment(n, n).dot(direction_.dv[i]);
    if (i < N) slope += g.segment(2 * n, n).dot(direction_.da[i]) + g.segment(3 * n, n).dot(direction_.du[i]);
    if (i < N && direction_.df[i].size() > 0)
      slope += g.segment(4 * n, direction_.df[i].size()).dot(direction_.df[i]);
    if (stages_[i]->ineq.m > 0) {  // the barrier -ε scale Σ log s
      const double scale = i < N ? problem_->timeStep() : 1.0;
      slope -= barrier_ * scale * direction_.ds[i].cwiseQuotient(solution_.s[i]).sum();
      if (restoration_)  // and the elastic rows' ρ scale Σ p - ε scale Σ log p
        slope += scale * (kRestorationPenalty * direction_.dp[i].sum() -
                          barrier_ * direction_.dp[i].cwiseQuotient(solution_.p[i]).sum());
    }
  }
  return slope - rho * constraint_l1_;
}

double Solver::meritPenalty(double rho) const {
  // A penalty above the largest new multiplier makes the Newton direction a descent direction of the l1
  // merit (Nocedal & Wright, Thm. 18.2); it never decreases within a phase.
  const int N = problem_->numStages();
  double max_multiplier = 0;
  for (int i = 0; i <= N; ++i) {
    max_multiplier = std::max({max_multiplier, direction_.lambda[i].lpNorm<Eigen::Infinity>(),
                               direction_.gamma[i].lpNorm<Eigen::Infinity>()});
    if (i < N) max_multiplier = std::max(max_multiplier, direction_.beta[i].lpNorm<Eigen::Infinity>());
    if (i < N && direction_.mu[i].size() > 0)
      max_multiplier = std::max(max_multiplier, direction_.mu[i].lpNorm<Eigen::Infinity>());
    if (stages_[i]->ineq.m > 0)
      max_multiplier =
          std::max(max_multiplier, (solution_.nu[i] + direction_.dnu[i]).lpNorm<Eigen::Infinity>());
  }
  return std::max(rho, 1.1 * max_multiplier + 1e-6);
}

double Solver::lineSearch(double& rho) {
  // Backtracking from the fraction-to-boundary step, accepted by the filter against the iterate's θ0 = |c|_1
  // and φ0 = J + barrier, or by Armijo on the l1 merit φ0 + ρ θ0.
  const bool filter = options_.line_search_method == LineSearchMethod::Filter;
  if (!filter) rho = meritPenalty(rho);
  const double theta0 = constraint_l1_, phi0 = filter ? cost_ + barrier_cost_ : merit(rho);
  const double slope = meritDirectionalDerivative(filter ? 0.0 : rho);
  const double kkt0 = barrier_kkt_error_;
  // Near the solution the merit decrease falls below round-off; a step that reduces the KKT error itself
  // is then accepted too (the second criterion of a filter on (merit, KKT error)).
  const double roundoff = 1e3 * std::numeric_limits<double>::epsilon() * (1.0 + std::abs(phi0));
  bool finite_trial = false;
  nonfinite_trials_only_ = false;  // also when no step size is tried (fraction to the boundary < min_step)
  for (double alpha = max_step_primal_; alpha >= options_.min_step; alpha *= options_.backtracking) {
    applyStep(problem_->robot(), solution_, direction_, alpha, max_step_dual_, trial_, scratch_,
              restoration_);
    evaluateAt(trial_, exact_hessian_active_);
    // A trial with non-finite values is cut back even without line search (as Ipopt does): the iterate
    // stays finite, so the solve can end on it and a warm start stays usable.
    // (The model's measures, not phi: the penalty ρ may overflow on its own when multipliers blow up.)
    const bool finite =
        std::isfinite(cost_ + barrier_cost_ + constraint_l1_) && std::isfinite(barrier_kkt_error_);
    finite_trial = finite_trial || finite;
    nonfinite_trials_only_ = !finite_trial;
    if (!finite) describeNonFinite("a trial step");
    bool accepted = !options_.line_search, objective_step = true;
    if (filter && !accepted) {
      accepted = filterAccepts(constraint_l1_, cost_ + barrier_cost_ - roundoff, theta0, phi0, alpha, slope,
                               objective_step);
    } else if (!accepted) {
      const bool armijo = merit(rho) <= phi0 + options_.armijo * alpha * std::min(slope, 0.0) + roundoff;
      const bool kkt_decrease = barrier_kkt_error_ <= (1.0 - options_.armijo * alpha) * kkt0;
      accepted = armijo || kkt_decrease;
    }
    if (finite && accepted) {
      // An iterate reached by a step that did not (have to) decrease φ joins the filter (Ipopt's rule).
      if (filter && !objective_step)
        filter_.add((1 - kFilterGammaTheta) * theta0, phi0 - kFilterGammaPhi * theta0);
      std::swap(solution_, trial_);
      if (!restoration_ && safeguardDuals()) evaluateAt(solution_, exact_hessian_active_);
      return alpha;
    }
  }
  evaluateAt(solution_, exact_hessian_active_);
  return 0;
}

}  // namespace kido
