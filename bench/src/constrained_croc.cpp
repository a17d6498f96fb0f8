// crocoddyl BoxFDDP on the constrained arm (torque box only). Only crocoddyl's public C++ API is used.
#include "constrained_croc.hpp"

#include <crocoddyl/core/activations/weighted-quadratic.hpp>
#include <crocoddyl/core/costs/cost-sum.hpp>
#include <crocoddyl/core/costs/residual.hpp>
#include <crocoddyl/core/integrator/euler.hpp>
#include <crocoddyl/core/optctrl/shooting.hpp>
#include <crocoddyl/core/residuals/control.hpp>
#include <crocoddyl/core/solvers/box-fddp.hpp>
#include <crocoddyl/multibody/actions/free-fwddyn.hpp>
#include <crocoddyl/multibody/actuations/full.hpp>
#include <crocoddyl/multibody/residuals/state.hpp>
#include <crocoddyl/multibody/states/multibody.hpp>
#include <exception>
#include <sstream>

#include "bench_common.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;
using FwdDyn = crocoddyl::DifferentialActionModelFreeFwdDynamics;
using StatePtr = std::shared_ptr<crocoddyl::StateMultibody>;

class IterationCounter : public crocoddyl::CallbackAbstract {
 public:
  void operator()(crocoddyl::SolverAbstract&) override { ++count; }
  int count = 0;
};

std::shared_ptr<crocoddyl::CostModelResidual> weightedQuadratic(
    const StatePtr& state, const std::shared_ptr<crocoddyl::ResidualModelAbstract>& residual,
    const VectorXd& weights) {
  auto activation = std::make_shared<crocoddyl::ActivationModelWeightedQuad>(weights);
  return std::make_shared<crocoddyl::CostModelResidual>(state, activation, residual);
}

struct CostSums {
  std::shared_ptr<crocoddyl::CostModelSum> running, terminal;
};

/// (28) running: 0.5|q - q_ref|^2 + 0.5|v|^2 + 0.5e-3|u - u_ref|^2 (times dt by the integrator);
/// (29) terminal: 0.5|q_N - q_ref|^2 + 0.5|v_N|^2.
CostSums costs(const StatePtr& state, std::size_t nu, const VectorXd& q_ref, const VectorXd& u_ref) {
  const int nv = state->get_nv();
  VectorXd x_ref(state->get_nx());
  x_ref << q_ref, VectorXd::Zero(nv);
  auto state_cost = weightedQuadratic(
      state, std::make_shared<crocoddyl::ResidualModelState>(state, x_ref, nu), VectorXd::Ones(2 * nv));
  auto control_cost = weightedQuadratic(
      state, std::make_shared<crocoddyl::ResidualModelControl>(state, u_ref), 1e-3 * VectorXd::Ones(nv));
  CostSums c{std::make_shared<crocoddyl::CostModelSum>(state, nu),
             std::make_shared<crocoddyl::CostModelSum>(state, nu)};
  c.running->addCost("state", state_cost, 1.0);
  c.running->addCost("control", control_cost, 1.0);
  c.terminal->addCost("state", state_cost, 1.0);
  return c;
}

std::shared_ptr<crocoddyl::ShootingProblem> buildProblem(const pinocchio::Model& model, const VectorXd& q_ref,
                                                         const VectorXd& u_ref, const VectorXd& torque_limit,
                                                         int num_stages, double horizon) {
  auto state = std::make_shared<crocoddyl::StateMultibody>(std::make_shared<pinocchio::Model>(model));
  auto actuation = std::make_shared<crocoddyl::ActuationModelFull>(state);
  const CostSums c = costs(state, actuation->get_nu(), q_ref, u_ref);
  auto running_dam = std::make_shared<FwdDyn>(state, actuation, c.running);
  // The box goes on the differential model before integration: the integrated model copies its bounds.
  running_dam->set_u_lb(-torque_limit);
  running_dam->set_u_ub(torque_limit);
  auto running = std::make_shared<crocoddyl::IntegratedActionModelEuler>(running_dam, horizon / num_stages);
  auto terminal = std::make_shared<crocoddyl::IntegratedActionModelEuler>(
      std::make_shared<FwdDyn>(state, actuation, c.terminal), 0.0);
  const std::vector<std::shared_ptr<crocoddyl::ActionModelAbstract>> runnings(num_stages, running);
  auto problem = std::make_shared<crocoddyl::ShootingProblem>(state->zero(), runnings, terminal);
  problem->set_nthreads(1);  // crocoddyl's default is 2
  return problem;
}

}  // namespace

