#include "kido/solver/stage_kkt.hpp"

#include "../internal/fixed_size.hpp"
#include "kido/solver/contact_stage.hpp"

namespace kido {

namespace {
const Vector kEmpty;  // a and u of the terminal stage
}  // namespace

StageKKTData::StageKKTData(const Robot& robot, const std::vector<CostPtr>& cost_terms,
                           const std::vector<ConstraintPtr>& constraints, bool terminal, int num_forces)
    : ineq(constraints, terminal ? 2 * robot.nv() : 4 * robot.nv() + num_forces) {
  const int n = robot.nv();
  const int ny = terminal ? 2 * n : 4 * n + num_forces;
  auto mark_blocks = [this](unsigned variables) {
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 5; ++c) written_blocks[r][c] |= ((variables >> r) & (variables >> c) & 1u) != 0;
  };
  for (const auto& c : cost_terms) {
    costs.push_back(c->createData(robot));
    needs_kinematics = needs_kinematics || c->needsKinematics();
    diagonal_hessian = diagonal_hessian && c->hasDiagonalHessian();
    mark_blocks(c->hessianVariables());
  }
  for (const auto& c : constraints) mark_blocks(c->hessianVariables());
  for (int k = 0; k < 5; ++k) written_blocks[k][k] = true;  // the restoration phase's proximity term
  diagonal_hessian = diagonal_hessian && ineq.m == 0;
  g = Vector::Zero(ny);
  H = Matrix::Zero(ny, ny);
  dID = Matrix::Zero(n, 3 * n);
  id_residual = Vector::Zero(n);
  state_residual = Vector::Zero(2 * n);
  Lq = Vector::Zero(n);
  Lv = Vector::Zero(n);
  La = Vector::Zero(terminal ? 0 : n);
  Lu = Vector::Zero(terminal ? 0 : n);
  condensing_factor = Matrix::Zero(3 * riccatiBlockStride(n), n);
  sqrt_weight = Vector::Zero(n);
  Huu_dID = Matrix::Zero(n, 3 * n);
  gu_plus_Huu_e = Vector::Zero(n);
  beta_dt = Vector::Zero(n);
  q_difference = Vector::Zero(n);
  // Costs of several variables (a frame velocity) and inequalities other than boxes fill off-diagonal
  // blocks of H: then it is cleared and added in full.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) off_diagonal_blocks = off_diagonal_blocks || (r != c && written_blocks[r][c]);
  hessian_coupled = off_diagonal_blocks;
}

StageKKTData::~StageKKTData() = default;

