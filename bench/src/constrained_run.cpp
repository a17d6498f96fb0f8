// The kido and crocoddyl BoxFDDP rows of the constrained arm benchmark.
#include "constrained_run.hpp"

#include <cstdio>
#include <exception>
#include <sstream>

#include "bench_common.hpp"
#include "robustness_checks.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;

class KidoRow : public ConstrainedRow {
 public:
  KidoRow(const ConstrainedInstance& instance, ConstraintSet set, int max_iterations)
      : instance_(instance), set_(set), problem_(makeKidoProblem(instance, set)) {
    kido::SolverOptions o;
    o.kkt_tolerance = 1e-8;
    o.max_iterations = max_iterations;
    o.threads = 1;
    solver_ = std::make_unique<kido::Solver>(problem_, o);
  }
  std::string name() const override {
    return set_ == ConstraintSet::None ? "kido, no limits (reference)"
                                       : std::string("kido, ") + toString(set_);
  }
  std::string description() const override {
    const kido::SolverOptions& o = solver_->options();
    std::ostringstream s;
    s << "kido::Solver defaults (line search, barrier_update " << kido::toString(o.barrier_update)
      << ", barrier_init " << o.barrier_init << ", switch_to_exact_hessian "
      << (o.switch_to_exact_hessian ? "true" : "false") << "), kkt_tolerance " << o.kkt_tolerance
      << ", max_iterations " << o.max_iterations << ", threads 1; constraints: " << toString(set_)
      << "; initial guess q_i = q0, v_i = v0, a_i = u_i = 0, multipliers 0";
    return s.str();
  }
  bool isKido() const override { return true; }
  ConstraintSet constraints() const override { return set_; }
  SolveOutcome solve(const InitialStateQV& state) override;

 private:
  const ConstrainedInstance& instance_;
  ConstraintSet set_;
  std::shared_ptr<kido::Problem> problem_;
  std::unique_ptr<kido::Solver> solver_;
};

SolveOutcome KidoRow::solve(const InitialStateQV& state) {
  problem_->setInitialState(state.q0, state.v0);
  solver_->initializeFromInitialState();
  SolveOutcome o;
  kido::SolverResult r;
  const auto start = Clock::now();
  try {
    r = solver_->solve();
  } catch (const std::exception& e) {
    o.status = "exception";
    o.reason = e.what();
    o.time_ms = millisecondsSince(start);
    return o;
  }
  o.time_ms = millisecondsSince(start);
  o.converged = r.converged();
  o.status = kido::toString(r.status);
  o.reason = r.reason;
  o.iterations = r.iterations;
  o.cost = r.cost;
  o.measure = r.kkt_error;
  o.barrier = r.barrier;
  o.reported_violation = r.max_violation;
  const kido::Solution& s = solver_->solution();
  o.violation = boundViolation(instance_.limits, s.q, s.v, s.u);
  const DynamicsConsistency d =
      dynamicsConsistency(instance_.robot->model(), s, problem_->timeStep(), r.kkt_error);
  o.one_step_defect = d.one_step;
  o.one_step_ratio = d.one_step_ratio;
  return o;
}

class BoxFddpRow : public ConstrainedRow {
 public:
  BoxFddpRow(const ConstrainedInstance& instance, int max_iterations, double th_stop)
      : instance_(instance),
        th_stop_(th_stop),
        croc_(instance.robot->model(), instance.q_ref, instance.u_ref, instance.limits.torque,
              instance.settings.num_stages, instance.settings.horizon, max_iterations, th_stop) {}
  std::string name() const override {
    if (th_stop_ <= 0) return "crocoddyl BoxFDDP, torque box";
    char buf[64];
    std::snprintf(buf, sizeof buf, "crocoddyl BoxFDDP, torque box, th_stop %.0e", th_stop_);
    return buf;
  }
  std::string description() const override { return croc_.settings(); }
  bool isKido() const override { return false; }
  ConstraintSet constraints() const override { return ConstraintSet::TorqueOnly; }
  SolveOutcome solve(const InitialStateQV& state) override;

 private:
  const ConstrainedInstance& instance_;
  double th_stop_;
  BoxFddpArm croc_;
};

SolveOutcome BoxFddpRow::solve(const InitialStateQV& state) {
  const BoxFddpResult r = croc_.solve(state.q0, state.v0);
  SolveOutcome o;
  o.converged = r.converged;
  o.status = r.threw ? "exception" : r.converged ? "converged" : "not converged";
  o.reason = r.error;
  o.iterations = r.iterations;
  o.time_ms = r.time_ms;
  o.cost = r.cost;
  o.measure = r.stop;
  o.reported_violation = boxViolation(croc_.controls(), croc_.lowerBound(), croc_.upperBound());
  std::vector<VectorXd> q, v;
  splitStates(croc_.states(), instance_.robot->nq(), q, v);
  o.violation = boundViolation(instance_.limits, q, v, croc_.controls());
  return o;
}

}  // namespace

std::unique_ptr<ConstrainedRow> makeKidoRow(const ConstrainedInstance& instance, ConstraintSet set,
                                            int max_iterations) {
  return std::make_unique<KidoRow>(instance, set, max_iterations);
}

std::unique_ptr<ConstrainedRow> makeBoxFddpRow(const ConstrainedInstance& instance, int max_iterations,
                                               double th_stop) {
  return std::make_unique<BoxFddpRow>(instance, max_iterations, th_stop);
}

}  // namespace bench
