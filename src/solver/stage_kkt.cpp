#include "kido/solver/stage_kkt.hpp"

namespace kido {

namespace {
const Vector kEmpty;  // a and u of the terminal stage
}  // namespace

StageKKTData::StageKKTData(const Robot& robot, const std::vector<CostPtr>& cost_terms, bool terminal)
    : robot(robot.createData()) {
  const int n = robot.nv();
  const int ny = terminal ? 2 * n : 4 * n;
  for (const auto& c : cost_terms) {
    costs.push_back(c->createData(robot));
    needs_kinematics = needs_kinematics || c->needsKinematics();
  }
  g = Vector::Zero(ny);
  H = Matrix::Zero(ny, ny);
  dID = Matrix::Zero(n, 3 * n);
  id_residual = Vector::Zero(n);
  state_residual = Vector::Zero(2 * n);
  Lq = Vector::Zero(n);
  Lv = Vector::Zero(n);
  La = Vector::Zero(terminal ? 0 : n);
  Lu = Vector::Zero(terminal ? 0 : n);
  HuuD = Matrix::Zero(n, 3 * n);
  gu_plus_Huu_e = Vector::Zero(n);
  beta_dt = Vector::Zero(n);
}

namespace {

double evaluateCosts(const std::vector<CostPtr>& terms, const Robot& robot, const StagePoint& x, double scale,
                     StageKKTData& data) {
  if (data.needs_kinematics) robot.computeKinematicsAndJacobians(data.robot, x.q);
  data.g.setZero();
  data.H.setZero();
  double cost = 0;
  for (std::size_t k = 0; k < terms.size(); ++k) {
    cost += terms[k]->calc(*data.costs[k], robot, data.robot, x);
    terms[k]->calcDiff(*data.costs[k], robot, data.robot, x, scale, data.g, data.H);
  }
  return scale * cost;
}

}  // namespace

void evaluateStage(const Problem& problem, int i, const Solution& s, StageKKTData& data, LQStage& lq,
                   bool exact_hessian) {
  const Robot& robot = problem.robot();
  const int n = robot.nv();
  const double dt = problem.timeStep();
  const Vector &q = s.q[i], &v = s.v[i], &a = s.a[i], &u = s.u[i];

  robot.rneaDerivatives(data.robot, q, v, a);
  data.dID.leftCols(n) = data.robot.pin.dtau_dq;
  data.dID.middleCols(n, n) = data.robot.pin.dtau_dv;
  data.dID.rightCols(n) = data.robot.pin.M;
  data.id_residual = data.robot.pin.tau - u;

  data.cost = evaluateCosts(problem.runningCosts(i), robot, StagePoint{q, v, a, u}, dt, data);
  if (exact_hessian) {
    data.beta_dt = dt * s.beta[i];
    robot.addInverseDynamicsHessian(data.robot, q, v, a, data.beta_dt, data.H.topLeftCorner(3 * n, 3 * n));
  }

  // (4): δ(q_i, q_{i+1}) + v_i Δτ and v_i - v_{i+1} + a_i Δτ.
  auto rq = data.state_residual.head(n);
  auto rv = data.state_residual.tail(n);
  robot.subtract(q, s.q[i + 1], rq);
  rq += dt * v;
  rv = v - s.v[i + 1] + dt * a;

  // (9)–(11) with δ's Jacobians ±I (Euclidean tangent). β enters through ID_z^T β Δτ.
  const auto gq = data.g.segment(0, n), gv = data.g.segment(n, n), ga = data.g.segment(2 * n, n),
             gu = data.g.segment(3 * n, n);
  data.Lq.noalias() = dt * (data.dID.leftCols(n).transpose() * s.beta[i]);
  data.Lq += gq + s.lambda[i + 1] - s.lambda[i];
  data.Lv.noalias() = dt * (data.dID.middleCols(n, n).transpose() * s.beta[i]);
  data.Lv += gv + dt * s.lambda[i + 1] + s.gamma[i + 1] - s.gamma[i];
  data.La.noalias() = dt * (data.dID.rightCols(n).transpose() * s.beta[i]);
  data.La += ga + dt * s.gamma[i + 1];
  data.Lu = gu - dt * s.beta[i];

  // Condensing (21)–(22). Each cost depends on one variable and ID does not depend on u, so L_zu = 0 for
  // z in (q, v, a) and only
  // ID_ỹ^T L_uu ID_ỹ and ID_ỹ^T (L_u + L_uu (ID - u)) remain. Solving for the new multipliers (not
  // increments) drops the multiplier terms: β cancels between L_z and ID_z^T L_u, λ and γ are unknowns.
  const auto Huu = data.H.bottomRightCorner(n, n);
  data.HuuD.noalias() = Huu.lazyProduct(data.dID);
  // ID_ỹ^T L_uu ID_ỹ is symmetric: form the upper blocks only, with coefficient-based products (faster
  // than Eigen's blocked GEMM at these sizes), then mirror.
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r <= c; ++r)
      lq.H.block(r * n, c * n, n, n).noalias() =
          data.dID.middleCols(r * n, n).transpose().lazyProduct(data.HuuD.middleCols(c * n, n));
  for (int c = 0; c < 3; ++c)
    for (int r = c + 1; r < 3; ++r) lq.H.block(r * n, c * n, n, n) = lq.H.block(c * n, r * n, n, n).transpose();
  lq.H += data.H.topLeftCorner(3 * n, 3 * n);
  data.gu_plus_Huu_e = gu;
  data.gu_plus_Huu_e.noalias() += Huu * data.id_residual;
  lq.h = data.g.head(3 * n);
  lq.h.noalias() += data.dID.transpose() * data.gu_plus_Huu_e;
  lq.b = data.state_residual;