namespace {

/// Zeroes what the costs accumulate into. On the fixed-base path most costs write only their own variable's
/// diagonal block of H, so only those are cleared (the full 4n x 4n Hessian is 16 blocks), or only the
/// diagonal if nothing else is ever written; all of H if some term couples variables (hessian_coupled) or the
/// exact inverse-dynamics Hessian filled the (q, v, a) block. The contact path clears written_blocks.
void resetCostDerivatives(int n, int num_variables, StageKKTData& data) {
  data.g.setZero();
  if (data.contact) {  // the contact path's costs and constraints may couple variables: their blocks
    const int rows = static_cast<int>(data.H.rows());  // layout (q, v, a, u, f), or (q, v) if terminal
    auto size = [&](int k) { return k < 4 ? n : rows - 4 * n; };
    for (int r = 0; r < num_variables; ++r)
      for (int c = 0; c < num_variables; ++c)
        if (data.written_blocks[r][c]) data.H.block(r * n, c * n, size(r), size(c)).setZero();
    return;
  }
  if (data.hessian_coupled) {
    data.H.setZero();
    data.hessian_coupled = data.off_diagonal_blocks;
    return;
  }
  if (data.diagonal_hessian)  // the common case: quadratic costs of q, v, a, u and no inequalities
    data.H.diagonal().setZero();
  else
    for (int k = 0; k < num_variables; ++k) data.H.block(k * n, k * n, n, n).setZero();
}

/// (9)–(11) and the condensing (21)–(22) of stage i, on fixed-size views when nv allows. The condensed
/// Hessian and gradient go to the LQ stage's padded layout (block stride np, see riccati.hpp).
template <int NV>
void stationarityAndCondensingImpl(int nv, double dt, const Solution& s, int i, StageKKTData& data,
                                   LQStage& lq) {
  constexpr int NP = internal::padded(NV);
  const int n = NV == Eigen::Dynamic ? nv : NV;  // compile-time constants where they can be
  const int np = NP == Eigen::Dynamic ? nv : NP;
  using internal::ConstMapBlock;
  using internal::ConstMapMatrix;
  using internal::MapMatrix;
  using internal::product;
  constexpr int NZ = internal::times(3, NV), NZP = internal::times(3, NP);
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
  MapMatrix<NZP, NZP> Q(lq.H.data(), 3 * np, 3 * np);
  MapMatrix<NZP, 1> h(lq.h.data(), 3 * np);
  auto cols = [n](const auto& M, int k) { return M.template middleCols<NV>(k * n, n); };
  // Block (r, c) of the padded Q: its n x n top-left corner holds the entries, the rest stays zero.
  auto qblock = [n, np](auto& M, int r, int c) { return M.template block<NV, NV>(r * np, c * np, n, n); };
  auto hblock = [n](const auto& M, int r, int c) { return M.template block<NV, NV>(r * n, c * n, n, n); };

  // (9)–(11) with δ's Jacobians ±I (Euclidean tangent). β enters through ID_z^T β Δτ.
  Lq.noalias() = dt * product<NV>(cols(D, 0).transpose(), beta);
  Lq += gq + lambda_next - lambda;
  Lv.noalias() = dt * product<NV>(cols(D, 1).transpose(), beta);
  Lv += gv + dt * lambda_next + gamma_next - gamma;
  La.noalias() = dt * product<NV>(cols(D, 2).transpose(), beta);
  La += ga + dt * gamma_next;
  Lu = gu - dt * beta;
  const bool has_inequalities = data.ineq.m > 0;
  if (has_inequalities) {  // + Δτ J^T ν of (6) in (9)–(11)
    const ConstMapMatrix<NZ, 1> g_nu(data.ineq.g_nu.data(), 3 * n);
    Lq += g_nu.template segment<NV>(0, n);
    Lv += g_nu.template segment<NV>(n, n);
    La += g_nu.template segment<NV>(2 * n, n);
    Lu += ConstMapMatrix<NV, 1>(data.ineq.g_nu.data() + 3 * n, n);
  }

  // Condensing (21)–(22). Each cost depends on one variable and ID does not depend on u, so L_zu = 0 for
  // z in (q, v, a): only ID_ỹ^T L_uu ID_ỹ and ID_ỹ^T (L_u + L_uu (ID - u)) remain. Solving for the new
  // multipliers (not increments) drops the multiplier terms: β cancels between L_z and ID_z^T L_u, and
  // λ, γ are unknowns. The condensed Hessian is symmetric: only its upper blocks (r <= c) are formed, the
  // Riccati step reads no other.
  if (isNonNegativeDiagonal(Huu, n)) {
    // L_uu = W diagonal: ID_ỹ^T W ID_ỹ = T T^T with T = ID_ỹ^T W^{1/2} (3n x n), stored padded (3np x n,
    // zero rows in the padding) so that T T^T is a product of whole-packet columns into the padded Q.
    MapMatrix<NZP, NV> T(data.condensing_factor.data(), 3 * np, n);
    data.sqrt_weight = Huu.diagonal().cwiseSqrt();
    const ConstMapMatrix<NV, 1> sqrt_w(data.sqrt_weight.data(), n);
    for (int r = 0; r < 3; ++r)
      T.template middleRows<NV>(r * np, n).noalias() = cols(D, r).transpose() * sqrt_w.asDiagonal();
    if constexpr (NV == Eigen::Dynamic) {
      // Large robots: a symmetric rank-n update (half the flops of the full product), mirrored (the
      // Riccati step reads whole diagonal blocks).
      Q.setZero();
      Q.template selfadjointView<Eigen::Lower>().rankUpdate(T);
      Q.template triangularView<Eigen::StrictlyUpper>() = Q.transpose();
    } else {
      // The upper blocks only (the Riccati step reads no other), each a product of whole-packet columns.
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r <= c; ++r)
          Q.template block<NP, NP>(r * np, c * np).noalias() =
              T.template middleRows<NP>(r * np).lazyProduct(T.template middleRows<NP>(c * np).transpose());
    }
  } else {
    MapMatrix<NV, NZ> HuuD(data.Huu_dID.data(), n, 3 * n);
    HuuD.noalias() = product<NV>(Huu, D);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r <= c; ++r)
        qblock(Q, r, c).noalias() = product<NV>(cols(D, r).transpose(), cols(HuuD, c));
  }
  for (int c = 0; c < 3; ++c) {
    if (data.hessian_coupled) {
      for (int r = 0; r <= c; ++r) qblock(Q, r, c) += hblock(Hyy, r, c);
    } else {  // the cost Hessian is block diagonal (each cost depends on one variable)
      qblock(Q, c, c) += hblock(Hyy, c, c);
    }
  }
  // The inequalities' condensed slacks and duals (L̄ of the paper) add to the gradient over (q, v, a, u).
  gu_plus_Huu_e = gu;
  if (has_inequalities) gu_plus_Huu_e += ConstMapMatrix<NV, 1>(data.ineq.barrier_gradient.data() + 3 * n, n);
  gu_plus_Huu_e.noalias() += product<NV>(Huu, e);
  for (int r = 0; r < 3; ++r) {
    auto hr = h.template segment<NV>(r * np, n);
    hr = data.g.template segment<NV>(r * n, n);
    if (has_inequalities) hr += data.ineq.barrier_gradient.template segment<NV>(r * n, n);
    hr.noalias() += product<NV>(cols(D, r).transpose(), gu_plus_Huu_e);
  }
  if (data.ineq.couples_controls) {
    // An inequality coupling u with (q, v, a) makes L_zu non-zero: the general terms of (21)/(22),
    // ID^T L_uz + L_zu ID and L_zu (ID - u).
    const ConstMapBlock<NZ, NV> Hyu(data.H.data() + 3 * n * ld, 3 * n, n, Eigen::OuterStride<>(ld));
    for (int r = 0; r < 3; ++r) {
      const auto Hru = Hyu.template middleRows<NV>(r * n, n);
      for (int c = r; c < 3; ++c) {
        qblock(Q, r, c).noalias() += Hru * cols(D, c);
        qblock(Q, r, c).noalias() +=
            cols(D, r).transpose() * Hyu.template middleRows<NV>(c * n, n).transpose();
      }
      h.template segment<NV>(r * np, n).noalias() += Hru * e;
    }
  }
}

