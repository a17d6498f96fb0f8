// The ANYmal posture benchmark (issue 10; the paper's Fig. 3 problem): kido's inverse-dynamics contact path
// against crocoddyl 3.2.1's FDDP on its contact forward dynamics and Intro on its contact inverse dynamics,
// N = 20/50, 1/2 threads, interleaved. The costs are the same as far as crocoddyl expresses them; crocoddyl
// has no hard inequalities, so its friction cones are quadratic-barrier costs and it has no joint limits.
#include <pinocchio/algorithm/center-of-mass.hpp>

#include "problem.hpp"

namespace bench {

namespace {

/// ANYmal B on a free-flyer at its SRDF's "standing" pose, four point feet held where they stand; the base
/// target 5 cm forward, 3 cm lower. Weights as kido.legged.posture_problem: configuration 100 (base) and 1
/// (joints), x10 at the end; velocity 0.1 (10 at the end), acceleration 1e-2, actuated torques 1e-3, forces
/// 1e-5 towards the weight split; friction cones mu = 0.5; kido also has the joint limits.
ProblemSpec makeLegged(const std::string& robots_dir) {
  ProblemSpec l;
  const std::string dir = robots_dir + "/anymal_b_simple_description/";
  l.name = "anymal", l.urdf = dir + "robots/anymal.urdf";
  l.robot = std::make_shared<kido::Robot>(kido::Robot::fromUrdfFile(l.urdf, {}, {}, true));
  l.robot->loadReferenceConfigurations(dir + "srdf/anymal.srdf");
  l.q_contact = l.q_ref = l.robot->referenceConfiguration("standing");
  l.q_ref.head<3>() += Eigen::Vector3d(0.05, 0.0, -0.03);
  const int n = l.robot->nv();
  l.w_q = VectorXd::Ones(n), l.w_q.head<6>().setConstant(100.0), l.w_v = VectorXd::Constant(n, 0.1);
  l.w_q_terminal = 10 * l.w_q, l.w_v_terminal = 100 * l.w_v, l.w_a = VectorXd::Constant(n, 1e-2);
  l.u_ref = VectorXd::Zero(n), l.w_u = VectorXd::Constant(n, 1e-3), l.w_u.head<6>().setZero();
  l.contacts = {"LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"};
  l.f_ref = VectorXd::Zero(3), l.f_ref[2] = 9.81 * pinocchio::computeTotalMass(l.robot->model()) / 4.0;
  l.w_f = VectorXd::Constant(3, 1e-5), l.mu = 0.5, l.joint_limits = true;
  return l;
}

}  // namespace

int runLegged(Options& o) {
  Experiment e(o, "legged", 300);
  e.horizons = o.get("horizons", e.quick ? std::vector<int>{20} : std::vector<int>{20, 50});
  e.threads = o.get("threads", e.quick ? std::vector<int>{1} : std::vector<int>{1, 2});
  const int states_count = o.get("states", e.quick ? 1 : 5);
  e.readTiming(o, 20);
  const ProblemSpec l = makeLegged(e.robots_dir);
  o.finish();
  printMachine(
      strf("kido legged benchmark (the paper's Fig. 3 posture problem): ANYmal, 4 point contacts; %s "
           "mode, %d initial state(s) (standing, v0 in [-0.2, 0.2]), T = 1 s",
           e.mode(), states_count));
  std::vector<State> states;  // the standing pose, random initial velocities
  Random random(e.seed);
  for (int k = 0; k < states_count; ++k) states.push_back({l.q_contact, random.uniform(l.robot->nv(), 0.2)});
  auto solvers = [&](int N, int t) {
    kido::SolverOptions options;
    options.max_iterations = e.max_iterations, options.threads = t;
    Runners out;
    out.push_back(std::make_unique<KidoRunner>("kido", kidoProblem(l, N), options));
    out.push_back(makeCroc("FDDP-contact-fwddyn", CrocMethod::FDDP, {&l, N, t, e.max_iterations}));
    out.push_back(makeCroc("Intro-contact-invdyn", CrocMethod::Intro, {&l, N, t, e.max_iterations}));
    return out;
  };
  auto after = [&](const Runner& kido, std::size_t k, std::size_t, Solve& s) {
    if (k > 0) return;
    double passive = 0;
    for (const VectorXd& u : kido.trajectory().u) passive = std::max(passive, u.head<6>().norm());
    e.checks.require("kido: converged, KKT error <= 1e-8 (1 = a miss)", s.converged);
    e.checks.atMost("kido: torques on the free-flyer, |u_base| max over stages", 1e-8, passive);
  };
  e.grid("anymal", l.robot->model(), states, solvers, after);
  const J settings = J().add("T", 1.0, "horizons", e.horizons, "threads", e.threads, "q_ref", l.q_ref);
  return e.finish(J().add("benchmark", "legged_fig3", "mode", e.mode(), "settings", settings));
}

}  // namespace bench
