#include "checks.hpp"

#include <cmath>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <random>
#include <sstream>

namespace bench {

namespace {

using Eigen::VectorXd;

/// A smooth, deliberately infeasible trajectory (multiple shooting allows gaps): q from q̄ towards q_ref,
/// velocities and accelerations from a fixed seed, torques u_i = ID(q_i, v_i, a_i).
kido::Solution commonTrajectory(const Case& c, const InitialState& s, int N, unsigned seed) {
  const pinocchio::Model& model = c.model();
  pinocchio::Data data(model);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  kido::Solution sol(model.nq, model.nv, N);
  for (int i = 0; i <= N; ++i) {
    const double t = static_cast<double>(i) / N;
    sol.q[i] = s.q0 + t * (c.q_ref - s.q0);
    sol.v[i] = VectorXd::NullaryExpr(model.nv, [&] { return 2.0 * unit(rng); });
    if (i == N) break;
    sol.a[i] = VectorXd::NullaryExpr(model.nv, [&] { return 5.0 * unit(rng); });
    sol.u[i] = pinocchio::rnea(model, data, sol.q[i], sol.v[i], sol.a[i]);
  }
  return sol;
}

DynamicsReplay replay(const Case& c, const InitialState& s, int N, const SweepSettings& settings) {
  auto problem = c.kidoProblem(N, settings.horizon);
  problem->setInitialState(s.q0, s.v0);
  kido::SolverOptions options;
  options.max_iterations = settings.max_iterations;
  kido::Solver solver(problem, options);
  const kido::SolverResult res = solver.solve();
  const kido::Solution& sol = solver.solution();
  const pinocchio::Model& model = c.model();
  pinocchio::Data data(model);
  const double dt = problem->timeStep();
  DynamicsReplay r;
  r.N = N;
  r.converged = res.converged();
  r.iterations = res.iterations;
  r.kkt_error = res.kkt_error;
  VectorXd q = s.q0, v = s.v0;
  for (int i = 0; i < N; ++i) {
    // one step from kido's own state
    const VectorXd a_i = pinocchio::aba(model, data, sol.q[i], sol.v[i], sol.u[i]);
    const VectorXd q_next = pinocchio::integrate(model, sol.q[i], (dt * sol.v[i]).eval());
    const VectorXd v_next = sol.v[i] + dt * a_i;
    r.step_defect = std::max({r.step_defect, (q_next - sol.q[i + 1]).lpNorm<Eigen::Infinity>(),
                              (v_next - sol.v[i + 1]).lpNorm<Eigen::Infinity>()});
    // open-loop simulation
    const VectorXd a_sim = pinocchio::aba(model, data, q, v, sol.u[i]);
    q = pinocchio::integrate(model, q, (dt * v).eval());
    v = v + dt * a_sim;
    r.rollout_error = std::max({r.rollout_error, (q - sol.q[i + 1]).lpNorm<Eigen::Infinity>(),
                                (v - sol.v[i + 1]).lpNorm<Eigen::Infinity>()});
  }
  if (!std::isfinite(r.step_defect) || !std::isfinite(r.rollout_error))
    r.step_defect = r.rollout_error = INFINITY;
  return r;
}

}  // namespace

CaseChecks runCaseChecks(const Case& c, const InitialState& state, const std::vector<int>& horizons,
                         const SweepSettings& settings) {
  CaseChecks k;
  k.case_name = c.name;
  k.aba_mismatch = crocoddylAbaMismatch(c.model(), 100, settings.seed + 1);
  k.aba_ok = k.aba_mismatch <= kAbaTolerance;

  const int N = horizons.front();
  const kido::Solution traj = commonTrajectory(c, state, N, settings.seed + 5);
  auto problem = c.kidoProblem(N, settings.horizon);
  problem->setInitialState(state.q0, state.v0);
  kido::Solver solver(problem, kido::SolverOptions{});
  solver.setInitialGuess(traj);
  solver.evaluate();
  k.cost_kido = solver.cost();
  CrocOptions co;
  co.num_stages = N;
  co.horizon = settings.horizon;
  k.cost_croc_fwd = c.crocRunner(CrocMethod::FDDP, co)->trajectoryCost(traj.q, traj.v, traj.a, traj.u);
  k.cost_croc_inv = c.crocRunner(CrocMethod::IntroInvDyn, co)->trajectoryCost(traj.q, traj.v, traj.a, traj.u);
  k.cost_rel_gap =
      std::max(std::abs(k.cost_croc_fwd - k.cost_kido), std::abs(k.cost_croc_inv - k.cost_kido)) /
      std::abs(k.cost_kido);
  k.cost_ok = k.cost_rel_gap <= kCostTolerance;

  k.dynamics_ok = true;
  for (int n : horizons) {
    k.replays.push_back(replay(c, state, n, settings));
    const DynamicsReplay& r = k.replays.back();
    k.dynamics_ok = k.dynamics_ok && r.converged && r.step_defect <= kStepDefectTolerance &&
                    r.rollout_error <= kRolloutTolerance;
  }
  return k;
}

SweepChecks checkSweep(const std::vector<Cell>& cells) {
  SweepChecks k;
  for (const Cell& cell : cells) {
    const Record& f = cell.record("FDDP");
    for (const char* name : {"kido", "kido-noLS"}) {
      const Record& r = cell.record(name);
      for (std::size_t st = 0; st < r.cost.size(); ++st) {
        std::ostringstream where;
        where << cell.case_name << " N=" << cell.N << " thr=" << cell.threads << " " << name << " state "
              << st;
        if (!r.converged[st]) {
          // kido-noLS is the paper's pure Gauss-Newton method, which converges linearly and sometimes needs
          // more than max_iterations: reported, not a failure. kido (defaults) must converge.
          if (std::string(name) == "kido") {
            k.kido_converged = false;
            k.failures.push_back(where.str() + ": not converged (" + r.status[st] + ")");
          } else {
            k.notes.push_back(where.str() + ": not converged (" + r.status[st] + "; pure Gauss-Newton)");
          }
        }
        if (!f.converged[st]) continue;
        const double gap = std::abs(r.cost[st] - f.cost[st]) / std::abs(f.cost[st]);
        double& worst = cell.N == 50 ? k.worst_gap_n50 : k.worst_gap_other;
        worst = std::max(worst, gap);
        ++k.compared;
        if (!(gap <= fddpCostTolerance(cell.N))) {
          k.cost_vs_fddp_ok = false;
          std::ostringstream msg;
          msg << where.str() << ": cost " << r.cost[st] << " vs FDDP " << f.cost[st] << " (gap " << 100 * gap
              << "%, tolerance " << 100 * fddpCostTolerance(cell.N) << "%)";
          k.failures.push_back(msg.str());
        }
      }
    }
  }
  return k;
}

}  // namespace bench