/// (19) and (16) of stage i on fixed-size views.
template <int NV>
void expandStageImpl(int nv, double dt, const StageKKTData& data, int i, Direction& d) {
  const int n = NV == Eigen::Dynamic ? nv : NV;
  using internal::ConstMapBlock;
  using internal::ConstMapMatrix;
  using internal::MapMatrix;
  using internal::product;
  constexpr int NZ = internal::times(3, NV);
  const int ld = 4 * n;
  const ConstMapMatrix<NV, NZ> D(data.dID.data(), n, 3 * n);
  const ConstMapBlock<NV, NV> Huu(data.H.data() + 3 * n * ld + 3 * n, n, n, Eigen::OuterStride<>(ld));
  const ConstMapMatrix<NV, 1> e(data.id_residual.data(), n), gu(data.g.data() + 3 * n, n),
      dq(d.dq[i].data(), n), dv(d.dv[i].data(), n), da(d.da[i].data(), n);
  MapMatrix<NV, 1> du(d.du[i].data(), n), beta(d.beta[i].data(), n);
  // (19): Δu = ID_q Δq + ID_v Δv + ID_a Δa + (ID - u).
  du = e;
  du.noalias() += product<NV>(D.template leftCols<NV>(n), dq);
  du.noalias() += product<NV>(D.template middleCols<NV>(n, n), dv);
  du.noalias() += product<NV>(D.template rightCols<NV>(n), da);
  // (16): β⁺ Δτ = L_u + L_uu Δu with L_u = g_u - β Δτ, i.e. the new multiplier is (g_u + L_uu Δu) / Δτ
  // (g_u and L_uu including the inequalities' condensed terms, and L_uz Δz if they couple u with z).
  beta = gu;
  if (data.ineq.m > 0) beta += ConstMapMatrix<NV, 1>(data.ineq.barrier_gradient.data() + 3 * n, n);
  beta.noalias() += product<NV>(Huu, du);
  if (data.ineq.couples_controls) {
    const ConstMapBlock<NZ, NV> Hyu(data.H.data() + 3 * n * ld, 3 * n, n, Eigen::OuterStride<>(ld));
    beta.noalias() += Hyu.template topRows<NV>(n).transpose() * dq;
    beta.noalias() += Hyu.template middleRows<NV>(n, n).transpose() * dv;
    beta.noalias() += Hyu.template bottomRows<NV>(n).transpose() * da;
  }
  beta /= dt;
}

void stationarityAndCondensing(int n, double dt, const Solution& s, int i, StageKKTData& data, LQStage& lq) {
  internal::dispatchNv(
      n, [&](auto nv) { stationarityAndCondensingImpl<decltype(nv)::value>(n, dt, s, i, data, lq); });
}

}  // namespace

