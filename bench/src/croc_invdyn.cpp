// crocoddyl's own inverse-dynamics path on the benchmark problem: DifferentialActionModelFreeInvDynamics
// (controls are the joint accelerations, torques come from RNEA inside the model), the torque cost through
// ResidualModelJointEffort, semi-implicit Euler (IntegratedActionModelEuler), solved by SolverIntro.
// Fully actuated: the model adds no equality constraint, so Intro runs its FDDP-like iteration.
#include <crocoddyl/core/activations/weighted-quadratic.hpp>
#include <crocoddyl/core/costs/cost-sum.hpp>
#include <crocoddyl/core/costs/residual.hpp>
#include <crocoddyl/core/integrator/euler.hpp>
#include <crocoddyl/core/optctrl/shooting.hpp>
#include <crocoddyl/core/residuals/joint-effort.hpp>
#include <crocoddyl/core/solvers/intro.hpp>
#include <crocoddyl/multibody/actions/free-invdyn.hpp>
#include <crocoddyl/multibody/actuations/full.hpp>
#include <crocoddyl/multibody/residuals/state.hpp>
#include <crocoddyl/multibody/states/multibody.hpp>
#include <stdexcept>

#include "croc_runner.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;

class IterationCount : public crocoddyl::CallbackAbstract {
 public:
  void operator()(crocoddyl::SolverAbstract&) override { ++count; }
  int count = 0;
};

class CrocIntroRunner : public CrocRunner {
 public:
  CrocIntroRunner(const pinocchio::Model& model, const VectorXd& q_ref, const VectorXd& u_ref,
                  const CrocOptions& options)
      : max_iterations_(options.max_iterations) {
    auto state = std::make_shared<crocoddyl::StateMultibody>(std::make_shared<pinocchio::Model>(model));
    auto actuation = std::make_shared<crocoddyl::ActuationModelFull>(state);
    const int nv = model.nv;
    const std::size_t nu = state->get_nv();  // controls: accelerations
    VectorXd x_ref(model.nq + nv);
    x_ref << q_ref, VectorXd::Zero(nv);
    auto state_cost = std::make_shared<crocoddyl::CostModelResidual>(
        state, std::make_shared<crocoddyl::ActivationModelWeightedQuad>(VectorXd::Ones(2 * nv)),
        std::make_shared<crocoddyl::ResidualModelState>(state, x_ref, nu));
    // 0.5 · 1e-3 |tau - u_ref|², tau = RNEA(q, v, a) computed by the action model.
    auto torque_cost = std::make_shared<crocoddyl::CostModelResidual>(
        state, std::make_shared<crocoddyl::ActivationModelWeightedQuad>(1e-3 * VectorXd::Ones(nv)),
        std::make_shared<crocoddyl::ResidualModelJointEffort>(state, actuation, u_ref));
    auto running_costs = std::make_shared<crocoddyl::CostModelSum>(state, nu);
    running_costs->addCost("state", state_cost, 1.0);
    running_costs->addCost("torque", torque_cost, 1.0);
    auto terminal_costs = std::make_shared<crocoddyl::CostModelSum>(state, nu);
    terminal_costs->addCost("state", state_cost, 1.0);
    auto running = std::make_shared<crocoddyl::IntegratedActionModelEuler>(
        std::make_shared<crocoddyl::DifferentialActionModelFreeInvDynamics>(state, actuation, running_costs),
        options.horizon / options.num_stages);
    auto terminal = std::make_shared<crocoddyl::IntegratedActionModelEuler>(
        std::make_shared<crocoddyl::DifferentialActionModelFreeInvDynamics>(state, actuation, terminal_costs),
        0.0);
    std::vector<std::shared_ptr<crocoddyl::ActionModelAbstract>> runnings(options.num_stages, running);
    problem_ = std::make_shared<crocoddyl::ShootingProblem>(state->zero(), runnings, terminal);
    problem_->set_nthreads(options.threads);  // crocoddyl's default is 2 whatever the machine
    solver_ = std::make_shared<crocoddyl::SolverIntro>(problem_);
    counter_ = std::make_shared<IterationCount>();
    solver_->setCallbacks({counter_});
  }

  void setInitialState(const VectorXd& q0, const VectorXd& v0) override {
    VectorXd x0(q0.size() + v0.size());
    x0 << q0, v0;
    problem_->set_x0(x0);
    const std::size_t N = problem_->get_T();
    xs_init_.assign(N + 1, x0);
    us_init_ = problem_->quasiStatic_xs(std::vector<VectorXd>(N, x0));
  }

  CrocSolveResult solve() override {
    if (xs_init_.empty()) throw std::logic_error("CrocIntroRunner::solve: call setInitialState first");
    counter_->count = 0;
    CrocSolveResult r;
    const auto start = Clock::now();
    r.converged = solver_->solve(xs_init_, us_init_, max_iterations_, false);
    r.time_ms = millisecondsSince(start);
    r.iterations = counter_->count;
    r.cost = solver_->get_cost();
    r.stop = solver_->get_stop();
    return r;
  }

  std::size_t threads() const override { return problem_->get_nthreads(); }
  double stopThreshold() const override { return solver_->get_th_stop(); }

  double trajectoryCost(const std::vector<VectorXd>& q, const std::vector<VectorXd>& v,
                        const std::vector<VectorXd>& a, const std::vector<VectorXd>&) override {
    std::vector<VectorXd> xs(q.size());
    for (std::size_t i = 0; i < q.size(); ++i) {
      xs[i].resize(q[i].size() + v[i].size());
      xs[i] << q[i], v[i];
    }
    return problem_->calc(xs, a);
  }

 private:
  int max_iterations_;
  std::shared_ptr<crocoddyl::ShootingProblem> problem_;
  std::shared_ptr<crocoddyl::SolverIntro> solver_;
  std::shared_ptr<IterationCount> counter_;
  std::vector<VectorXd> xs_init_, us_init_;
};

}  // namespace

std::unique_ptr<CrocRunner> makeCrocIntroInvDyn(const pinocchio::Model& model, const VectorXd& q_ref,
                                                const VectorXd& u_ref, const CrocOptions& options) {
  return std::make_unique<CrocIntroRunner>(model, q_ref, u_ref, options);
}

}  // namespace bench
