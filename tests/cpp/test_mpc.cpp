// kido::MPC: the warm-start shift, the feedback policy against perturbed re-solves, a state that follows
// the prediction, schedules and bad input.
#include <gtest/gtest.h>

#include <pinocchio/algorithm/joint-configuration.hpp>

#include "kido/mpc/mpc.hpp"
#include "legged_common.hpp"
#include "test_common.hpp"

namespace {

using kido::MPC;
using kido::MPCOptions;
using kido::Solution;
using namespace kido_test;

std::shared_ptr<kido::Problem> anymalProblem(int N, const Vector& shift) {
  kido_test::LeggedSpec spec;
  spec.N = N;
  spec.T = 0.05 * N;
  spec.mpc = true;
  return kido_test::makeLeggedProblem(kido_test::anymalStanding(), kido_test::anymalFootNames(),
                                      kido::ContactType::Point3D, spec, shift);
}

// An MPC of anymalProblem(N, 3 cm forward), converged at t = 0 from its standing start.
std::unique_ptr<MPC> convergedAnymalMpc(int N, double tolerance) {
  MPCOptions options;
  options.init_kkt_tolerance = tolerance;
  auto mpc = std::make_unique<MPC>(anymalProblem(N, Vector::Constant(3, 0.03)), options);
  const kido::Problem& p = mpc->problem();
  EXPECT_TRUE(mpc->init(0.0, p.initialConfiguration(), p.initialVelocity()).converged());
  return mpc;
}

// The Panda reaching a posture with torque limits (fixed base), configuration costs per stage.
std::shared_ptr<kido::Problem> armProblem(int N) {
  const auto robot = kido_test::panda();
  const int n = robot->nv();
  Vector q_ref(n);
  q_ref << 0.3, 0.4, -0.2, -1.6, 0.1, 1.9, 0.5;
  auto problem = std::make_shared<kido::Problem>(robot, 0.05 * N, N);
  problem->setInitialState(q_ref + Vector::LinSpaced(n, -0.2, 0.2), Vector::Zero(n));
  for (int i = 0; i < N; ++i)
    problem->addRunningCost(std::make_shared<kido::ConfigurationCost>(*robot, Vector::Ones(n), q_ref), i);
  problem->addRunningCost(std::make_shared<kido::VelocityCost>(*robot, Vector::Constant(n, 0.1)));
  problem->addRunningCost(
      std::make_shared<kido::TorqueCost>(*robot, Vector::Constant(n, 1e-3), robot->gravityTorque(q_ref)));
  problem->addTerminalCost(
      std::make_shared<kido::ConfigurationCost>(*robot, Vector::Constant(n, 10.0), q_ref));
  problem->addTerminalCost(std::make_shared<kido::VelocityCost>(*robot, Vector::Ones(n)));
  problem->addRunningConstraint(std::make_shared<kido::TorqueLimits>(*robot));
  return problem;
}

double maxDifference(const std::vector<Vector>& a, const std::vector<Vector>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).lpNorm<Eigen::Infinity>());
  return d;
}

TEST(MPC, ShiftInTimeInterpolatesBetweenStages) {
  const auto problem = anymalProblem(10, Vector::Constant(3, 0.03));
  MPC mpc(problem);
  ASSERT_TRUE(mpc.init(0.0, problem->initialConfiguration(), problem->initialVelocity()).converged());
  const kido::Robot& robot = problem->robot();
  const Solution before = mpc.solver().solution();
  const int N = problem->numStages();
  const double dt = problem->timeStep();

  mpc.solver().shiftInTime(0.0);
  EXPECT_EQ(maxDifference(mpc.solver().solution().q, before.q), 0.0);

  mpc.solver().shiftInTime(0.25 * dt);
  const Solution& quarter = mpc.solver().solution();
  for (int i = 0; i < N; ++i) {
    const Vector q = pinocchio::interpolate(robot.model(), before.q[i], before.q[i + 1], 0.25);
    EXPECT_LT((quarter.q[i] - q).norm(), 1e-12) << "stage " << i;
    EXPECT_LT((quarter.v[i] - (0.75 * before.v[i] + 0.25 * before.v[i + 1])).norm(), 1e-12);
    if (i + 1 < N) {
      EXPECT_LT((quarter.f[i] - (0.75 * before.f[i] + 0.25 * before.f[i + 1])).norm(), 1e-12);
    }
    if (before.nu[i].size() == before.nu[i + 1].size()) {
      EXPECT_LT((quarter.nu[i] - (0.75 * before.nu[i] + 0.25 * before.nu[i + 1])).norm(), 1e-12);
    } else {  // stage 0 has no position and velocity limits ((3) fixes q_0, v_0): its own duals stay
      EXPECT_EQ((quarter.nu[i] - before.nu[i]).norm(), 0.0);
    }
  }
  EXPECT_LT((quarter.q[N] - before.q[N]).norm(), 1e-12);  // held beyond the horizon
  EXPECT_LT((quarter.u[N - 1] - before.u[N - 1]).norm(), 1e-12);

  // A whole stage more (1.25 Δτ in all): stage i is old stage i + 1 at a quarter towards i + 2.
  mpc.solver().shiftInTime(dt);
  const Solution& shifted = mpc.solver().solution();
  for (int i = 0; i + 2 <= N; ++i)
    EXPECT_LT(
        (shifted.q[i] - pinocchio::interpolate(robot.model(), before.q[i + 1], before.q[i + 2], 0.25)).norm(),
        1e-12)
        << "stage " << i;
}

