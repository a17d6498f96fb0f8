// crocoddyl FDDP/DDP runs of the robustness experiment, with a callback recording crocoddyl's own
// per-iteration values. Only crocoddyl's public C++ API is used.
#include "robustness_croc.hpp"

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
#include <exception>
#include <sstream>

#include "bench_common.hpp"

namespace bench {

namespace {

using Eigen::VectorXd;
using ActionPtr = std::shared_ptr<crocoddyl::ActionModelAbstract>;

/// Records, after every iteration, what the solver reports about it.
class HistoryCallback : public crocoddyl::CallbackAbstract {
 public:
  void operator()(crocoddyl::SolverAbstract& solver) override {
    CrocCallbackRecord r;
    r.stop = solver.get_stop();
    r.expected = std::abs(solver.get_d()[0] + 0.5 * solver.get_d()[1]);
    double qu_squared = 0;
    if (auto* ddp = dynamic_cast<crocoddyl::SolverDDP*>(&solver))
      for (const VectorXd& qu : ddp->get_Qu()) qu_squared += qu.squaredNorm();
    r.qu_norm = std::sqrt(qu_squared);
    r.ffeas = solver.get_ffeas();
    r.cost_after = solver.get_cost();
    r.steplength = solver.get_steplength();
    r.preg = solver.get_preg();
    r.time_ms = millisecondsSince(start);
    records.push_back(r);
  }
  Clock::time_point start = Clock::now();
  std::vector<CrocCallbackRecord> records;
};

/// Weighted quadratic cost on a residual, weight 1 in the sum.
std::shared_ptr<crocoddyl::CostModelResidual> quadraticCost(
    const std::shared_ptr<crocoddyl::StateMultibody>& state,
    const std::shared_ptr<crocoddyl::ResidualModelAbstract>& residual, const VectorXd& weights) {
  auto activation = std::make_shared<crocoddyl::ActivationModelWeightedQuad>(weights);
  return std::make_shared<crocoddyl::CostModelResidual>(state, activation, residual);
}

/// Running: (28), 0.5|q - q_ref|^2 + 0.5|v|^2 + 0.5e-3|u - u_ref|^2 (times dt by the Euler integrator);
/// terminal: (29), 0.5|q_N - q_ref|^2 + 0.5|v_N|^2 (dt = 0: not scaled).
std::shared_ptr<crocoddyl::ShootingProblem> buildProblem(const pinocchio::Model& model, const VectorXd& q_ref,
                                                         const VectorXd& u_ref, int num_stages,
                                                         double horizon) {
  auto state = std::make_shared<crocoddyl::StateMultibody>(std::make_shared<pinocchio::Model>(model));
  auto actuation = std::make_shared<crocoddyl::ActuationModelFull>(state);
  const std::size_t nu = actuation->get_nu();
  const int nv = model.nv;
  VectorXd x_ref(model.nq + nv);
  x_ref << q_ref, VectorXd::Zero(nv);
  auto state_cost = quadraticCost(state, std::make_shared<crocoddyl::ResidualModelState>(state, x_ref, nu),
                                  VectorXd::Ones(2 * nv));
  auto control_cost = quadraticCost(state, std::make_shared<crocoddyl::ResidualModelControl>(state, u_ref),
                                    1e-3 * VectorXd::Ones(nv));
  auto running_sum = std::make_shared<crocoddyl::CostModelSum>(state, nu);
  running_sum->addCost("state", state_cost, 1.0);
  running_sum->addCost("control", control_cost, 1.0);
  auto terminal_sum = std::make_shared<crocoddyl::CostModelSum>(state, nu);
  terminal_sum->addCost("state", state_cost, 1.0);
  using FwdDyn = crocoddyl::DifferentialActionModelFreeFwdDynamics;
  auto running = std::make_shared<crocoddyl::IntegratedActionModelEuler>(
      std::make_shared<FwdDyn>(state, actuation, running_sum), horizon / num_stages);
  auto terminal = std::make_shared<crocoddyl::IntegratedActionModelEuler>(
      std::make_shared<FwdDyn>(state, actuation, terminal_sum), 0.0);
  const std::vector<ActionPtr> runnings(num_stages, running);
  auto problem = std::make_shared<crocoddyl::ShootingProblem>(state->zero(), runnings, terminal);
  problem->set_nthreads(1);  // crocoddyl's default is 2; the experiment is single-threaded
  return problem;
}

bool allFinite(const std::vector<VectorXd>& vs) {
  for (const VectorXd& v : vs)
    if (!v.allFinite()) return false;
  return true;
}

}  // namespace

struct RobustnessCroc::Impl {
  CrocSolver type = CrocSolver::FDDP;
  int max_iterations = 300;
  std::shared_ptr<crocoddyl::ShootingProblem> problem;
  std::shared_ptr<crocoddyl::SolverDDP> solver;  // SolverFDDP derives from SolverDDP
  std::shared_ptr<HistoryCallback> callback;
};

RobustnessCroc::RobustnessCroc(const pinocchio::Model& model, const VectorXd& q_ref, const VectorXd& u_ref,
                               CrocSolver type, int num_stages, double horizon, int max_iterations)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.type = type;
  s.max_iterations = max_iterations;
  s.problem = buildProblem(model, q_ref, u_ref, num_stages, horizon);
  if (type == CrocSolver::FDDP)
    s.solver = std::make_shared<crocoddyl::SolverFDDP>(s.problem);
  else
    s.solver = std::make_shared<crocoddyl::SolverDDP>(s.problem);
  s.callback = std::make_shared<HistoryCallback>();
  s.solver->setCallbacks({s.callback});
}