double evaluateStageCosts(const std::vector<CostPtr>& terms, const Robot& robot, RobotData& robot_data,
                          const StagePoint& x, double scale, int num_variables, StageKKTData& data) {
  if (data.needs_kinematics) robot.computeKinematicsAndJacobians(robot_data, x.q);
  resetCostDerivatives(robot.nv(), num_variables, data);
  double cost = 0;
  for (std::size_t k = 0; k < terms.size(); ++k)
    cost += terms[k]->calcAndDiff(*data.costs[k], robot, robot_data, x, scale, data.g, data.H);
  return scale * cost;
}

double evaluateProximity(const Robot& robot, const StagePoint& y, const StagePoint& reference, double zeta,
                         double scale, int num_variables, StageKKTData& data) {
  const int n = robot.nv();
  resetCostDerivatives(n, num_variables, data);
  const double w = scale * zeta;
  robot.subtract(y.q, reference.q, data.q_difference);
  double squared = data.q_difference.squaredNorm();
  data.g.head(n) = w * data.q_difference;  // the difference's Jacobian taken as I (a proximity term)
  auto add = [&](const Vector& x, const Vector& x_reference, int offset) {
    if (x.size() == 0) return;
    data.g.segment(offset, x.size()) = w * (x - x_reference);
    squared += (x - x_reference).squaredNorm();
  };
  add(y.v, reference.v, n);
  if (num_variables > 2) {
    add(y.a, reference.a, 2 * n);
    add(y.u, reference.u, 3 * n);
    add(y.f, reference.f, 4 * n);
  }
  data.H.diagonal().array() += w;
  return 0.5 * w * squared;
}

void stateEquationResidual(const Robot& robot, const Solution& s, int i, double dt, StageKKTData& data) {
  const int n = robot.nv();
  auto rq = data.state_residual.head(n);
  robot.subtract(s.q[i], s.q[i + 1], rq);
  rq += dt * s.v[i];
  data.state_residual.tail(n) = s.v[i] - s.v[i + 1] + dt * s.a[i];
}

void evaluateStage(const Problem& problem, int i, const Solution& s, RobotData& robot_data,
                   StageKKTData& data, LQStage& lq, bool exact_hessian, double barrier,
                   const RestorationTerms* restoration) {
  const Robot& robot = problem.robot();
  const int n = robot.nv();
  const double dt = problem.timeStep();
  const Vector &q = s.q[i], &v = s.v[i], &a = s.a[i], &u = s.u[i];

  robot.rneaDerivatives(robot_data, q, v, a, data.dID);
  data.id_residual = robot_data.pin.tau - u;

  const StagePoint y{q, v, a, u};
  if (restoration) {
    const Solution& r = *restoration->reference;
    data.cost =
        evaluateProximity(robot, y, {r.q[i], r.v[i], r.a[i], r.u[i]}, restoration->proximity, dt, 4, data);
  } else {
    data.cost = evaluateStageCosts(problem.runningCosts(i), robot, robot_data, y, dt, 4, data);
  }
  if (exact_hessian) {
    data.beta_dt = dt * s.beta[i];
    robot.addInverseDynamicsHessian(robot_data, q, v, a, data.beta_dt, data.H.topLeftCorner(3 * n, 3 * n));
    data.hessian_coupled = true;
  }
  evaluateInequalities(problem.runningConstraints(i), robot, y, s.s[i], s.nu[i], barrier, dt, data.ineq,
                       data.H, restoration ? &s.p[i] : nullptr, restoration ? restoration->penalty : 0.0);
  data.cost += data.ineq.penalty_value;

  stateEquationResidual(robot, s, i, dt, data);
  const auto rq = data.state_residual.head(n), rv = data.state_residual.tail(n);

  stationarityAndCondensing(n, dt, s, i, data, lq);
  lq.offsetSegment(0) = rq;
  lq.offsetSegment(1) = rv;

  data.primal_squared = data.state_residual.squaredNorm() + dt * dt * data.id_residual.squaredNorm();
  data.dual_squared =
      data.Lq.squaredNorm() + data.Lv.squaredNorm() + data.La.squaredNorm() + data.Lu.squaredNorm();
  data.constraint_l1 = data.state_residual.lpNorm<1>() + dt * data.id_residual.lpNorm<1>();
}

