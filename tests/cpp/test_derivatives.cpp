// Analytic derivatives against central finite differences: RNEA derivatives, the manifold difference's
// Jacobians, every cost term's residual Jacobian / gradient / Gauss-Newton Hessian, the state equation (4)
// against the LQ dynamics of the Riccati recursion, and the KKT stationarity residuals (8)–(11) against the
// gradient of the Lagrangian assembled from the robot's primitives only.
//
// Tolerances: central differences with step h = 1e-6 have a truncation error O(h² |f'''|) ~ 1e-11 and a
// round-off error O(ε |f| / h) ~ 1e-10 |f|, so 1e-6 relative (floor 1) separates any real mistake (an O(1)
// error: a wrong sign, a missing term, a transposed block) from numerical noise by four orders of magnitude.

#include <functional>

#include "kido/solver/stage_kkt.hpp"
#include "test_common.hpp"

namespace {

using namespace kido_test;
using kido::CostTerm;
using kido::Robot;
using kido::StagePoint;
using kido::StageVariable;

constexpr double kStep = 1e-6;
constexpr double kFdTol = 1e-6;

using VectorFunction = std::function<Vector(const Vector&)>;

/// d f(q ⊕ w) / dw at w = 0, by central differences in the tangent space.
Matrix fdConfigurationJacobian(const Robot& robot, const Vector& q, const VectorFunction& f) {
  const int n = robot.nv();
  const Vector f0 = f(q);
  Matrix J(f0.size(), n);
  for (int k = 0; k < n; ++k) {
    const Vector e = kStep * Vector::Unit(n, k);
    J.col(k) = (f(integrate(robot, q, e)) - f(integrate(robot, q, -e))) / (2 * kStep);
  }
  return J;
}

/// d f(x) / dx for x in a vector space.
Matrix fdJacobian(const Vector& x, const VectorFunction& f) {
  const Vector f0 = f(x);
  Matrix J(f0.size(), x.size());
  for (int k = 0; k < x.size(); ++k) {
    const Vector e = kStep * Vector::Unit(x.size(), k);
    J.col(k) = (f(x + e) - f(x - e)) / (2 * kStep);
  }
  return J;
}

std::vector<std::pair<std::string, std::shared_ptr<const Robot>>> robots() {
  return {{"panda", panda()}, {"continuous_chain", continuousChain()}};
}

// --- Robot::rneaDerivatives ------------------------------------------------------------------------

TEST(RobotDerivatives, RneaDerivativesMatchFiniteDifferences) {
  for (const auto& [label, robot_ptr] : robots()) {
    const Robot& robot = *robot_ptr;
    for (unsigned seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(label + ", seed " + std::to_string(seed));
      Rng rng(seed);
      const int n = robot.nv();
      const Vector q = randomConfiguration(robot, rng), v = uniform(rng, n, -3, 3),
                   a = uniform(rng, n, -5, 5);

      kido::RobotData data = robot.createData();
      // Stale values in the outputs must not survive the call.
      data.pin.tau.setConstant(1e3);
      data.pin.dtau_dq.setConstant(1e3);
      data.pin.dtau_dv.setConstant(-1e3);
      data.pin.M.setConstant(1e3);
      robot.rneaDerivatives(data, q, v, a);
      const Vector tau = data.pin.tau;
      const Matrix dtau_dq = data.pin.dtau_dq, dtau_dv = data.pin.dtau_dv, M = data.pin.M;

      kido::RobotData scratch = robot.createData();
      auto id = [&](const Vector& qq, const Vector& vv, const Vector& aa) -> Vector {
        robot.rnea(scratch, qq, vv, aa);
        return scratch.pin.tau;
      };
      EXPECT_MATRIX_NEAR(tau, id(q, v, a), 1e-12);
      EXPECT_MATRIX_NEAR(
          dtau_dq, fdConfigurationJacobian(robot, q, [&](const Vector& x) { return id(x, v, a); }), kFdTol);
      EXPECT_MATRIX_NEAR(dtau_dv, fdJacobian(v, [&](const Vector& x) { return id(q, x, a); }), kFdTol);
      EXPECT_MATRIX_NEAR(M, fdJacobian(a, [&](const Vector& x) { return id(q, v, x); }), kFdTol);
      EXPECT_EQ((M - M.transpose()).norm(), 0.0) << "M must be filled symmetrically";
      EXPECT_EQ(Eigen::LLT<Matrix>(M).info(), Eigen::Success) << "M must be positive definite";
    }
  }
}

TEST(RobotDerivatives, ForwardDynamicsInvertsInverseDynamics) {
  for (const auto& [label, robot_ptr] : robots()) {
    SCOPED_TRACE(label);
    const Robot& robot = *robot_ptr;
    Rng rng(11);
    const int n = robot.nv();
    const Vector q = randomConfiguration(robot, rng), v = uniform(rng, n, -3, 3), a = uniform(rng, n, -5, 5);
    kido::RobotData data = robot.createData();
    robot.rnea(data, q, v, a);
    const Vector tau = data.pin.tau;
    EXPECT_MATRIX_NEAR(robot.forwardDynamics(q, v, tau), a, 1e-9);
    robot.rnea(data, q, Vector::Zero(n), Vector::Zero(n));
    EXPECT_MATRIX_NEAR(robot.gravityTorque(q), Vector(data.pin.tau), 1e-12);
  }
}

// --- Robot::subtract / subtractJacobians -----------------------------------------------------------

TEST(RobotDerivatives, SubtractJacobiansMatchFiniteDifferences) {
  for (const auto& [label, robot_ptr] : robots()) {
    const Robot& robot = *robot_ptr;
    for (unsigned seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(label + ", seed " + std::to_string(seed));
      Rng rng(100 + seed);
      const int n = robot.nv();
      const Vector q0 = randomConfiguration(robot, rng);
      const Vector w = uniform(rng, n, -1, 1);  // |w| < π: no wrap-around of continuous joints
      const Vector q1 = integrate(robot, q0, w);
      // The paper's δ: δ(q0 ⊕ w, q0) = w.
      EXPECT_MATRIX_NEAR(subtract(robot, q1, q0), w, 1e-12);

      // Outputs pre-filled with garbage: every entry must be written (off-diagonal blocks included).
      Matrix d_dq1 = Matrix::Constant(n, n, 7.0), d_dq0 = Matrix::Constant(n, n, -3.0);
      robot.subtractJacobians(q1, q0, d_dq1, d_dq0);
      EXPECT_MATRIX_NEAR(
          d_dq1, fdConfigurationJacobian(robot, q1, [&](const Vector& x) { return subtract(robot, x, q0); }),
          kFdTol);
      EXPECT_MATRIX_NEAR(
          d_dq0, fdConfigurationJacobian(robot, q0, [&](const Vector& x) { return subtract(robot, q1, x); }),
          kFdTol);
      // Revolute and continuous joints: the Riccati recursion relies on δ's Jacobians being exactly ±I.
      EXPECT_TRUE(robot.hasEuclideanTangent());
      EXPECT_EQ((d_dq1 - Matrix::Identity(n, n)).norm(), 0.0);
      EXPECT_EQ((d_dq0 + Matrix::Identity(n, n)).norm(), 0.0);
    }
  }
}

TEST(RobotDerivatives, IntegrateJacobiansMatchFiniteDifferences) {
  for (const auto& [label, robot_ptr] : robots()) {
    const Robot& robot = *robot_ptr;
    for (unsigned seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(label + ", seed " + std::to_string(seed));
      Rng rng(150 + seed);
      const int n = robot.nv();
      const Vector q = randomConfiguration(robot, rng), dv = uniform(rng, n, -1, 1);
      const Vector q_end = integrate(robot, q, dv);
      Matrix d_dq = Matrix::Constant(n, n, 5.0), d_ddv = Matrix::Constant(n, n, -2.0);
      robot.integrateJacobians(q, dv, d_dq, d_ddv);
      // Tangent-space Jacobians of q ⊕ dv, measured at q ⊕ dv through δ(·, q ⊕ dv).
      EXPECT_MATRIX_NEAR(
          d_dq,
          fdConfigurationJacobian(
              robot, q, [&](const Vector& x) { return subtract(robot, integrate(robot, x, dv), q_end); }),
          kFdTol);
      EXPECT_MATRIX_NEAR(
          d_ddv,
          fdJacobian(dv, [&](const Vector& x) { return subtract(robot, integrate(robot, q, x), q_end); }),
          kFdTol);
    }
  }
}

// --- cost terms ------------------------------------------------------------------------------------

struct StageValues {
  Vector q, v, a, u;
};

/// Checks a cost's residual Jacobian, gradient and Gauss-Newton Hessian against finite differences of its
/// residual and value, in the stage layout (q, v, a, u) and with calcDiff's accumulate-and-scale contract.
void checkCostDerivatives(const Robot& robot, const CostTerm& cost, const StageValues& x, Rng& rng) {
  const int n = robot.nv();
  const int m = cost.residualSize();
  const int var = static_cast<int>(cost.variable());
  auto data = cost.createData(robot);
  kido::RobotData robot_data = robot.createData();

  // Value and residual at the stage point moved by dx in the cost's variable (q: on the manifold).
  auto evaluate = [&](const Vector& dx, Vector* residual) {
    StageValues y = x;
    switch (cost.variable()) {
      case StageVariable::q:
        y.q = integrate(robot, x.q, dx);
        break;
      case StageVariable::v:
        y.v += dx;
        break;
      case StageVariable::a:
        y.a += dx;
        break;
      case StageVariable::u:
        y.u += dx;
        break;
      case StageVariable::f:  // force costs have their own test (test_contact_solver.cpp)
        ADD_FAILURE() << cost.name() << ": a force cost has no force variable in this fixed-base test";
        break;
    }
    if (cost.needsKinematics()) robot.computeKinematicsAndJacobians(robot_data, y.q);
    const double value = cost.calc(*data, robot, robot_data, StagePoint{y.q, y.v, y.a, y.u});
    if (residual) *residual = data->r;
    return value;
  };

  Vector r0;
  const double value = evaluate(Vector::Zero(n), &r0);
  ASSERT_EQ(r0.size(), m);
  EXPECT_NEAR(value, 0.5 * r0.dot(cost.weight().cwiseProduct(r0)), 1e-12 * std::max(1.0, value));

  Matrix J_fd(m, n);
  Vector g_fd(n);
  for (int k = 0; k < n; ++k) {
    const Vector e = kStep * Vector::Unit(n, k);
    Vector rp, rm;
    const double vp = evaluate(e, &rp), vm = evaluate(-e, &rm);
    J_fd.col(k) = (rp - rm) / (2 * kStep);
    g_fd[k] = (vp - vm) / (2 * kStep);
  }

  // calcDiff after calc at the unperturbed point (kinematics as the solver computes them).
  evaluate(Vector::Zero(n), nullptr);
  const double scale = 0.037;  // Δτ-like scaling
  const Vector g_before = uniform(rng, 4 * n, -1, 1);
  const Matrix H_before = uniform(rng, 16 * n * n, -1, 1).reshaped(4 * n, 4 * n);
  Vector g = g_before;
  Matrix H = H_before;
  cost.calcDiff(*data, robot, robot_data, StagePoint{x.q, x.v, x.a, x.u}, scale, g, H);
  const Vector dg = (g - g_before) / scale;
  const Matrix dH = (H - H_before) / scale;

  EXPECT_MATRIX_NEAR(data->J, J_fd, kFdTol) << "residual Jacobian";
  EXPECT_MATRIX_NEAR(Vector(dg.segment(var * n, n)), g_fd, kFdTol) << "gradient";
  const Matrix W = cost.weight().asDiagonal();
  EXPECT_MATRIX_NEAR(Matrix(dH.block(var * n, var * n, n, n)), Matrix(J_fd.transpose() * W * J_fd), kFdTol)
      << "Gauss-Newton Hessian";
  EXPECT_MATRIX_NEAR(Matrix(dH.block(var * n, var * n, n, n)), Matrix(data->J.transpose() * W * data->J),
                     1e-12);
  // Nothing outside the cost's own variable block may change.
  Vector dg_rest = dg;
  dg_rest.segment(var * n, n).setZero();
  Matrix dH_rest = dH;
  dH_rest.block(var * n, var * n, n, n).setZero();
  EXPECT_LE(dg_rest.lpNorm<Eigen::Infinity>(), 1e-13);
  EXPECT_LE(dH_rest.lpNorm<Eigen::Infinity>(), 1e-13);
}

/// The residual vanishes at the reference: defines the sign/argument convention independently of derivatives.
double costAt(const Robot& robot, const CostTerm& cost, const StageValues& x) {
  auto data = cost.createData(robot);
  kido::RobotData robot_data = robot.createData();
  if (cost.needsKinematics()) robot.computeKinematicsAndJacobians(robot_data, x.q);
  return cost.calc(*data, robot, robot_data, StagePoint{x.q, x.v, x.a, x.u});
}

StageValues randomStage(const Robot& robot, Rng& rng) {
  const int n = robot.nv();
  return {randomConfiguration(robot, rng), uniform(rng, n, -2, 2), uniform(rng, n, -3, 3),
          uniform(rng, n, -20, 20)};
}

TEST(CostDerivatives, PandaHandFrameExists) {
  const auto names = panda()->frameNames();
  EXPECT_NE(std::find(names.begin(), names.end(), pandaHand()), names.end());
}

// GCC 12's -Warray-bounds misreads Eigen's AVX copy of 3-vectors (a translation inside an SE3, a 24-byte
// heap vector) into dynamic vectors: the 4-wide packet loop it flags never runs for size 3.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
TEST(CostDerivatives, AllCostsMatchFiniteDifferences) {
  const std::vector<std::pair<std::shared_ptr<const Robot>, std::string>> cases = {
      {panda(), pandaHand()}, {continuousChain(), "tip"}};
  for (const auto& [robot_ptr, frame] : cases) {
    const Robot& robot = *robot_ptr;
    const int n = robot.nv();
    for (unsigned seed = 1; seed <= 3; ++seed) {
      Rng rng(200 + seed);
      const StageValues x = randomStage(robot, rng);
      // Frame references: the frame's pose at a nearby configuration (keeps log6 away from rotations by π).
      kido::RobotData rd = robot.createData();
      const Vector q_near = integrate(robot, x.q, uniform(rng, n, -0.5, 0.5));
      robot.framesForwardKinematics(rd, q_near);
      const pinocchio::SE3 target = rd.pin.oMf[robot.frameId(frame)];

      const Vector q_ref = randomConfiguration(robot, rng);
      const Vector v_ref = uniform(rng, n, -1, 1), a_ref = uniform(rng, n, -1, 1),
                   u_ref = uniform(rng, n, -5, 5);
      const std::vector<std::shared_ptr<const CostTerm>> costs = {
          std::make_shared<kido::ConfigurationCost>(robot, randomWeight(rng, n, 1.0), q_ref),
          std::make_shared<kido::VelocityCost>(robot, randomWeight(rng, n, 1.0), v_ref),
          std::make_shared<kido::AccelerationCost>(robot, randomWeight(rng, n, 1.0), a_ref),
          std::make_shared<kido::TorqueCost>(robot, randomWeight(rng, n, 1.0), u_ref),
          std::make_shared<kido::FramePositionCost>(robot, frame, randomWeight(rng, 3, 1.0),
                                                    target.translation() + uniform(rng, 3, -0.1, 0.1)),
          std::make_shared<kido::FramePlacementCost>(robot, frame, randomWeight(rng, 6, 1.0), target),
      };
      for (const auto& cost : costs) {
        SCOPED_TRACE(robot.name() + ", " + cost->name() + ", seed " + std::to_string(seed));
        checkCostDerivatives(robot, *cost, x, rng);
      }

      // Zero residual at the reference.
      StageValues at_ref = x;
      at_ref.q = q_ref;
      at_ref.v = v_ref;
      at_ref.a = a_ref;
      at_ref.u = u_ref;
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(costAt(robot, *costs[k], at_ref), 0.0, 1e-24) << costs[k]->name();
      at_ref.q = q_near;
      EXPECT_NEAR(costAt(robot, *costs[5], at_ref), 0.0, 1e-20) << "FramePlacementCost at its reference";
      EXPECT_GT(costAt(robot, *costs[5], x), 1e-6) << "FramePlacementCost away from its reference";
      kido::FramePositionCost position(robot, frame, Vector::Ones(3), target.translation());
      EXPECT_NEAR(costAt(robot, position, at_ref), 0.0, 1e-20) << "FramePositionCost at its reference";
    }
  }
}

// --- state equation (4) and the LQ dynamics of the Riccati recursion -------------------------------
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

TEST(StateEquation, LinearisationIsTheRiccatiDynamics) {
  for (const auto& [label, robot_ptr] : robots()) {
    const Robot& robot = *robot_ptr;
    const int n = robot.nv();
    for (unsigned seed = 1; seed <= 3; ++seed) {
      Rng rng(300 + seed);
      ProblemSpec spec;
      spec.N = 3;
      spec.T = 0.09 * seed;
      const auto problem = makeProblem(robot_ptr, spec, rng);
      const double dt = problem->timeStep();
      const kido::Solution s0 = randomSolution(robot, spec.N, rng);
      for (int i = 0; i < spec.N; ++i) {
        SCOPED_TRACE(label + ", seed " + std::to_string(seed) + ", stage " + std::to_string(i));
        kido::StageKKTData data(robot, problem->runningCosts(i), problem->runningConstraints(i), false);
        kido::LQStage lq(n);
        kido::RobotData robot_data = robot.createData();
        auto residual = [&](const kido::Solution& s) -> Vector {
          kido::evaluateStage(*problem, i, s, robot_data, data, lq);
          EXPECT_EQ(lq.offsetSegment(0), data.state_residual.head(robot.nv()));
          EXPECT_EQ(lq.offsetSegment(1), data.state_residual.tail(robot.nv()));
          return data.state_residual;
        };
        // (4) as a function of each of q_i, v_i, a_i, u_i, q_{i+1}, v_{i+1}.
        auto fd = [&](std::vector<Vector> kido::Solution::*member, int stage) {
          kido::Solution s = s0;
          Vector& x = (s.*member)[stage];
          const Vector x0 = x;
          const bool is_q = member == &kido::Solution::q;
          return is_q ? fdConfigurationJacobian(robot, x0,
                                                [&](const Vector& y) {
                                                  x = y;
                                                  return residual(s);
                                                })
                      : fdJacobian(x0, [&](const Vector& y) {
                          x = y;
                          return residual(s);
                        });
        };
        const Matrix I = Matrix::Identity(n, n), Z = Matrix::Zero(n, n);
        Matrix A(2 * n, 2 * n), B(2 * n, n);
        A << I, dt * I, Z, I;
        B << Z, dt * I;
        Matrix dx_i(2 * n, 2 * n), dx_next(2 * n, 2 * n);
        dx_i << fd(&kido::Solution::q, i), fd(&kido::Solution::v, i);
        dx_next << fd(&kido::Solution::q, i + 1), fd(&kido::Solution::v, i + 1);
        EXPECT_MATRIX_NEAR(dx_i, A, kFdTol);
        EXPECT_MATRIX_NEAR(fd(&kido::Solution::a, i), B, kFdTol);
        EXPECT_MATRIX_NEAR(dx_next, Matrix(-Matrix::Identity(2 * n, 2 * n)), kFdTol);
        EXPECT_MATRIX_NEAR(fd(&kido::Solution::u, i), Matrix(Matrix::Zero(2 * n, n)), kFdTol);

        // A forward-Euler step q_{i+1} = q_i ⊕ v_i Δτ, v_{i+1} = v_i + a_i Δτ has a zero residual.
        kido::Solution s = s0;
        s.q[i + 1] = integrate(robot, s.q[i], dt * s.v[i]);
        s.v[i + 1] = s.v[i] + dt * s.a[i];
        EXPECT_LE(residual(s).norm(), 1e-13);

        // (2): the inverse-dynamics residual and its Jacobian are those of the robot.
        residual(s0);
        kido::RobotData rd = robot.createData();
        robot.rneaDerivatives(rd, s0.q[i], s0.v[i], s0.a[i]);
        EXPECT_MATRIX_NEAR(data.id_residual, Vector(rd.pin.tau - s0.u[i]), 1e-12);
        Matrix dID(n, 3 * n);
        dID << rd.pin.dtau_dq, rd.pin.dtau_dv, rd.pin.M;
        EXPECT_MATRIX_NEAR(data.dID, dID, 1e-12);
      }
    }
  }
}

// --- KKT residuals (8)–(11) and the KKT error ------------------------------------------------------

double costSum(const Robot& robot, const std::vector<kido::CostPtr>& costs, const Vector& q, const Vector& v,
               const Vector& a, const Vector& u) {
  kido::RobotData rd = robot.createData();
  robot.computeKinematicsAndJacobians(rd, q);
  double sum = 0;
  for (const auto& c : costs) {
    auto d = c->createData(robot);
    sum += c->calc(*d, robot, rd, StagePoint{q, v, a, u});
  }
  return sum;
}

/// The Lagrangian of the OCP written out from the paper's (2)–(4), with the robot's primitives only:
///   Σ Δτ l(y_i) + φ + λ_0ᵀ δ(q̄, q_0) + γ_0ᵀ (v̄ − v_0)
///   + Σ [λ_{i+1}ᵀ (δ(q_i, q_{i+1}) + Δτ v_i) + γ_{i+1}ᵀ (v_i − v_{i+1} + Δτ a_i) + Δτ β_iᵀ (ID_i − u_i)].
double lagrangian(const kido::Problem& p, const kido::Solution& s) {
  const Robot& robot = p.robot();
  const int N = p.numStages();
  const double dt = p.timeStep();
  const Vector empty;
  double L = costSum(robot, p.terminalCosts(), s.q[N], s.v[N], empty, empty);
  L += s.lambda[0].dot(subtract(robot, p.initialConfiguration(), s.q[0])) +
       s.gamma[0].dot(p.initialVelocity() - s.v[0]);
  kido::RobotData rd = robot.createData();
  for (int i = 0; i < N; ++i) {
    L += dt * costSum(robot, p.runningCosts(i), s.q[i], s.v[i], s.a[i], s.u[i]);
    L += s.lambda[i + 1].dot(subtract(robot, s.q[i], s.q[i + 1]) + dt * s.v[i]);
    L += s.gamma[i + 1].dot(s.v[i] - s.v[i + 1] + dt * s.a[i]);
    robot.rnea(rd, s.q[i], s.v[i], s.a[i]);
    L += dt * s.beta[i].dot(rd.pin.tau - s.u[i]);
  }
  return L;
}

/// Gradient of the Lagrangian with respect to one primal block, by central differences.
Vector fdLagrangianGradient(const kido::Problem& p, const kido::Solution& s0,
                            std::vector<Vector> kido::Solution::*member, int stage) {
  const Robot& robot = p.robot();
  kido::Solution s = s0;
  const int n = robot.nv();
  Vector g(n);
  for (int k = 0; k < n; ++k) {
    const Vector e = kStep * Vector::Unit(n, k);
    const Vector& x0 = (s0.*member)[stage];
    const bool is_q = member == &kido::Solution::q;
    (s.*member)[stage] = is_q ? integrate(robot, x0, e) : Vector(x0 + e);
    const double Lp = lagrangian(p, s);
    (s.*member)[stage] = is_q ? integrate(robot, x0, -e) : Vector(x0 - e);
    const double Lm = lagrangian(p, s);
    (s.*member)[stage] = x0;
    g[k] = (Lp - Lm) / (2 * kStep);
  }
  return g;
}

TEST(KKTResiduals, StationarityIsTheLagrangianGradient) {
  struct Case {
    std::shared_ptr<const Robot> robot;
    std::string frame;
    bool frame_costs;
  };
  const std::vector<Case> cases = {
      {panda(), pandaHand(), false}, {panda(), pandaHand(), true}, {continuousChain(), "tip", true}};
  unsigned seed = 400;
  for (const auto& c : cases) {
    ++seed;
    SCOPED_TRACE(c.robot->name() + (c.frame_costs ? " with frame costs" : ""));
    Rng rng(seed);
    ProblemSpec spec;
    spec.N = 3;
    spec.frame_costs = c.frame_costs;
    spec.frame = c.frame;
    spec.acceleration_cost = true;
    spec.per_stage_references = true;
    const auto problem = makeProblem(c.robot, spec, rng);
    const kido::Solution s = randomSolution(*c.robot, spec.N, rng);
    kido::Solver solver(problem);
    solver.setInitialGuess(s);
    const double kkt = solver.evaluate();

    // The KKT error from first principles: constraint residuals and FD gradients of the Lagrangian.
    const Robot& robot = *c.robot;
    const double dt = problem->timeStep();
    const int N = spec.N;
    double squared = subtract(robot, problem->initialConfiguration(), s.q[0]).squaredNorm() +
                     (problem->initialVelocity() - s.v[0]).squaredNorm();
    kido::RobotData rd = robot.createData();
    for (int i = 0; i <= N; ++i) {
      SCOPED_TRACE("stage " + std::to_string(i));
      const kido::StageKKTData& d = solver.stageData(i);
      const Vector Lq = fdLagrangianGradient(*problem, s, &kido::Solution::q, i);
      const Vector Lv = fdLagrangianGradient(*problem, s, &kido::Solution::v, i);
      EXPECT_MATRIX_NEAR(d.Lq, Lq, kFdTol);
      EXPECT_MATRIX_NEAR(d.Lv, Lv, kFdTol);
      squared += Lq.squaredNorm() + Lv.squaredNorm();
      if (i == N) break;
      const Vector La = fdLagrangianGradient(*problem, s, &kido::Solution::a, i);
      const Vector Lu = fdLagrangianGradient(*problem, s, &kido::Solution::u, i);
      EXPECT_MATRIX_NEAR(d.La, La, kFdTol);
      EXPECT_MATRIX_NEAR(d.Lu, Lu, kFdTol);
      squared += La.squaredNorm() + Lu.squaredNorm();
      robot.rnea(rd, s.q[i], s.v[i], s.a[i]);
      squared += (subtract(robot, s.q[i], s.q[i + 1]) + dt * s.v[i]).squaredNorm() +
                 (s.v[i] - s.v[i + 1] + dt * s.a[i]).squaredNorm() +
                 dt * dt * (rd.pin.tau - s.u[i]).squaredNorm();
    }
    EXPECT_NEAR(kkt, std::sqrt(squared), 1e-6 * std::sqrt(squared));
    EXPECT_EQ(kkt, solver.kktError());
    EXPECT_NEAR(solver.kktError(), std::hypot(solver.primalResidual(), solver.dualResidual()), 1e-12 * kkt);
  }
}

// SolverOptions::exact_hessian adds β^T ∇²ID Δτ to the (q, v, a) block of the stage Hessian. With costs whose
// residuals are linear in (q, v, a, u) (configuration on revolute joints, velocity, acceleration, torque),
// that block is then the exact Hessian of the Lagrangian, i.e. the Jacobian of (L_q, L_v, L_a) of (9)–(11).
TEST(KKTResiduals, ExactHessianIsTheJacobianOfTheStationarity) {
  const auto robot = panda();
  const int n = robot->nv();
  Rng rng(500);
  ProblemSpec spec;
  spec.N = 3;
  spec.acceleration_cost = true;
  const auto problem = makeProblem(robot, spec, rng);
  const kido::Solution s0 = randomSolution(*robot, spec.N, rng);
  for (bool exact : {true, false}) {
    kido::SolverOptions options;
    options.exact_hessian = exact;
    kido::Solver solver(problem, options);
    for (int i = 0; i < spec.N; ++i) {
      SCOPED_TRACE(std::string(exact ? "exact" : "Gauss-Newton") + " Hessian, stage " + std::to_string(i));
      solver.setInitialGuess(s0);
      solver.evaluate();
      const Matrix H = solver.stageData(i).H.topLeftCorner(3 * n, 3 * n);
      // Jacobian of (L_q, L_v, L_a) of stage i with respect to (q_i, v_i, a_i).
      kido::Solution s = s0;
      auto stationarity = [&]() -> Vector {
        solver.setInitialGuess(s);
        solver.evaluate();
        const kido::StageKKTData& d = solver.stageData(i);
        Vector L(3 * n);
        L << d.Lq, d.Lv, d.La;
        return L;
      };
      Matrix J(3 * n, 3 * n);
      J << fdConfigurationJacobian(*robot, s0.q[i],
                                   [&](const Vector& x) {
                                     s.q[i] = x;
                                     return stationarity();
                                   }),
          fdJacobian(s0.v[i],
                     [&](const Vector& x) {
                       s = s0;
                       s.v[i] = x;
                       return stationarity();
                     }),
          fdJacobian(s0.a[i], [&](const Vector& x) {
            s = s0;
            s.a[i] = x;
            return stationarity();
          });
      if (exact) {
        EXPECT_MATRIX_NEAR(H, J, kFdTol);
      } else {
        // The Gauss-Newton Hessian misses β^T ∇²ID Δτ, which is not small at this iterate.
        EXPECT_GT(relativeError(H, J), 1e-3);
      }
    }
  }
}

}  // namespace