TEST(MPC, UpdateAtTheSameTimeAndStateKeepsTheSolution) {
  const auto owned = convergedAnymalMpc(10, 1e-9);
  MPC& mpc = *owned;
  const Vector q0 = mpc.problem().initialConfiguration(), v0 = mpc.problem().initialVelocity();
  const Solution before = mpc.solver().solution();
  const auto& stats = mpc.update(0.0, q0, v0);
  EXPECT_TRUE(stats.ok);
  EXPECT_LT(stats.kkt_error, 1e-8);
  EXPECT_LT(maxDifference(mpc.solver().solution().q, before.q), 1e-8);
  EXPECT_LT(maxDifference(mpc.solver().solution().u, before.u), 1e-6);
}

// The state follows the prediction exactly (no model error): 40 warm-started updates (0.1 s) stay on the
// solution a full solve from the same state finds, by every warm start.
TEST(MPC, StateOnThePredictionStaysOnTheConvergedSolution) {
  for (const bool legged : {false, true}) {
    for (const auto warm_start :
         {kido::WarmStart::None, kido::WarmStart::WholeStages, kido::WarmStart::Interpolate}) {
      SCOPED_TRACE(std::string(legged ? "ANYmal" : "Panda") + ", warm start " +
                   std::to_string(static_cast<int>(warm_start)));
      const auto problem = legged ? anymalProblem(20, Vector::Constant(3, 0.04)) : armProblem(20);
      MPCOptions options;
      options.init_kkt_tolerance = 1e-9;
      options.warm_start = warm_start;
      MPC mpc(problem, options);
      ASSERT_TRUE(mpc.init(0.0, problem->initialConfiguration(), problem->initialVelocity()).converged());
      const int n = problem->robot().nv();
      double t = 0;
      for (int period = 0; period < 40; ++period) {
        t += 0.0025;  // the predicted state 2.5 ms ahead, where control() takes its reference
        const Solution& s = mpc.solver().solution();
        const double theta = (t - mpc.time()) / problem->timeStep();
        Vector dq(n);
        problem->robot().subtract(s.q[1], s.q[0], dq);
        const Vector q = integrate(problem->robot(), s.q[0], theta * dq);
        const Vector v = (1 - theta) * s.v[0] + theta * s.v[1];
        ASSERT_TRUE(mpc.update(t, q, v).ok);
      }
      mpc.solver().evaluate();
      const double kkt_after = mpc.solver().barrierKktError();
      // A cold, converged solve of the same problem from the same state.
      MPC reference(legged ? anymalProblem(20, Vector::Constant(3, 0.04)) : armProblem(20), options);
      ASSERT_TRUE(reference.init(t, problem->initialConfiguration(), problem->initialVelocity()).converged());
      const Solution& a = mpc.solver().solution();
      const Solution& b = reference.solver().solution();
      const double du =
          (a.u[0] - b.u[0]).lpNorm<Eigen::Infinity>() / std::max(1.0, b.u[0].lpNorm<Eigen::Infinity>());
      std::printf("%s warm start %d: KKT after the last update %.2e, |du_0|/|u_0| %.2e, |dq| %.2e\n",
                  legged ? "ANYmal" : "Panda", static_cast<int>(warm_start), kkt_after, du,
                  maxDifference(a.q, b.q));
      EXPECT_LT(kkt_after, 1e-2);
      EXPECT_LT(du, 1e-2);
      EXPECT_LT(maxDifference(a.q, b.q), 1e-3);
    }
  }
}

