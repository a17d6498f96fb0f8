// crocoddyl side of the benchmark: problem construction, timed solves, iteration primitives and the
// forward-dynamics consistency check. Only crocoddyl's public C++ API is used.
#include "croc_arm.hpp"

#include <cmath>
#include <crocoddyl/core/activations/weighted-quadratic.hpp>
#include <crocoddyl/core/costs/cost-sum.hpp>
#include <crocoddyl/core/costs/residual.hpp>
#include <crocoddyl/core/integrator/euler.hpp>
#include <crocoddyl/core/optctrl/shooting.hpp>
#include <crocoddyl/core/residuals/control.hpp>
#include <crocoddyl/core/solvers/ddp.hpp>
#include <crocoddyl/core/solvers/fddp.hpp>
#include <crocoddyl/multibody/actions/free-fwddyn.hpp>
#include <crocoddyl/multibody/actuations/full.hpp>
#include <crocoddyl/multibody/residuals/state.hpp>
#include <crocoddyl/multibody/states/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <random>
#include <stdexcept>

namespace bench {

const char* toString(CrocSolver type) {
  return type == CrocSolver::FDDP ? "crocoddyl-FDDP" : "crocoddyl-DDP";
}

namespace {

using Eigen::VectorXd;

/// Counts solver iterations: crocoddyl calls its callbacks once at the end of every iteration.
class IterationCounter : public crocoddyl::CallbackAbstract {
 public:
  void operator()(crocoddyl::SolverAbstract&) override { ++count; }
  int count = 0;
};

struct ArmModels {
  std::shared_ptr<crocoddyl::StateMultibody> state;
  std::shared_ptr<crocoddyl::ActuationModelFull> actuation;
  std::shared_ptr<crocoddyl::DifferentialActionModelFreeFwdDynamics> running, terminal;
};

ArmModels buildModels(const pinocchio::Model& model, const VectorXd& q_ref, const VectorXd& u_ref) {
  ArmModels m;
  auto pin_model = std::make_shared<pinocchio::Model>(model);
  m.state = std::make_shared<crocoddyl::StateMultibody>(pin_model);
  m.actuation = std::make_shared<crocoddyl::ActuationModelFull>(m.state);
  const int nq = model.nq, nv = model.nv;
  const std::size_t nu = m.actuation->get_nu();
  VectorXd x_ref(nq + nv);
  x_ref << q_ref, VectorXd::Zero(nv);
  // (28): 0.5 |q - q_ref|² + 0.5 |v|² + 0.5 · 1e-3 |u - u_ref|², integrated over dt by the Euler model.
  auto state_residual = std::make_shared<crocoddyl::ResidualModelState>(m.state, x_ref, nu);
  auto state_activation = std::make_shared<crocoddyl::ActivationModelWeightedQuad>(VectorXd::Ones(2 * nv));
  auto control_residual = std::make_shared<crocoddyl::ResidualModelControl>(m.state, u_ref);
  auto control_activation =
      std::make_shared<crocoddyl::ActivationModelWeightedQuad>(1e-3 * VectorXd::Ones(nv));
  auto running_costs = std::make_shared<crocoddyl::CostModelSum>(m.state, nu);
  running_costs->addCost(
      "state", std::make_shared<crocoddyl::CostModelResidual>(m.state, state_activation, state_residual),
      1.0);
  running_costs->addCost(
      "control",
      std::make_shared<crocoddyl::CostModelResidual>(m.state, control_activation, control_residual), 1.0);
  // (29): 0.5 |q_N - q_ref|² + 0.5 |v_N|², not scaled (terminal node with dt = 0).
  auto terminal_costs = std::make_shared<crocoddyl::CostModelSum>(m.state, nu);
  terminal_costs->addCost(
      "state", std::make_shared<crocoddyl::CostModelResidual>(m.state, state_activation, state_residual),
      1.0);
  m.running = std::make_shared<crocoddyl::DifferentialActionModelFreeFwdDynamics>(m.state, m.actuation,
                                                                                  running_costs);
  m.terminal = std::make_shared<crocoddyl::DifferentialActionModelFreeFwdDynamics>(m.state, m.actuation,
                                                                                   terminal_costs);
  return m;
}

}  // namespace

struct CrocArm::Impl {
  CrocOptions options;
  ArmModels models;
  std::shared_ptr<crocoddyl::ShootingProblem> problem;
  std::shared_ptr<crocoddyl::SolverDDP> solver;  // SolverFDDP derives from SolverDDP
  std::shared_ptr<IterationCounter> counter;
  std::vector<VectorXd> xs_init, us_init;
  std::vector<VectorXd> xs_fixed, us_fixed;  // trajectory of the iteration primitives
};

CrocArm::CrocArm(const pinocchio::Model& model, const Eigen::VectorXd& q_ref, const Eigen::VectorXd& u_ref,
                 const CrocOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  s.models = buildModels(model, q_ref, u_ref);
  const double dt = options.horizon / options.num_stages;
  auto running = std::make_shared<crocoddyl::IntegratedActionModelEuler>(s.models.running, dt);
  auto terminal = std::make_shared<crocoddyl::IntegratedActionModelEuler>(s.models.terminal, 0.0);
  std::vector<std::shared_ptr<crocoddyl::ActionModelAbstract>> runnings(options.num_stages, running);
  VectorXd x0 = s.models.state->zero();
  s.problem = std::make_shared<crocoddyl::ShootingProblem>(x0, runnings, terminal);
  // crocoddyl's default is 2 threads whatever the machine: always set it.
  s.problem->set_nthreads(options.threads);
  if (options.solver == CrocSolver::FDDP)
    s.solver = std::make_shared<crocoddyl::SolverFDDP>(s.problem);
  else
    s.solver = std::make_shared<crocoddyl::SolverDDP>(s.problem);
  s.counter = std::make_shared<IterationCounter>();
  s.solver->setCallbacks({s.counter});
}

CrocArm::~CrocArm() = default;

void CrocArm::setInitialState(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) {
  Impl& s = *impl_;
  VectorXd x0(q0.size() + v0.size());
  x0 << q0, v0;
  s.problem->set_x0(x0);
  const std::size_t N = s.problem->get_T();
  s.xs_init.assign(N + 1, x0);
  const std::vector<VectorXd> xs_running(N, x0);
  s.us_init = s.problem->quasiStatic_xs(xs_running);
}

CrocSolveResult CrocArm::solve() {
  Impl& s = *impl_;
  if (s.xs_init.empty()) throw std::logic_error("CrocArm::solve: call setInitialState first");
  s.counter->count = 0;
  CrocSolveResult r;
  const auto start = Clock::now();
  r.converged = s.solver->solve(s.xs_init, s.us_init, s.options.max_iterations, false);
  r.time_ms = millisecondsSince(start);
  r.iterations = s.counter->count;
  r.cost = s.solver->get_cost();
  r.stop = s.solver->get_stop();
  return r;
}

void CrocArm::prepareIteration(const std::vector<Eigen::VectorXd>& xs_in,
                               const std::vector<Eigen::VectorXd>& us_in) {
  Impl& s = *impl_;
  s.xs_fixed = xs_in;  // copies: the arguments may be this solver's own trajectories
  s.us_fixed = us_in;
  s.problem->set_x0(s.xs_fixed.front());
  // One solver iteration from (xs, us) resets the solver's internal state left by earlier solves (the
  // regularisation, the rollout's start xs_try[0] = x0), which the primitives rely on.
  s.solver->solve(s.xs_fixed, s.us_fixed, 1, false);
  s.solver->setCandidate(s.xs_fixed, s.us_fixed, false);
  // calc first: solver.calcDiff() calls it only on the first iteration of a solve, and the nodes' data may
  // still hold another trajectory. Then derivatives and gaps, so the backward pass starts consistent.
  s.problem->calc(s.xs_fixed, s.us_fixed);
  s.solver->calcDiff();
}

CrocIterationSample CrocArm::sampleIteration() {
  Impl& s = *impl_;
  if (s.xs_fixed.empty()) throw std::logic_error("CrocArm::sampleIteration: call prepareIteration first");
  // The forward pass leaves the nodes' calc data at the trial point: restore them at (xs, us), untimed, as in
  // a solve, where the accepted rollout has just computed them. Without this the stale data feed back into
  // the next sample's derivatives and, over many samples, the rollouts diverge.
  s.problem->calc(s.xs_fixed, s.us_fixed);
  const auto t0 = Clock::now();
  s.problem->calcDiff(s.xs_fixed, s.us_fixed);
  const auto t1 = Clock::now();
  s.solver->backwardPass();
  const auto t2 = Clock::now();
  s.solver->forwardPass(1.0);
  const auto t3 = Clock::now();
  auto us_of = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::micro>(b - a).count();
  };
  return {us_of(t0, t1), us_of(t1, t2), us_of(t2, t3)};
}

