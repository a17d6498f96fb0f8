// The restoration phase (Ipopt's, in the Riccati structure): entered when the main phase's line search
// fails or it stalls; minimises the constraint violation (elastic rows g + s - p = 0, objective ρ Σ Δτ p)
// with a proximity term ζ/2 |y ⊖ y_R|², and returns to the main phase at an acceptable iterate, or reports
// the problem locally infeasible.
#include "restoration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "kido/solver/contact_stage.hpp"
#include "kido/solver/solver.hpp"

namespace kido {

using namespace internal;

double Solver::infeasibility() const {
  double theta = initial_residual_.lpNorm<1>();
  for (const auto& st : stages_) theta += st->constraint_l1 + st->ineq.violation_l1;
  return theta;
}

double Solver::maxConstraintViolation() const {
  double worst = initial_residual_.lpNorm<Eigen::Infinity>();
  for (const auto& st : stages_) {
    worst = std::max(worst, st->ineq.max_violation);
    if (st->id_residual.size() > 0) worst = std::max(worst, st->id_residual.lpNorm<Eigen::Infinity>());
    if (st->state_residual.size() > 0) worst = std::max(worst, st->state_residual.lpNorm<Eigen::Infinity>());
    if (st->contact) worst = std::max(worst, st->contact->equality.lpNorm<Eigen::Infinity>());
  }
  return worst;
}

void Solver::enterRestoration() {
  // In the spirit of Ipopt's restoration phase, in the same Riccati structure: minimise the inequalities'
  // violation ρ Σ p Δτ with the elastic rows g + s - p = 0 (the dynamics (2)–(5) alone can always be met:
  // any (q, v, u) has an acceleration), plus the proximity ζ/2 |y ⊖ y_R|² Δτ that keeps the point near y_R.
  // The multipliers start at 0 (the main phase's may have blown up: that is often why its line search
  // failed), the slacks at the centred split of each row's g.
  restoration_entry_infeasibility_ = infeasibility();
  restoration_reference_ = solution_;
  main_barrier_ = barrier_;
  // Ipopt's barrier of the phase, μ_R = max(μ, |c|∞): the phase's own problem is scaled by the violation
  // it removes. With the main phase's ε (0.1 against violations in the hundreds of N·m) the phase's KKT
  // error never reached κ_ε ε, its ε never fell and its steps crawled at the fraction to the boundary.
  barrier_ = std::max(barrier_, std::min(maxConstraintViolation(), kMaxRestorationBarrier));
  restoration_ = true;
  ++restorations_;
  // The restoration objective is linear in p: its curvature is that of the constraints, mostly β^T ∇²ID,
  // which Gauss-Newton drops. The exact Hessian (with the Gauss-Newton fallback) where the main phase may
  // use it.
  exact_hessian_active_ = !contact_path_ && (options_.exact_hessian || options_.switch_to_exact_hessian);
  restoration_terms_ = {&restoration_reference_, std::sqrt(barrier_), kRestorationPenalty};
  const int N = problem_->numStages();
  for (int i = 0; i <= N; ++i) {
    initializeElasticRows(stages_[i]->ineq, barrier_, kRestorationPenalty, solution_.s[i], solution_.p[i],
                          solution_.nu[i]);
    solution_.lambda[i].setZero();
    solution_.gamma[i].setZero();
    if (i == N) break;
    solution_.beta[i].setZero();
    solution_.mu[i].setZero();
  }
  evaluateAt(solution_, exact_hessian_active_);
  resetFilter();  // the phase's own θ and φ
}

bool Solver::stalls(const std::vector<IterationStats>& history) const {
  const int k = static_cast<int>(history.size());
  if (k < kStallWindow) return false;
  for (int j = k - kStallWindow; j < k; ++j)
    if (history[j].restoration || !(history[j].step_size < kStallStep)) return false;
  return primal_residual_ >= 0.99 * history[k - kStallWindow].primal_residual;
}

void Solver::startRestoration() {
  rebuildIfProblemChanged();
  if (!evaluated_) evaluate();
  restorations_ = 0;
  enterRestoration();
  evaluated_ = true;
}

bool Solver::restorationSucceeded() const {
  // Back to the main phase at a feasible point, or, the first time, once the violation θ has dropped to
  // κ θ_R (Ipopt's rule). A second entry means the main phase failed again from where the first left it:
  // the restoration then runs to a feasible point or to its own convergence (a stationary point of the
  // violation: infeasible), instead of cycling between the phases.
  const bool feasible =
      max_violation_ <= options_.kkt_tolerance && primal_residual_ <= options_.kkt_tolerance;
  if (feasible) return true;
  return restorations_ == 1 && infeasibility() <= kRestorationProgress * restoration_entry_infeasibility_;
}

void Solver::leaveRestoration() {
  // The main phase resumes at the restoration's iterate: its rows' residual g + s is the elastic p, and
  // the duals ν in (0, ρ) are valid main-phase duals.
  restoration_ = false;
  barrier_ = main_barrier_;
  exact_hessian_active_ = options_.exact_hessian && !contact_path_;
  evaluateAt(solution_, exact_hessian_active_);
  resetFilter();
}

void Solver::describeInfeasibility() {
  // The most violated row, and the first and last stage where its constraint is violated at all.
  const int N = problem_->numStages();
  const double tolerance = options_.kkt_tolerance;
  int worst_stage = -1, worst_row = 0;
  std::size_t worst_k = 0;
  double worst = 0;
  for (int i = 0; i <= N; ++i) {
    const StageInequalityData& d = stages_[i]->ineq;
    for (std::size_t k = 0; k < d.data.size(); ++k) {
      Eigen::Index row = 0;
      const double g = d.data[k]->g.size() > 0 ? d.data[k]->g.maxCoeff(&row) : 0.0;
      if (g > worst) worst = g, worst_stage = i, worst_k = k, worst_row = static_cast<int>(row);
    }
  }
  if (worst_stage < 0) {
    reason_.assign("locally infeasible: the restoration phase converged with the dynamics violated");
    return;
  }
  const auto& constraints =
      worst_stage < N ? problem_->runningConstraints(worst_stage) : problem_->terminalConstraints();
  const std::string& name = constraints[worst_k]->name();
  int first = worst_stage, last = worst_stage;
  for (int i = 0; i <= N; ++i) {
    const auto& stage_constraints = i < N ? problem_->runningConstraints(i) : problem_->terminalConstraints();
    const StageInequalityData& d = stages_[i]->ineq;
    for (std::size_t k = 0; k < d.data.size(); ++k)
      if (stage_constraints[k]->name() == name && d.data[k]->g.size() > 0 &&
          d.data[k]->g.maxCoeff() > tolerance) {
        first = std::min(first, i);
        last = std::max(last, i);
      }
  }
  char msg[400];
  std::snprintf(msg, sizeof msg,
                "locally infeasible: the constraint violation cannot be reduced further (l1 %.3g); %s stays "
                "violated on stages %d to %d%s, most at stage %d (its row %d, by %.3g); the least-violating "
                "iterate is returned",
                infeasibility(), name.c_str(), first, last, last == N ? " (N: terminal)" : "", worst_stage,
                worst_row, worst);
  reason_.assign(msg);
}

}  // namespace kido
