#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <sstream>

#include "conversions.hpp"
#include "solver_result.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace kido::python {

RowMatrix stack(const std::vector<Vector>& rows) {
  RowMatrix M(rows.size(), rows.empty() ? 0 : rows.front().size());
  for (std::size_t i = 0; i < rows.size(); ++i) M.row(i) = rows[i].transpose();
  return M;
}

PyResult makeResult(const Solver& solver, SolverResult r) {
  const Solution& s = solver.solution();
  return PyResult{std::move(r),
                  stack(s.q),
                  stack(s.v),
                  stack(s.a),
                  stack(s.u),
                  stack(s.beta),
                  stack(s.lambda),
                  stack(s.gamma),
                  solver.accelerationFeedbackGain(),
                  solver.torqueFeedbackGain(),
                  s.s,
                  s.nu,
                  s.f,
                  s.mu};
}

namespace {

const Choices<BarrierUpdate, 3> kBarrierUpdates = {{"monotone", BarrierUpdate::Monotone},
                                                   {"fixed", BarrierUpdate::Fixed},
                                                   {"adaptive", BarrierUpdate::Adaptive}};
const Choices<LineSearchMethod, 2> kLineSearchMethods = {{"merit", LineSearchMethod::Merit},
                                                         {"filter", LineSearchMethod::Filter}};

std::vector<Vector> unstack(const RowMatrix& M, Eigen::Index rows, Eigen::Index cols, const char* name) {
  if (M.rows() != rows || M.cols() != cols) {
    std::ostringstream msg;
    msg << "initial guess: " << name << " must have shape (" << rows << ", " << cols << "), got (" << M.rows()
        << ", " << M.cols() << ")";
    throw std::invalid_argument(msg.str());
  }
  std::vector<Vector> out(rows);
  for (Eigen::Index i = 0; i < rows; ++i) out[i] = M.row(i).transpose();
  return out;
}

nb::dict historyDict(const SolverResult& r) {
  const std::size_t n = r.history.size();
  Vector iteration(n), cost(n), kkt(n), primal(n), dual(n), step(n), time(n), exact(n), barrier(n),
      step_dual(n), violation(n), restoration(n);
  for (std::size_t k = 0; k < n; ++k) {
    const IterationStats& s = r.history[k];
    iteration[k] = s.iteration;
    cost[k] = s.cost;
    kkt[k] = s.kkt_error;
    primal[k] = s.primal_residual;
    dual[k] = s.dual_residual;
    step[k] = s.step_size;
    time[k] = s.time_ms;
    exact[k] = s.exact_hessian ? 1.0 : 0.0;
    barrier[k] = s.barrier;
    step_dual[k] = s.step_size_dual;
    violation[k] = s.max_violation;
    restoration[k] = s.restoration ? 1.0 : 0.0;
  }
  nb::dict d;
  d["iteration"] = iteration;
  d["cost"] = cost;
  d["kkt_error"] = kkt;
  d["primal_residual"] = primal;
  d["dual_residual"] = dual;
  d["step_size"] = step;
  d["time_ms"] = time;
  d["exact_hessian"] = exact;
  d["barrier"] = barrier;
  d["step_size_dual"] = step_dual;
  d["max_violation"] = violation;
  d["restoration"] = restoration;
  return d;
}

void setGuess(Solver& solver, const std::optional<RowMatrix>& q, const std::optional<RowMatrix>& v,
              const std::optional<RowMatrix>& a, const std::optional<RowMatrix>& u) {
  const Robot& robot = solver.problem().robot();
  const Eigen::Index N = solver.problem().numStages();
  Solution guess = solver.solution();
  if (q) guess.q = unstack(*q, N + 1, robot.nq(), "q");
  if (v) guess.v = unstack(*v, N + 1, robot.nv(), "v");
  if (a) guess.a = unstack(*a, N, robot.nv(), "a");
  if (u) guess.u = unstack(*u, N, robot.nv(), "u");
  // f and mu are no arguments here: the solver's are kept where a stage's contacts did not change since, and
  // left out (empty: zeros) where they did (set_contact_status), instead of failing their size check.
  const Problem& problem = solver.problem();
  for (Eigen::Index i = 0; i < N; ++i) {
    if (guess.f[i].size() != problem.contacts().numForces(static_cast<int>(i))) guess.f[i].resize(0);
    if (guess.mu[i].size() != problem.numEqualities(static_cast<int>(i))) guess.mu[i].resize(0);
  }
  solver.setInitialGuess(guess);
}

}  // namespace

