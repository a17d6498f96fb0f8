// kido.MPC, kido.MPCOptions, kido.MPCUpdateStats.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <sstream>

#include "conversions.hpp"
#include "kido/mpc/mpc.hpp"
#include "solver_result.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace kido::python {

namespace {

const Choices<WarmStart, 3> kWarmStarts = {{"whole_stages", WarmStart::WholeStages},
                                           {"interpolate", WarmStart::Interpolate},
                                           {"none", WarmStart::None}};

// A schedule as a list of (time, q) pairs, or a callable t -> q (called for every stage at every update).
void setSchedule(MPC& mpc, nb::object schedule) {
  if (PyCallable_Check(schedule.ptr())) {
    const int nq = mpc.problem().robot().nq();
    mpc.setConfigurationSchedule([fn = schedule, nq](double t, VectorRef out) {
      nb::gil_scoped_acquire gil;
      Vector q;
      if (!nb::try_cast(fn(t), q))
        throw nb::type_error("the configuration schedule function must return a 1-D array of floats");
      if (q.size() != nq || !q.allFinite()) {
        std::ostringstream msg;
        msg << "the configuration schedule function returned " << q.size() << " entries at t = " << t
            << " (expected nq = " << nq << " finite entries)";
        throw std::invalid_argument(msg.str());
      }
      out = q;
    });
    return;
  }
  std::vector<std::pair<double, Vector>> entries;
  if (!nb::try_cast(schedule, entries))
    throw nb::type_error("schedule must be a list of (time, configuration) pairs or a function of time");
  ConfigurationSchedule s;
  for (const auto& [t, q] : entries) s.add(mpc.problem().robot(), t, q);
  mpc.setConfigurationSchedule(std::move(s));
}

}  // namespace

void bindMpc(nb::module_& m) {
  nb::class_<MPCOptions>(m, "MPCOptions", "Options of kido.MPC.")
      .def(nb::init<>())
      .def_rw("iterations", &MPCOptions::iterations, "Newton steps per update (the paper: 1).")
      .def_rw("barrier", &MPCOptions::barrier, "The interior point's fixed ε in init() and update().")
      .def_rw("threads", &MPCOptions::threads, "OpenMP threads of the solver.")
      .def_prop_rw(
          "warm_start",
          [](const MPCOptions& o) { return std::string(choiceName(o.warm_start, kWarmStarts)); },
          [](MPCOptions& o, const std::string& v) {
            o.warm_start = parseChoice(v, kWarmStarts, "kido.MPCOptions.warm_start");
          },
          "How update() moves the previous solution: 'none' (default: as it is; the Newton step absorbs\n"
          "the new initial state exactly), 'whole_stages' (by whole stages once that much time has elapsed)\n"
          "or 'interpolate' (by the elapsed time, between stages).")
      .def_rw("init_max_iterations", &MPCOptions::init_max_iterations)
      .def_rw("init_kkt_tolerance", &MPCOptions::init_kkt_tolerance,
              "init() converges the barrier problem to this KKT error.")
      .def_rw("verbose_init", &MPCOptions::verbose_init, "Print init()'s iteration table.")
      .def("__repr__", [](const MPCOptions& o) {
        std::ostringstream s;
        s << "kido.MPCOptions(iterations=" << o.iterations << ", barrier=" << o.barrier
          << ", threads=" << o.threads << ")";
        return s.str();
      });

  nb::class_<MPCUpdateStats>(m, "MPCUpdateStats", "What one MPC.update() did.")
      .def_ro("time", &MPCUpdateStats::time, "t of the update [s].")
      .def_ro("kkt_error", &MPCUpdateStats::kkt_error,
              "KKT error of the barrier problem at the update's last linearisation.")
      .def_ro("time_ms", &MPCUpdateStats::time_ms, "Wall time of the update [ms] (C++ side).")
      .def_ro("step_size", &MPCUpdateStats::step_size, "Primal step of the last Newton step.")
      .def_ro("ok", &MPCUpdateStats::ok, "False: a Riccati recursion failed (the previous control stays).")
      .def("__repr__", [](const MPCUpdateStats& s) {
        std::ostringstream o;
        o << "kido.MPCUpdateStats(time=" << s.time << ", kkt_error=" << s.kkt_error
          << ", time_ms=" << s.time_ms << ", ok=" << (s.ok ? "True" : "False") << ")";
        return o.str();
      });

  nb::class_<MPC>(
      m, "MPC",
      "Model predictive control around the solver: init() converges once from the measured state,\n"
      "update() shifts the horizon, warm-starts and takes a fixed number of Newton steps at a\n"
      "fixed barrier, control() is the Riccati feedback policy between updates.")
      .def(
          "__init__",
          [](MPC* self, std::shared_ptr<Problem> problem, const std::optional<MPCOptions>& options) {
            new (self) MPC(std::move(problem), options ? *options : MPCOptions());
          },
          "problem"_a, "options"_a = nb::none())
      .def(
          "init",
          [](MPC& mpc, double t, const Vector& q, const Vector& v) {
            SolverResult r;
            {
              nb::gil_scoped_release release;
              r = mpc.init(t, q, v);
            }
            return makeResult(mpc.solver(), std::move(r));
          },
          "t"_a, "q"_a, "v"_a, "Solves to convergence from the measured state (q, v) at time t.")
      .def(
          "update",
          [](MPC& mpc, double t, const Vector& q, const Vector& v) {
            nb::gil_scoped_release release;
            return mpc.update(t, q, v);
          },
          "t"_a, "q"_a, "v"_a,
          "One control period at time t from the measured state: shift, warm start, Newton step(s).")
      .def(
          "control",
          [](MPC& mpc, double t, const Vector& q, const Vector& v) {
            Vector u(mpc.problem().robot().nv());
            mpc.control(t, q, v, u);
            return u;
          },
          "t"_a, "q"_a, "v"_a,
          "u = u_0 + K (x ⊖ x̂(t)): the torque (size nv) to apply at time t in state (q, v).")
      .def("set_configuration_schedule", &setSchedule, "schedule"_a,
           "Targets of the problem's ConfigurationCost terms over time: a list of (time, q) pairs (each\n"
           "from its time on) or a function t -> q. Stage i follows the target at t + i Δτ; every stage\n"
           "needs its own ConfigurationCost object.")
      .def_prop_ro("problem", &MPC::problemPtr, "The problem (its initial state is the last measured one).")
      .def_prop_ro(
          "solver", [](MPC& mpc) -> Solver& { return mpc.solver(); }, nb::rv_policy::reference_internal)
      .def_prop_ro("time", &MPC::time)
      .def_prop_ro("initialized", &MPC::initialized)
      .def_prop_ro("last_update", &MPC::lastUpdate)
      .def_prop_ro("options", &MPC::options)
      .def_prop_ro("torque", &MPC::torque, "u_0 (size nv).")
      .def_prop_ro("feedback_gain", &MPC::feedbackGain, "K_u of control(), shape (nv, 2 nv).")
      .def_prop_ro(
          "q", [](const MPC& mpc) { return stack(mpc.solver().solution().q); },
          "Predicted configurations (N+1, nq).")
      .def_prop_ro(
          "v", [](const MPC& mpc) { return stack(mpc.solver().solution().v); },
          "Predicted velocities (N+1, nv).")
      .def_prop_ro(
          "u", [](const MPC& mpc) { return stack(mpc.solver().solution().u); }, "Predicted torques (N, nv).")
      .def_prop_ro(
          "f", [](const MPC& mpc) { return mpc.solver().solution().f; },
          "Predicted contact forces per running stage (N arrays).");
}

}  // namespace kido::python
