// The solver end to end: dynamic consistency of the solution, thread independence, full Newton steps from
// the paper's Fig. 2 random initial states, warm start, input validation and status reporting.

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <limits>
#include <set>

#include "kido/ocp/constraint.hpp"
#include "kido/ocp/legged_costs.hpp"
#include "kido/robot/contact_kinematics.hpp"
#include "kido/solver/stage_kkt.hpp"
#include "test_common.hpp"

namespace {

using namespace kido_test;
using kido::Solver;
using kido::SolverOptions;
using kido::SolverResult;
using kido::SolverStatus;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// --- (a) dynamic consistency -----------------------------------------------------------------------

// Simulating the solution's torques with forward dynamics (ABA) and the same forward-Euler scheme must
// reproduce the solution's states. Error model: write the solution as x_{i+1} = F_i(x_i) + d_i, where F_i
// is the simulator's step with torque u_i and d_i its defect, which is made of the residuals of (2) and (4):
//   d_i = (−r_q,i, −r_v,i + Δτ M_i⁻¹ (ID_i − u_i)),  so |d_i| ≤ (1 + ‖M_i⁻¹‖) · KKT error.
// The simulation x̂ starts at x_0 = (q̄, v̄) up to the residual of (3), so to first order
//   e_k = x̂_k − x_k = −Σ_{i<k} Φ_{k−1}⋯Φ_{i+1} d_i  (− Φ_{k−1}⋯Φ_0 e_0),   Φ_i = ∂F_i/∂x,
// and |e_k| ≤ b_k := Σ_i ‖Φ_{k−1}⋯Φ_{i+1}‖ |d_i|. We assert |e_k| ≤ 2 b_k + 1e-12 (factor 2 for the
// second-order terms and round-off) and that the bound itself is small (≤ 1e-6), i.e. the KKT error of
// 1e-10 is enough to make the trajectory dynamically consistent to the brief's 1e-6.
TEST(Solver, SolutionIsDynamicallyConsistent) {
  const auto robot = panda();
  const int n = robot->nv();
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity());
  SolverOptions options;
  options.kkt_tolerance = 1e-10;
  Solver solver(problem, options);
  const SolverResult result = solver.solve();
  ASSERT_TRUE(result.converged()) << result.reason;
  ASSERT_LE(result.kkt_error, 1e-10);

  const kido::Solution& s = solver.solution();
  const int N = problem->numStages();
  const double dt = problem->timeStep();
  // Simulation.
  std::vector<Vector> q_sim(N + 1), v_sim(N + 1);
  q_sim[0] = problem->initialConfiguration();
  v_sim[0] = problem->initialVelocity();
  for (int i = 0; i < N; ++i) {
    const Vector a = robot->forwardDynamics(q_sim[i], v_sim[i], s.u[i]);
    q_sim[i + 1] = integrate(*robot, q_sim[i], dt * v_sim[i]);
    v_sim[i + 1] = v_sim[i] + dt * a;
  }
  // Defects d_i and step Jacobians Φ_i (from the solver's ID derivatives at the solution).
  std::vector<Vector> defect(N);
  std::vector<Matrix> Phi(N);
  const Matrix I = Matrix::Identity(n, n);
  for (int i = 0; i < N; ++i) {
    const Vector a_fd = robot->forwardDynamics(s.q[i], s.v[i], s.u[i]);
    defect[i].resize(2 * n);
    defect[i] << s.q[i + 1] - integrate(*robot, s.q[i], dt * s.v[i]), s.v[i + 1] - s.v[i] - dt * a_fd;
    const Matrix& dID = solver.stageData(i).dID;
    const Eigen::LLT<Matrix> M(dID.rightCols(n));
    Phi[i].resize(2 * n, 2 * n);
    Phi[i] << I, dt * I, -dt * M.solve(dID.leftCols(n)), I - dt * M.solve(dID.middleCols(n, n));
  }
  double max_error = 0, max_bound = 0, max_defect = 0;
  Vector e0(2 * n);
  e0 << subtract(*robot, q_sim[0], s.q[0]), v_sim[0] - s.v[0];
  for (int k = 0; k <= N; ++k) {
    // b_k, including the initial-state residual propagated by Φ_{k−1}⋯Φ_0.
    double bound = 0;
    Matrix G = Matrix::Identity(2 * n, 2 * n);  // Φ_{k−1}⋯Φ_{i+1}
    for (int i = k - 1; i >= 0; --i) {
      bound += G.operatorNorm() * defect[i].norm();
      G = G * Phi[i];
    }
    bound += G.operatorNorm() * e0.norm();
    const double error = std::hypot(subtract(*robot, q_sim[k], s.q[k]).norm(), (v_sim[k] - s.v[k]).norm());
    EXPECT_LE(error, 2 * bound + 1e-12) << "stage " << k;
    max_error = std::max(max_error, error);
    max_bound = std::max(max_bound, bound);
    if (k < N) max_defect = std::max(max_defect, defect[k].norm());
  }
  std::printf(
      "[dynamic consistency] KKT %.2e, max defect %.2e, max simulation error %.2e, first-order bound %.2e\n",
      result.kkt_error, max_defect, max_error, max_bound);
  EXPECT_LE(max_bound, 1e-6);
  EXPECT_LE(max_error, 1e-6);
}

// --- (b) threads ------------------------------------------------------------------------------------

TEST(Solver, OneAndTwoThreadsGiveIdenticalIterates) {
  for (bool line_search : {true, false}) {
    SCOPED_TRACE(line_search ? "line search" : "full steps");
    auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity());
    SolverOptions o1, o2;
    o1.line_search = o2.line_search = line_search;
    o1.kkt_tolerance = o2.kkt_tolerance = 1e-10;
    o1.threads = 1;
    o2.threads = 2;
    Solver s1(problem, o1), s2(problem, o2);
    const SolverResult r1 = s1.solve(), r2 = s2.solve();
    ASSERT_TRUE(r1.converged());
    ASSERT_TRUE(r2.converged());
    ASSERT_EQ(r1.history.size(), r2.history.size());
    for (std::size_t k = 0; k < r1.history.size(); ++k) {
      EXPECT_NEAR(r1.history[k].kkt_error, r2.history[k].kkt_error, 1e-12 * r1.history[k].kkt_error) << k;
      EXPECT_NEAR(r1.history[k].cost, r2.history[k].cost, 1e-12 * r1.history[k].cost) << k;
      EXPECT_EQ(r1.history[k].step_size, r2.history[k].step_size) << k;
    }
    const kido::Solution &a = s1.solution(), &b = s2.solution();
    for (int i = 0; i <= problem->numStages(); ++i) {
      EXPECT_MATRIX_NEAR(a.q[i], b.q[i], 1e-12);
      EXPECT_MATRIX_NEAR(a.v[i], b.v[i], 1e-12);
      EXPECT_MATRIX_NEAR(a.lambda[i], b.lambda[i], 1e-12);
      EXPECT_MATRIX_NEAR(a.gamma[i], b.gamma[i], 1e-12);
      if (i == problem->numStages()) break;
      EXPECT_MATRIX_NEAR(a.a[i], b.a[i], 1e-12);
      EXPECT_MATRIX_NEAR(a.u[i], b.u[i], 1e-12);
      EXPECT_MATRIX_NEAR(a.beta[i], b.beta[i], 1e-12);
    }
  }
}

