// The ANYmal posture benchmark (issue 10; the paper's Fig. 3 problem): kido's inverse-dynamics contact path
// against crocoddyl 3.2.1's FDDP on its contact forward dynamics and Intro on its contact inverse dynamics,
// N = 20/50, 1/2 threads, interleaved. The costs are the same as far as crocoddyl expresses them; crocoddyl
// has no hard inequalities, so its friction cones are quadratic-barrier costs and it has no joint limits.
#include <crocoddyl/core/activations/quadratic-barrier.hpp>
#include <crocoddyl/core/activations/weighted-quadratic.hpp>
#include <crocoddyl/core/costs/cost-sum.hpp>
#include <crocoddyl/core/costs/residual.hpp>
#include <crocoddyl/core/residuals/control.hpp>
#include <crocoddyl/core/residuals/joint-acceleration.hpp>
#include <crocoddyl/core/residuals/joint-effort.hpp>
#include <crocoddyl/multibody/actions/contact-fwddyn.hpp>
#include <crocoddyl/multibody/actions/contact-invdyn.hpp>
#include <crocoddyl/multibody/actuations/floating-base.hpp>
#include <crocoddyl/multibody/contacts/contact-3d.hpp>
#include <crocoddyl/multibody/contacts/multiple-contacts.hpp>
#include <crocoddyl/multibody/residuals/contact-force.hpp>
#include <crocoddyl/multibody/residuals/contact-friction-cone.hpp>
#include <crocoddyl/multibody/residuals/state.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>

#include "arm.hpp"

