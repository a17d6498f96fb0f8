#include "kido/solver/stage_kkt.hpp"

#include "../internal/fixed_size.hpp"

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

/// (9)–(11) and the condensing (21)–(22) of stage i, on fixed-size views when nv allows.
template <int NV>
void stationarityAndCondensingImpl(int nv, double dt, const Solution& s, int i, StageKKTData& data,
                                   LQStage& lq) {
  const int n = NV == Eigen::Dynamic ? nv : NV;  // a compile-time constant where it can be
  using internal::ConstMapBlock;
  using internal::ConstMapMatrix;
  using internal::MapMatrix;
  constexpr int NZ = internal::times(3, NV);
  const int ld = 4 * n;  // leading dimension of the stage Hessian over (q, v, a, u)
  const ConstMapMatrix<NV, NZ> D(data.dID.data(), n, 3 * n);
  const ConstMapMatrix<NV, 1> beta(s.beta[i].data(), n), lambda(s.lambda[i].data(), n),
      lambda_next(s.lambda[i + 1].data(), n), gamma(s.gamma[i].data(), n),
      gamma_next(s.gamma[i + 1].data(), n), e(data.id_residual.data(), n), gq(data.g.data(), n),
      gv(data.g.data() + n, n), ga(data.g.data() + 2 * n, n), gu(data.g.data() + 3 * n, n);
  const ConstMapBlock<NZ, NZ> Hyy(data.H.data(), 3 * n, 3 * n, Eigen::OuterStride<>(ld));
  const ConstMapBlock<NV, NV> Huu(data.H.data() + 3 * n * ld + 3 * n, n, n, Eigen::OuterStride<>(ld));
  MapMatrix<NV, 1> Lq(data.Lq.data(), n), Lv(data.Lv.data(), n), La(data.La.data(), n), Lu(data.Lu.data(), n),
      gu_plus_Huu_e(data.gu_plus_Huu_e.data(), n);
  MapMatrix<NV, NZ> HuuD(data.HuuD.data(), n, 3 * n);
  MapMatrix<NZ, NZ> Q(lq.H.data(), 3 * n, 3 * n);
  MapMatrix<NZ, 1> h(lq.h.data(), 3 * n);
  auto cols = [n](const auto& M, int k) { return M.template middleCols<NV>(k * n, n); };

  // (9)–(11) with δ's Jacobians ±I (Euclidean tangent). β enters through ID_z^T β Δτ.
  Lq.noalias() = dt * (cols(D, 0).transpose() * beta);
  Lq += gq + lambda_next - lambda;
  Lv.noalias() = dt * (cols(D, 1).transpose() * beta);
  Lv += gv + dt * lambda_next + gamma_next - gamma;
  La.noalias() = dt * (cols(D, 2).transpose() * beta);
  La += ga + dt * gamma_next;
  Lu = gu - dt * beta;

  // Condensing (21)–(22). Each cost depends on one variable and ID does not depend on u, so L_zu = 0 for
  // z in (q, v, a): only ID_ỹ^T L_uu ID_ỹ and ID_ỹ^T (L_u + L_uu (ID - u)) remain. Solving for the new
  // multipliers (not increments) drops the multiplier terms: β cancels between L_z and ID_z^T L_u, and
  // λ, γ are unknowns. ID_ỹ^T L_uu ID_ỹ is symmetric: the upper blocks are formed, then mirrored.
  HuuD.noalias() = Huu * D;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r <= c; ++r)
      Q.template block<NV, NV>(r * n, c * n, n, n).noalias() = cols(D, r).transpose() * cols(HuuD, c);
  for (int c = 0; c < 3; ++c)
    for (int r = c + 1; r < 3; ++r)
      Q.template block<NV, NV>(r * n, c * n, n, n) = Q.template block<NV, NV>(c * n, r * n, n, n).transpose();
  Q += Hyy;
  gu_plus_Huu_e = gu;
  gu_plus_Huu_e.noalias() += Huu * e;
  h = data.g.head(3 * n);
  h.noalias() += D.transpose() * gu_plus_Huu_e;
}

void stationarityAndCondensing(int n, double dt, const Solution& s, int i, StageKKTData& data, LQStage& lq) {
  internal::dispatchNv(
      n, [&](auto nv) { stationarityAndCondensingImpl<decltype(nv)::value>(n, dt, s, i, data, lq); });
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

  stationarityAndCondensing(n, dt, s, i, data, lq);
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
