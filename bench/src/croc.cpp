// crocoddyl's side of every experiment. Only crocoddyl's public C++ API is used.
#include <cmath>
#include <crocoddyl/core/activations/weighted-quadratic.hpp>
#include <crocoddyl/core/costs/cost-sum.hpp>
#include <crocoddyl/core/costs/residual.hpp>
#include <crocoddyl/core/integrator/euler.hpp>
#include <crocoddyl/core/optctrl/shooting.hpp>
#include <crocoddyl/core/residuals/control.hpp>
#include <crocoddyl/core/residuals/joint-effort.hpp>
#include <crocoddyl/core/solvers/box-fddp.hpp>
#include <crocoddyl/core/solvers/intro.hpp>
#include <crocoddyl/multibody/actions/free-fwddyn.hpp>
#include <crocoddyl/multibody/actions/free-invdyn.hpp>
#include <crocoddyl/multibody/actuations/full.hpp>
#include <crocoddyl/multibody/residuals/state.hpp>
#include <crocoddyl/multibody/states/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>

#include "arm.hpp"

namespace bench {

namespace {

using Dam = std::shared_ptr<crocoddyl::DifferentialActionModelAbstract>;

/// Running (28) 0.5|x - (q_ref, 0)|^2 + 0.5e-3|u - u_ref|^2 (times dt by the integrator) and terminal (29)
/// 0.5|x_N - (q_ref, 0)|^2 models. Inverse dynamics: u = RNEA(q, v, a) inside the model.
std::pair<Dam, Dam> armModels(const pinocchio::Model& model, const VectorXd& q_ref, const VectorXd& u_ref,
                              bool inverse_dynamics) {
  auto state = std::make_shared<crocoddyl::StateMultibody>(std::make_shared<pinocchio::Model>(model));
  auto actuation = std::make_shared<crocoddyl::ActuationModelFull>(state);
  const int nv = model.nv;  // fully actuated: nu = nv, torques or accelerations
  VectorXd x_ref(model.nq + nv);
  x_ref << q_ref, VectorXd::Zero(nv);
  auto quadratic = [&](std::shared_ptr<crocoddyl::ResidualModelAbstract> residual, const VectorXd& weights) {
    auto activation = std::make_shared<crocoddyl::ActivationModelWeightedQuad>(weights);
    return std::make_shared<crocoddyl::CostModelResidual>(state, activation, residual);
  };
  auto state_cost =
      quadratic(std::make_shared<crocoddyl::ResidualModelState>(state, x_ref, nv), VectorXd::Ones(2 * nv));
  std::shared_ptr<crocoddyl::ResidualModelAbstract> control =
      std::make_shared<crocoddyl::ResidualModelControl>(state, u_ref);
  if (inverse_dynamics)
    control = std::make_shared<crocoddyl::ResidualModelJointEffort>(state, actuation, u_ref);
  auto running = std::make_shared<crocoddyl::CostModelSum>(state, nv);
  auto terminal = std::make_shared<crocoddyl::CostModelSum>(state, nv);
  running->addCost("state", state_cost, 1.0);
  running->addCost("control", quadratic(control, 1e-3 * VectorXd::Ones(nv)), 1.0);
  terminal->addCost("state", state_cost, 1.0);
  using Inv = crocoddyl::DifferentialActionModelFreeInvDynamics;
  using Fwd = crocoddyl::DifferentialActionModelFreeFwdDynamics;
  if (inverse_dynamics)
    return {std::make_shared<Inv>(state, actuation, running),
            std::make_shared<Inv>(state, actuation, terminal)};
  return {std::make_shared<Fwd>(state, actuation, running),
          std::make_shared<Fwd>(state, actuation, terminal)};
}

/// Counts iterations (crocoddyl calls its callbacks once at the end of each) and, if asked, records them:
/// iterate j's measure is the stop value of iteration j + 1, whose backward pass ran at iterate j; its cost
/// is the previous callback's (j = 0: the initial guess's).
struct Callback : crocoddyl::CallbackAbstract {
  void operator()(crocoddyl::SolverAbstract& solver) override {
    ++count;
    if (!record) return;
    const double stop = solver.get_stop(), expected = std::abs(solver.get_d()[0] + 0.5 * solver.get_d()[1]);
    history.push_back({stop, cost_before, msSince(start)});
    cost_before = solver.get_cost();
    // crocoddyl 3.2.1's stop is |d_0 + d_1/2|, the expected decrease of a full step (what the plot says).
    const double rel = std::abs(stop - expected) / std::max({std::abs(stop), expected, 1e-300});
    if (std::isfinite(rel)) stop_mismatch = std::max(stop_mismatch, rel);
  }
  bool record = false;
  int count = 0;
  double cost_before = 0, stop_mismatch = 0;
  Clock::time_point start;
  std::vector<Iterate> history;
};

class CrocRunner : public Runner {
 public:
  CrocRunner(const std::string& runner_name, CrocMethod method, const CrocSpec& spec)
      : spec_(spec), method_(method) {
    auto [running, terminal] = spec.models.first ? spec.models
                                                 : armModels(spec.arm->robot->model(), spec.arm->q_ref,
                                                             spec.arm->u_ref, method == CrocMethod::Intro);
    const auto& state = *running->get_state();
    if (spec.torque_limit.size()) running->set_u_lb(-spec.torque_limit), running->set_u_ub(spec.torque_limit);
    const std::vector<std::shared_ptr<crocoddyl::ActionModelAbstract>> runnings(
        spec.num_stages,
        std::make_shared<crocoddyl::IntegratedActionModelEuler>(running, 1.0 / spec.num_stages));
    problem_ = std::make_shared<crocoddyl::ShootingProblem>(
        VectorXd::Zero(state.get_nx()), runnings,
        std::make_shared<crocoddyl::IntegratedActionModelEuler>(terminal, 0.0));
    problem_->set_nthreads(spec.threads);
    if (method == CrocMethod::FDDP) solver_ = std::make_shared<crocoddyl::SolverFDDP>(problem_);
    if (method == CrocMethod::DDP) solver_ = std::make_shared<crocoddyl::SolverDDP>(problem_);
    if (method == CrocMethod::BoxFDDP) solver_ = std::make_shared<crocoddyl::SolverBoxFDDP>(problem_);
    if (method == CrocMethod::Intro) solver_ = std::make_shared<crocoddyl::SolverIntro>(problem_);
    if (spec.th_stop > 0) solver_->set_th_stop(spec.th_stop);
    callback_->record = spec.record;
    solver_->setCallbacks({callback_});
    name = runner_name, tolerance = solver_->get_th_stop();
    threads = static_cast<int>(problem_->get_nthreads());
  }