void bindSolver(nb::module_& m) {
  nb::class_<SolverOptions> options(m, "SolverOptions", "Options of kido.Solver.");
  options.attr("max_threads") = SolverOptions::kMaxThreads;
  options.def(nb::init<>())
      .def_rw("max_iterations", &SolverOptions::max_iterations)
      .def_rw("kkt_tolerance", &SolverOptions::kkt_tolerance,
              "Stop when the KKT error (l2 norm) is at most this.")
      .def_rw("threads", &SolverOptions::threads,
              "OpenMP threads over stages (Algorithm 1, lines 1–3, 7–9), 1 to SolverOptions.max_threads.")
      .def_rw("verbose", &SolverOptions::verbose, "Print an iteration table.")
      .def_rw("line_search", &SolverOptions::line_search,
              "Backtracking on an l1 merit function (True) or full Newton steps (False).")
      .def_rw("exact_hessian", &SolverOptions::exact_hessian,
              "False: the paper's Gauss-Newton Hessian. True: add the inverse-dynamics term β^T ∇²ID Δτ\n"
              "(second-order RNEA derivatives; costlier iterations, much faster local convergence).")
      .def_rw("switch_to_exact_hessian", &SolverOptions::switch_to_exact_hessian,
              "True (default): when Gauss-Newton contracts the KKT error by less than slow_contraction per\n"
              "iteration (mean over 5 iterations, from iteration 10), switch to the exact Hessian for the\n"
              "rest of the solve. False: the paper's pure Gauss-Newton method.")
      .def_rw("slow_contraction", &SolverOptions::slow_contraction)
      .def_prop_rw(
          "line_search_method",
          [](const SolverOptions& o) {
            return std::string(choiceName(o.line_search_method, kLineSearchMethods));
          },
          [](SolverOptions& o, const std::string& v) {
            o.line_search_method =
                parseChoice(v, kLineSearchMethods, "kido.SolverOptions.line_search_method");
          },
          "'merit' (Armijo on the l1 merit J + barrier + rho |c|_1) or 'filter' (Waechter & Biegler's "
          "filter,\n"
          "as in Ipopt: accepts full Newton steps that a merit with a large rho cuts short near curved\n"
          "constraints).")
      .def_prop_rw(
          "barrier_update",
          [](const SolverOptions& o) { return std::string(choiceName(o.barrier_update, kBarrierUpdates)); },
          [](SolverOptions& o, const std::string& v) {
            o.barrier_update = parseChoice(v, kBarrierUpdates, "kido.SolverOptions.barrier_update");
          },
          "'monotone' (Fiacco–McCormick, default), 'fixed' (ε = barrier_init, e.g. MPC) or 'adaptive'\n"
          "(Mehrotra's probing at every iteration: one more Riccati solve per iteration).")
      .def_rw("barrier_init", &SolverOptions::barrier_init, "Interior point: ε at the start of solve().")
      .def_rw("barrier_kkt_factor", &SolverOptions::barrier_kkt_factor)
      .def_rw("barrier_decrease", &SolverOptions::barrier_decrease)
      .def_rw("barrier_superlinear", &SolverOptions::barrier_superlinear)
      .def_rw("fraction_to_boundary", &SolverOptions::fraction_to_boundary)
      .def_rw("armijo", &SolverOptions::armijo)
      .def_rw("backtracking", &SolverOptions::backtracking)
      .def_rw("min_step", &SolverOptions::min_step)
      .def("__repr__", [](const SolverOptions& o) {
        std::ostringstream s;
        s << "kido.SolverOptions(max_iterations=" << o.max_iterations << ", kkt_tolerance=" << o.kkt_tolerance
          << ", threads=" << o.threads << ", verbose=" << (o.verbose ? "True" : "False")
          << ", line_search=" << (o.line_search ? "True" : "False") << ", line_search_method='"
          << toString(o.line_search_method) << "', barrier_update='" << toString(o.barrier_update) << "')";
        return s.str();
      });

  nb::class_<PyResult>(m, "SolverResult", "Outcome of Solver.solve(): status, statistics and trajectories.")
      .def_prop_ro(
          "status", [](const PyResult& r) { return std::string(toString(r.result.status)); },
          "'converged', 'max_iterations', 'line_search_failed', 'numerical_failure' or 'infeasible'.")
      .def_prop_ro("converged", [](const PyResult& r) { return r.result.converged(); })
      .def_prop_ro("reason", [](const PyResult& r) { return r.result.reason; })
      .def_prop_ro("iterations", [](const PyResult& r) { return r.result.iterations; })
      .def_prop_ro("kkt_error", [](const PyResult& r) { return r.result.kkt_error; })
      .def_prop_ro("cost", [](const PyResult& r) { return r.result.cost; })
      .def_prop_ro("primal_residual", [](const PyResult& r) { return r.result.primal_residual; })
      .def_prop_ro("dual_residual", [](const PyResult& r) { return r.result.dual_residual; })
      .def_prop_ro("solve_time_ms", [](const PyResult& r) { return r.result.solve_time_ms; })
      .def_prop_ro(
          "barrier", [](const PyResult& r) { return r.result.barrier; }, "Final ε (0 without inequalities).")
      .def_prop_ro(
          "max_violation", [](const PyResult& r) { return r.result.max_violation; },
          "Largest violation of an inequality g(y) <= 0 at the result (0 when all hold).")
      .def_prop_ro(
          "restorations", [](const PyResult& r) { return r.result.restorations; },
          "Times the solve entered the restoration phase (on line-search failure of the main phase).")
      .def_ro("s", &PyResult::s, "Slacks of the inequalities per stage (N+1 arrays).")
      .def_ro("nu", &PyResult::nu, "Duals of the inequalities per stage (N+1 arrays).")
      .def_ro(
          "f", &PyResult::f,
          "Contact forces per running stage (N arrays): the active contacts' blocks in declaration order\n"
          "(point: force in world axes; surface: force and torque in the contact frame).")
      .def_ro("mu", &PyResult::mu, "Multipliers of the equalities (5) per running stage (N arrays).")
      .def_prop_ro(
          "history", [](const PyResult& r) { return historyDict(r.result); },
          "Per-iteration statistics as a dict of arrays (iteration, cost, kkt_error, primal_residual,\n"
          "dual_residual, step_size, time_ms, exact_hessian: 1 where the step used the exact Hessian,\n"
          "barrier, step_size_dual, max_violation, restoration: 1 on restoration-phase iterates).")
      .def_ro("q", &PyResult::q, "Configurations, shape (N+1, nq).")
      .def_ro("v", &PyResult::v, "Velocities, shape (N+1, nv).")
      .def_ro("a", &PyResult::a, "Accelerations, shape (N, nv).")
      .def_ro("u", &PyResult::u, "Torques, shape (N, nv).")
      .def_ro("beta", &PyResult::beta, "Multipliers of the inverse dynamics (2), shape (N, nv).")
      .def_ro("lam", &PyResult::lambda, "Multipliers λ of (3)/(4), shape (N+1, nv).")
      .def_ro("gamma", &PyResult::gamma, "Multipliers γ of (3)/(4), shape (N+1, nv).")
      .def_ro("acceleration_gain", &PyResult::K_a, "Δa_0 = K Δx_0 at stage 0, shape (nv, 2 nv).")
      .def_ro("torque_gain", &PyResult::K_u, "Δu_0 = K Δx_0 at stage 0, shape (nv, 2 nv), x = (q, v).")
      .def("__repr__", [](const PyResult& r) {
        std::ostringstream s;
        s << "kido.SolverResult(status='" << toString(r.result.status)
          << "', iterations=" << r.result.iterations << ", kkt_error=" << r.result.kkt_error
          << ", cost=" << r.result.cost << ")";
        return s.str();
      });

  nb::class_<Solver>(m, "Solver",
                     "The paper's IDRR solver: Newton's method on the inverse-dynamics KKT system with the\n"
                     "torques condensed out and a Riccati recursion (Algorithm 1).")
      .def(
          "__init__",
          [](Solver* self, std::shared_ptr<Problem> problem, const std::optional<SolverOptions>& options) {
            new (self) Solver(problem, options ? *options : SolverOptions());
          },
          "problem"_a, "options"_a = nb::none())
      .def(
          "solve",
          [](Solver& s) {
            SolverResult r;
            {
              nb::gil_scoped_release release;
              r = s.solve();
            }
            return makeResult(s, std::move(r));
          },
          "Newton iterations from the current iterate: the initial state on the first call, the previous\n"
          "solution afterwards (warm start), or what set_initial_guess() gave.")
      .def("set_initial_guess", &setGuess, "q"_a = nb::none(), "v"_a = nb::none(), "a"_a = nb::none(),
           "u"_a = nb::none(),
           "Sets (some of) the trajectories the next solve() starts from; q, v: (N+1, n), a, u: (N, nv).")
      .def("reset", &Solver::initializeFromInitialState,
           "Back to q_i = q0, v_i = v0, a_i = 0, u_i = 0, multipliers 0 (the paper's initialisation).")
      .def_prop_rw(
          "options", [](Solver& s) -> SolverOptions& { return s.options(); },
          [](Solver& s, const SolverOptions& o) {
            o.check();
            s.options() = o;
          },
          nb::rv_policy::reference_internal,
          "The solver's options (changes apply to the next solve(); they are checked then).")
      .def(
          "kkt_error", [](Solver& s) { return s.evaluate(); },
          "KKT error of (2)–(4), (8)–(11) at the current iterate.")
      .def(
          "residuals",
          [](Solver& s) {
            s.evaluate();
            return std::make_pair(s.primalResidual(), s.dualResidual());
          },
          "(primal, dual) residuals (l2 norms of (2)–(5) and of (8)–(11)) at the current iterate.")
      .def("shift_in_time", &Solver::shiftInTime, "elapsed"_a,
           "Warm start of a horizon that begins `elapsed` seconds later: every stage takes the iterate at\n"
           "its time + elapsed (interpolated between stages, held at the last one). kido.MPC does this.");
}

}  // namespace kido::python
