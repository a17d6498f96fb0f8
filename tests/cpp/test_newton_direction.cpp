// The Newton direction of the IDRR solver (condensing (19)–(24), sparse Riccati recursion, expansion)
// against kido::solveDenseNewtonSystem, which assembles the full uncondensed KKT system in all primal
// variables and multipliers and solves it by LU, using none of the solver's structure.

#include "kido/build_info.hpp"
#include "kido/solver/dense_newton.hpp"
#include "kido/solver/stage_kkt.hpp"
#include "test_common.hpp"

namespace {

using namespace kido_test;
using kido::Direction;
using kido::Solver;

// Both directions solve the same linear system, one by a sparse recursion, one by a dense LU with full
// pivoting; at condition numbers of these small problems (≲1e6) they agree to ~1e-12 relative.
constexpr double kDirectionTol = 1e-9;

void expectDirectionsIdentical(const Direction& d, const Direction& ref) {
  EXPECT_EQ(trajectoryError(d.dq, ref.dq), 0.0) << "dq";
  EXPECT_EQ(trajectoryError(d.dv, ref.dv), 0.0) << "dv";
  EXPECT_EQ(trajectoryError(d.da, ref.da), 0.0) << "da";
  EXPECT_EQ(trajectoryError(d.du, ref.du), 0.0) << "du";
  EXPECT_EQ(trajectoryError(d.beta, ref.beta), 0.0) << "beta";
  EXPECT_EQ(trajectoryError(d.lambda, ref.lambda), 0.0) << "lambda";
  EXPECT_EQ(trajectoryError(d.gamma, ref.gamma), 0.0) << "gamma";
}

struct Case {
  std::string label;
  std::shared_ptr<const kido::Robot> robot;
  ProblemSpec spec;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (int N : {1, 3, 8}) {
    for (int variant = 0; variant < 4; ++variant) {
      ProblemSpec spec;
      spec.N = N;
      spec.T = 0.04 * N;
      spec.frame = pandaHand();
      spec.frame_costs = variant & 1;
      spec.per_stage_references = variant & 2;
      spec.acceleration_cost = variant == 3;
      out.push_back({"panda N=" + std::to_string(N) + (spec.frame_costs ? " frame" : "") +
                         (spec.per_stage_references ? " per-stage" : "") +
                         (spec.acceleration_cost ? " acc" : ""),
                     panda(), spec});
    }
  }
  ProblemSpec spec;
  spec.N = 4;
  spec.T = 0.2;
  spec.frame = "tip";
  spec.frame_costs = true;
  spec.per_stage_references = true;
  out.push_back({"continuous_chain N=4 frame per-stage", continuousChain(), spec});
  spec.torque_cost = false;
  spec.acceleration_cost = true;  // Q_ww from the acceleration cost alone
  out.push_back({"continuous_chain N=4 acceleration cost, no torque cost", continuousChain(), spec});
  return out;
}

TEST(NewtonDirection, RiccatiMatchesDenseNewtonSystem) {
  unsigned seed = 1000;
  for (const auto& c : cases()) {
    for (int trial = 0; trial < 2; ++trial) {
      SCOPED_TRACE(c.label + ", trial " + std::to_string(trial));
      Rng rng(++seed);
      const auto problem = makeProblem(c.robot, c.spec, rng);
      Solver solver(problem);
      solver.setInitialGuess(randomSolution(*c.robot, c.spec.N, rng));
      const double kkt = solver.evaluate();
      ASSERT_TRUE(std::isfinite(kkt));
      ASSERT_GT(kkt, 1.0) << "the iterate should be far from optimal";
      ASSERT_TRUE(solver.computeDirection()) << solver.reason();
      const Direction dense = kido::solveDenseNewtonSystem(solver);
      expectDirectionsNear(solver.direction(), dense, kDirectionTol);
    }
  }
}

// SolverOptions::exact_hessian changes only the stage Hessians, which the dense reference reads from the
// same stage data: the condensing and the recursion must still solve the (now exact) Newton system.
TEST(NewtonDirection, ExactHessianRiccatiMatchesDenseNewtonSystem) {
  unsigned seed = 1500;
  int compared = 0;
  for (int N : {1, 3, 8}) {
    for (bool frame_costs : {false, true}) {
      SCOPED_TRACE("N = " + std::to_string(N) + (frame_costs ? ", frame costs" : ""));
      Rng rng(++seed);
      ProblemSpec spec;
      spec.N = N;
      spec.T = 0.04 * N;
      spec.frame = pandaHand();
      spec.frame_costs = frame_costs;
      const auto problem = makeProblem(panda(), spec, rng);
      kido::SolverOptions options;
      options.exact_hessian = true;
      Solver solver(problem, options);
      kido::Solution guess = randomSolution(*panda(), N, rng);
      for (auto& beta : guess.beta) beta *= 0.05;  // keeps β^T ∇²ID from making Q_ww indefinite
      solver.setInitialGuess(guess);
      solver.evaluate();
      ASSERT_TRUE(solver.computeDirection()) << solver.reason();
      expectDirectionsNear(solver.direction(), kido::solveDenseNewtonSystem(solver), kDirectionTol);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 6);
}

// The direction must also be independent of the iterate's multipliers' current values (the Gauss-Newton
// KKT system is linear in them, and the direction returns the new multipliers): the dense reference and
// the Riccati recursion are rebuilt from a random iterate, then the multipliers are changed.
TEST(NewtonDirection, NewMultipliersDoNotDependOnOldOnes) {
  Rng rng(77);
  ProblemSpec spec;
  spec.N = 5;
  spec.frame = pandaHand();
  spec.frame_costs = true;
  const auto problem = makeProblem(panda(), spec, rng);
  kido::Solution s = randomSolution(*panda(), spec.N, rng);
  Solver solver(problem);
  solver.setInitialGuess(s);
  solver.evaluate();
  ASSERT_TRUE(solver.computeDirection());
  const Direction d1 = solver.direction();
  for (auto* m : {&s.lambda, &s.gamma, &s.beta})
    for (auto& x : *m) x = uniform(rng, x.size(), -50, 50);
  solver.setInitialGuess(s);
  solver.evaluate();
  ASSERT_TRUE(solver.computeDirection());
  expectDirectionsNear(solver.direction(), d1, 1e-10);
}

TEST(NewtonDirection, OneAndTwoThreadsGiveIdenticalDirections) {
  unsigned seed = 2000;
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.label);
    Rng rng(++seed);
    const auto problem = makeProblem(c.robot, c.spec, rng);
    const kido::Solution guess = randomSolution(*c.robot, c.spec.N, rng);
    kido::SolverOptions one, two;
    one.threads = 1;
    two.threads = 2;
    Solver s1(problem, one), s2(problem, two);
    s1.setInitialGuess(guess);
    s2.setInitialGuess(guess);
    EXPECT_EQ(s1.evaluate(), s2.evaluate());
    EXPECT_EQ(s1.cost(), s2.cost());
    ASSERT_TRUE(s1.computeDirection());
    ASSERT_TRUE(s2.computeDirection());
    if (std::string(kido::simdInstructionSet()) == "default") {
      expectDirectionsIdentical(s1.direction(), s2.direction());
    } else {
      // With AVX, Eigen peels its loops over fixed-size objects (pinocchio's kinematics, the frame costs)
      // up to the next 32-byte boundary, and a worker thread's stack sits at a different offset from it
      // than the main thread's: the same sums are then split differently, a round-off-level difference.
      // Bitwise identity holds with KIDO_SIMD=off (16-byte packets, every address aligned to them).
      expectDirectionsNear(s1.direction(), s2.direction(), 1e-14);
    }
  }
}