namespace bench {

namespace {

/// ANYmal B on a free-flyer at its SRDF's "standing" pose, four point feet held where they stand; the base
/// target 5 cm forward, 3 cm lower. Weights as kido.legged.posture_problem: configuration 100 (base) and 1
/// (joints), x10 at the end; velocity 0.1 (10 at the end), acceleration 1e-2, actuated torques 1e-3, forces
/// 1e-5 towards the weight split; friction cones mu = 0.5; kido also has the joint limits.
struct Legged {
  std::shared_ptr<kido::Robot> robot;
  std::vector<std::string> feet = {"LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"};
  VectorXd q_stand, q_ref, w_q, w_v;
  double foot_force = 0;
};
constexpr double kMu = 0.5;

Legged makeLegged(const std::string& robots_dir) {
  Legged l;
  const std::string dir = robots_dir + "/anymal_b_simple_description/";
  l.robot =
      std::make_shared<kido::Robot>(kido::Robot::fromUrdfFile(dir + "robots/anymal.urdf", {}, {}, true));
  l.robot->loadReferenceConfigurations(dir + "srdf/anymal.srdf");
  l.q_stand = l.q_ref = l.robot->referenceConfiguration("standing");
  l.q_ref.head<3>() += Eigen::Vector3d(0.05, 0.0, -0.03);
  const int n = l.robot->nv();
  l.w_q = VectorXd::Ones(n), l.w_q.head<6>().setConstant(100.0), l.w_v = VectorXd::Constant(n, 0.1);
  l.foot_force = 9.81 * pinocchio::computeTotalMass(l.robot->model()) / 4.0;
  return l;
}

std::shared_ptr<kido::Problem> kidoProblem(const Legged& l, int N) {
  const kido::Robot& r = *l.robot;
  const int n = r.nv();
  auto p = std::make_shared<kido::Problem>(l.robot, 1.0, N);
  VectorXd w_u = VectorXd::Constant(n, 1e-3), f_ref = VectorXd::Zero(3);
  w_u.head<6>().setZero(), f_ref[2] = l.foot_force;
  p->setInitialState(l.q_stand, VectorXd::Zero(n));
  for (const std::string& foot : l.feet) p->addContact(foot, kido::ContactType::Point3D, l.q_stand);
  p->addRunningCost(std::make_shared<kido::ConfigurationCost>(r, l.w_q, l.q_ref));
  p->addTerminalCost(std::make_shared<kido::ConfigurationCost>(r, 10 * l.w_q, l.q_ref));
  p->addRunningCost(std::make_shared<kido::VelocityCost>(r, l.w_v));
  p->addTerminalCost(std::make_shared<kido::VelocityCost>(r, 100 * l.w_v));
  p->addRunningCost(std::make_shared<kido::AccelerationCost>(r, VectorXd::Constant(n, 1e-2)));
  p->addRunningCost(std::make_shared<kido::TorqueCost>(r, w_u));
  for (const std::string& foot : l.feet) {
    p->addRunningCost(std::make_shared<kido::ContactForceCost>(*p, foot, VectorXd::Constant(3, 1e-5), f_ref));
    p->setFrictionCoefficient(foot, kMu);
  }
  p->addRunningConstraint(std::make_shared<kido::PositionLimits>(r));
  p->addRunningConstraint(std::make_shared<kido::VelocityLimits>(r));
  p->addRunningConstraint(std::make_shared<kido::TorqueLimits>(r));
  return p;
}

/// crocoddyl's running and terminal models of the same problem: contact forward dynamics (controls: the 12
/// joint torques) or, with `inverse`, contact inverse dynamics (controls: a and the 12 forces), both with
/// ContactModel3D in LOCAL_WORLD_ALIGNED at kido's references and kido's Baumgarte gains.
std::pair<CrocModel, CrocModel> crocModels(const Legged& l, const kido::BaumgarteGains& gains, bool inverse) {
  using namespace crocoddyl;
  const pinocchio::Model& model = l.robot->model();
  auto state = std::make_shared<StateMultibody>(std::make_shared<pinocchio::Model>(model));
  auto actuation = std::make_shared<ActuationModelFloatingBase>(state);
  const std::size_t nv = model.nv, nc = 3 * l.feet.size(), nu = inverse ? nv + nc : actuation->get_nu();
  pinocchio::Data data(model);
  pinocchio::framesForwardKinematics(model, data, l.q_stand);
  auto contacts = std::make_shared<ContactModelMultiple>(state, nu);
  VectorXd x_ref(model.nq + nv), w_x(2 * nv), w_terminal(2 * nv);
  x_ref << l.q_ref, VectorXd::Zero(nv);
  w_x << l.w_q, l.w_v;
  w_terminal << 10 * l.w_q, 100 * l.w_v;
  // A residual's cost into `sum`: quadratic, unless `a` is given.
  auto add = [&](CostModelSum& sum, const std::string& name, std::shared_ptr<ResidualModelAbstract> r,
                 double weight, std::shared_ptr<ActivationModelAbstract> a = nullptr) {
    sum.addCost(
        name,
        a ? std::make_shared<CostModelResidual>(state, a, r) : std::make_shared<CostModelResidual>(state, r),
        weight);
  };
  auto running = std::make_shared<CostModelSum>(state, nu),
       terminal = std::make_shared<CostModelSum>(state, nu);
  const auto state_residual = std::make_shared<ResidualModelState>(state, x_ref, nu);
  add(*running, "state", state_residual, 1, std::make_shared<ActivationModelWeightedQuad>(w_x));
  add(*terminal, "state", state_residual, 1, std::make_shared<ActivationModelWeightedQuad>(w_terminal));
  add(*running, "a", std::make_shared<ResidualModelJointAcceleration>(state, VectorXd::Zero(nv), nu), 1e-2);
  const VectorXd no_torque = VectorXd::Zero(actuation->get_nu());
  if (inverse)
    add(*running, "u", std::make_shared<ResidualModelJointEffort>(state, actuation, no_torque, nu), 1e-3);
  else
    add(*running, "u", std::make_shared<ResidualModelControl>(state, nu), 1e-3);
  const FrictionCone cone(Eigen::Matrix3d::Identity(), kMu, 4, true);  // inscribed pyramid, as kido's
  const pinocchio::Force f_ref(Eigen::Vector3d(0, 0, l.foot_force), Eigen::Vector3d::Zero());
  for (const std::string& foot : l.feet) {
    const auto id = model.getFrameId(foot);
    contacts->addContact(foot, std::make_shared<ContactModel3D>(state, id, data.oMf[id].translation(),
                                                                pinocchio::LOCAL_WORLD_ALIGNED, nu,
                                                                Eigen::Vector2d(gains.k_p, gains.k_v)));
    add(*running, foot + "_f", std::make_shared<ResidualModelContactForce>(state, id, f_ref, 3, nu, !inverse),
        1e-5);
    add(*running, foot + "_cone",
        std::make_shared<ResidualModelContactFrictionCone>(state, id, cone, nu, !inverse), 10.0,
        std::make_shared<ActivationModelQuadraticBarrier>(ActivationBounds(cone.get_lb(), cone.get_ub())));
  }
  if (inverse)
    return {
        std::make_shared<DifferentialActionModelContactInvDynamics>(state, actuation, contacts, running),
        std::make_shared<DifferentialActionModelContactInvDynamics>(state, actuation, contacts, terminal)};
  return {std::make_shared<DifferentialActionModelContactFwdDynamics>(state, actuation, contacts, running),
          std::make_shared<DifferentialActionModelContactFwdDynamics>(state, actuation, contacts, terminal)};
}

}  // namespace

int runLegged(Options& o) {
  Experiment e(o, "legged", 300);
  const std::vector<int> horizons = o.counts("horizons", e.quick ? "20" : "20,50"),
                         threads = o.counts("threads", e.quick ? "1" : "1,2");
  const int states_count = o.count("states", e.quick ? 1 : 5);
  e.readTiming(o, 20);
  const Legged l = makeLegged(e.robots_dir);
  o.finish();
  printMachine(
      strf("kido legged benchmark (the paper's Fig. 3 posture problem): ANYmal, 4 point contacts; %s "
           "mode, %d initial state(s) (standing, v0 in [-0.2, 0.2]), T = 1 s",
           e.mode(), states_count));
  std::vector<State> states;  // the standing pose, random initial velocities
  Random random(e.seed);
  for (int k = 0; k < states_count; ++k) states.push_back({l.q_stand, random.uniform(l.robot->nv(), 0.2)});
  for (int N : horizons)
    for (int t : threads) {
      kido::SolverOptions options;
      options.max_iterations = e.max_iterations, options.threads = t;
      Runners runners;
      const auto problem = kidoProblem(l, N);
      runners.push_back(std::make_unique<KidoRunner>("kido", problem, options));
      for (const bool inverse : {false, true}) {
        CrocSpec spec{nullptr, N, t, e.max_iterations};
        spec.models = crocModels(l, problem->baumgarteGains(), inverse);
        runners.push_back(makeCroc(inverse ? "Intro-contact-invdyn" : "FDDP-contact-fwddyn",
                                   inverse ? CrocMethod::Intro : CrocMethod::FDDP, spec));
      }
      auto after = [&](std::size_t k, std::size_t, Solve& s) {
        if (k > 0) return;
        double passive = 0;
        for (const VectorXd& u : runners[0]->trajectory().u) passive = std::max(passive, u.head<6>().norm());
        e.checks.require("kido: converged, KKT error <= 1e-8 (1 = a miss)", s.converged);
        e.checks.atMost("kido: torques on the free-flyer, |u_base| max over stages", 1e-8, passive);
      };
      e.timedCell({"anymal", l.robot->nv(), N, t, states}, runners, l.robot->model(), after);
    }
  const J settings = J::object("T", 1.0, "horizons", horizons, "threads", threads, "q_ref", l.q_ref);
  return e.finish(J::object("benchmark", "legged_fig3", "mode", e.mode(), "settings", settings));
}

}  // namespace bench