  Solve solve(const State& x) override {
    VectorXd x0(x.q0.size() + x.v0.size());
    x0 << x.q0, x.v0;
    problem_->set_x0(x0);
    const std::vector<VectorXd> xs(spec_.num_stages + 1, x0);
    const std::vector<VectorXd> us = problem_->quasiStatic_xs(std::vector<VectorXd>(spec_.num_stages, x0));
    Solve s;
    if (spec_.record) s.initial_cost = problem_->calc(xs, us);
    Callback& c = *callback_;
    c.count = 0, c.cost_before = s.initial_cost, c.stop_mismatch = 0, c.history.clear();
    const auto start = c.start = Clock::now();
    try {
      s.converged = solver_->solve(xs, us, static_cast<std::size_t>(spec_.max_iterations), false);
    } catch (const std::exception& e) {
      s.threw = true, s.reason = e.what();
    }
    s.ms = msSince(start);
    s.iterations = c.count, s.cost = solver_->get_cost(), s.stop = solver_->get_stop(), s.history = c.history;
    const bool capped = s.iterations >= spec_.max_iterations;
    s.status = s.threw ? "exception" : s.converged ? "converged" : capped ? "max_iterations" : "stopped";
    if (!s.threw)
      s.reason = s.converged ? "solve() returned true (feasible and stop < th_stop)"
                 : capped    ? "iteration cap without meeting its stopping test"
                             : "solve() returned false before the cap (regularisation at reg_max)";
    for (const auto* vs : {&solver_->get_xs(), &solver_->get_us()})
      for (const VectorXd& v : *vs) s.healthy = s.healthy && v.allFinite();
    if (spec_.record) s.extra["stop_definition_mismatch"] = c.stop_mismatch;
    if (!spec_.torque_limit.size()) return s;
    const auto& node = problem_->get_runningModels().front();  // the bounds crocoddyl itself holds
    double worst = 0;
    for (const VectorXd& u : solver_->get_us())
      worst = std::max({worst, (u - node->get_u_ub()).maxCoeff(), (node->get_u_lb() - u).maxCoeff()});
    s.extra["reported_violation"] = std::isfinite(worst) ? worst : INFINITY;
    return s;
  }

  kido::Solution trajectory() const override {
    const int nq = problem_->get_runningModels()[0]->get_state()->get_nq(),
              nv = problem_->get_runningModels()[0]->get_state()->get_nv();
    kido::Solution sol(nq, nv, spec_.num_stages);
    for (int i = 0; i <= spec_.num_stages; ++i) {
      sol.q[i] = solver_->get_xs()[i].head(nq), sol.v[i] = solver_->get_xs()[i].tail(nv);
      if (i < spec_.num_stages) (method_ == CrocMethod::Intro ? sol.a : sol.u)[i] = solver_->get_us()[i];
    }
    return sol;
  }

  double cost(const kido::Solution& t) override {
    std::vector<VectorXd> xs;
    for (std::size_t i = 0; i < t.q.size(); ++i)
      xs.push_back((VectorXd(t.q[i].size() + t.v[i].size()) << t.q[i], t.v[i]).finished());
    return problem_->calc(xs, method_ == CrocMethod::Intro ? t.a : t.u);
  }

 private:
  CrocSpec spec_;
  CrocMethod method_;
  std::shared_ptr<crocoddyl::ShootingProblem> problem_;
  std::shared_ptr<crocoddyl::SolverDDP> solver_;  // every crocoddyl solver used here derives from SolverDDP
  std::shared_ptr<Callback> callback_ = std::make_shared<Callback>();
};

}  // namespace

std::unique_ptr<Runner> makeCroc(const std::string& name, CrocMethod method, const CrocSpec& spec) {
  return std::make_unique<CrocRunner>(name, method, spec);
}

double crocAbaMismatch(const pinocchio::Model& model, int samples, unsigned seed) {
  const Dam dam = armModels(model, VectorXd::Zero(model.nq), VectorXd::Zero(model.nv), false).first;
  auto data = dam->createData();
  pinocchio::Data pin(model);
  Random random(seed);
  double worst = 0;
  for (int k = 0; k < samples; ++k) {
    VectorXd x(model.nq + model.nv);
    x << random.configuration(model, 3), random.uniform(model.nv, 5);
    const VectorXd u = random.uniform(model.nv, 20);
    dam->calc(data, x, u);
    const double err = (data->xout - pinocchio::aba(model, pin, x.head(model.nq), x.tail(model.nv), u))
                           .lpNorm<Eigen::Infinity>();
    worst = std::isfinite(err) ? std::max(worst, err) : INFINITY;
  }
  return worst;
}

}  // namespace bench
