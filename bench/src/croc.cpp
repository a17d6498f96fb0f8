// crocoddyl's side of every experiment. Only crocoddyl's public C++ API is used.
// (The action models' headers bring CostModelSum, ContactModelMultiple and StateMultibody, which they take.)
#include <cmath>
#include <crocoddyl/core/activations/quadratic-barrier.hpp>
#include <crocoddyl/core/activations/weighted-quadratic.hpp>
#include <crocoddyl/core/costs/residual.hpp>
#include <crocoddyl/core/integrator/euler.hpp>
#include <crocoddyl/core/optctrl/shooting.hpp>
#include <crocoddyl/core/residuals/control.hpp>
#include <crocoddyl/core/residuals/joint-acceleration.hpp>
#include <crocoddyl/core/residuals/joint-effort.hpp>
#include <crocoddyl/core/solvers/box-fddp.hpp>
#include <crocoddyl/core/solvers/intro.hpp>
#include <crocoddyl/multibody/actions/contact-fwddyn.hpp>
#include <crocoddyl/multibody/actions/contact-invdyn.hpp>
#include <crocoddyl/multibody/actions/free-fwddyn.hpp>
#include <crocoddyl/multibody/actions/free-invdyn.hpp>
#include <crocoddyl/multibody/actuations/floating-base.hpp>
#include <crocoddyl/multibody/actuations/full.hpp>
#include <crocoddyl/multibody/contacts/contact-3d.hpp>
#include <crocoddyl/multibody/residuals/contact-force.hpp>
#include <crocoddyl/multibody/residuals/contact-friction-cone.hpp>
#include <crocoddyl/multibody/residuals/state.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/frames.hpp>

#include "problem.hpp"

