#include "kido/solver/dense_newton.hpp"

#include <Eigen/LU>

#include "kido/solver/contact_stage.hpp"

namespace kido {

Direction solveDenseNewtonSystem(const Solver& solver) {
  const Problem& problem = solver.problem();
  const Robot& robot = problem.robot();
  const Solution& s = solver.solution();
  const int n = robot.nv(), N = problem.numStages();
  const double dt = problem.timeStep();
  // Primal: (q, v, a, u, f) per stage, (q, v) terminal. Dual: initial state, then per stage the state
  // equation, the inverse dynamics and the equalities (5). Then, per stage with inequalities, Δs_i and ν⁺_i.
  auto nf = [&](int i) { return i < N ? problem.contacts().numForces(i) : 0; };
  auto nc = [&](int i) { return solver.usesContactPath() && i < N ? problem.numEqualities(i) : 0; };
  std::vector<int> primal_offset(N + 2), dual_offset(N + 1);
  for (int i = 0; i <= N; ++i) primal_offset[i + 1] = primal_offset[i] + (i < N ? 4 * n + nf(i) : 2 * n);
  const int np = primal_offset[N + 1];
  dual_offset[0] = np + 2 * n;
  for (int i = 0; i < N; ++i) dual_offset[i + 1] = dual_offset[i] + 3 * n + nc(i);
  const int nd = dual_offset[N] - np;
  std::vector<int> ineq_offset(N + 1);
  int nineq = 0;
  for (int i = 0; i <= N; ++i) {
    ineq_offset[i] = np + nd + nineq;
    const StageInequalityData& d = solver.stageData(i).ineq;
    nineq += (d.penalty > 0 ? 3 : 2) * d.m;  // Δs, ν⁺ (and Δp of the restoration phase's elastic rows)
  }
  const int nz = np + nd + nineq;
  auto qi = [&](int i) { return primal_offset[i]; };  // offset of q_i; v_i, a_i, u_i, f_i follow
  Matrix K = Matrix::Zero(nz, nz);
  Vector rhs = Vector::Zero(nz);
  const Matrix I = Matrix::Identity(n, n);
  Matrix d1(n, n), d0(n, n);
  Vector r(n);

  for (int i = 0; i <= N; ++i) {
    const StageKKTData& st = solver.stageData(i);
    const int ny = i < N ? 4 * n + nf(i) : 2 * n;
    K.block(qi(i), qi(i), ny, ny) = st.H.topLeftCorner(ny, ny);
    rhs.segment(qi(i), ny) = -st.g.head(ny);
  }
  // Initial state (3), linearised as (17).
  int row = np;
  robot.subtractJacobians(problem.initialConfiguration(), s.q[0], d1, d0);
  robot.subtract(problem.initialConfiguration(), s.q[0], r);
  K.block(row, qi(0), n, n) = d0;
  K.block(row + n, qi(0) + n, n, n) = -I;
  rhs.segment(row, n) = -r;
  rhs.segment(row + n, n) = -(problem.initialVelocity() - s.v[0]);
  for (int i = 0; i < N; ++i) {
    row = dual_offset[i];
    // State equation (4), linearised as (18).
    robot.subtractJacobians(s.q[i], s.q[i + 1], d1, d0);
    robot.subtract(s.q[i], s.q[i + 1], r);
    K.block(row, qi(i), n, n) = d1;
    K.block(row, qi(i) + n, n, n) = dt * I;
    K.block(row, qi(i + 1), n, n) = d0;
    rhs.segment(row, n) = -(r + dt * s.v[i]);
    K.block(row + n, qi(i) + n, n, n) = I;
    K.block(row + n, qi(i) + 2 * n, n, n) = dt * I;
    K.block(row + n, qi(i + 1) + n, n, n) = -I;
    rhs.segment(row + n, n) = -(s.v[i] - s.v[i + 1] + dt * s.a[i]);
    // Inverse dynamics (2) times Δτ, linearised as (19).
    const StageKKTData& st = solver.stageData(i);
    const int fi = qi(i) + 4 * n;
    if (st.contact) {  // ID(q, v, a, f): [ID_q, ID_v, ID_a] then ID_f
      const ContactStageData& c = *st.contact;
      K.block(row + 2 * n, qi(i), n, 3 * n) = dt * c.dID.leftCols(3 * n);
      K.block(row + 2 * n, fi, n, nf(i)) = dt * c.dID.rightCols(nf(i));
      // (5) times Δτ: S_p Δu = -S_p u, r_y Δy = -r.
      const int er = row + 3 * n, p = c.num_passive;
      K.block(er, qi(i) + 3 * n, p, p) = dt * Matrix::Identity(p, p);
      K.block(er + p, qi(i), c.nf, 3 * n) = dt * c.baumgarte_jacobian;
      rhs.segment(er, c.nc) = -dt * c.equality;
    } else {
      K.block(row + 2 * n, qi(i), n, 3 * n) = dt * st.dID;
    }
    K.block(row + 2 * n, qi(i) + 3 * n, n, n) = -dt * I;
    rhs.segment(row + 2 * n, n) = -dt * st.id_residual;
  }
  K.block(0, np, np, nd) = K.block(np, 0, nd, np).transpose();

  // Inequalities (6)/(7)/(12), not eliminated: scale·J^T ν⁺ in the stationarity of y, the linearised
  // g + s = 0 and the linearised complementarity S ν⁺ + N Δs = ε. The stage Hessian the solver built
  // already holds the condensed barrier term scale·J^T diag(σ) J: it is taken out again here. Elastic rows
  // (restoration phase): g + s - p = 0 and the complementarity of p with its dual ρ - ν,
  // (ρ - ν) Δp - p ν⁺ = ε - p ρ.
  for (int i = 0; i <= N; ++i) {
    const StageKKTData& st = solver.stageData(i);
    const int m = st.ineq.m;
    if (m == 0) continue;
    const int ny = i < N ? 4 * n + nf(i) : 2 * n;
    const double scale = i < N ? dt : 1.0;
    const auto& constraints = i < N ? problem.runningConstraints(i) : problem.terminalConstraints();
    Matrix J(m, ny);
    for (std::size_t k = 0; k < constraints.size(); ++k)
      J.middleRows(st.ineq.offset[k], constraints[k]->dimension()) =
          constraints[k]->denseJacobian(*st.ineq.data[k], ny);
    const Vector& si = s.s[i];
    const Vector& nui = s.nu[i];
    const int ds = ineq_offset[i], nu = ds + m;
    K.block(qi(i), qi(i), ny, ny) -= scale * J.transpose() * st.ineq.sigma.asDiagonal() * J;
    K.block(qi(i), nu, ny, m) = scale * J.transpose();
    K.block(nu, qi(i), m, ny) = scale * J;  // rows of the linearised (7)
    K.block(nu, ds, m, m) = scale * Matrix::Identity(m, m);
    rhs.segment(nu, m) = -scale * (st.ineq.g + si);
    K.block(ds, ds, m, m) = nui.asDiagonal();  // rows of the linearised (12)
    K.block(ds, nu, m, m) = si.asDiagonal();
    rhs.segment(ds, m) = Vector::Constant(m, solver.barrier());
    if (!(st.ineq.penalty > 0)) continue;
    const Vector& pi = s.p[i];
    const int dp = nu + m;
    const double rho = st.ineq.penalty;
    K.block(nu, dp, m, m) = -scale * Matrix::Identity(m, m);
    rhs.segment(nu, m) += scale * pi;
    K.block(dp, dp, m, m) = (Vector::Constant(m, rho) - nui).asDiagonal();
    K.block(dp, nu, m, m) = -Matrix(pi.asDiagonal());
    rhs.segment(dp, m) = Vector::Constant(m, solver.barrier()) - rho * pi;
  }

  const Vector z = K.fullPivLu().solve(rhs);
  Direction d(n, N);
  for (int i = 0; i < N; ++i) {
    d.df[i] = z.segment(qi(i) + 4 * n, nf(i));
    d.mu[i] = z.segment(dual_offset[i] + 3 * n, nc(i));
  }
  for (int i = 0; i <= N; ++i) {
    const int m = solver.stageData(i).ineq.m;
    d.ds[i] = z.segment(ineq_offset[i], m);
    d.dnu[i] = z.segment(ineq_offset[i] + m, m) - s.nu[i];
    // No elastic rows in the main phase: Δp = 0 (the solver's dp is sized but unused there).
    d.dp[i] =
        solver.stageData(i).ineq.penalty > 0 ? Vector(z.segment(ineq_offset[i] + 2 * m, m)) : Vector::Zero(m);
  }
  d.lambda[0] = z.segment(np, n);
  d.gamma[0] = z.segment(np + n, n);
  for (int i = 0; i <= N; ++i) {
    d.dq[i] = z.segment(qi(i), n);
    d.dv[i] = z.segment(qi(i) + n, n);
    if (i == N) break;
    d.da[i] = z.segment(qi(i) + 2 * n, n);
    d.du[i] = z.segment(qi(i) + 3 * n, n);
    const int m = dual_offset[i];
    d.lambda[i + 1] = z.segment(m, n);
    d.gamma[i + 1] = z.segment(m + n, n);
    d.beta[i] = z.segment(m + 2 * n, n);
  }
  return d;
}

}  // namespace kido