struct BoxFddpArm::Impl {
  int max_iterations = 300;
  bool th_stop_set = false;
  std::shared_ptr<crocoddyl::ShootingProblem> problem;
  std::shared_ptr<crocoddyl::SolverBoxFDDP> solver;
  std::shared_ptr<IterationCounter> counter;
};

BoxFddpArm::BoxFddpArm(const pinocchio::Model& model, const VectorXd& q_ref, const VectorXd& u_ref,
                       const VectorXd& torque_limit, int num_stages, double horizon, int max_iterations,
                       double th_stop)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.max_iterations = max_iterations;
  s.problem = buildProblem(model, q_ref, u_ref, torque_limit, num_stages, horizon);
  s.solver = std::make_shared<crocoddyl::SolverBoxFDDP>(s.problem);
  s.th_stop_set = th_stop > 0;
  if (s.th_stop_set) s.solver->set_th_stop(th_stop);
  s.counter = std::make_shared<IterationCounter>();
  s.solver->setCallbacks({s.counter});
}

BoxFddpArm::~BoxFddpArm() = default;

BoxFddpResult BoxFddpArm::solve(const VectorXd& q0, const VectorXd& v0) {
  Impl& s = *impl_;
  VectorXd x0(q0.size() + v0.size());
  x0 << q0, v0;
  s.problem->set_x0(x0);
  const std::size_t N = s.problem->get_T();
  const std::vector<VectorXd> xs(N + 1, x0);
  const std::vector<VectorXd> us = s.problem->quasiStatic_xs(std::vector<VectorXd>(N, x0));
  s.counter->count = 0;
  BoxFddpResult r;
  const auto start = Clock::now();
  try {
    r.converged = s.solver->solve(xs, us, static_cast<std::size_t>(s.max_iterations), false);
  } catch (const std::exception& e) {
    r.threw = true;
    r.error = e.what();
  }
  r.time_ms = millisecondsSince(start);
  r.iterations = s.counter->count;
  r.cost = s.solver->get_cost();
  r.stop = s.solver->get_stop();
  return r;
}

const std::vector<VectorXd>& BoxFddpArm::states() const { return impl_->solver->get_xs(); }
const std::vector<VectorXd>& BoxFddpArm::controls() const { return impl_->solver->get_us(); }
VectorXd BoxFddpArm::lowerBound() const { return impl_->problem->get_runningModels().front()->get_u_lb(); }
VectorXd BoxFddpArm::upperBound() const { return impl_->problem->get_runningModels().front()->get_u_ub(); }

std::string BoxFddpArm::settings() const {
  const crocoddyl::SolverBoxFDDP& solver = *impl_->solver;
  std::ostringstream o;
  o << "crocoddyl::SolverBoxFDDP on DifferentialActionModelFreeFwdDynamics + ActuationModelFull with "
       "set_u_lb/set_u_ub = -/+ torque limit (running nodes), IntegratedActionModelEuler (semi-implicit); "
       "guess xs = x0, us = quasiStatic; set: maxiter = "
    << impl_->max_iterations << ", is_feasible = false, nthreads = " << impl_->problem->get_nthreads()
    << (impl_->th_stop_set ? ", th_stop = " : "; default th_stop = ") << solver.get_th_stop()
    << "; defaults: reg_min = " << solver.get_reg_min() << ", reg_max = " << solver.get_reg_max()
    << ", th_acceptstep = " << solver.get_th_acceptstep();
  return o.str();
}

}  // namespace bench