// --- (c) full Newton steps from the paper's Fig. 2 random initial states ------------------------------

// The paper (Sec. IV-C, KUKA iiwa14): with full Newton steps and no regularisation, "IDRR reduced the KKT
// error at each iteration in all cases". Here: the Panda arm (the same 7-DOF reaching problem), 20 trials,
// q̄ uniform in [-1, 1] (clipped into the joint limits), v̄ uniform in [-10, 10], trajectory initialised at
// (q̄, v̄), Gauss-Newton Hessian, max_iterations = 300 (the library default). Solved once, checked by two
// tests.
struct FullNewtonTrial {
  SolverResult result;
  std::vector<int> increases;  ///< iterations k with KKT_k >= KKT_{k-1}
};

const std::vector<FullNewtonTrial>& fullNewtonTrials() {
  static const std::vector<FullNewtonTrial> trials = [] {
    const auto robot = panda();
    const int n = robot->nv();
    Rng rng(20210530);
    std::vector<FullNewtonTrial> out;
    std::printf(
        "[full Newton] trial  status          iterations  final KKT  KKT increases (iteration: ratio)\n");
    for (int trial = 0; trial < 20; ++trial) {
      const Vector q0 =
          uniform(rng, n, -1, 1).cwiseMax(robot->lowerPositionLimit()).cwiseMin(robot->upperPositionLimit());
      const Vector v0 = uniform(rng, n, -10, 10);
      auto problem = makeArmReachingProblem(q0, v0);
      SolverOptions options;
      options.line_search = false;
      options.switch_to_exact_hessian = false;  // the paper's method: Gauss-Newton throughout
      options.kkt_tolerance = 1e-8;
      options.max_iterations = 300;
      Solver solver(problem, options);  // trajectory initialised at (q̄, v̄), multipliers 0
      FullNewtonTrial t{solver.solve(), {}};
      const auto& h = t.result.history;
      std::printf("[full Newton] %5d  %-15s %10d  %9.2e ", trial, kido::toString(t.result.status),
                  t.result.iterations, t.result.kkt_error);
      for (std::size_t k = 1; k < h.size(); ++k) {
        if (h[k].kkt_error < h[k - 1].kkt_error) continue;
        t.increases.push_back(static_cast<int>(k));
        std::printf(" %zu: %.2f", k, h[k].kkt_error / h[k - 1].kkt_error);
      }
      std::printf("\n");
      out.push_back(std::move(t));
    }
    return out;
  }();
  return trials;
}

TEST(Solver, FullNewtonStepsFromRandomInitialStatesConverge) {
  int converged = 0, max_iterations = 0;
  for (std::size_t trial = 0; trial < fullNewtonTrials().size(); ++trial) {
    const SolverResult& r = fullNewtonTrials()[trial].result;
    EXPECT_TRUE(r.converged()) << "trial " << trial << ": " << r.reason;
    EXPECT_LE(r.kkt_error, 1e-8) << "trial " << trial;
    converged += r.converged();
    max_iterations = std::max(max_iterations, r.iterations);
  }
  std::printf("[full Newton] %d of 20 trials converged to KKT <= 1e-8, at most %d iterations\n", converged,
              max_iterations);
}

// The paper's claim, checked trial by trial. It does NOT hold for every trial on the Panda with the
// Gauss-Newton Hessian: trials 7 and 18 of this seed see the KKT error rise at some iterations before it
// converges (tests/python/test_solver.py finds the same with numpy's seeds, trial 10). Every other trial
// must decrease strictly, and the two counterexamples must still be counterexamples: if the solver changes
// so that the claim holds everywhere, this test fails and the documented exception must be revisited.
TEST(Solver, FullNewtonStepsDecreaseTheKKTErrorAtEveryIteration) {
  const std::set<std::size_t> counterexamples = {7, 18};
  int increases = 0;
  for (std::size_t trial = 0; trial < fullNewtonTrials().size(); ++trial) {
    const auto& t = fullNewtonTrials()[trial];
    if (counterexamples.count(trial)) {
      EXPECT_FALSE(t.increases.empty())
          << "trial " << trial << " now decreases monotonically: update the test";
    } else {
      for (int k : t.increases)
        ADD_FAILURE() << "trial " << trial << ": KKT error went from " << t.result.history[k - 1].kkt_error
                      << " to " << t.result.history[k].kkt_error << " at iteration " << k;
    }
    increases += static_cast<int>(t.increases.size());
  }
  std::printf("[full Newton] %d KKT increases, in trials {7, 18} of 20\n", increases);
}

// --- (d) warm start and initial guesses --------------------------------------------------------------

TEST(Solver, WarmStartFromTheSolutionTakesNoIteration) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity());
  Solver solver(problem);
  const SolverResult first = solver.solve();
  ASSERT_TRUE(first.converged());
  ASSERT_GT(first.iterations, 0);
  const kido::Solution solution = solver.solution();
  const SolverResult again = solver.solve();
  EXPECT_TRUE(again.converged());
  EXPECT_EQ(again.iterations, 0);
  EXPECT_EQ(again.history.size(), 1u);
  EXPECT_EQ(again.kkt_error, first.kkt_error);
  // The same through setInitialGuess on a fresh solver.
  Solver fresh(problem);
  fresh.setInitialGuess(solution);
  const SolverResult warm = fresh.solve();
  EXPECT_TRUE(warm.converged());
  EXPECT_EQ(warm.iterations, 0);
  EXPECT_NEAR(warm.kkt_error, first.kkt_error, 1e-12);
}