namespace bench {

namespace {

using namespace crocoddyl;
using Dam = std::shared_ptr<DifferentialActionModelAbstract>;
/// (a, b) in one vector: crocoddyl's states x = (q, v).
VectorXd stack(const VectorXd& a, const VectorXd& b) {
  return (VectorXd(a.size() + b.size()) << a, b).finished();
}

/// The spec's running and terminal models (crocoddyl adds its costs in the order of their names), with
/// ActivationModelWeightedQuad of its weights; the integrator multiplies the running cost by dt. Inverse
/// dynamics: the controls are a (and the contact forces), u = RNEA(q, v, a) - J^T f inside the model.
/// Contacts: ContactModel3D in LOCAL_WORLD_ALIGNED at kido's references, with kido's Baumgarte gains for N.
std::pair<Dam, Dam> crocModels(const ProblemSpec& spec, int num_stages, bool inverse) {
  const pinocchio::Model& model = spec.robot->model();
  auto state = std::make_shared<StateMultibody>(std::make_shared<pinocchio::Model>(model));
  std::shared_ptr<ActuationModelAbstract> actuation = std::make_shared<ActuationModelFull>(state);
  if (spec.robot->hasFloatingBase()) actuation = std::make_shared<ActuationModelFloatingBase>(state);
  const std::size_t nv = model.nv, na = actuation->get_nu(), nc = 3 * spec.contacts.size();
  const std::size_t nu = inverse ? nv + nc : na;
  auto running = std::make_shared<CostModelSum>(state, nu),
       terminal = std::make_shared<CostModelSum>(state, nu);
  auto add = [&](CostModelSum& sum, const std::string& name, std::shared_ptr<ResidualModelAbstract> residual,
                 const VectorXd& weights) {
    auto activation = std::make_shared<ActivationModelWeightedQuad>(weights);
    sum.addCost(name, std::make_shared<CostModelResidual>(state, activation, residual), 1.0);
  };
  const auto state_residual =
      std::make_shared<ResidualModelState>(state, stack(spec.q_ref, VectorXd::Zero(nv)), nu);
  add(*running, "state", state_residual, stack(spec.w_q, spec.w_v));
  add(*terminal, "state", state_residual, stack(spec.w_q_terminal, spec.w_v_terminal));
  if (spec.w_a.size())
    add(*running, "a", std::make_shared<ResidualModelJointAcceleration>(state, VectorXd::Zero(nv), nu),
        spec.w_a);
  const VectorXd u_ref = spec.u_ref.tail(na), w_u = spec.w_u.tail(na);  // the actuated joints'
  if (inverse)
    add(*running, "u", std::make_shared<ResidualModelJointEffort>(state, actuation, u_ref, nu), w_u);
  else
    add(*running, "u", std::make_shared<ResidualModelControl>(state, u_ref), w_u);
  std::shared_ptr<ContactModelMultiple> contacts;
  if (!spec.contacts.empty()) {
    const kido::BaumgarteGains gains = kido::Problem(spec.robot, 1.0, num_stages).baumgarteGains();
    pinocchio::Data data(model);
    pinocchio::framesForwardKinematics(model, data, spec.q_contact);
    contacts = std::make_shared<ContactModelMultiple>(state, nu);
    const FrictionCone cone(Eigen::Matrix3d::Identity(), spec.mu, 4, true);  // inscribed pyramid, as kido's
    const pinocchio::Force f_ref(Eigen::Vector3d(spec.f_ref), Eigen::Vector3d::Zero());
    for (const std::string& frame : spec.contacts) {
      const auto id = model.getFrameId(frame);
      contacts->addContact(frame, std::make_shared<ContactModel3D>(state, id, data.oMf[id].translation(),
                                                                   pinocchio::LOCAL_WORLD_ALIGNED, nu,
                                                                   Eigen::Vector2d(gains.k_p, gains.k_v)));
      add(*running, frame + "_f",
          std::make_shared<ResidualModelContactForce>(state, id, f_ref, 3, nu, !inverse), spec.w_f);
      const auto cone_residual =
          std::make_shared<ResidualModelContactFrictionCone>(state, id, cone, nu, !inverse);
      const auto barrier =
          std::make_shared<ActivationModelQuadraticBarrier>(ActivationBounds(cone.get_lb(), cone.get_ub()));
      running->addCost(frame + "_cone", std::make_shared<CostModelResidual>(state, barrier, cone_residual),
                       10.0);
    }
  }
  auto dam = [&](const std::shared_ptr<CostModelSum>& costs) -> Dam {
    if (contacts && inverse)
      return std::make_shared<DifferentialActionModelContactInvDynamics>(state, actuation, contacts, costs);
    if (contacts)  // enable_force: else crocoddyl leaves the force costs' derivatives at zero
      return std::make_shared<DifferentialActionModelContactFwdDynamics>(state, actuation, contacts, costs,
                                                                         0.0, true);
    if (inverse) return std::make_shared<DifferentialActionModelFreeInvDynamics>(state, actuation, costs);
    return std::make_shared<DifferentialActionModelFreeFwdDynamics>(state, actuation, costs);
  };
  return {dam(running), dam(terminal)};
}

/// Counts iterations (crocoddyl calls its callbacks once at the end of each) and, if asked, records them:
/// iterate j's measure is the stop value of iteration j + 1, whose backward pass ran at iterate j; its cost
/// is the previous callback's (j = 0: the initial guess's).
struct Callback : CallbackAbstract {
  void operator()(SolverAbstract& solver) override {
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
    auto [running, terminal] = crocModels(*spec.problem, spec.num_stages, method == CrocMethod::Intro);
    const auto& state = *running->get_state();
    if (spec.torque_limit.size()) running->set_u_lb(-spec.torque_limit), running->set_u_ub(spec.torque_limit);
    const std::vector<std::shared_ptr<ActionModelAbstract>> runnings(
        spec.num_stages, std::make_shared<IntegratedActionModelEuler>(running, 1.0 / spec.num_stages));
    problem_ = std::make_shared<ShootingProblem>(VectorXd::Zero(state.get_nx()), runnings,
                                                 std::make_shared<IntegratedActionModelEuler>(terminal, 0.0));
    problem_->set_nthreads(spec.threads);
    if (method == CrocMethod::FDDP) solver_ = std::make_shared<SolverFDDP>(problem_);
    if (method == CrocMethod::DDP) solver_ = std::make_shared<SolverDDP>(problem_);
    if (method == CrocMethod::BoxFDDP) solver_ = std::make_shared<SolverBoxFDDP>(problem_);
    if (method == CrocMethod::Intro) solver_ = std::make_shared<SolverIntro>(problem_);
    if (spec.th_stop > 0) solver_->set_th_stop(spec.th_stop);
    callback_->record = spec.record;
    solver_->setCallbacks({callback_});
    name = runner_name, tolerance = solver_->get_th_stop();
    threads = static_cast<int>(problem_->get_nthreads());
  }