void evaluateTerminal(const Problem& problem, const Solution& s, RobotData& robot_data, StageKKTData& data,
                      LQTerminal& terminal, double barrier, const RestorationTerms* restoration) {
  const Robot& robot = problem.robot();
  const int n = robot.nv();
  const int N = problem.numStages();
  const StagePoint y{s.q[N], s.v[N], kEmpty, kEmpty};
  if (restoration) {
    const Solution& r = *restoration->reference;
    data.cost =
        evaluateProximity(robot, y, {r.q[N], r.v[N], kEmpty, kEmpty}, restoration->proximity, 1.0, 2, data);
  } else {
    data.cost = evaluateStageCosts(problem.terminalCosts(), robot, robot_data, y, 1.0, 2, data);
  }
  evaluateInequalities(problem.terminalConstraints(), robot, y, s.s[N], s.nu[N], barrier, 1.0, data.ineq,
                       data.H, restoration ? &s.p[N] : nullptr, restoration ? restoration->penalty : 0.0);
  data.cost += data.ineq.penalty_value;
  // (8) with δ_{q_N}(q_{N-1}, q_N) = -I.
  data.Lq = data.g.head(n) - s.lambda[N];
  data.Lv = data.g.tail(n) - s.gamma[N];
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) terminal.hessianBlock(r, c) = data.H.block(r * n, c * n, n, n);
    terminal.gradientSegment(r) = data.g.segment(r * n, n);
  }
  if (data.ineq.m > 0) {
    data.Lq += data.ineq.g_nu.head(n);
    data.Lv += data.ineq.g_nu.tail(n);
    terminal.gradientSegment(0) += data.ineq.barrier_gradient.head(n);
    terminal.gradientSegment(1) += data.ineq.barrier_gradient.tail(n);
  }
  data.primal_squared = 0;
  data.dual_squared = data.Lq.squaredNorm() + data.Lv.squaredNorm();
  data.constraint_l1 = 0;
}

void shiftStageBarrier(const Problem& problem, int i, const Solution& s, StageKKTData& data, LQStage& lq,
                       double barrier, double delta) {
  if (data.ineq.m == 0) return;
  const int n = problem.robot().nv();
  shiftBarrier(problem.runningConstraints(i), s.s[i], s.nu[i], barrier, delta, problem.timeStep(), data.ineq,
               data.ineq.penalty > 0 ? &s.p[i] : nullptr);
  // (22): h_r += Δb_r + ID_rᵀ Δb_u for r in (q, v, a), where Δb is the barrier gradient's change.
  const Vector& shift = data.ineq.barrier_shift;
  const auto shift_u = shift.segment(3 * n, n);
  data.gu_plus_Huu_e += shift_u;
  for (int r = 0; r < 3; ++r) {
    auto hr = lq.h.segment(r * lq.np, n);
    hr += shift.segment(r * n, n);
    hr.noalias() += data.dID.middleCols(r * n, n).transpose() * shift_u;
  }
}

void shiftTerminalBarrier(const Problem& problem, const Solution& s, StageKKTData& data, LQTerminal& terminal,
                          double barrier, double delta) {
  if (data.ineq.m == 0) return;
  const int n = problem.robot().nv(), N = problem.numStages();
  shiftBarrier(problem.terminalConstraints(), s.s[N], s.nu[N], barrier, delta, 1.0, data.ineq,
               data.ineq.penalty > 0 ? &s.p[N] : nullptr);
  for (int r = 0; r < 2; ++r) terminal.gradientSegment(r) += data.ineq.barrier_shift.segment(r * n, n);
}

void expandStage(const Problem& problem, int i, const Solution& s, StageKKTData& data, Direction& d) {
  const int n = problem.robot().nv();
  internal::dispatchNv(
      n, [&](auto nv) { expandStageImpl<decltype(nv)::value>(n, problem.timeStep(), data, i, d); });
  const bool elastic = data.ineq.penalty > 0;
  expandInequalities(problem.runningConstraints(i), StagePoint{d.dq[i], d.dv[i], d.da[i], d.du[i]}, s.s[i],
                     s.nu[i], data.ineq, d.ds[i], d.dnu[i], elastic ? &s.p[i] : nullptr,
                     elastic ? &d.dp[i] : nullptr);
}

void expandTerminal(const Problem& problem, const Solution& s, StageKKTData& data, Direction& d) {
  const int N = problem.numStages();
  const bool elastic = data.ineq.penalty > 0;
  expandInequalities(problem.terminalConstraints(), StagePoint{d.dq[N], d.dv[N], kEmpty, kEmpty}, s.s[N],
                     s.nu[N], data.ineq, d.ds[N], d.dnu[N], elastic ? &s.p[N] : nullptr,
                     elastic ? &d.dp[N] : nullptr);
}

void initialStateResidual(const Problem& problem, const Solution& s, Vector& residual) {
  const int n = problem.robot().nv();
  auto rq = residual.head(n);
  problem.robot().subtract(problem.initialConfiguration(), s.q[0], rq);
  residual.tail(n) = problem.initialVelocity() - s.v[0];
}

}  // namespace kido