// u_0 of the converged problem as a function of the initial state, against u_0 + K_u Δx (central
// differences). Fixed base with the exact Hessian: K_u is the exact sensitivity.
TEST(MPC, FeedbackGainIsTheSensitivityOfTheFirstTorque) {
  const auto problem = armProblem(20);
  MPCOptions options;
  options.init_kkt_tolerance = 1e-11;
  MPC mpc(problem, options);
  mpc.solver().options().exact_hessian = true;
  const Vector q0 = problem->initialConfiguration(), v0 = problem->initialVelocity();
  ASSERT_TRUE(mpc.init(0.0, q0, v0).converged());
  const Matrix K = mpc.feedbackGain();
  const Vector u0 = mpc.torque();
  const int n = problem->robot().nv();
  Rng rng(3);
  const Vector dx = 1e-4 * kido_test::uniform(rng, 2 * n, -1, 1);
  auto solveFrom = [&](double sign) {
    MPC other(armProblem(20), options);
    const Vector q = kido_test::integrate(problem->robot(), q0, sign * dx.head(n));
    const Vector v = v0 + sign * dx.tail(n);
    EXPECT_TRUE(other.init(0.0, q, v).converged());
    return Vector(other.torque());
  };
  const Vector du = 0.5 * (solveFrom(1) - solveFrom(-1));
  EXPECT_LT((du - K * dx).norm(), 1e-3 * du.norm())
      << "du " << du.transpose() << "\nK dx " << (K * dx).transpose();
  // control() is that law around the prediction: at the update's own time x̂ = x_0.
  Vector u(n);
  const Vector q = kido_test::integrate(problem->robot(), q0, dx.head(n));
  mpc.control(0.0, q, v0 + dx.tail(n), u);
  EXPECT_LT((u - (u0 + K * dx)).norm(), 1e-9 * (1 + u.norm()));
}

TEST(MPC, FeedbackGainOnTheContactPath) {
  // Gauss-Newton only on the contact path: K_u drops β^T ∇²ID, so the sensitivity matches to first order in
  // the inverse-dynamics multipliers only; a loose bound still catches a wrong sign or frame of Δx.
  MPCOptions options;
  options.init_kkt_tolerance = 1e-10;
  const auto owned = convergedAnymalMpc(10, options.init_kkt_tolerance);
  const MPC& mpc = *owned;
  const kido::Problem& problem = owned->problem();
  const Vector q0 = problem.initialConfiguration(), v0 = problem.initialVelocity();
  const int n = problem.robot().nv();
  Rng rng(5);
  const Vector dx = 1e-4 * kido_test::uniform(rng, 2 * n, -1, 1);
  auto solveFrom = [&](double sign) {
    MPC other(anymalProblem(10, Vector::Constant(3, 0.03)), options);
    const Vector q = kido_test::integrate(problem.robot(), q0, sign * dx.head(n));
    EXPECT_TRUE(other.init(0.0, q, v0 + sign * dx.tail(n)).converged());
    return Vector(other.torque());
  };
  const Vector du = 0.5 * (solveFrom(1) - solveFrom(-1));
  const Vector Kdx = mpc.feedbackGain() * dx;
  EXPECT_LT((du - Kdx).norm(), 0.2 * du.norm()) << "du " << du.transpose() << "\nK dx " << Kdx.transpose();
  EXPECT_GT(du.dot(Kdx), 0.9 * du.norm() * Kdx.norm());
}

TEST(MPC, ScheduleMovesEachStagesTarget) {
  const auto problem = anymalProblem(10, Vector::Zero(3));
  MPC mpc(problem);
  const Vector q_stand = problem->initialConfiguration();
  Vector q_low = q_stand;
  q_low[2] -= 0.05;
  kido::ConfigurationSchedule schedule;
  schedule.add(problem->robot(), 0.0, q_stand);
  schedule.add(problem->robot(), 0.2, q_low);
  mpc.setConfigurationSchedule(schedule);
  ASSERT_TRUE(mpc.init(0.0, q_stand, Vector::Zero(problem->robot().nv())).converged());
  const double dt = problem->timeStep();
  for (int i = 0; i < problem->numStages(); ++i) {
    auto cost = std::dynamic_pointer_cast<const kido::ConfigurationCost>(problem->runningCosts(i)[0]);
    ASSERT_TRUE(cost);
    const Vector& expected = i * dt < 0.2 - 1e-12 ? q_stand : q_low;
    EXPECT_EQ((cost->reference() - expected).norm(), 0.0) << "stage " << i;
  }
  // The base goes down towards the end of the horizon, not at its start.
  const Solution& s = mpc.solver().solution();
  EXPECT_LT(s.q.back()[2], q_stand[2] - 0.01);
  EXPECT_GT(s.q[2][2], q_stand[2] - 0.003);

  // A function of time instead.
  mpc.setConfigurationSchedule([&](double t, kido::VectorRef q) {
    q = q_stand;
    q[2] -= 0.1 * t;
  });
  mpc.update(0.1, s.q[0], s.v[0]);
  auto terminal = std::dynamic_pointer_cast<const kido::ConfigurationCost>(problem->terminalCosts()[0]);
  EXPECT_NEAR(terminal->reference()[2], q_stand[2] - 0.1 * (0.1 + problem->horizon()), 1e-14);
}

