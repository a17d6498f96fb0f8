// Inequality constraints and the interior point: constraint Jacobians against finite differences, the
// three Jacobian products against the dense Jacobian, input validation, and the Riccati direction with
// slacks and duals condensed against a dense solve of the full Newton system including Δs and ν⁺.

#include "kido/ocp/constraint.hpp"
#include "kido/solver/dense_newton.hpp"
#include "kido/solver/stage_kkt.hpp"
#include "test_common.hpp"

namespace {

using namespace kido_test;
using kido::ConstraintPtr;
using kido::StagePoint;
using kido::StageVariable;

struct Point {
  Vector q, v, a, u;
  StagePoint view() const { return {q, v, a, u}; }
};

Point randomPoint(int n, Rng& rng) {
  return {uniform(rng, n, -1, 1), uniform(rng, n, -2, 2), uniform(rng, n, -3, 3), uniform(rng, n, -5, 5)};
}

/// A mix of every kind: boxes on each variable (some entries unbounded) and an affine inequality that
/// couples u with q.
std::vector<ConstraintPtr> runningConstraints(const kido::Robot& robot, Rng& rng) {
  const int n = robot.nv();
  const double inf = INFINITY;
  Vector lo = -uniform(rng, n, 0.5, 1.5), hi = uniform(rng, n, 0.5, 1.5);
  lo[1] = -inf;
  hi[2] = inf;
  Matrix C = Matrix::Zero(3, 4 * n);
  C.row(0).head(n) = uniform(rng, n, -1, 1).transpose();                // q
  C.row(0).tail(n) = uniform(rng, n, -1, 1).transpose();                // with u: couples u and q
  C.row(1).segment(n, 2 * n) = uniform(rng, 2 * n, -1, 1).transpose();  // v and a
  C.row(2).tail(n) = uniform(rng, n, -1, 1).transpose();                // u only
  return {
      std::make_shared<kido::PositionLimits>(robot, robot.lowerPositionLimit(), robot.upperPositionLimit()),
      std::make_shared<kido::VelocityLimits>(robot, 2 * lo, 2 * hi),
      std::make_shared<kido::AccelerationLimits>(robot, 3 * lo, 3 * hi),
      std::make_shared<kido::TorqueLimits>(robot, 5 * lo, 5 * hi),
      std::make_shared<kido::AffineInequality>(robot, C, uniform(rng, 3, 0.5, 1.0))};
}

TEST(Constraints, JacobiansMatchFiniteDifferencesAndProductsMatchTheDenseJacobian) {
  const auto robot = panda();
  const int n = robot->nv(), ny = 4 * n;
  Rng rng(7);
  for (const auto& c : runningConstraints(*robot, rng)) {
    SCOPED_TRACE(c->name());
    auto data = c->createData();
    const Point y = randomPoint(n, rng);
    c->calc(*data, *robot, y.view());
    const Vector g0 = data->g;
    const Matrix J = c->denseJacobian(*data, ny);
    ASSERT_EQ(J.rows(), c->dimension());
    // Central differences over the stacked (q, v, a, u): g is affine, so they are exact up to round-off.
    const double eps = 1e-6;
    for (int j = 0; j < ny; ++j) {
      Point plus = y, minus = y;
      Vector* var[] = {&plus.q, &plus.v, &plus.a, &plus.u};
      Vector* var_m[] = {&minus.q, &minus.v, &minus.a, &minus.u};
      (*var[j / n])[j % n] += eps;
      (*var_m[j / n])[j % n] -= eps;
      c->calc(*data, *robot, plus.view());
      const Vector gp = data->g;
      c->calc(*data, *robot, minus.view());
      const Vector fd = (gp - data->g) / (2 * eps);
      EXPECT_LE((fd - J.col(j)).lpNorm<Eigen::Infinity>(), 1e-8) << "column " << j;
    }
    c->calc(*data, *robot, y.view());
    EXPECT_EQ(data->g, g0);
    const Point dy = randomPoint(n, rng);
    Vector stacked(ny);
    stacked << dy.q, dy.v, dy.a, dy.u;
    Vector Jdy(c->dimension());
    c->jacobianTimes(*data, dy.view(), Jdy);
    EXPECT_LE((Jdy - J * stacked).lpNorm<Eigen::Infinity>(), 1e-12);
    const Vector d = uniform(rng, c->dimension(), 0.1, 2.0);
    Matrix H = Matrix::Zero(ny, ny);
    c->addWeightedGramian(*data, d, 0.3, H);
    EXPECT_LE((H - 0.3 * J.transpose() * d.asDiagonal() * J).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_EQ(c->hasBlockDiagonalGramian(), c->name() != "AffineInequality");
  }
}

TEST(Constraints, BadInputIsRejectedWithAMessage) {
  const auto robot = panda();
  const int n = robot->nv();
  const Vector lo = -Vector::Ones(n), hi = Vector::Ones(n);
  auto expectThrow = [](auto&& f, const std::string& fragment) {
    try {
      f();
      ADD_FAILURE() << "no exception, expected one mentioning '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expectThrow([&] { std::make_shared<kido::TorqueLimits>(*robot, hi, lo); }, "infeasible bounds");
  expectThrow([&] { std::make_shared<kido::TorqueLimits>(*robot, lo, Vector::Ones(n + 1)); }, "size nv");
  Vector nan = hi;
  nan[3] = NAN;
  expectThrow([&] { std::make_shared<kido::VelocityLimits>(*robot, lo, nan); }, "NaN");
  expectThrow(
      [&] { std::make_shared<kido::AffineInequality>(*robot, Matrix::Ones(2, 3 * n), Vector::Ones(2)); },
      "columns");
  auto box = std::make_shared<kido::TorqueLimits>(*robot, lo, hi);
  Vector open = hi;
  open[0] = INFINITY;
  expectThrow([&] { box->setBounds(lo, open); }, "finite bounds must not change");
  kido::Problem problem(robot, 1.0, 5);
  expectThrow([&] { problem.addTerminalConstraint(box); }, "terminal stage");
  expectThrow([&] { problem.addRunningConstraint(box, 5); }, "out of range");
}

/// A Panda problem with every kind of constraint on the running stages and position/velocity limits on the
/// terminal stage, at a random iterate with random positive slacks and duals.
struct ConstrainedCase {
  std::shared_ptr<kido::Problem> problem;
  kido::Solution guess;
};

ConstrainedCase constrainedCase(int N, Rng& rng) {
  const auto robot = panda();
  const int n = robot->nv();
  ProblemSpec spec;
  spec.N = N;
  spec.T = 0.05 * N;
  auto problem = makeProblem(robot, spec, rng);
  for (const auto& c : runningConstraints(*robot, rng)) problem->addRunningConstraint(c);
  problem->addRunningConstraint(
      std::make_shared<kido::TorqueLimits>(*robot, -Vector::Constant(n, 9), Vector::Constant(n, 9)),
      N / 2);  // a per-stage bound
  problem->addTerminalConstraint(std::make_shared<kido::PositionLimits>(*robot, robot->lowerPositionLimit(),
                                                                        robot->upperPositionLimit()));
  problem->addTerminalConstraint(
      std::make_shared<kido::VelocityLimits>(*robot, -Vector::Ones(n), Vector::Ones(n)));
  kido::Solution guess = randomSolution(*robot, N, rng);
  for (int i = 0; i <= N; ++i) {
    guess.s[i] = uniform(rng, problem->numInequalities(i), 0.1, 2.0);
    guess.nu[i] = uniform(rng, problem->numInequalities(i), 0.1, 2.0);
  }
  return {problem, guess};
}

double maxError(const std::vector<Vector>& x, const std::vector<Vector>& ref) {
  double err = 0, scale = 1;
  for (std::size_t i = 0; i < x.size(); ++i) {
    err = std::max(err, (x[i] - ref[i]).lpNorm<Eigen::Infinity>());
    scale = std::max(scale, ref[i].lpNorm<Eigen::Infinity>());
  }
  return err / scale;
}

TEST(InteriorPoint, RiccatiDirectionMatchesTheDenseNewtonSystemWithSlacksAndDuals) {
  for (int N : {1, 4}) {
    for (unsigned seed = 1; seed <= 2; ++seed) {
      SCOPED_TRACE("N = " + std::to_string(N) + ", seed " + std::to_string(seed));
      Rng rng(500 + seed);
      auto c = constrainedCase(N, rng);
      kido::Solver solver(c.problem);
      solver.setInitialGuess(c.guess);
      EXPECT_EQ(solver.solution().s[0], c.guess.s[0]) << "valid slacks of a guess are kept";
      solver.setBarrier(0.37);
      ASSERT_TRUE(std::isfinite(solver.evaluate()));
      ASSERT_TRUE(solver.computeDirection()) << solver.reason();
      const kido::Direction dense = kido::solveDenseNewtonSystem(solver);
      const kido::Direction& d = solver.direction();
      constexpr double tol = 1e-8;
      EXPECT_LE(maxError(d.dq, dense.dq), tol);
      EXPECT_LE(maxError(d.dv, dense.dv), tol);
      EXPECT_LE(maxError(d.da, dense.da), tol);
      EXPECT_LE(maxError(d.du, dense.du), tol);
      EXPECT_LE(maxError(d.beta, dense.beta), tol);
      EXPECT_LE(maxError(d.lambda, dense.lambda), tol);
      EXPECT_LE(maxError(d.gamma, dense.gamma), tol);
      EXPECT_LE(maxError(d.ds, dense.ds), tol);
      EXPECT_LE(maxError(d.dnu, dense.dnu), tol);
    }
  }
}

// The restoration phase's elastic rows g + s - p = 0, p > 0 (penalty ρ, dual ν in (0, ρ)) and its proximity
// objective, condensed into the same Riccati recursion, against the dense Newton system with Δs, Δp and ν⁺
// as unknowns.
TEST(Restoration, RiccatiDirectionMatchesTheDenseNewtonSystemWithElasticRows) {
  for (int N : {1, 4}) {
    for (unsigned seed = 1; seed <= 2; ++seed) {
      SCOPED_TRACE("N = " + std::to_string(N) + ", seed " + std::to_string(seed));
      Rng rng(540 + seed);
      auto c = constrainedCase(N, rng);
      kido::Solver solver(c.problem);
      solver.setInitialGuess(c.guess);
      solver.setBarrier(0.37);
      ASSERT_TRUE(std::isfinite(solver.evaluate()));
      solver.startRestoration();
      ASSERT_TRUE(solver.inRestoration());
      ASSERT_TRUE(std::isfinite(solver.kktError()));
      ASSERT_TRUE(solver.computeDirection()) << solver.reason();
      const kido::Direction dense = kido::solveDenseNewtonSystem(solver);
      const kido::Direction& d = solver.direction();
      constexpr double tol = 1e-8;
      EXPECT_LE(maxError(d.dq, dense.dq), tol);
      EXPECT_LE(maxError(d.dv, dense.dv), tol);
      EXPECT_LE(maxError(d.da, dense.da), tol);
      EXPECT_LE(maxError(d.du, dense.du), tol);
      EXPECT_LE(maxError(d.beta, dense.beta), tol);
      EXPECT_LE(maxError(d.lambda, dense.lambda), tol);
      EXPECT_LE(maxError(d.gamma, dense.gamma), tol);
      EXPECT_LE(maxError(d.ds, dense.ds), tol);
      EXPECT_LE(maxError(d.dnu, dense.dnu), tol);
      EXPECT_LE(maxError(d.dp, dense.dp), tol);
    }
  }
}

// Entering the restoration phase splits each row's g into s - p = -g with s p = ε_R (so both are positive
// and the row residual is zero), with the dual strictly inside (0, ρ). ε_R is Ipopt's max(ε, |c|∞): the
// phase's barrier is scaled by the violation it has to remove (capped at 100).
TEST(Restoration, ElasticRowsStartCentredAndFeasible) {
  Rng rng(550);
  auto c = constrainedCase(4, rng);
  kido::Solver solver(c.problem);
  solver.setInitialGuess(c.guess);
  solver.setBarrier(0.05);
  solver.evaluate();
  double violation = 0;  // |c|∞ over the stages: (2), (4) and max(0, g)
  for (int i = 0; i <= 4; ++i) {
    const auto& st = solver.stageData(i);
    violation = std::max({violation, st.ineq.g.maxCoeff(), st.state_residual.lpNorm<Eigen::Infinity>()});
    if (i < 4) violation = std::max(violation, st.id_residual.lpNorm<Eigen::Infinity>());
  }
  ASSERT_GT(violation, 0.05) << "the case must exercise the barrier's scaling";
  solver.startRestoration();
  const double barrier = solver.barrier();
  EXPECT_GE(barrier, std::min(violation, 100.0));
  EXPECT_LE(barrier, 100.0);
  for (int i = 0; i <= 4; ++i) {
    const auto& d = solver.stageData(i).ineq;
    const kido::Solution& x = solver.solution();
    ASSERT_GT(d.m, 0);
    EXPECT_LE((x.s[i] - x.p[i] + d.g).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + barrier)) << "stage " << i;
    EXPECT_LE((x.s[i].cwiseProduct(x.p[i]).array() - barrier).abs().maxCoeff(), 1e-12 * (1 + barrier))
        << "stage " << i;
    EXPECT_GT(x.s[i].minCoeff(), 0);
    EXPECT_GT(x.p[i].minCoeff(), 0);
    EXPECT_GT(x.nu[i].minCoeff(), 0);
    EXPECT_LT(x.nu[i].maxCoeff(), d.penalty);
    EXPECT_LE(d.residual.lpNorm<Eigen::Infinity>(), 1e-12 * (1 + barrier)) << "stage " << i;
  }
}

TEST(Restoration, BarrierUpdateMatchesAFreshEvaluation) {
  Rng rng(560);
  auto c = constrainedCase(4, rng);
  kido::Solver solver(c.problem);
  solver.setInitialGuess(c.guess);
  solver.setBarrier(0.37);
  solver.evaluate();
  solver.startRestoration();
  expectBarrierShiftMatchesFreshEvaluation(solver, 0.37, 0.02);
}

TEST(InteriorPoint, BarrierUpdateMatchesAFreshEvaluation) {
  Rng rng(520);
  auto c = constrainedCase(4, rng);
  kido::Solver solver(c.problem);
  solver.setInitialGuess(c.guess);
  expectBarrierShiftMatchesFreshEvaluation(solver, 0.37, 0.02);
}

TEST(InteriorPoint, FractionToBoundaryKeepsSlacksAndDualsPositive) {
  const Vector x = (Vector(3) << 1.0, 0.5, 2.0).finished();
  const Vector dx = (Vector(3) << -2.0, 1.0, -1.0).finished();
  const double alpha = kido::fractionToBoundary(x, dx, 0.995);
  EXPECT_DOUBLE_EQ(alpha, 0.995 * 0.5);
  EXPECT_GT((x + alpha * dx).minCoeff(), 0);
  EXPECT_EQ(kido::fractionToBoundary(x, -dx.cwiseAbs() * 0 + dx.cwiseAbs(), 0.995), 1.0);
}

TEST(InteriorPoint, SlacksStartPositiveFromAnInfeasibleStart) {
  const auto robot = panda();
  const int n = robot->nv();
  auto problem = std::make_shared<kido::Problem>(robot, 1.0, 10);
  // The initial state lies outside the position limits of joint 0.
  Vector q0 = Vector::Zero(n);
  q0[0] = robot->upperPositionLimit()[0] + 0.5;
  problem->setInitialState(q0, Vector::Zero(n));
  problem->addRunningConstraint(std::make_shared<kido::PositionLimits>(*robot, robot->lowerPositionLimit(),
                                                                       robot->upperPositionLimit()));
  kido::Solver solver(problem);
  for (int i = 0; i < 10; ++i) {
    EXPECT_GT(solver.solution().s[i].minCoeff(), 0);
    EXPECT_GT(solver.solution().nu[i].minCoeff(), 0);
  }
}

}  // namespace