double CrocArm::stopThreshold() const { return impl_->solver->get_th_stop(); }
std::size_t CrocArm::threads() const { return impl_->problem->get_nthreads(); }
double CrocArm::trajectoryCost(const std::vector<Eigen::VectorXd>& xs,
                               const std::vector<Eigen::VectorXd>& us) {
  return impl_->problem->calc(xs, us);
}
const std::vector<Eigen::VectorXd>& CrocArm::states() const { return impl_->solver->get_xs(); }
const std::vector<Eigen::VectorXd>& CrocArm::controls() const { return impl_->solver->get_us(); }

double crocoddylAbaMismatch(const pinocchio::Model& model, int samples, unsigned seed) {
  const Eigen::VectorXd q_ref = Eigen::VectorXd::Zero(model.nq), u_ref = Eigen::VectorXd::Zero(model.nv);
  ArmModels m = buildModels(model, q_ref, u_ref);
  auto data = m.running->createData();
  pinocchio::Data pin_data(model);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst = 0;
  for (int k = 0; k < samples; ++k) {
    Eigen::VectorXd q(model.nq), v(model.nv), u(model.nv);
    for (int j = 0; j < model.nq; ++j) {
      const double lo = model.lowerPositionLimit[j], hi = model.upperPositionLimit[j];
      q[j] =
          (std::isfinite(lo) && std::isfinite(hi)) ? lo + 0.5 * (unit(rng) + 1.0) * (hi - lo) : 3 * unit(rng);
    }
    for (int j = 0; j < model.nv; ++j) v[j] = 5 * unit(rng);
    for (int j = 0; j < model.nv; ++j) u[j] = 20 * unit(rng);
    Eigen::VectorXd x(model.nq + model.nv);
    x << q, v;
    m.running->calc(data, x, u);
    const Eigen::VectorXd a_pin = pinocchio::aba(model, pin_data, q, v, u);
    const double err = (data->xout - a_pin).lpNorm<Eigen::Infinity>();
    worst = std::isfinite(err) ? std::max(worst, err) : INFINITY;
  }
  return worst;
}

}  // namespace bench