TEST(Solver, InitialGuessIsValidated) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 5);
  Solver solver(problem);
  const kido::Solution good = solver.solution();
  const kido::Solution before = solver.solution();
  auto expectRejected = [&](const std::function<void(kido::Solution&)>& spoil, const std::string& needle) {
    kido::Solution bad = good;
    spoil(bad);
    EXPECT_TRUE(throwsInvalidArgument([&] { solver.setInitialGuess(bad); }, needle));
  };
  expectRejected([](kido::Solution& s) { s.q.pop_back(); }, "q has 5 stages, expected 6");
  expectRejected([](kido::Solution& s) { s.a.push_back(s.a[0]); }, "a has 6 stages");
  expectRejected([](kido::Solution& s) { s.v[2].resize(3); }, "v[2]");
  expectRejected([](kido::Solution& s) { s.q[1].resize(9); }, "q[1]");
  expectRejected([](kido::Solution& s) { s.u[0][3] = kNaN; }, "u[0]: contains NaN");
  expectRejected([](kido::Solution& s) { s.q[5][0] = INFINITY; }, "q[5]: contains NaN");
  expectRejected([](kido::Solution& s) { s.beta[4][6] = kNaN; }, "beta[4]");
  expectRejected([](kido::Solution& s) { s.lambda.clear(); }, "lambda");
  expectRejected([](kido::Solution& s) { s.gamma[0][0] = kNaN; }, "gamma[0]");
  // A rejected guess leaves the iterate untouched.
  for (int i = 0; i <= 5; ++i) EXPECT_EQ(solver.solution().q[i], before.q[i]);
  EXPECT_NO_THROW(solver.setInitialGuess(good));
}

// Costs added and initial states changed after the solver was built are picked up by the next solve().
TEST(Solver, ProblemChangesAfterConstructionAreUsed) {
  const auto robot = panda();
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 20);
  SolverOptions options;
  options.kkt_tolerance = 1e-10;
  Solver solver(problem, options);
  ASSERT_TRUE(solver.solve().converged());
  const double cost_before = solver.cost();

  kido::RobotData data = robot->createData();
  robot->framesForwardKinematics(data, Vector::Constant(7, 0.3).cwiseMin(robot->upperPositionLimit()));
  problem->addRunningCost(
      std::make_shared<kido::FramePositionCost>(*robot, pandaHand(), Vector::Constant(3, 50.0),
                                                data.pin.oMf[robot->frameId(pandaHand())].translation()));
  problem->setInitialState(Vector::Constant(7, -0.2).cwiseMax(robot->lowerPositionLimit()),
                           Vector::Constant(7, 1.0));
  const SolverResult warm = solver.solve();
  ASSERT_TRUE(warm.converged()) << warm.reason;
  EXPECT_GT(warm.iterations, 0);
  EXPECT_NE(solver.cost(), cost_before);

  Solver fresh(problem, options);
  const SolverResult cold = fresh.solve();
  ASSERT_TRUE(cold.converged()) << cold.reason;
  EXPECT_NEAR(solver.cost(), fresh.cost(), 1e-9 * fresh.cost());
  for (int i = 0; i <= problem->numStages(); ++i) {
    EXPECT_MATRIX_NEAR(solver.solution().q[i], fresh.solution().q[i], 1e-8);
    EXPECT_MATRIX_NEAR(solver.solution().v[i], fresh.solution().v[i], 1e-8);
    if (i < problem->numStages()) {
      EXPECT_MATRIX_NEAR(solver.solution().u[i], fresh.solution().u[i], 1e-7);
    }
  }
  EXPECT_MATRIX_NEAR(solver.solution().q[0], problem->initialConfiguration(), 1e-12);
}

// --- (e) input validation ----------------------------------------------------------------------------

TEST(Validation, Problem) {
  const auto robot = panda();
  const int n = robot->nv();
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(robot, 1.0, 0); }, "N must be >= 1, got 0"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(robot, 1.0, -3); }, "N must be >= 1"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(robot, 0.0, 10); },
                                    "horizon T must be a finite positive"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(robot, -1.0, 10); }, "horizon T"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(robot, kNaN, 10); }, "horizon T"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(robot, INFINITY, 10); }, "horizon T"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(nullptr, 1.0, 10); }, "robot is null"));

  kido::Problem problem(robot, 1.0, 10);
  const Vector q = Vector::Zero(n), v = Vector::Zero(n);
  EXPECT_TRUE(
      throwsInvalidArgument([&] { problem.setInitialState(Vector::Zero(n + 2), v); },
                            "initial configuration q0: expected a configuration of size nq = 7, got size 9"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.setInitialState(q, Vector::Zero(3)); },
                                    "initial velocity v0: expected a vector of size nv = 7, got size 3"));
  Vector q_nan = q;
  q_nan[2] = kNaN;
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.setInitialState(q_nan, v); },
                                    "initial configuration q0: contains NaN"));
  Vector v_inf = v;
  v_inf[0] = -INFINITY;
  EXPECT_TRUE(
      throwsInvalidArgument([&] { problem.setInitialState(q, v_inf); }, "initial velocity v0: contains NaN"));

  const Vector ones = Vector::Ones(n);
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { problem.addTerminalCost(std::make_shared<kido::TorqueCost>(*robot, ones)); },
      "TorqueCost depends on a, u or f"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { problem.addTerminalCost(std::make_shared<kido::AccelerationCost>(*robot, ones)); },
      "AccelerationCost"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { problem.addRunningCost(std::make_shared<kido::VelocityCost>(*robot, ones), 10); },
      "stage 10 out of range"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { problem.addRunningCost(std::make_shared<kido::VelocityCost>(*robot, ones), -1); },
      "out of range"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.addRunningCost(nullptr); }, "cost is null"));
  const auto other = continuousChain();
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { problem.addRunningCost(std::make_shared<kido::TorqueCost>(*other, Vector::Ones(other->nv()))); },
      "built for a robot of another size"));
  EXPECT_TRUE(problem.terminalCosts().empty());
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(problem.runningCosts(i).empty());
}

TEST(Validation, Costs) {
  const auto robot = panda();
  const int n = robot->nv();
  const Vector ones = Vector::Ones(n), q = Vector::Zero(n);
  Vector negative = ones, nan = ones;
  negative[3] = -1e-3;
  nan[6] = kNaN;
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::ConfigurationCost(*robot, Vector::Ones(n - 1), q); },
                                    "ConfigurationCost weight: expected size 7, got size 6"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::ConfigurationCost(*robot, negative, q); },
                                    "ConfigurationCost weight: entries must be >= 0"));
  EXPECT_TRUE(
      throwsInvalidArgument([&] { (void)kido::ConfigurationCost(*robot, nan, q); }, "weight: contains NaN"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::ConfigurationCost(*robot, ones, Vector::Zero(3)); },
                                    "ConfigurationCost reference"));
  EXPECT_TRUE(
      throwsInvalidArgument([&] { (void)kido::VelocityCost(*robot, negative); }, "VelocityCost weight"));
  EXPECT_TRUE(
      throwsInvalidArgument([&] { (void)kido::AccelerationCost(*robot, nan); }, "AccelerationCost weight"));
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::TorqueCost(*robot, Vector::Ones(n + 1)); },
                                    "TorqueCost weight"));
  EXPECT_TRUE(
      throwsInvalidArgument([&] { (void)kido::TorqueCost(*robot, ones, nan); }, "TorqueCost reference"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { (void)kido::FramePositionCost(*robot, "no_such_frame", Vector::Ones(3), Vector::Zero(3)); },
      "unknown frame 'no_such_frame'"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { (void)kido::FramePositionCost(*robot, pandaHand(), Vector::Ones(6), Vector::Zero(3)); },
      "FramePositionCost weight: expected size 3"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { (void)kido::FramePositionCost(*robot, pandaHand(), Vector::Ones(3), Vector::Zero(2)); },
      "reference"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { (void)kido::FramePlacementCost(*robot, "nowhere", Vector::Ones(6), pinocchio::SE3::Identity()); },
      "unknown frame 'nowhere'"));
  pinocchio::SE3 bad = pinocchio::SE3::Identity();
  bad.translation()[1] = kNaN;
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { (void)kido::FramePlacementCost(*robot, pandaHand(), Vector::Ones(6), bad); },
      "FramePlacementCost reference: contains NaN"));
  // setWeight on an existing cost validates too, and keeps the old weight on failure.
  kido::VelocityCost cost(*robot, ones);
  EXPECT_TRUE(throwsInvalidArgument([&] { cost.setWeight(negative); }, "entries must be >= 0"));
  EXPECT_EQ(cost.weight(), ones);
}

