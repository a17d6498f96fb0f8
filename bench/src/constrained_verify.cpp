// Correctness checks of the constrained arm benchmark.
#include "constrained_verify.hpp"

#include <algorithm>
#include <cmath>

namespace bench {

void CheckResult::add(double value, bool pass) {
  worst = std::max(worst, std::isfinite(value) ? value : INFINITY);
  ok = ok && pass;
}

namespace {

struct Checks {
  CheckResult converged{"constrained kido rows: converged from every state (1 = a failure)", 0, 0};
  CheckResult kkt{"constrained kido rows: final KKT error", 0, kConstrainedKktTolerance};
  CheckResult bounds{"constrained kido rows: violation of their own bounds, every stage", 0, kBoundTolerance};
  CheckResult reported{"constrained kido rows: |SolverResult::max_violation - measured here|", 0,
                       kBoundTolerance};
  CheckResult defect{"kido rows: aba explicit-Euler one-step defect / its bound from the KKT error", 0, 1.0};
  CheckResult defect_abs{"kido rows: aba explicit-Euler one-step defect, |.|_inf over stages", 0,
                         kOneStepTolerance};
  CheckResult box{"crocoddyl BoxFDDP: violation of its own torque box", 0, kBoxTolerance};
  CheckResult excess{
      "unconstrained kido: by how much it exceeds the torque limits, min over the calibration states (> tol)",
      0, kMinUnconstrainedExcess};
  CheckResult repeat{"every row: same iterations and status in every repeat (1 = not)", 0, 0};
  std::vector<CheckResult> all() const {
    return {converged, kkt, bounds, reported, defect, defect_abs, box, excess, repeat};
  }
};

double ownViolation(const SolveOutcome& o, ConstraintSet set) {
  const BoundViolation& v = o.violation;
  return set == ConstraintSet::All ? std::max({v.torque, v.velocity, v.position}) : v.torque;
}

void checkConstrainedKido(const SolveOutcome& o, ConstraintSet set, Checks& c) {
  c.converged.add(o.converged ? 0 : 1, o.converged);
  c.kkt.add(o.measure, o.measure <= kConstrainedKktTolerance);
  const double own = ownViolation(o, set);
  c.bounds.add(own, own <= kBoundTolerance);
  const double gap = std::abs(o.reported_violation - own);
  c.reported.add(gap, gap <= kBoundTolerance);
}

}  // namespace

std::vector<CheckResult> verify(const std::vector<RowResults>& rows, int calibration_states) {
  Checks c;
  double min_excess = INFINITY;
  for (const RowResults& row : rows) {
    c.repeat.add(row.repeatable ? 0 : 1, row.repeatable);
    for (std::size_t s = 0; s < row.outcomes.size(); ++s) {
      const SolveOutcome& o = row.outcomes[s];
      if (!row.kido) {
        c.box.add(o.reported_violation, o.reported_violation <= kBoxTolerance);
        continue;
      }
      if (o.converged) {
        c.defect.add(o.one_step_ratio, o.one_step_ratio <= 1.0);
        c.defect_abs.add(o.one_step_defect, o.one_step_defect <= kOneStepTolerance);
      }
      if (row.constraints == ConstraintSet::None) {
        if (static_cast<int>(s) < calibration_states) min_excess = std::min(min_excess, o.violation.torque);
      } else {
        checkConstrainedKido(o, row.constraints, c);
      }
    }
  }
  c.excess.add(min_excess, min_excess > kMinUnconstrainedExcess);
  c.excess.worst = min_excess;
  return c.all();
}

}  // namespace bench
