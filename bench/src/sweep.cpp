#include "sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "dynamics_floor.hpp"
#include "machine.hpp"

namespace bench {

const std::vector<std::string> kSolverNames = {"kido", "kido-noLS", "FDDP", "DDP", "Intro-invdyn"};

const Record& Cell::record(const std::string& solver) const {
  for (const Record& r : records)
    if (r.solver == solver) return r;
  throw std::logic_error("Cell::record: no solver " + solver);
}

Cell runCell(const Case& c, const std::vector<InitialState>& states, int N, int threads,
             const SweepSettings& settings) {
  Cell cell;
  cell.case_name = c.name;
  cell.nv = c.nv();
  cell.N = N;
  cell.threads = threads;
  cell.load_start = loadAverage();
  const int S = static_cast<int>(states.size());

  auto problem = c.kidoProblem(N, settings.horizon);
  kido::SolverOptions ls_on, ls_off;
  ls_on.threads = ls_off.threads = threads;
  ls_on.max_iterations = ls_off.max_iterations = settings.max_iterations;
  // kido-noLS is the paper's method: full Gauss-Newton steps, no switch to the exact Hessian (kido's default
  // since e766099; the default solver `kido` keeps it).
  ls_off.line_search = false;
  ls_off.switch_to_exact_hessian = false;
  kido::Solver kido_ls(problem, ls_on), kido_full(problem, ls_off);

  CrocOptions co;
  co.num_stages = N;
  co.horizon = settings.horizon;
  co.threads = threads;
  co.max_iterations = settings.max_iterations;
  std::vector<std::unique_ptr<CrocRunner>> croc;
  croc.push_back(c.crocRunner(CrocMethod::FDDP, co));
  croc.push_back(c.crocRunner(CrocMethod::DDP, co));
  croc.push_back(c.crocRunner(CrocMethod::IntroInvDyn, co));
  cell.th_stop = croc[0]->stopThreshold();
  for (const auto& r : croc)
    cell.croc_threads_ok = cell.croc_threads_ok && r->threads() == static_cast<std::size_t>(threads);

  const std::string kido_init = "q_i = q0, v_i = v0, a_i = 0, u_i = 0, multipliers 0 (kido's default)";
  const std::string fwd_init = "xs_i = (q0, v0) for all i (infeasible), us_i = problem.quasiStatic (g(q0))";
  const std::string inv_init = "xs_i = (q0, v0) for all i (infeasible), us_i = a_i = 0 (quasiStatic)";
  cell.records = {
      Record(kSolverNames[0], kido_init + "; options: defaults", S),
      Record(kSolverNames[1], kido_init + "; line_search = false, switch_to_exact_hessian = false", S),
      Record(kSolverNames[2], fwd_init, S), Record(kSolverNames[3], fwd_init, S),
      Record(kSolverNames[4], inv_init, S)};

  auto runKido = [&](kido::Solver& solver, Record& rec, int repeat, int s, bool record) {
    problem->setInitialState(states[s].q0, states[s].v0);
    solver.initializeFromInitialState();
    const auto start = Clock::now();
    const kido::SolverResult res = solver.solve();
    const double ms = millisecondsSince(start);
    if (record)
      rec.add(repeat, s, ms, res.iterations, res.cost, res.converged(), res.kkt_error,
              kido::toString(res.status));
  };
  auto runCroc = [&](CrocRunner& runner, Record& rec, int repeat, int s, bool record) {
    runner.setInitialState(states[s].q0, states[s].v0);
    const CrocSolveResult res = runner.solve();
    if (record)
      rec.add(repeat, s, res.time_ms, res.iterations, res.cost, res.converged, res.stop,
              res.converged ? "converged" : "not_converged");
  };
  auto round = [&](int repeat, bool record, int states_in_round) {
    for (int s = 0; s < states_in_round; ++s) {
      runKido(kido_ls, cell.records[0], repeat, s, record);
      runKido(kido_full, cell.records[1], repeat, s, record);
      for (std::size_t k = 0; k < croc.size(); ++k) runCroc(*croc[k], cell.records[2 + k], repeat, s, record);
    }
  };

  FloorSampler floor(c.model(), settings.seed + 4);
  auto sampleFloor = [&] {
    // Single-threaded floor. After a 2-thread solve the OpenMP worker spins on the other CPU for a while
    // before it sleeps: let it settle first.
    if (threads > 1) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    floor.sample(settings.floor_batches, 50);
  };

  // Warm-up (untimed): every solver once from the first state (allocations, caches, OpenMP pool).
  if (settings.warmup) round(-1, false, 1);
  // First timed repeat decides how many fit into the budget.
  sampleFloor();
  const auto t0 = Clock::now();
  round(0, true, S);
  const double round_s = millisecondsSince(t0) / 1e3;
  int repeats = settings.max_repeats;
  if (round_s > 0) repeats = static_cast<int>(std::ceil(settings.budget_seconds / round_s));
  repeats = std::max(1, std::min(settings.max_repeats, std::max(settings.min_repeats, repeats)));
  for (int repeat = 1; repeat < repeats; ++repeat) {
    sampleFloor();
    round(repeat, true, S);
  }
  cell.repeats = repeats;
  cell.floor_rnea_us = floor.rnea();
  cell.floor_drnea_us = floor.rneaDerivatives();
  cell.load_end = loadAverage();
  return cell;
}

}  // namespace bench