TEST(Validation, Robot) {
  EXPECT_TRUE(throwsInvalidArgument([] { kido::Robot::fromUrdfFile("/nonexistent/robot.urdf"); },
                                    "cannot open URDF file '/nonexistent/robot.urdf'"));
  EXPECT_TRUE(throwsInvalidArgument([] { kido::Robot::fromUrdfString("<robot name='x'><link name='a'>"); },
                                    "cannot parse URDF string"));
  EXPECT_TRUE(
      throwsInvalidArgument([] { kido::Robot::fromUrdfString("not xml at all"); }, "cannot parse URDF"));
  EXPECT_TRUE(throwsInvalidArgument([] { kido::Robot::fromUrdfFile(pandaUrdfPath(), {"panda_joint99"}); },
                                    "cannot lock joint 'panda_joint99'"));
  EXPECT_TRUE(throwsInvalidArgument(
      [] { kido::Robot::fromUrdfFile(pandaUrdfPath(), {"panda_finger_joint1"}, Vector::Zero(3)); },
      "locked-joint configuration"));
  // A robot without joints has nothing to control.
  EXPECT_TRUE(throwsInvalidArgument(
      [] { kido::Robot::fromUrdfString("<robot name='rock'><link name='base'/></robot>"); }, "no joints"));
  // Locked joints are really removed, and the lock configuration is used.
  const auto full = kido::Robot::fromUrdfFile(pandaUrdfPath());
  EXPECT_EQ(full.nv(), 9);
  EXPECT_EQ(panda()->nv(), 7);
  EXPECT_EQ(panda()->nq(), 7);
  EXPECT_TRUE(
      throwsInvalidArgument([] { panda()->frameId("panda_link42"); }, "unknown frame 'panda_link42'"));
}

// A free body (a URDF "floating" joint, nothing actuated, no contact): the passive-joint equality leaves it
// in free fall, which the solver must reproduce: v_N = v_0 + T g along the world's z axis (identity
// attitude).
TEST(FloatingBase, FreeBodyFallsFreely) {
  const std::string floating_base = R"(<robot name="floater">
    <link name="world"/>
    <link name="body"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
    <joint name="base" type="floating"><parent link="world"/><child link="body"/></joint>
  </robot>)";
  const auto robot = std::make_shared<kido::Robot>(kido::Robot::fromUrdfString(floating_base));
  ASSERT_EQ(robot->nv(), 6);
  EXPECT_FALSE(robot->hasEuclideanTangent());
  auto problem = std::make_shared<kido::Problem>(robot, 1.0, 10);
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, Vector::Ones(6)));
  problem->setInitialState(robot->neutralConfiguration(), Vector::Zero(6));
  Solver solver(problem);
  const kido::SolverResult result = solver.solve();
  ASSERT_TRUE(result.converged()) << result.reason;
  Vector expected = Vector::Zero(6);
  expected[2] = -9.81;
  EXPECT_LT((solver.solution().v.back() - expected).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(Validation, SolverOptions) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 4);
  auto expectRejected = [&](const std::function<void(SolverOptions&)>& spoil, const std::string& needle) {
    SolverOptions o;
    spoil(o);
    EXPECT_TRUE(throwsInvalidArgument([&] { o.check(); }, needle));
    EXPECT_TRUE(throwsInvalidArgument([&] { Solver s(problem, o); }, needle));
    // Options changed after construction are checked by solve().
    Solver s(problem);
    spoil(s.options());
    EXPECT_TRUE(throwsInvalidArgument([&] { s.solve(); }, needle));
  };
  expectRejected([](SolverOptions& o) { o.max_iterations = -1; }, "max_iterations must be >= 0");
  expectRejected([](SolverOptions& o) { o.kkt_tolerance = 0; }, "kkt_tolerance");
  expectRejected([](SolverOptions& o) { o.kkt_tolerance = -1e-8; }, "kkt_tolerance");
  expectRejected([](SolverOptions& o) { o.kkt_tolerance = kNaN; }, "kkt_tolerance");
  expectRejected([](SolverOptions& o) { o.kkt_tolerance = INFINITY; }, "kkt_tolerance");
  expectRejected([](SolverOptions& o) { o.threads = 0; }, "threads must be >= 1");
  expectRejected([](SolverOptions& o) { o.armijo = 0; }, "armijo");
  expectRejected([](SolverOptions& o) { o.armijo = 0.5; }, "armijo");
  expectRejected([](SolverOptions& o) { o.armijo = kNaN; }, "armijo");
  expectRejected([](SolverOptions& o) { o.backtracking = 1; }, "backtracking");
  expectRejected([](SolverOptions& o) { o.backtracking = 0; }, "backtracking");
  expectRejected([](SolverOptions& o) { o.backtracking = kNaN; }, "backtracking");
  expectRejected([](SolverOptions& o) { o.min_step = 0; }, "min_step");
  expectRejected([](SolverOptions& o) { o.min_step = 1; }, "min_step");
  expectRejected([](SolverOptions& o) { o.min_step = kNaN; }, "min_step");
  EXPECT_TRUE(throwsInvalidArgument([] { Solver s(nullptr); }, "problem is null"));
  EXPECT_NO_THROW(SolverOptions().check());
}

// --- (f) status reporting ------------------------------------------------------------------------------