  Solve solve(const State& x) override {
    const VectorXd x0 = stack(x.q0, x.v0);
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
    if (!s.threw && !s.converged)  // before the cap: regularisation at reg_max
      s.reason = capped ? "iteration cap without meeting its stopping test" : "solve() returned false";
    for (const auto* vs : {&solver_->get_xs(), &solver_->get_us()})
      for (const VectorXd& v : *vs) s.healthy = s.healthy && v.allFinite();
    if (spec_.record) s.extra["stop_definition_mismatch"] = c.stop_mismatch;
    if (!spec_.torque_limit.size()) return s;
    const auto& node = problem_->get_runningModels().front();  // the bounds crocoddyl itself holds
    const std::size_t N = spec_.num_stages;
    s.extra["reported_violation"] = outside(solver_->get_us(), N, node->get_u_lb(), node->get_u_ub());
    return s;
  }

  kido::Solution trajectory() const override {
    const int nq = spec_.problem->robot->nq(), nv = spec_.problem->robot->nv();
    kido::Solution sol(nq, nv, spec_.num_stages);
    for (int i = 0; i <= spec_.num_stages; ++i) {
      sol.q[i] = solver_->get_xs()[i].head(nq), sol.v[i] = solver_->get_xs()[i].tail(nv);
      if (i < spec_.num_stages) (method_ == CrocMethod::Intro ? sol.a : sol.u)[i] = solver_->get_us()[i];
    }
    return sol;
  }

  double cost(const kido::Solution& t) override {
    std::vector<VectorXd> xs;
    for (std::size_t i = 0; i < t.q.size(); ++i) xs.push_back(stack(t.q[i], t.v[i]));
    return problem_->calc(xs, method_ == CrocMethod::Intro ? t.a : t.u);
  }

 private:
  CrocSpec spec_;
  CrocMethod method_;
  std::shared_ptr<ShootingProblem> problem_;
  std::shared_ptr<SolverDDP> solver_;  // every crocoddyl solver used here derives from SolverDDP
  std::shared_ptr<Callback> callback_ = std::make_shared<Callback>();
};

}  // namespace

std::unique_ptr<Runner> makeCroc(const std::string& name, CrocMethod method, const CrocSpec& spec) {
  return std::make_unique<CrocRunner>(name, method, spec);
}

double crocAbaMismatch(const ProblemSpec& arm, int samples, unsigned seed) {
  const pinocchio::Model& model = arm.robot->model();
  const Dam dam = crocModels(arm, 1, false).first;
  auto data = dam->createData();
  pinocchio::Data pin(model);
  Random random(seed);
  double worst = 0;
  for (int k = 0; k < samples; ++k) {
    const VectorXd q = random.configuration(model, 3), x = stack(q, random.uniform(model.nv, 5));
    const VectorXd u = random.uniform(model.nv, 20);
    dam->calc(data, x, u);
    const double err = (data->xout - pinocchio::aba(model, pin, x.head(model.nq), x.tail(model.nv), u))
                           .lpNorm<Eigen::Infinity>();
    worst = std::isfinite(err) ? std::max(worst, err) : INFINITY;
  }
  return worst;
}

}  // namespace bench