RobustnessCroc::~RobustnessCroc() = default;

CrocTrialRun RobustnessCroc::solve(const VectorXd& q0, const VectorXd& v0) {
  Impl& s = *impl_;
  VectorXd x0(q0.size() + v0.size());
  x0 << q0, v0;
  s.problem->set_x0(x0);
  const std::size_t N = s.problem->get_T();
  const std::vector<VectorXd> xs(N + 1, x0);
  const std::vector<VectorXd> us = s.problem->quasiStatic_xs(std::vector<VectorXd>(N, x0));
  CrocTrialRun run;
  run.initial_cost = s.problem->calc(xs, us);
  s.callback->records.clear();
  s.callback->start = Clock::now();
  try {
    run.converged = s.solver->solve(xs, us, static_cast<std::size_t>(s.max_iterations), false);
  } catch (const std::exception& e) {
    run.threw = true;
    run.error = e.what();
  }
  run.time_ms = millisecondsSince(s.callback->start);
  run.callbacks = s.callback->records;
  run.iterations = static_cast<int>(run.callbacks.size());
  run.final_cost = s.solver->get_cost();
  run.final_stop = s.solver->get_stop();
  run.trajectory_finite = allFinite(s.solver->get_xs()) && allFinite(s.solver->get_us());
  return run;
}

double RobustnessCroc::costAt(const std::vector<VectorXd>& xs, const std::vector<VectorXd>& us) {
  impl_->problem->set_x0(xs.front());
  return impl_->problem->calc(xs, us);
}

double RobustnessCroc::stopThreshold() const { return impl_->solver->get_th_stop(); }

std::string RobustnessCroc::settings() const {
  const crocoddyl::SolverDDP& solver = *impl_->solver;
  std::ostringstream o;
  o << toString(impl_->type) << ": set: maxiter = " << impl_->max_iterations
    << ", is_feasible = false, problem.nthreads = " << impl_->problem->get_nthreads()
    << "; crocoddyl defaults: th_stop = " << solver.get_th_stop()
    << ", init_reg = NAN (reg_min), reg_min = " << solver.get_reg_min()
    << ", reg_max = " << solver.get_reg_max() << ", reg_incfactor = " << solver.get_reg_incfactor()
    << ", reg_decfactor = " << solver.get_reg_decfactor()
    << ", th_acceptstep = " << solver.get_th_acceptstep() << ", " << solver.get_alphas().size()
    << " step lengths 1 ... " << solver.get_alphas().back();
  return o.str();
}

TrialRecord toTrialRecord(const CrocTrialRun& run, int max_iterations) {
  TrialRecord t;
  t.iterations = run.iterations;
  t.time_ms = run.time_ms;
  t.initial_cost = run.initial_cost;
  t.final_cost = run.final_cost;
  t.final_measure = run.final_stop;
  double cost_before = run.initial_cost;
  for (std::size_t j = 0; j < run.callbacks.size(); ++j) {
    const CrocCallbackRecord& c = run.callbacks[j];
    t.history.push_back(
        {static_cast<int>(j), c.stop, cost_before, c.ffeas, c.qu_norm, c.steplength, c.preg, c.time_ms});
    cost_before = c.cost_after;
  }
  t.status = run.threw                          ? "exception"
             : run.converged                    ? "converged"
             : run.iterations >= max_iterations ? "max_iterations"
                                                : "stopped";
  if (run.converged) {
    t.outcome = Outcome::Converged;
    t.reason = "solve() returned true (feasible and stop < th_stop)";
    return t;
  }
  t.reason = run.error;
  const std::string stall = t.status == "max_iterations"
                                ? "iteration cap without meeting its stopping test"
                                : "solve() returned false before the cap (regularisation at reg_max)";
  classifyFailure(t, run.threw, historyFinite(t) && run.trajectory_finite, stall);
  return t;
}

}  // namespace bench