// Without any cost on a or u, Q_ww = H_aa + M H_uu M + Δτ² P_vv reduces to Δτ² P_vv. With only configuration
// costs P_vv of the terminal stage is 0, so Q_ww = 0 at stage N−1: the Riccati recursion must report it.
TEST(Status, SingularQwwIsANumericalFailure) {
  const auto robot = panda();
  const int n = robot->nv();
  auto problem = std::make_shared<kido::Problem>(robot, 1.0, 10);
  problem->addRunningCost(
      std::make_shared<kido::ConfigurationCost>(*robot, Vector::Ones(n), Vector::Zero(n)));
  problem->addTerminalCost(
      std::make_shared<kido::ConfigurationCost>(*robot, Vector::Ones(n), Vector::Zero(n)));
  problem->setInitialState(exampleInitialConfiguration(), exampleInitialVelocity());
  Solver solver(problem);
  const SolverResult result = solver.solve();
  EXPECT_EQ(result.status, SolverStatus::NumericalFailure);
  EXPECT_STREQ(kido::toString(result.status), "numerical_failure");
  EXPECT_NE(result.reason.find("Q_ww is not positive definite at stage 9"), std::string::npos)
      << result.reason;
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(solver.reason(), result.reason);
  EXPECT_FALSE(solver.computeDirection());
}

// With a velocity cost but still no cost on a or u, Q_ww = Δτ² P_vv with P_vv ≻ 0 (the velocity weights
// reach P_vv at every stage), so the condensed problem is well posed and the solver converges.
TEST(Status, VelocityCostAloneMakesQwwPositiveDefinite) {
  const auto robot = panda();
  const int n = robot->nv();
  auto problem = std::make_shared<kido::Problem>(robot, 1.0, 10);
  problem->addRunningCost(
      std::make_shared<kido::ConfigurationCost>(*robot, Vector::Ones(n), Vector::Zero(n)));
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, Vector::Ones(n)));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, Vector::Ones(n)));
  problem->setInitialState(exampleInitialConfiguration(), exampleInitialVelocity());
  Solver solver(problem);
  const SolverResult result = solver.solve();
  EXPECT_TRUE(result.converged()) << toString(result.status) << ": " << result.reason;
}

// (3) fixes v_0 = v̄: a velocity bound that v̄ violates at stage 0 cannot hold, and the solver says so before
// iterating. The same bound from stage 1 on is feasible (a_0 is free, so v_1 can be anything) and converges.
TEST(Status, InitialStateOutsideAStageZeroBoundIsInfeasible) {
  const Vector v0 = exampleInitialVelocity();
  const int n = static_cast<int>(v0.size());
  const double bound = 0.5 * v0.cwiseAbs().maxCoeff();
  ASSERT_GT(bound, 0);
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), v0);
  const auto limits = std::make_shared<kido::VelocityLimits>(problem->robot(), Vector::Constant(n, -bound),
                                                             Vector::Constant(n, bound));
  problem->addRunningConstraint(limits);
  Solver solver(problem);
  const SolverResult result = solver.solve();
  EXPECT_EQ(result.status, SolverStatus::Infeasible);
  EXPECT_STREQ(kido::toString(result.status), "infeasible");
  EXPECT_FALSE(result.converged());
  EXPECT_EQ(result.iterations, 0);
  EXPECT_NE(result.reason.find("violates VelocityLimits at stage 0 by"), std::string::npos) << result.reason;
  EXPECT_EQ(solver.reason(), result.reason);

  auto later = makeArmReachingProblem(exampleInitialConfiguration(), v0);
  for (int i = 1; i < later->numStages(); ++i) later->addRunningConstraint(limits, i);
  Solver feasible(later);
  const SolverResult r = feasible.solve();
  ASSERT_TRUE(r.converged()) << toString(r.status) << ": " << r.reason;
  for (int i = 1; i < later->numStages(); ++i)
    EXPECT_LE(feasible.solution().v[i].cwiseAbs().maxCoeff(), bound + 1e-8) << "stage " << i;
}

// The Panda held at rest with its shoulder raised: every joint in a ±0.03 rad box and |v| <= 0.05 on every
// stage, but the shoulder's torque box only 30% of its gravity torque. No trajectory can satisfy all three
// (the arm must fall), which the interior point alone only finds out by line-search failure: the
// restoration phase minimises the violation and reports `infeasible`, naming a violated constraint, with a
// trajectory that satisfies the dynamics. With a torque box of 1.5x the gravity torque the same problem
// converges (heldArmProblem: test_common.hpp).
// Both line searches (the filter, the default, and the l1 merit) detect the infeasibility and solve the
// holdable variant.
class HeldArm : public ::testing::TestWithParam<kido::LineSearchMethod> {};

TEST_P(HeldArm, ThatCannotHoldItselfIsInfeasible) {
  const auto problem = heldArmProblem(0.3);
  kido::SolverOptions options;
  options.line_search_method = GetParam();
  Solver solver(problem, options);
  const SolverResult result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::Infeasible) << toString(result.status) << ": " << result.reason;
  EXPECT_GE(result.restorations, 1);
  EXPECT_NE(result.reason.find("locally infeasible"), std::string::npos) << result.reason;
  EXPECT_NE(result.reason.find("Limits stays violated on stages"), std::string::npos) << result.reason;
  EXPECT_GT(result.max_violation, 1e-3);
  EXPECT_TRUE(std::isfinite(result.cost) && std::isfinite(result.kkt_error));
  // The least-violating iterate satisfies the dynamics: (2)-(4) hold, only inequalities are violated.
  const kido::Solution& s = solver.solution();
  const auto& robot = problem->robot();
  kido::RobotData data = robot.createData();
  const double dt = problem->timeStep();
  for (int i = 0; i < problem->numStages(); ++i) {
    robot.rnea(data, s.q[i], s.v[i], s.a[i]);
    EXPECT_LE((data.pin.tau - s.u[i]).lpNorm<Eigen::Infinity>(), 1e-6) << "stage " << i;
    EXPECT_LE((s.v[i + 1] - s.v[i] - dt * s.a[i]).lpNorm<Eigen::Infinity>(), 1e-8) << "stage " << i;
  }
  EXPECT_LE((s.q[0] - problem->initialConfiguration()).lpNorm<Eigen::Infinity>(), 1e-8);
  bool history_has_restoration = false;
  for (const auto& row : result.history) history_has_restoration = history_has_restoration || row.restoration;
  EXPECT_TRUE(history_has_restoration);

  Solver holdable(heldArmProblem(1.5), options);
  const SolverResult r = holdable.solve();
  ASSERT_TRUE(r.converged()) << toString(r.status) << ": " << r.reason;
  EXPECT_LE(r.max_violation, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Status, HeldArm,
                         ::testing::Values(kido::LineSearchMethod::Filter, kido::LineSearchMethod::Merit),
                         [](const auto& info) { return std::string(kido::toString(info.param)); });