  data.primal_squared = data.state_residual.squaredNorm() + dt * dt * data.id_residual.squaredNorm();
  data.dual_squared =
      data.Lq.squaredNorm() + data.Lv.squaredNorm() + data.La.squaredNorm() + data.Lu.squaredNorm();
  data.constraint_l1 = data.state_residual.lpNorm<1>() + dt * data.id_residual.lpNorm<1>();
}

void evaluateTerminal(const Problem& problem, const Solution& s, StageKKTData& data, Eigen::MatrixXd& H_N,
                      Eigen::VectorXd& h_N) {
  const Robot& robot = problem.robot();
  const int n = robot.nv();
  const int N = problem.numStages();
  data.cost =
      evaluateCosts(problem.terminalCosts(), robot, StagePoint{s.q[N], s.v[N], kEmpty, kEmpty}, 1.0, data);
  // (8) with δ_{q_N}(q_{N-1}, q_N) = -I.
  data.Lq = data.g.head(n) - s.lambda[N];
  data.Lv = data.g.tail(n) - s.gamma[N];
  H_N = data.H;
  h_N = data.g;
  data.primal_squared = 0;
  data.dual_squared = data.Lq.squaredNorm() + data.Lv.squaredNorm();
  data.constraint_l1 = 0;
}

void expandStage(const Problem& problem, int i, const StageKKTData& data, Direction& d) {
  const int n = problem.robot().nv();
  const double dt = problem.timeStep();
  // (19): Δu = ID_q Δq + ID_v Δv + ID_a Δa + (ID - u).
  d.du[i] = data.id_residual;
  d.du[i].noalias() += data.dID.leftCols(n) * d.dq[i];
  d.du[i].noalias() += data.dID.middleCols(n, n) * d.dv[i];
  d.du[i].noalias() += data.dID.rightCols(n) * d.da[i];
  // (16): β⁺ Δτ = L_u + L_uu Δu = (L_u + L_uu (ID - u)) + L_uu ID_ỹ Δỹ.
  d.beta[i] = data.gu_plus_Huu_e;
  d.beta[i].noalias() += data.HuuD.leftCols(n) * d.dq[i];
  d.beta[i].noalias() += data.HuuD.middleCols(n, n) * d.dv[i];
  d.beta[i].noalias() += data.HuuD.rightCols(n) * d.da[i];
  d.beta[i] /= dt;
}

void initialStateResidual(const Problem& problem, const Solution& s, Vector& residual) {
  const int n = problem.robot().nv();
  auto rq = residual.head(n);
  problem.robot().subtract(problem.initialConfiguration(), s.q[0], rq);
  residual.tail(n) = problem.initialVelocity() - s.v[0];
}

}  // namespace kido