TEST(MPC, BadInputIsAnErrorAndTheMpcStaysUsable) {
  const auto problem = anymalProblem(10, Vector::Constant(3, 0.03));
  const Vector q0 = problem->initialConfiguration(), v0 = problem->initialVelocity();
  MPC mpc(problem), twin(anymalProblem(10, Vector::Constant(3, 0.03)));
  EXPECT_THROW(mpc.update(0.0, q0, v0), std::invalid_argument);  // before init
  ASSERT_TRUE(mpc.init(0.0, q0, v0).converged());
  ASSERT_TRUE(twin.init(0.0, q0, v0).converged());
  Vector q_nan = q0;
  q_nan[8] = std::nan("");
  Vector v_inf = v0;
  v_inf[2] = std::numeric_limits<double>::infinity();
  Vector q_bad_quaternion = q0;
  q_bad_quaternion[6] = 3.0;
  EXPECT_THROW(mpc.update(0.01, q0.head(10), v0), std::invalid_argument);
  EXPECT_THROW(mpc.update(0.01, q0, v0.head(3)), std::invalid_argument);
  EXPECT_THROW(mpc.update(0.01, q_nan, v0), std::invalid_argument);
  EXPECT_THROW(mpc.update(0.01, q0, v_inf), std::invalid_argument);
  EXPECT_THROW(mpc.update(0.01, q_bad_quaternion, v0), std::invalid_argument);
  EXPECT_THROW(mpc.update(std::nan(""), q0, v0), std::invalid_argument);
  ASSERT_TRUE(mpc.update(0.01, q0, v0).ok);
  ASSERT_TRUE(twin.update(0.01, q0, v0).ok);
  EXPECT_THROW(mpc.update(0.005, q0, v0), std::invalid_argument);  // time going backwards
  kido::ConfigurationSchedule schedule;
  schedule.add(problem->robot(), 0.5, q0);
  EXPECT_THROW(schedule.add(problem->robot(), 0.5, q0), std::invalid_argument);
  EXPECT_THROW(schedule.add(problem->robot(), 0.2, q0), std::invalid_argument);
  EXPECT_THROW(schedule.add(problem->robot(), 0.7, q_nan), std::invalid_argument);
  EXPECT_THROW(MPCOptions{0}.check(), std::invalid_argument);
  // A finite state whose dynamics overflow (v = 1e200: the Coriolis terms are inf): the update reports
  // failure, and the iterate stays finite and where it was.
  {
    MPC third(anymalProblem(10, Vector::Constant(3, 0.03)));
    ASSERT_TRUE(third.init(0.0, q0, v0).converged());
    const Solution before = third.solver().solution();
    const Vector v_huge = Vector::Constant(v0.size(), 1e200);
    EXPECT_FALSE(third.update(0.01, q0, v_huge).ok);
    EXPECT_EQ(maxDifference(third.solver().solution().q, before.q), 0.0);
    EXPECT_EQ(maxDifference(third.solver().solution().u, before.u), 0.0);
    Vector u(v0.size());
    third.control(0.01, q0, v0, u);
    EXPECT_TRUE(u.allFinite());
    EXPECT_TRUE(third.update(0.02, q0, v0).ok);  // and it recovers with a sane state
  }
  // After all of that, the MPC is where an MPC without the bad calls is.
  ASSERT_TRUE(mpc.update(0.02, q0, v0).ok);
  ASSERT_TRUE(twin.update(0.02, q0, v0).ok);
  // (Equal up to round-off: Eigen's vectorised sums depend on the alignment of each MPC's own buffers.)
  EXPECT_LT(maxDifference(mpc.solver().solution().q, twin.solver().solution().q), 1e-12);
  EXPECT_LT(maxDifference(mpc.solver().solution().u, twin.solver().solution().u), 1e-9);
}

TEST(MPC, ScheduleNeedsOneCostPerStage) {
  kido_test::LeggedSpec spec;  // one ConfigurationCost object shared by every running stage
  const auto problem = kido_test::makeLeggedProblem(kido_test::anymalStanding(), kido_test::anymalFootNames(),
                                                    kido::ContactType::Point3D, spec, Vector::Zero(3));
  MPC mpc(problem);
  kido::ConfigurationSchedule schedule;
  schedule.add(problem->robot(), 0.0, problem->initialConfiguration());
  try {
    mpc.setConfigurationSchedule(schedule);
    FAIL() << "a shared ConfigurationCost was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one cost object per stage"), std::string::npos) << e.what();
  }
}

}  // namespace