// The filter keeps the non-dominated pairs (θ, φ) only, rejects what they dominate, and stays within its
// capacity (it never allocates after construction).
TEST(Filter, KeepsTheNonDominatedPairsWithinItsCapacity) {
  kido::Filter filter(3);
  EXPECT_FALSE(filter.dominates(1.0, 1.0));
  filter.add(1.0, 5.0);
  filter.add(3.0, 2.0);
  EXPECT_TRUE(filter.dominates(1.0, 5.0));
  EXPECT_TRUE(filter.dominates(4.0, 2.5));
  EXPECT_FALSE(filter.dominates(0.5, 6.0));  // less violation
  EXPECT_FALSE(filter.dominates(2.0, 3.0));  // between the two corners
  EXPECT_FALSE(filter.dominates(4.0, 1.0));  // lower objective
  filter.add(0.5, 1.0);                      // dominates both entries: they go
  EXPECT_EQ(filter.size(), 1u);
  EXPECT_TRUE(filter.dominates(1.0, 5.0));
  filter.add(0.1, 9.0);
  filter.add(0.01, 20.0);
  filter.add(0.001, 30.0);  // full: the oldest, (0.5, 1), goes
  EXPECT_EQ(filter.size(), 3u);
  EXPECT_FALSE(filter.dominates(0.6, 2.0));
  filter.clear();
  EXPECT_FALSE(filter.dominates(1e9, 1e9));
}

// 0.5 |v - v̄|² whose residual is NaN where v_0 (joint 0) differs from v̄_0, or, with nan_at_start, where it
// equals it: a model that returns NaN away from (or at) the initial guess.
class NaNVelocityCost : public kido::CostTerm {
 public:
  NaNVelocityCost(int n, Vector reference, bool nan_at_start)
      : CostTerm("NaNVelocityCost", kido::StageVariable::v, n, Vector::Ones(n)),
        reference_(std::move(reference)),
        nan_at_start_(nan_at_start) {}

 protected:
  void residual(kido::CostData& data, const kido::Robot&, kido::RobotData&,
                const kido::StagePoint& x) const override {
    data.r = x.v - reference_;
    if ((x.v[0] == reference_[0]) == nan_at_start_) data.r[0] = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  Vector reference_;
  bool nan_at_start_;
};

// Every trial step leaves the region where the model is finite: the solve ends with numerical_failure, says
// where, and keeps the last finite iterate (a warm start stays usable), with and without line search.
TEST(Status, NonFiniteTrialsEndTheSolveOnTheLastFiniteIterate) {
  for (const bool line_search : {true, false}) {
    auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 10);
    const int n = problem->robot().nv();
    problem->addRunningCost(std::make_shared<NaNVelocityCost>(n, exampleInitialVelocity(), false));
    SolverOptions options;
    options.line_search = line_search;
    Solver solver(problem, options);
    const kido::Solution start = solver.solution();
    const SolverResult result = solver.solve();
    EXPECT_EQ(result.status, SolverStatus::NumericalFailure) << toString(result.status);
    EXPECT_NE(result.reason.find("a trial step: stage 1 has a non-finite cost"), std::string::npos)
        << result.reason;
    EXPECT_NE(result.reason.find("the last finite iterate is kept"), std::string::npos) << result.reason;
    EXPECT_TRUE(std::isfinite(result.cost) && std::isfinite(result.kkt_error));
    for (int i = 0; i <= problem->numStages(); ++i) {
      EXPECT_EQ(solver.solution().q[i], start.q[i]) << "stage " << i;
      EXPECT_EQ(solver.solution().v[i], start.v[i]) << "stage " << i;
    }
  }
}

// A model that is NaN at the initial guess itself: numerical_failure at iteration 0, naming the stage.
TEST(Status, NonFiniteInitialIterateIsANumericalFailure) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 10);
  const int n = problem->robot().nv();
  problem->addRunningCost(std::make_shared<NaNVelocityCost>(n, exampleInitialVelocity(), true));
  Solver solver(problem);
  const SolverResult result = solver.solve();
  EXPECT_EQ(result.status, SolverStatus::NumericalFailure);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_NE(result.reason.find("the iterate: stage 0 has a non-finite cost"), std::string::npos)
      << result.reason;
}

TEST(Status, MaxIterations) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity());
  for (int max_iterations : {0, 1, 2}) {
    SolverOptions options;
    options.max_iterations = max_iterations;
    Solver solver(problem, options);
    const SolverResult result = solver.solve();
    EXPECT_EQ(result.status, SolverStatus::MaxIterations);
    EXPECT_FALSE(result.converged());
    EXPECT_EQ(result.iterations, max_iterations);
    EXPECT_EQ(result.history.size(), static_cast<std::size_t>(max_iterations + 1));
    EXPECT_EQ(result.reason, "maximum number of iterations reached");
    EXPECT_EQ(result.kkt_error, result.history.back().kkt_error);
    EXPECT_GT(result.kkt_error, options.kkt_tolerance);
  }
}

TEST(Status, ConvergedResultIsConsistent) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity());
  Solver solver(problem);
  const SolverResult result = solver.solve();
  ASSERT_TRUE(result.converged());
  EXPECT_STREQ(kido::toString(result.status), "converged");
  EXPECT_EQ(result.history.size(), static_cast<std::size_t>(result.iterations + 1));
  EXPECT_EQ(result.kkt_error, result.history.back().kkt_error);
  EXPECT_LE(result.kkt_error, solver.options().kkt_tolerance);
  EXPECT_EQ(result.cost, solver.cost());
  EXPECT_NEAR(result.kkt_error, std::hypot(result.primal_residual, result.dual_residual), 1e-15);
  for (std::size_t k = 0; k + 1 < result.history.size(); ++k) {
    EXPECT_GT(result.history[k].step_size, 0.0);
    EXPECT_LE(result.history[k].step_size, 1.0);
    EXPECT_LE(result.history[k].time_ms, result.history[k + 1].time_ms);
  }
  EXPECT_EQ(result.history.back().step_size, 0.0);
  EXPECT_LE(result.history.back().time_ms, result.solve_time_ms);
  // The torque feedback gain at the solution is [ID_q, ID_v] + M K (19).
  const Matrix Ku = solver.torqueFeedbackGain();
  const int n = problem->robot().nv();
  const Matrix& dID = solver.stageData(0).dID;
  EXPECT_MATRIX_NEAR(Ku, Matrix(dID.leftCols(2 * n) + dID.rightCols(n) * solver.accelerationFeedbackGain()),
                     1e-12);
}

// --- (g) inputs found by fuzzing the Python API (tests/python/test_fuzz_api.py) ---------------------------

