#include "json_report.hpp"

#include <cmath>
#include <fstream>

#include "json.hpp"

namespace bench {

namespace {

using json::boolean;
using json::num;
using json::numbers;
using json::str;
using json::strings;
using json::summary;

void writeCase(std::ostream& js, const CaseEntry& e) {
  const Case& c = *e.c;
  js << "{\"name\": " << str(c.name) << ", \"robot\": " << str(c.robot) << ", \"problem\": " << str(c.problem)
     << ", \"urdf\": " << str(c.urdf) << ", \"locked_joints\": " << strings(c.locked_joints)
     << ", \"nq\": " << c.model().nq << ", \"nv\": " << c.nv()
     << ", \"joint_names\": " << strings(c.kido_robot->jointNames())
     << ", \"q_ref_rule\": " << str(c.q_ref_rule) << ", \"q_ref\": " << numbers(c.q_ref)
     << ", \"u_ref\": " << numbers(c.u_ref) << ", \"initial_states\": [";
  for (std::size_t s = 0; s < e.states.size(); ++s)
    js << (s ? ", " : "") << "{\"q0\": " << numbers(e.states[s].q0) << ", \"v0\": " << numbers(e.states[s].v0)
       << "}";
  js << "]}";
}

void writeRecord(std::ostream& js, const Record& r) {
  std::vector<std::string> status(r.status.begin(), r.status.end());
  js << "{\"solver\": " << str(r.solver) << ", \"init\": " << str(r.init)
     << ", \"solve_ms\": " << summary(r.solveSummary()) << ", \"iter_ms\": " << summary(r.iterSummary())
     << ", \"converged_solve_ms\": " << summary(r.convergedSolveSummary())
     << ", \"iterations\": " << numbers(r.iterations) << ", \"cost\": " << numbers(r.cost)
     << ", \"converged\": " << numbers(r.converged) << ", \"final_stop_value\": " << numbers(r.final_stop)
     << ", \"status\": " << strings(status) << ", \"deterministic\": " << boolean(r.deterministic) << "}";
}

void writeCell(std::ostream& js, const Cell& c) {
  const double k = c.record("kido").iterSummary().median, kn = c.record("kido-noLS").iterSummary().median;
  const double f = c.record("FDDP").iterSummary().median, d = c.record("DDP").iterSummary().median;
  const double in = c.record("Intro-invdyn").iterSummary().median, fl = c.floorMs();
  js << "{\"case\": " << str(c.case_name) << ", \"nv\": " << c.nv << ", \"N\": " << c.N
     << ", \"threads\": " << c.threads << ", \"repeats\": " << c.repeats << ", \"floor_ms\": " << num(fl)
     << ", \"floor_rnea_us\": " << summary(c.floor_rnea_us)
     << ", \"floor_rnea_derivatives_us\": " << summary(c.floor_drnea_us)
     << ", \"load_average_start\": " << str(c.load_start) << ", \"load_average_end\": " << str(c.load_end)
     << ", \"crocoddyl_th_stop\": " << num(c.th_stop)
     << ", \"crocoddyl_threads_ok\": " << boolean(c.croc_threads_ok)
     << ", \"ratios\": {\"kido_over_fddp\": " << num(k / f) << ", \"kido_over_floor\": " << num(k / fl)
     << ", \"kido_over_ddp\": " << num(k / d) << ", \"kido_over_intro\": " << num(k / in)
     << ", \"kido_noLS_over_fddp\": " << num(kn / f) << ", \"kido_noLS_over_floor\": " << num(kn / fl)
     << "}, \"solvers\": [";
  for (std::size_t i = 0; i < c.records.size(); ++i) {
    js << (i ? ",\n        " : "\n        ");
    writeRecord(js, c.records[i]);
  }
  js << "]}";
}

void writeChecks(std::ostream& js, const CaseChecks& k) {
  js << "{\"case\": " << str(k.case_name) << ", \"crocoddyl_aba_max_error\": " << num(k.aba_mismatch)
     << ", \"aba_ok\": " << boolean(k.aba_ok)
     << ", \"common_trajectory_cost\": {\"kido\": " << num(k.cost_kido)
     << ", \"crocoddyl_fwddyn\": " << num(k.cost_croc_fwd)
     << ", \"crocoddyl_invdyn\": " << num(k.cost_croc_inv)
     << ", \"max_relative_gap\": " << num(k.cost_rel_gap) << ", \"tolerance\": " << num(kCostTolerance)
     << "}, \"cost_ok\": " << boolean(k.cost_ok) << ", \"forward_dynamics_replay\": [";
  for (std::size_t i = 0; i < k.replays.size(); ++i) {
    const DynamicsReplay& r = k.replays[i];
    js << (i ? ", " : "") << "{\"N\": " << r.N << ", \"converged\": " << boolean(r.converged)
       << ", \"iterations\": " << r.iterations << ", \"kkt_error\": " << num(r.kkt_error)
       << ", \"one_step_defect\": " << num(r.step_defect) << ", \"rollout_error\": " << num(r.rollout_error)
       << "}";
  }
  js << "], \"step_defect_tolerance\": " << num(kStepDefectTolerance)
     << ", \"rollout_tolerance\": " << num(kRolloutTolerance)
     << ", \"dynamics_ok\": " << boolean(k.dynamics_ok) << ", \"ok\": " << boolean(k.ok()) << "}";
}

}  // namespace

bool writeJson(const std::string& path, const RunInfo& info, const std::vector<CaseEntry>& cases,
               const std::vector<Cell>& cells, const std::vector<CaseChecks>& case_checks,
               const SweepChecks& sweep_checks, const std::vector<Goal>& goals, bool all_ok) {
  std::ofstream js(path);
  if (!js) return false;
  const SweepSettings& s = info.settings;
  js << "{\n  \"benchmark\": \"sweep_fig1\",\n  \"mode\": " << str(info.mode)
     << ",\n  \"machine\": {\"cpu\": " << str(info.cpu) << ", \"logical_cpus\": " << info.logical_cpus
     << ", \"load_average_start\": " << str(info.load_start)
     << ", \"load_average_end\": " << str(info.load_end)
     << "},\n  \"versions\": {\"kido\": " << str(info.kido_version)
     << ", \"kido_source\": " << str(info.kido_source) << ", \"pinocchio\": " << str(info.pinocchio_version)
     << ", \"crocoddyl\": " << str(info.crocoddyl_version) << ", \"compiler\": " << str(info.compiler)
     << ", \"build_flags\": " << str(info.build_flags) << ", \"eigen_nb_threads\": " << info.eigen_threads
     << "},\n  \"settings\": {\"T\": " << num(s.horizon) << ", \"horizons\": " << numbers(info.horizons)
     << ", \"threads\": " << numbers(info.threads) << ", \"states\": " << info.states
     << ", \"v_scale\": " << num(info.v_scale) << ", \"seed\": " << s.seed
     << ", \"max_iterations\": " << s.max_iterations << ", \"min_repeats\": " << s.min_repeats
     << ", \"max_repeats\": " << s.max_repeats << ", \"budget_seconds_per_cell\": " << num(s.budget_seconds)
     << ", \"warmup\": " << boolean(s.warmup) << ", \"kido_kkt_tolerance\": 1e-8"
     << ", \"discretisation\": {\"kido\": \"explicit Euler\", \"crocoddyl\": \"semi-implicit Euler "
        "(IntegratedActionModelEuler)\"}"
     << ", \"iter_ms\": \"solve time / iterations, per solve\""
     << ", \"floor\": \"N * (median t_RNEA + median t_dRNEA), single-threaded, sampled between the cell's "
        "repeats\"},\n  \"skipped\": "
     << strings(info.skipped) << ",\n  \"cases\": [";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    js << (i ? ",\n    " : "\n    ");
    writeCase(js, cases[i]);
  }
  js << "\n  ],\n  \"cells\": [";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    js << (i ? ",\n    " : "\n    ");
    writeCell(js, cells[i]);
  }
  js << "\n  ],\n  \"goals\": [";
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const Goal& g = goals[i];
    js << (i ? ",\n    " : "\n    ") << "{\"name\": " << str(g.name) << ", \"text\": " << str(g.text)
       << ", \"bound\": " << num(g.bound) << ", \"evaluated\": " << boolean(!g.items.empty())
       << ", \"met\": " << boolean(g.met()) << ", \"items\": [";
    for (std::size_t j = 0; j < g.items.size(); ++j)
      js << (j ? ", " : "") << "{\"case\": " << str(g.items[j].case_name) << ", \"N\": " << g.items[j].N
         << ", \"value\": " << num(g.items[j].value) << ", \"met\": " << boolean(g.items[j].met) << "}";
    js << "]}";
  }
  js << "\n  ],\n  \"checks\": {\"cases\": [";
  for (std::size_t i = 0; i < case_checks.size(); ++i) {
    js << (i ? ",\n    " : "\n    ");
    writeChecks(js, case_checks[i]);
  }
  js << "],\n    \"sweep\": {\"kido_all_converged\": " << boolean(sweep_checks.kido_converged)
     << ", \"kido_vs_fddp_cost_ok\": " << boolean(sweep_checks.cost_vs_fddp_ok)
     << ", \"compared_pairs\": " << sweep_checks.compared
     << ", \"worst_gap_N50\": " << num(sweep_checks.worst_gap_n50 < 0 ? NAN : sweep_checks.worst_gap_n50)
     << ", \"worst_gap_other_N\": "
     << num(sweep_checks.worst_gap_other < 0 ? NAN : sweep_checks.worst_gap_other)
     << ", \"failures\": " << strings(sweep_checks.failures) << ", \"notes\": " << strings(sweep_checks.notes)
     << "},\n    \"all_ok\": " << boolean(all_ok) << "}\n}\n";
  return static_cast<bool>(js);
}

}  // namespace bench