// After one full Newton step the constraints that are linear in the tangent-space increments hold exactly:
// the initial state (3) and the state equation (4) (δ is exactly linear for revolute and continuous joints),
// and the stationarity conditions that are linear: (11) for u (quadratic torque cost, u enters (2)
// linearly) and (8) at the terminal stage (quadratic configuration/velocity costs, no frame cost).
TEST(NewtonDirection, FullStepSatisfiesTheLinearConditions) {
  for (const auto& robot : {panda(), continuousChain()}) {
    SCOPED_TRACE(robot->name());
    Rng rng(3000);
    ProblemSpec spec;
    spec.N = 6;
    spec.T = 0.3;
    spec.per_stage_references = true;
    const auto problem = makeProblem(robot, spec, rng);
    kido::SolverOptions options;
    options.line_search = false;
    options.max_iterations = 1;
    Solver solver(problem, options);
    solver.setInitialGuess(randomSolution(*robot, spec.N, rng));
    const double kkt0 = solver.evaluate();
    const kido::SolverResult result = solver.solve();
    ASSERT_EQ(result.iterations, 1);
    ASSERT_EQ(result.status, kido::SolverStatus::MaxIterations);
    solver.evaluate();
    const double tol = 1e-11 * std::max(1.0, kkt0);
    const kido::Solution& s = solver.solution();
    EXPECT_LE(subtract(*robot, problem->initialConfiguration(), s.q[0]).norm(), tol);
    EXPECT_LE((problem->initialVelocity() - s.v[0]).norm(), tol);
    for (int i = 0; i < spec.N; ++i) {
      EXPECT_LE(solver.stageData(i).state_residual.norm(), tol) << "stage " << i;
      EXPECT_LE(solver.stageData(i).Lu.norm(), tol) << "stage " << i;
    }
    // The configuration cost δ(q, q_ref) is linear in the increment on a vector space; on SO(2) it wraps
    // at ±π, which a random iterate of the continuous chain crosses, so (8) is only checked for the arm.
    if (robot->nq() == robot->nv()) {
      EXPECT_LE(solver.stageData(spec.N).Lq.norm(), tol);
    }
    EXPECT_LE(solver.stageData(spec.N).Lv.norm(), tol);
    // The inverse dynamics (2) is nonlinear: its residual is second order, not zero.
    double id_residual = 0;
    for (int i = 0; i < spec.N; ++i) id_residual += solver.stageData(i).id_residual.norm();
    EXPECT_GT(id_residual, tol);
  }
}

}  // namespace