TEST(Validation, StageIndicesAreChecked) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 4);
  EXPECT_EQ(problem->numInequalities(4), 0);  // the terminal stage
  EXPECT_EQ(problem->numEqualities(4), 0);
  EXPECT_EQ(problem->contacts().numForces(4), 0);
  EXPECT_EQ(problem->numRunningCosts(3), 3);
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->numInequalities(5); }, "stage 5 out of range [0, 4]"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->numInequalities(-1); }, "stage -1 out of range [0, 4]"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->numEqualities(-1); }, "out of range [0, 4]"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->contacts().numForces(-1); }, "out of range [0, 4]"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->numRunningCosts(4); }, "stage 4 out of range [0, 3]"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->contacts().status(4); }, "0..3"));
}

TEST(Validation, HorizonHasAMaximum) {
  const int N = kido::Problem::kMaxStages;
  EXPECT_TRUE(throwsInvalidArgument([&] { (void)kido::Problem(panda(), 1.0, N + 1); },
                                    "N must be at most " + std::to_string(N)));
  EXPECT_EQ(kido::Problem(panda(), 1.0, 1000).numStages(), 1000);
}

// The default Baumgarte gains (time constant 4 Δτ) stay finite for any accepted Δτ: 0 for a huge one, and Δτ
// below Problem::kMinTimeStep (where k_p = 1 / (4 Δτ)² overflows) is refused.
TEST(Validation, ExtremeTimeSteps) {
  const kido::Problem huge(panda(), 1.7e308, 1);
  EXPECT_TRUE(std::isfinite(huge.baumgarteGains().k_p) && std::isfinite(huge.baumgarteGains().k_v));
  EXPECT_TRUE(throwsInvalidArgument([] { (void)kido::Problem(panda(), 1e-160, 1); }, "time step"));
  kido::Problem tiny(panda(), kido::Problem::kMinTimeStep, 1);
  EXPECT_TRUE(std::isfinite(tiny.baumgarteGains().k_p));
  EXPECT_TRUE(throwsInvalidArgument([&] { tiny.setBaumgarteTimeConstant(1e-160); }, "too small"));
  const kido::BaumgarteGains gains = kido::baumgarteGainsFromTimeConstant(0.5);
  EXPECT_DOUBLE_EQ(gains.k_p, 4.0);
  EXPECT_DOUBLE_EQ(gains.k_v, 4.0);
}

TEST(Validation, BoxBoundsOfDifferentSizes) {
  const auto robot = panda();
  const Vector zero = Vector::Zero(robot->nv());
  EXPECT_TRUE(
      throwsInvalidArgument([&] { (void)kido::TorqueLimits(*robot, zero, Vector()); }, "size nv = 7"));
  EXPECT_TRUE(
      throwsInvalidArgument([&] { (void)kido::VelocityLimits(*robot, Vector(), zero); }, "size nv = 7"));
}

// A terminal inequality must fit the terminal stage's (q, v): an AffineInequality over (q, v, a, u) does not,
// even with zero a and u columns.
TEST(Validation, TerminalAffineInequalityNeedsTwoNvColumns) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), exampleInitialVelocity(), 4);
  const int n = problem->robot().nv();
  Matrix C = Matrix::Zero(3, 4 * n);
  C(0, 0) = 1;
  const auto over_controls = std::make_shared<kido::AffineInequality>(problem->robot(), C, Vector::Ones(3));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem->addTerminalConstraint(over_controls); },
                                    "a terminal AffineInequality needs C over (q, v)"));
  EXPECT_NO_THROW(problem->addRunningConstraint(over_controls));
  const Matrix Cqv = C.leftCols(2 * n);
  EXPECT_NO_THROW(problem->addTerminalConstraint(
      std::make_shared<kido::AffineInequality>(problem->robot(), Cqv, Vector::Ones(3))));
  EXPECT_EQ(problem->numInequalities(4), 3);
}

// Frame and configuration costs hold frame indices and nq of their robot: a robot with the same nv but other
// frames is refused; another Robot of the same model is the same robot.
TEST(Validation, CostsOfAnotherRobot) {
  const auto robot = panda();
  pinocchio::Model renamed = robot->model();
  for (auto& frame : renamed.frames)
    if (frame.name == pandaHand()) frame.name = "panda_palm";
  const auto other = std::make_shared<const kido::Robot>(renamed);
  const auto same = std::make_shared<const kido::Robot>(robot->model());
  EXPECT_TRUE(other->hasSameStructure(renamed));
  EXPECT_FALSE(robot->hasSameStructure(renamed));
  EXPECT_TRUE(robot->hasSameStructure(same->model()));
  const auto hand =
      std::make_shared<kido::FramePositionCost>(*robot, pandaHand(), Vector::Ones(3), Vector::Zero(3));
  const auto posture =
      std::make_shared<kido::ConfigurationCost>(*robot, Vector::Ones(7), robot->neutralConfiguration());
  kido::Problem problem(other, 1.0, 4);
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.addTerminalCost(hand); }, "joints or frames differ"));
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.addRunningCost(posture, 2); }, "joints or frames differ"));
  kido::Problem same_model(same, 1.0, 4);
  EXPECT_NO_THROW(same_model.addTerminalCost(hand));
  EXPECT_NO_THROW(same_model.addRunningCost(posture));
}

// A force cost reads f at its contact's offset: only a contact of the problem it is added to, on the same
// frame and with the same dimension, may be its contact.
TEST(Validation, ForceCostOfAnotherProblem) {
  const auto robot = panda();
  const Vector q = exampleInitialConfiguration();
  kido::Problem surface(robot, 1.0, 3), point(robot, 1.0, 3), none(robot, 1.0, 3), twin(robot, 1.0, 3);
  surface.addContact(pandaHand(), kido::ContactType::Surface6D, q);
  point.addContact(pandaHand(), kido::ContactType::Point3D, q);
  twin.addContact(pandaHand(), kido::ContactType::Point3D, q);
  const auto wrench =
      std::make_shared<kido::ContactForceCost>(surface, pandaHand(), Vector::Ones(6), Vector::Zero(6));
  const auto force =
      std::make_shared<kido::ContactForceCost>(twin, pandaHand(), Vector::Ones(3), Vector::Zero(3));
  EXPECT_TRUE(throwsInvalidArgument([&] { point.addRunningCost(wrench); }, "does not declare"));
  EXPECT_TRUE(throwsInvalidArgument([&] { none.addRunningCost(force); }, "does not declare"));
  EXPECT_NO_THROW(point.addRunningCost(force));  // the same contact, declared on another problem
}

TEST(Validation, RejectedFrictionCoefficientKeepsTheOldOne) {
  kido::Problem problem(panda(), 1.0, 3);
  problem.addContact(pandaHand(), kido::ContactType::Surface6D, exampleInitialConfiguration());
  problem.setFrictionCoefficient(pandaHand(), 0.7);
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.setFrictionCoefficient(pandaHand(), -1.0); }, "friction"));
  EXPECT_EQ(problem.contacts().contact(0).friction, 0.7);
  EXPECT_NO_THROW(problem.setCenterOfPressureLimits(pandaHand(), 0.05, 0.05));
}

