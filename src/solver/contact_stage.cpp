#include "kido/solver/contact_stage.hpp"

#include "kido/solver/stage_kkt.hpp"

namespace kido {

namespace {

ContactSet activeContacts(const Problem& problem, int stage) {
  std::vector<Contact> contacts;
  if (stage >= problem.numStages()) return ContactSet();
  for (int k : problem.contacts().activeContacts(stage)) {
    const ContactDeclaration& c = problem.contacts().contact(k);
    contacts.push_back({c.frame_name, c.type});
  }
  return ContactSet(problem.robot(), contacts);
}

/// Base block (6 x 6, the free-flyer) of A_qq = -J2⁻¹ J1 and A_qv = -Δτ J2⁻¹, and b_q = -J2⁻¹ r_q.
void stateEquationBase(const ContactStageData& c, double dt, ConstrainedLQStage& lq) {
  const Matrix6 J2_inv = c.J2_base.inverse();  // 6 x 6, fixed size: no heap
  lq.G.noalias() = -J2_inv * c.J1_base;
  lq.F = -dt * J2_inv;
}

}  // namespace

ContactStageData::ContactStageData(const Problem& problem, int stage)
    : contacts(activeContacts(problem, stage)) {
  const Robot& robot = problem.robot();
  const bool terminal = stage >= problem.numStages();
  n = robot.nv();
  nf = problem.contacts().numForces(stage);
  num_passive = terminal ? 0 : robot.numPassiveJoints();
  nc = num_passive + nf;
  dID = Matrix::Zero(n, 3 * n + nf);
  equality = Vector::Zero(nc);
  baumgarte_jacobian = Matrix::Zero(nf, 3 * n);
  J1_base.setIdentity();
  J2_base = -Matrix6::Identity();
  J2_incoming = -Matrix6::Identity();
  Lf = Vector::Zero(nf);
  Huu_dID = Matrix::Zero(n, 3 * n + nf);
  gu_tilde = Vector::Zero(n);
  du_scratch = Vector::Zero(n);
}

void evaluateContactStage(const Problem& problem, int i, const Solution& s, RobotData& robot_data,
                          StageKKTData& data, ConstrainedLQStage& lq, double barrier,
                          const RestorationTerms* restoration) {
  const Robot& robot = problem.robot();
  ContactStageData& c = *data.contact;
  const int n = c.n, nf = c.nf, np = c.num_passive, nz = 3 * n + nf;
  const double dt = problem.timeStep();
  const Vector &q = s.q[i], &v = s.v[i], &a = s.a[i], &u = s.u[i], &f = s.f[i];
  const BaumgarteGains& gains = problem.baumgarteGains();

  // (2) with the contact forces as external forces: ID(q, v, a, f) = M a + h - Σ Jᵀ f, and [ID_z].
  inverseDynamicsDerivatives(robot, robot_data, c.contacts, q, v, a, f, c.dID);
  data.id_residual = robot_data.pin.tau - u;

  // (5): passive torques and the Baumgarte equalities, r = acc + k_v vel + k_p err per active contact.
  c.equality.head(np) = u.head(np);
  if (nf > 0) {
    // References are values of the problem (they may change between solves, e.g. in MPC).
    const auto& active = problem.contacts().activeContacts(i);
    for (int k = 0; k < static_cast<int>(active.size()); ++k)
      c.contacts.setReference(k, problem.contacts().contact(active[k]).reference);
    contactResidualDerivatives(robot, robot_data, c.contacts, gains, q, v, a, c.equality.tail(nf),
                               c.baumgarte_jacobian, /*kinematics_ready=*/true);  // by the ID derivatives
  }

  const StagePoint y{q, v, a, u, f, problem.contacts().forceOffsets(i)};
  if (restoration) {
    const Solution& r = *restoration->reference;
    data.cost = evaluateProximity(robot, y, {r.q[i], r.v[i], r.a[i], r.u[i], r.f[i]}, restoration->proximity,
                                  dt, 5, data);
  } else {
    data.cost = evaluateStageCosts(problem.runningCosts(i), robot, robot_data, y, dt, 5, data);
  }
  evaluateInequalities(problem.runningConstraints(i), robot, y, s.s[i], s.nu[i], barrier, dt, data.ineq,
                       data.H, restoration ? &s.p[i] : nullptr, restoration ? restoration->penalty : 0.0);
  data.cost += data.ineq.penalty_value;

  // (4) and the base blocks of δ's Jacobians (identity elsewhere).
  stateEquationResidual(robot, s, i, dt, data);
  const auto rq = data.state_residual.head(n), rv = data.state_residual.tail(n);
  const bool floating = robot.hasFloatingBase();
  if (floating) {
    robot.subtractJacobiansBase(q, s.q[i + 1], c.J1_base, c.J2_base);
    Matrix6 unused;  // ∂δ/∂q_{i-1}
    robot.subtractJacobiansBase(i == 0 ? problem.initialConfiguration() : s.q[i - 1], q, unused,
                                c.J2_incoming);
  }

  // Stationarity (9)–(11) and ∂L/∂f, with (5) and (2) entering as Δτ μᵀ C and Δτ βᵀ (ID - u).
  const auto ID_q = c.dID.leftCols(n), ID_v = c.dID.middleCols(n, n), ID_a = c.dID.middleCols(2 * n, n);
  const auto ID_f = c.dID.rightCols(nf);
  const Vector &beta = s.beta[i], &mu = s.mu[i];
  const auto mu_c = mu.tail(nf);
  data.Lq.noalias() = dt * ID_q.transpose() * beta;
  data.Lv.noalias() = dt * ID_v.transpose() * beta;
  data.La.noalias() = dt * ID_a.transpose() * beta;
  c.Lf.noalias() = dt * ID_f.transpose() * beta;
  if (nf > 0) {
    data.Lq.noalias() += dt * c.baumgarte_jacobian.leftCols(n).transpose() * mu_c;
    data.Lv.noalias() += dt * c.baumgarte_jacobian.middleCols(n, n).transpose() * mu_c;
    data.La.noalias() += dt * c.baumgarte_jacobian.rightCols(n).transpose() * mu_c;
  }
  // λ terms: J1ᵀ λ_{i+1} + J2_inᵀ λ_i, ±I outside the base block.
  data.Lq += data.g.segment(0, n) + s.lambda[i + 1] - s.lambda[i];
  if (floating) {
    data.Lq.head<6>() += (c.J1_base.transpose() - Matrix6::Identity()) * s.lambda[i + 1].head<6>() +
                         (c.J2_incoming.transpose() + Matrix6::Identity()) * s.lambda[i].head<6>();
  }
  data.Lv += data.g.segment(n, n) + dt * s.lambda[i + 1] + s.gamma[i + 1] - s.gamma[i];
  data.La += data.g.segment(2 * n, n) + dt * s.gamma[i + 1];
  data.Lu = data.g.segment(3 * n, n) - dt * beta;
  data.Lu.head(np) += dt * mu.head(np);
  c.Lf += data.g.segment(4 * n, nf);
  const bool has_inequalities = data.ineq.m > 0;
  if (has_inequalities) {
    data.Lq += data.ineq.g_nu.segment(0, n);
    data.Lv += data.ineq.g_nu.segment(n, n);
    data.La += data.ineq.g_nu.segment(2 * n, n);
    data.Lu += data.ineq.g_nu.segment(3 * n, n);
    c.Lf += data.ineq.g_nu.segment(4 * n, nf);
  }

  // Condensing (21)–(24) over z = (q, v, a, f), the LQ order (x, w). H is the full Lagrangian Hessian in
  // the stage layout (q, v, a, u, f): gather its z rows and columns, then add the torque terms.
  const int ny = 4 * n + nf;
  const auto H = data.H.topLeftCorner(ny, ny);
  auto Q = lq.H.topLeftCorner(nz, nz);
  Q.topLeftCorner(3 * n, 3 * n) = H.topLeftCorner(3 * n, 3 * n);
  Q.topRightCorner(3 * n, nf) = H.block(0, 4 * n, 3 * n, nf);
  Q.bottomLeftCorner(nf, 3 * n) = H.block(4 * n, 0, nf, 3 * n);
  Q.bottomRightCorner(nf, nf) = H.block(4 * n, 4 * n, nf, nf);
  const auto Huu = H.block(3 * n, 3 * n, n, n);
  if (isNonNegativeDiagonal(Huu, n)) {
    // Torque costs and bounds give a diagonal L_uu: ID_zᵀ L_uu ID_z (21) as a symmetric rank-n update of
    // the upper triangle, all the Riccati step reads (half the flops of the general product).
    c.Huu_dID.noalias() = Huu.diagonal().cwiseSqrt().asDiagonal() * c.dID;
    // Rows of zero weight add nothing: on a floating base those of the passive joints, whose torques (5)
    // fixes to zero (a third of ANYmal's rows).
    const int skip = c.num_passive > 0 && Huu.diagonal().head(c.num_passive).isZero(0.0) ? c.num_passive : 0;
    Q.selfadjointView<Eigen::Upper>().rankUpdate(c.Huu_dID.bottomRows(n - skip).transpose());
  } else {
    c.Huu_dID.noalias() = Huu * c.dID;
    Q.noalias() += c.dID.transpose() * c.Huu_dID;
  }
  c.gu_tilde = data.g.segment(3 * n, n);
  if (has_inequalities) c.gu_tilde += data.ineq.barrier_gradient.segment(3 * n, n);
  c.gu_tilde.noalias() += Huu * data.id_residual;
  auto hz = lq.h.head(nz);
  hz.head(3 * n) = data.g.head(3 * n);
  hz.tail(nf) = data.g.segment(4 * n, nf);
  if (has_inequalities) {
    hz.head(3 * n) += data.ineq.barrier_gradient.head(3 * n);
    hz.tail(nf) += data.ineq.barrier_gradient.segment(4 * n, nf);
  }
  hz.noalias() += c.dID.transpose() * c.gu_tilde;
  if (data.ineq.couples_controls) {  // L_zu ≠ 0: ID_zᵀ L_uz + L_zu ID_z and L_zu (ID - u)
    for (int blk = 0; blk < 2; ++blk) {
      const int row = blk == 0 ? 0 : 4 * n, zrow = blk == 0 ? 0 : 3 * n, rows = blk == 0 ? 3 * n : nf;
      const auto Hzu = H.block(row, 3 * n, rows, n);
      Q.middleRows(zrow, rows).noalias() += Hzu * c.dID;
      Q.middleCols(zrow, rows).noalias() += c.dID.transpose() * Hzu.transpose();
      hz.segment(zrow, rows).noalias() += Hzu * data.id_residual;
    }
  }
  // Condensed equalities (23)/(24): D = [S_p ID_z; r_z], d = [S_p ID; r], split into D_x and D_w.
  lq.Dx.topRows(np) = c.dID.topLeftCorner(np, 2 * n);
  lq.Dw.topRows(np) = c.dID.topRightCorner(np, n + nf);
  lq.d.head(np) = robot_data.pin.tau.head(np);
  if (nf > 0) {
    lq.Dx.bottomRows(nf) = c.baumgarte_jacobian.leftCols(2 * n);
    lq.Dw.bottomLeftCorner(nf, n) = c.baumgarte_jacobian.rightCols(n);
    lq.Dw.bottomRightCorner(nf, nf).setZero();
    lq.d.tail(nf) = c.equality.tail(nf);
  }
  // State equation of the LQ subproblem.
  lq.b.head(n) = rq;
  lq.b.tail(n) = rv;
  if (floating) {
    stateEquationBase(c, dt, lq);
    lq.b.head<6>() = -(c.J2_base.inverse() * rq.head<6>());
  }

  data.primal_squared = data.state_residual.squaredNorm() + dt * dt * data.id_residual.squaredNorm() +
                        dt * dt * c.equality.squaredNorm();
  data.dual_squared = data.Lq.squaredNorm() + data.Lv.squaredNorm() + data.La.squaredNorm() +
                      data.Lu.squaredNorm() + c.Lf.squaredNorm();
  data.constraint_l1 =
      data.state_residual.lpNorm<1>() + dt * data.id_residual.lpNorm<1>() + dt * c.equality.lpNorm<1>();
}

void evaluateContactTerminal(const Problem& problem, const Solution& s, RobotData& robot_data,
                             StageKKTData& data, ConstrainedLQTerminal& terminal, double barrier,
                             const RestorationTerms* restoration) {
  const Robot& robot = problem.robot();
  ContactStageData& c = *data.contact;
  const int n = robot.nv(), N = problem.numStages();
  const StagePoint y{s.q[N], s.v[N], emptyVector(), emptyVector()};
  if (restoration) {
    const Solution& r = *restoration->reference;
    data.cost = evaluateProximity(robot, y, {r.q[N], r.v[N], emptyVector(), emptyVector()},
                                  restoration->proximity, 1.0, 2, data);
  } else {
    data.cost = evaluateStageCosts(problem.terminalCosts(), robot, robot_data, y, 1.0, 2, data);
  }
  evaluateInequalities(problem.terminalConstraints(), robot, y, s.s[N], s.nu[N], barrier, 1.0, data.ineq,
                       data.H, restoration ? &s.p[N] : nullptr, restoration ? restoration->penalty : 0.0);
  data.cost += data.ineq.penalty_value;
  // (8): g_q + J2(q_{N-1}, q_N)ᵀ λ_N, g_v - γ_N.
  data.Lq = data.g.head(n) - s.lambda[N];
  if (robot.hasFloatingBase()) {
    Matrix6 unused;
    robot.subtractJacobiansBase(s.q[N - 1], s.q[N], unused, c.J2_incoming);
    data.Lq.head<6>() += (c.J2_incoming.transpose() + Matrix6::Identity()) * s.lambda[N].head<6>();
  }
  data.Lv = data.g.tail(n) - s.gamma[N];
  terminal.H = data.H.topLeftCorner(2 * n, 2 * n);
  terminal.h = data.g.head(2 * n);
  if (data.ineq.m > 0) {
    data.Lq += data.ineq.g_nu.head(n);
    data.Lv += data.ineq.g_nu.tail(n);
    terminal.h += data.ineq.barrier_gradient;
  }
  data.primal_squared = 0;
  data.dual_squared = data.Lq.squaredNorm() + data.Lv.squaredNorm();
  data.constraint_l1 = 0;
}

void shiftContactStageBarrier(const Problem& problem, int i, const Solution& s, StageKKTData& data,
                              ConstrainedLQStage& lq, double barrier, double delta) {
  if (data.ineq.m == 0) return;
  ContactStageData& c = *data.contact;
  const int n = c.n, nf = c.nf;
  shiftBarrier(problem.runningConstraints(i), s.s[i], s.nu[i], barrier, delta, problem.timeStep(), data.ineq,
               data.ineq.penalty > 0 ? &s.p[i] : nullptr);
  // The condensed gradient over z = (q, v, a, f) gains Δb_z + ID_zᵀ Δb_u (Δb: the barrier gradient's change).
  const Vector& shift = data.ineq.barrier_shift;
  const auto shift_u = shift.segment(3 * n, n);
  c.gu_tilde += shift_u;
  auto hz = lq.h.head(3 * n + nf);
  hz.head(3 * n) += shift.head(3 * n);
  hz.tail(nf) += shift.segment(4 * n, nf);
  hz.noalias() += c.dID.transpose() * shift_u;
}

void shiftContactTerminalBarrier(const Problem& problem, const Solution& s, StageKKTData& data,
                                 ConstrainedLQTerminal& terminal, double barrier, double delta) {
  if (data.ineq.m == 0) return;
  const int N = problem.numStages();
  shiftBarrier(problem.terminalConstraints(), s.s[N], s.nu[N], barrier, delta, 1.0, data.ineq,
               data.ineq.penalty > 0 ? &s.p[N] : nullptr);
  terminal.h += data.ineq.barrier_shift;
}

void contactInitialState(const Problem& problem, const Solution& s, StageKKTData& stage0, Vector& residual,
                         Vector& x0) {
  const Robot& robot = problem.robot();
  const int n = robot.nv();
  auto rq = residual.head(n);
  robot.subtract(problem.initialConfiguration(), s.q[0], rq);
  residual.tail(n) = problem.initialVelocity() - s.v[0];
  x0 = residual;
  if (robot.hasFloatingBase()) {  // δ(q̄, q_0) + J2 Δq_0 = 0
    const Matrix6& J2 = stage0.contact->J2_incoming;
    x0.head<6>() = -(J2.inverse() * rq.head<6>());
  }
}

void expandContactStage(const Problem& problem, int i, const Solution& s, StageKKTData& data, Direction& d) {
  ContactStageData& c = *data.contact;
  const int n = c.n, nf = c.nf, np = c.num_passive;
  const double dt = problem.timeStep();
  // (19): Δu = ID_q Δq + ID_v Δv + ID_a Δa + ID_f Δf + (ID - u).
  Vector& du = d.du[i];
  du = data.id_residual;
  du.noalias() += c.dID.leftCols(n) * d.dq[i];
  du.noalias() += c.dID.middleCols(n, n) * d.dv[i];
  du.noalias() += c.dID.middleCols(2 * n, n) * d.da[i];
  du.noalias() += c.dID.rightCols(nf) * d.df[i];
  // The Riccati step returns Δτ μ⁺ in d.mu[i]; (16): β⁺ Δτ = L_u + L_uu Δu + L_uz Δz + Δτ S_pᵀ μ_p⁺.
  d.mu[i] /= dt;
  Vector& beta = d.beta[i];
  beta = data.g.segment(3 * n, n);
  if (data.ineq.m > 0) beta += data.ineq.barrier_gradient.segment(3 * n, n);
  beta.noalias() += data.H.block(3 * n, 3 * n, n, n) * du;
  if (data.ineq.couples_controls) {
    beta.noalias() += data.H.block(3 * n, 0, n, n) * d.dq[i];
    beta.noalias() += data.H.block(3 * n, n, n, n) * d.dv[i];
    beta.noalias() += data.H.block(3 * n, 2 * n, n, n) * d.da[i];
    beta.noalias() += data.H.block(3 * n, 4 * n, n, nf) * d.df[i];
  }
  beta /= dt;
  beta.head(np) += d.mu[i].head(np);
  // λ⁺_i = -J2_inᵀ⁻¹ π_q,i on the base (π_q = λ elsewhere).
  if (problem.robot().hasFloatingBase())
    d.lambda[i].head<6>() = -(c.J2_incoming.transpose().inverse() * d.lambda[i].head<6>());
  expandInequalities(
      problem.runningConstraints(i),
      StagePoint{d.dq[i], d.dv[i], d.da[i], d.du[i], d.df[i], problem.contacts().forceOffsets(i)}, s.s[i],
      s.nu[i], data.ineq, d.ds[i], d.dnu[i], data.ineq.penalty > 0 ? &s.p[i] : nullptr, &d.dp[i]);
}

void expandContactTerminal(const Problem& problem, const Solution& s, StageKKTData& data, Direction& d) {
  const int N = problem.numStages();
  if (problem.robot().hasFloatingBase())
    d.lambda[N].head<6>() = -(data.contact->J2_incoming.transpose().inverse() * d.lambda[N].head<6>());
  expandInequalities(problem.terminalConstraints(),
                     StagePoint{d.dq[N], d.dv[N], emptyVector(), emptyVector()}, s.s[N], s.nu[N], data.ineq,
                     d.ds[N], d.dnu[N], data.ineq.penalty > 0 ? &s.p[N] : nullptr, &d.dp[N]);
}

}  // namespace kido
