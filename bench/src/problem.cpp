// kido's side of the problem, and the pinocchio algorithms the benchmark runs itself: the dynamics floor,
// the forward-dynamics replay and the common trajectory (with croc.cpp, its only pinocchio-heavy unit).
#include "problem.hpp"

#include <Eigen/Eigenvalues>
#include <fstream>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace bench {

namespace {

struct RobotSpec {
  const char *name, *urdf;  ///< urdf: below example-robot-data's robots/ (iiwa: given)
  std::vector<std::string> locked;
};
const std::vector<std::string> kBaxterLocked = {"head_pan", "l_gripper_l_finger_joint",
                                                "l_gripper_r_finger_joint", "r_gripper_l_finger_joint",
                                                "r_gripper_r_finger_joint"};
const RobotSpec kRobots[] = {  // Talos: 2x6 legs, 2 torso, 2x7 arms, 2 grippers, 2 head joints
    {"panda", "panda_description/urdf/panda.urdf", {"panda_finger_joint1", "panda_finger_joint2"}},
    {"iiwa", "", {}},
    {"baxter", "baxter_description/urdf/baxter.urdf", kBaxterLocked},
    {"talos", "talos_data/robots/talos_reduced.urdf", {}}};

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

ProblemSpec makeSpec(const std::string& name, const std::string& robots_dir, const std::string& iiwa_urdf,
                     const std::string& urdf) {
  if (name == "anymal") return makeLegged(robots_dir);
  const RobotSpec* spec =
      std::find_if(std::begin(kRobots), std::end(kRobots), [&](auto& r) { return r.name == name; });
  if (spec == std::end(kRobots)) throw std::invalid_argument("unknown robot " + name);
  ProblemSpec arm;
  arm.name = name, arm.urdf = urdf, arm.locked_joints = spec->locked;
  if (arm.urdf.empty()) arm.urdf = name == "iiwa" ? iiwa_urdf : robots_dir + "/" + spec->urdf;
  if (arm.urdf.empty() || !std::ifstream(arm.urdf).good()) {
    arm.missing = name == "iiwa" ? "no iiwa URDF (pybullet not importable in the venv; pass --iiwa-urdf PATH)"
                                 : "no URDF '" + arm.urdf + "' (pass --robots-dir)";
    return arm;
  }
  arm.robot = std::make_shared<kido::Robot>(kido::Robot::fromUrdfFile(arm.urdf, arm.locked_joints));
  const int n = arm.robot->nv();
  arm.q_ref = VectorXd::NullaryExpr(n, [](Eigen::Index j) { return j % 2 ? M_PI / 2 : 0.0; });
  arm.q_ref = arm.q_ref.cwiseMax(arm.robot->lowerPositionLimit()).cwiseMin(arm.robot->upperPositionLimit());
  arm.u_ref = arm.robot->gravityTorque(arm.q_ref);
  arm.w_q = arm.w_v = arm.w_q_terminal = arm.w_v_terminal = VectorXd::Ones(n);
  arm.w_u = 1e-3 * VectorXd::Ones(n);
  return arm;
}

J ProblemSpec::json() const {
  return J().add("name", name, "urdf", urdf, "locked_joints", locked_joints, "nq", robot->nq(), "nv",
                 robot->nv(), "joint_names", robot->jointNames(), "q_ref", q_ref, "u_ref", u_ref);
}

std::shared_ptr<kido::Problem> kidoProblem(const ProblemSpec& s, int num_stages) {
  const kido::Robot& r = *s.robot;
  auto p = std::make_shared<kido::Problem>(s.robot, 1.0, num_stages);
  for (const std::string& frame : s.contacts) p->addContact(frame, kido::ContactType::Point3D, s.q_contact);
  p->addRunningCost(std::make_shared<kido::ConfigurationCost>(r, s.w_q, s.q_ref));
  p->addTerminalCost(std::make_shared<kido::ConfigurationCost>(r, s.w_q_terminal, s.q_ref));
  p->addRunningCost(std::make_shared<kido::VelocityCost>(r, s.w_v));
  p->addTerminalCost(std::make_shared<kido::VelocityCost>(r, s.w_v_terminal));
  if (s.w_a.size()) p->addRunningCost(std::make_shared<kido::AccelerationCost>(r, s.w_a));
  p->addRunningCost(std::make_shared<kido::TorqueCost>(r, s.w_u, s.u_ref));
  for (const std::string& frame : s.contacts) {
    p->addRunningCost(std::make_shared<kido::ContactForceCost>(*p, frame, s.w_f, s.f_ref));
    p->setFrictionCoefficient(frame, s.mu);
  }
  if (!s.joint_limits) return p;
  p->addRunningConstraint(std::make_shared<kido::PositionLimits>(r));
  p->addRunningConstraint(std::make_shared<kido::VelocityLimits>(r));
  p->addRunningConstraint(std::make_shared<kido::TorqueLimits>(r));
  return p;
}

VectorXd Random::uniform(int size, double scale) {
  return VectorXd::NullaryExpr(size, [&] { return scale * unit(rng); });
}

VectorXd Random::configuration(const pinocchio::Model& m, double unbounded_scale) {
  VectorXd q(m.nq);
  for (int j = 0; j < m.nq; ++j) {
    const double lo = m.lowerPositionLimit[j], hi = m.upperPositionLimit[j];
    // hi - lo: pinocchio stores a free-flyer's missing limits as -/+ the largest double.
    q[j] = std::isfinite(hi - lo) ? lo + 0.5 * (unit(rng) + 1.0) * (hi - lo) : unbounded_scale * unit(rng);
  }
  return q;
}

std::vector<State> drawStates(const ProblemSpec& spec, int count, unsigned seed, double v_scale,
                              double margin) {
  const kido::Robot& robot = *spec.robot;
  Random random(seed);
  const VectorXd lo = robot.lowerPositionLimit().array() + margin,
                 hi = robot.upperPositionLimit().array() - margin;
  std::vector<State> states;
  for (int k = 0; k < count; ++k) {
    const VectorXd q = spec.contacts.empty()
                           ? VectorXd(random.uniform(robot.nv(), 1.0).cwiseMax(lo).cwiseMin(hi))
                           : spec.q_contact;
    states.push_back({q, random.uniform(robot.nv(), v_scale)});
  }
  return states;
}

KidoRunner::KidoRunner(const std::string& runner_name, std::shared_ptr<kido::Problem> problem,
                       const kido::SolverOptions& o)
    : problem_(std::move(problem)), solver_(problem_, o) {
  name = runner_name, tolerance = o.kkt_tolerance, threads = o.threads;
}

Solve KidoRunner::solve(const State& x) {
  problem_->setInitialState(x.q0, x.v0);
  solver_.initializeFromInitialState();
  Solve s;
  kido::SolverResult r;
  const auto start = Clock::now();
  try {
    r = solver_.solve();
  } catch (const std::exception& e) {
    s.threw = true, s.reason = e.what();
  }
  s.ms = msSince(start);
  s.iterations = r.iterations, s.cost = r.cost, s.stop = r.kkt_error, s.converged = r.converged();
  s.status = s.threw ? "exception" : kido::toString(r.status);
  if (!s.threw) s.reason = r.reason;
  for (const kido::IterationStats& i : r.history) s.history.push_back({i.kkt_error, i.cost, i.time_ms});
  s.initial_cost = s.history.empty() ? r.cost : s.history.front().cost;
  s.healthy = r.status != kido::SolverStatus::NumericalFailure;
  const kido::Solution& sol = solver_.solution();
  for (const auto* xs : {&sol.q, &sol.v, &sol.a, &sol.u})
    for (const VectorXd& v : *xs) s.healthy = s.healthy && v.allFinite();
  if (r.barrier > 0) s.extra["barrier"] = r.barrier, s.extra["reported_violation"] = r.max_violation;
  return s;
}

double KidoRunner::cost(const kido::Solution& trajectory) {
  problem_->setInitialState(trajectory.q.front(), trajectory.v.front());
  solver_.setInitialGuess(trajectory);
  solver_.evaluate();
  return solver_.cost();
}

Floor::Floor(const pinocchio::Model& m, unsigned seed) : model(m), data(m) {
  Random random(seed);
  for (int k = 0; k < 64; ++k) {  // q uniform within the limits (unit quaternions), v and a in [-10, 10]
    q.push_back(random.configuration(m, 1)), v.push_back(random.uniform(m.nv, 10));
    a.push_back(random.uniform(m.nv, 10)), pinocchio::normalize(m, q.back());
  }
  // Entries outside the kinematic tree's sparsity are never written by the derivatives (toolchain.md).
  data.dtau_dq.setZero(), data.dtau_dv.setZero(), data.M.setZero();
}

void Floor::sample(int batches, int calls) {
  auto time = [&](auto call) {  // us per call, over `calls` calls on successive states
    const auto start = Clock::now();
    for (int k = 0; k < calls; ++k) call((next + k) % q.size());
    return 1e3 * msSince(start) / calls;
  };
  for (int b = 0; b < batches; ++b, next += calls) {
    rnea_us.push_back(
        time([&](std::size_t i) { sink += pinocchio::rnea(model, data, q[i], v[i], a[i])[0]; }));
    derivatives_us.push_back(time([&](std::size_t i) {
      pinocchio::computeRNEADerivatives(model, data, q[i], v[i], a[i]);
      sink += data.dtau_dq(0, 0);
    }));
  }
  if (!std::isfinite(sink)) rnea_us.back() = NAN;
}

Replay replay(const pinocchio::Model& model, const kido::Solution& s, double kkt) {
  pinocchio::Data data(model);
  const double dt = 1.0 / s.numStages();
  auto step = [&](const VectorXd& q, const VectorXd& v, const VectorXd& u, VectorXd& q_next,
                  VectorXd& v_next) {
    const VectorXd a = pinocchio::aba(model, data, q, v, u);
    q_next = pinocchio::integrate(model, q, (dt * v).eval());  // q_next may be q, v_next may be v
    v_next = v + dt * a;
  };
  auto distance = [](const VectorXd& q, const VectorXd& v, const VectorXd& q_to, const VectorXd& v_to) {
    const double d = std::max((q - q_to).lpNorm<Eigen::Infinity>(), (v - v_to).lpNorm<Eigen::Infinity>());
    return std::isfinite(d) ? d : INFINITY;
  };
  Replay r;
  VectorXd q = s.q.front(), v = s.v.front(), q1, v1;
  for (int i = 0; i < s.numStages(); ++i) {
    step(q, v, s.u[i], q, v);
    r.rollout = std::max(r.rollout, distance(q, v, s.q[i + 1], s.v[i + 1]));
    step(s.q[i], s.v[i], s.u[i], q1, v1);
    const double defect = distance(q1, v1, s.q[i + 1], s.v[i + 1]);
    pinocchio::computeMinverse(model, data, s.q[i]);                               // the upper triangle
    const double norm = data.Minv.selfadjointView<Eigen::Upper>().operatorNorm();  // max |eigenvalue|
    r.one_step = std::max(r.one_step, defect);
    r.ratio = std::max(r.ratio, defect / ((1.0 + norm) * kkt + 1e-12));
  }
  return r;
}

double outside(const std::vector<VectorXd>& ys, std::size_t count, const VectorXd& lower,
               const VectorXd& upper) {
  double worst = 0;
  for (std::size_t i = 0; i < std::min(count, ys.size()); ++i)
    worst = std::max({worst, (ys[i] - upper).maxCoeff(), (lower - ys[i]).maxCoeff()});
  return std::isfinite(worst) ? worst : INFINITY;
}

kido::Solution commonTrajectory(const ProblemSpec& arm, const VectorXd& q0, int num_stages, unsigned seed) {
  const pinocchio::Model& model = arm.robot->model();
  pinocchio::Data data(model);
  Random random(seed);
  kido::Solution sol(model.nq, model.nv, num_stages);
  for (int i = 0; i <= num_stages; ++i) {
    sol.q[i] = q0 + (static_cast<double>(i) / num_stages) * (arm.q_ref - q0);
    sol.v[i] = random.uniform(model.nv, 2.0);
    if (i == num_stages) break;
    sol.a[i] = random.uniform(model.nv, 5.0);
    sol.u[i] = pinocchio::rnea(model, data, sol.q[i], sol.v[i], sol.a[i]);
  }
  return sol;
}

}  // namespace bench