TEST(Validation, ContactReferencesAreRigidTransforms) {
  kido::Problem problem(panda(), 1.0, 3);
  pinocchio::SE3 sheared = pinocchio::SE3::Identity();
  sheared.rotation()(0, 1) = 0.5;
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { problem.addContact(pandaHand(), kido::ContactType::Surface6D, sheared); }, "not a rotation"));
  problem.addContact(pandaHand(), kido::ContactType::Surface6D, pinocchio::SE3::Identity());
  EXPECT_TRUE(throwsInvalidArgument([&] { problem.setContactReference(0, sheared); }, "not a rotation"));
  EXPECT_TRUE(
      throwsInvalidArgument([&] { problem.setContactReference(1, sheared); }, "index 1 out of range"));
  kido::ContactSet contacts(*panda(), {{pandaHand(), kido::ContactType::Point3D}});
  EXPECT_TRUE(throwsInvalidArgument([&] { contacts.setReference(0, sheared); }, "not a rotation"));
  EXPECT_TRUE(throwsInvalidArgument(
      [&] { contacts.setReferencePosition(0, Eigen::Vector3d::Constant(kNaN)); }, "NaN"));
  EXPECT_TRUE(throwsInvalidArgument([&] { contacts.setReferencePosition(1, Eigen::Vector3d::Zero()); },
                                    "contact index 1 out of range [0, 0]"));
}

TEST(Validation, NormalizeRejectsNonFiniteConfigurations) {
  EXPECT_TRUE(throwsInvalidArgument([] { panda()->normalize(Vector::Constant(7, kNaN)); }, "NaN"));
  EXPECT_TRUE(throwsInvalidArgument([] { panda()->normalize(Vector::Zero(3)); }, "size nq = 7"));
  EXPECT_TRUE(throwsInvalidArgument(
      [] { continuousChain()->normalize(Vector::Zero(continuousChain()->nq())); }, "has no unit direction"));
}

TEST(Validation, ThreadsHaveAMaximum) {
  SolverOptions o;
  o.threads = SolverOptions::kMaxThreads;
  EXPECT_NO_THROW(o.check());
  o.threads = SolverOptions::kMaxThreads + 1;
  EXPECT_TRUE(throwsInvalidArgument([&] { o.check(); }, "threads must be >= 1 and <= 256"));
}

// The solver picks up a contact declared after it was built: the contact path (forces, equalities (5)), and
// from the contact-free warm start the solution a solver built with the contact finds.
TEST(Solver, ContactDeclaredAfterConstructionIsUsed) {
  const Vector q0 = exampleInitialConfiguration();
  auto problem = makeArmReachingProblem(q0, Vector::Zero(7), 5);
  Solver solver(problem);
  ASSERT_TRUE(solver.solve().converged());
  ASSERT_FALSE(solver.usesContactPath());
  problem->addContact(pandaHand(), kido::ContactType::Point3D, q0);
  const SolverResult result = solver.solve();
  ASSERT_TRUE(result.converged()) << result.reason;
  EXPECT_TRUE(solver.usesContactPath());
  const kido::Robot& robot = problem->robot();
  kido::ContactSet contacts(robot, {{pandaHand(), kido::ContactType::Point3D}});
  contacts.setReference(0, problem->contacts().contact(0).reference);
  kido::RobotData data = robot.createData();
  Vector residual(3);
  const kido::Solution& x = solver.solution();
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(x.f[i].size(), 3);
    kido::contactResidual(robot, data, contacts, problem->baumgarteGains(), x.q[i], x.v[i], x.a[i], residual);
    EXPECT_LE(residual.norm(), 1e-8) << "stage " << i;
  }
  Solver fresh(problem);
  ASSERT_TRUE(fresh.solve().converged());
  for (int i = 0; i <= 5; ++i) EXPECT_MATRIX_NEAR(x.q[i], fresh.solution().q[i], 1e-6);
}

// reset() and setInitialGuess() after a constraint was added size the slacks by the new structure.
TEST(Solver, ResetAfterNewConstraintsRebuilds) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), Vector::Zero(7), 4);
  Solver solver(problem);
  problem->addRunningConstraint(std::make_shared<kido::TorqueLimits>(problem->robot()));
  solver.initializeFromInitialState();
  for (int i = 0; i <= 4; ++i) EXPECT_EQ(solver.solution().s[i].size(), problem->numInequalities(i));
  problem->addRunningConstraint(std::make_shared<kido::VelocityLimits>(problem->robot()));
  solver.setInitialGuess(solver.solution());
  for (int i = 0; i <= 4; ++i) EXPECT_EQ(solver.solution().nu[i].size(), problem->numInequalities(i));
  EXPECT_TRUE(solver.solve().converged());
}

// The KKT error weighs (2) and (7) by Δτ; with Δτ = 1e-8 it was below the tolerance at iterates far off the
// torque limits and the inverse dynamics. Converged now means both hold to the tolerance by themselves.
TEST(Status, TinyTimeStepConvergesOnTheConstraints) {
  const auto robot = panda();
  const int n = robot->nv();
  auto problem = std::make_shared<kido::Problem>(robot, 1e-8, 1);
  problem->setInitialState(exampleInitialConfiguration(), Vector::Zero(n));
  problem->addRunningCost(std::make_shared<kido::TorqueCost>(*robot, Vector::Ones(n)));
  problem->addRunningConstraint(
      std::make_shared<kido::TorqueLimits>(*robot, Vector::Constant(n, 10.0), Vector::Constant(n, 20.0)));
  Solver solver(problem);
  const SolverResult result = solver.solve();
  ASSERT_TRUE(result.converged()) << result.reason;
  const kido::Solution& x = solver.solution();
  EXPECT_LE(result.max_violation, 1e-8);
  EXPECT_GE(x.u[0].minCoeff(), 10.0 - 1e-8);
  kido::RobotData data = robot->createData();
  robot->rnea(data, x.q[0], x.v[0], x.a[0]);
  EXPECT_LE((data.pin.tau - x.u[0]).norm(), 1e-8);
}

// max_iterations is a limit, not a size: INT_MAX is valid, and the history holds the iterations taken.
TEST(Status, LargestMaxIterations) {
  auto problem = makeArmReachingProblem(exampleInitialConfiguration(), Vector::Zero(7), 5);
  SolverOptions options;
  options.max_iterations = std::numeric_limits<int>::max();
  Solver solver(problem, options);
  const SolverResult result = solver.solve();
  ASSERT_TRUE(result.converged()) << result.reason;
  EXPECT_EQ(result.history.size(), static_cast<std::size_t>(result.iterations + 1));
  EXPECT_LE(result.history.capacity(), static_cast<std::size_t>(SolverResult::kReservedHistory));
}

}  // namespace
