#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <sstream>

#include "conversions.hpp"
#include "kido/ocp/constraint.hpp"
#include "kido/ocp/frame_costs.hpp"
#include "kido/ocp/problem.hpp"
#include "kido/ocp/state_costs.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace kido::python {

namespace {

/// Bounds given by the user or, where omitted, the robot's (URDF) defaults.
Vector boundOr(const std::optional<Vector>& given, const Vector& fallback) {
  return given ? *given : fallback;
}

void bindConstraints(nb::module_& m) {
  nb::class_<Inequality>(
      m, "Inequality",
      "Base of inequality constraints g(y) <= 0 on one stage, handled by the interior point.")
      .def_prop_ro("name", &Inequality::name)
      .def_prop_ro("dimension", &Inequality::dimension, "Number of scalar inequalities.");
  nb::class_<BoxConstraint, Inequality>(m, "BoxConstraint", "lower <= y_k <= upper on one stage variable.")
      .def_prop_ro("variable", &BoxConstraint::variable)
      .def_prop_ro("lower", &BoxConstraint::lower)
      .def_prop_ro("upper", &BoxConstraint::upper)
      .def("set_bounds", &BoxConstraint::setBounds, "lower"_a, "upper"_a,
           "New bound values; which entries are finite must stay the same.");
  const char* bounds_doc = "lower, upper: arrays of size nv (±inf for no bound); lower <= upper.";
  nb::class_<PositionLimits, BoxConstraint>(m, "PositionLimits", "Joint position limits on q.")
      .def(
          "__init__",
          [](PositionLimits* self, const Robot& robot, const std::optional<Vector>& lower,
             const std::optional<Vector>& upper) {
            new (self) PositionLimits(robot, boundOr(lower, robot.lowerPositionLimit()),
                                      boundOr(upper, robot.upperPositionLimit()));
          },
          "robot"_a, "lower"_a = nb::none(), "upper"_a = nb::none(), bounds_doc);
  nb::class_<VelocityLimits, BoxConstraint>(m, "VelocityLimits", "Joint velocity limits on v.")
      .def(
          "__init__",
          [](VelocityLimits* self, const Robot& robot, const std::optional<Vector>& lower,
             const std::optional<Vector>& upper) {
            new (self) VelocityLimits(robot, boundOr(lower, robot.lowerVelocityLimit()),
                                      boundOr(upper, robot.upperVelocityLimit()));
          },
          "robot"_a, "lower"_a = nb::none(), "upper"_a = nb::none(), bounds_doc);
  nb::class_<AccelerationLimits, BoxConstraint>(m, "AccelerationLimits", "Joint acceleration bounds on a.")
      .def(nb::init<const Robot&, const Vector&, const Vector&>(), "robot"_a, "lower"_a, "upper"_a,
           bounds_doc);
  nb::class_<TorqueLimits, BoxConstraint>(
      m, "TorqueLimits", "Torque limits on u = ID(q, v, a) (condensed: no u in the Riccati recursion).")
      .def(
          "__init__",
          [](TorqueLimits* self, const Robot& robot, const std::optional<Vector>& lower,
             const std::optional<Vector>& upper) {
            new (self) TorqueLimits(robot, boundOr(lower, robot.lowerEffortLimit()),
                                    boundOr(upper, robot.upperEffortLimit()));
          },
          "robot"_a, "lower"_a = nb::none(), "upper"_a = nb::none(), bounds_doc);
  nb::class_<AffineInequality, Inequality>(
      m, "AffineInequality",
      "C y <= d: C of shape (m, 4 nv) over (q, v, a, u), or (m, 2 nv) over (q, v) (also terminal).")
      .def(nb::init<const Robot&, const Matrix&, const Vector&>(), "robot"_a, "C"_a, "d"_a)
      .def_prop_ro("C", &AffineInequality::C)
      .def_prop_rw("d", [](const AffineInequality& c) { return c.d(); }, &AffineInequality::setBound);
}

}  // namespace

void bindContactProblem(nb::module_& m, nb::class_<Problem>& problem);

namespace {
// The problem holds its costs as const (it never changes them); Python hands back the user's own objects.
std::vector<std::shared_ptr<CostTerm>> mutableCosts(const std::vector<CostPtr>& costs) {
  std::vector<std::shared_ptr<CostTerm>> out;
  out.reserve(costs.size());
  for (const CostPtr& c : costs) out.push_back(std::const_pointer_cast<CostTerm>(c));
  return out;
}
}  // namespace

void bindOcp(nb::module_& m) {
  bindConstraints(m);
  nb::enum_<StageVariable>(m, "StageVariable", "The stage variable a cost term depends on.")
      .value("q", StageVariable::q)
      .value("v", StageVariable::v)
      .value("a", StageVariable::a)
      .value("u", StageVariable::u)
      .value("f", StageVariable::f);

  nb::class_<CostTerm>(m, "CostTerm", "Base of cost terms 0.5 r^T diag(weight) r on one stage variable.")
      .def_prop_ro("name", &CostTerm::name)
      .def_prop_ro("variable", &CostTerm::variable)
      .def_prop_ro("residual_size", &CostTerm::residualSize)
      .def_prop_rw(
          "weight", [](const CostTerm& c) { return c.weight(); },
          [](CostTerm& c, nb::handle w) { c.setWeight(toWeight(w, c.residualSize())); },
          "Diagonal of the weight matrix (entries >= 0); a scalar sets every entry.");

  nb::class_<ConfigurationCost, CostTerm>(m, "ConfigurationCost", "0.5 |q ⊖ q_ref|²_W (manifold difference).")
      .def(
          "__init__",
          [](ConfigurationCost* self, const Robot& robot, nb::handle weight, const Vector& reference) {
            new (self) ConfigurationCost(robot, toWeight(weight, robot.nv()), reference);
          },
          "robot"_a, "weight"_a, "reference"_a)
      .def_prop_rw("reference", &ConfigurationCost::reference, &ConfigurationCost::setReference);

  nb::class_<TangentCost, CostTerm>(m, "TangentCost", "0.5 |x - x_ref|²_W for x one of v, a, u.")
      .def_prop_rw("reference", &TangentCost::reference, &TangentCost::setReference);

  nb::class_<VelocityCost, TangentCost>(m, "VelocityCost", "0.5 |v - v_ref|²_W (v_ref = 0 by default).")
      .def(
          "__init__",
          [](VelocityCost* self, const Robot& robot, nb::handle weight,
             const std::optional<Vector>& reference) {
            new (self) VelocityCost(robot, toWeight(weight, robot.nv()),
                                    optionalVector(reference, "VelocityCost reference"));
          },
          "robot"_a, "weight"_a, "reference"_a = nb::none());
  nb::class_<AccelerationCost, TangentCost>(m, "AccelerationCost",
                                            "0.5 |a - a_ref|²_W (a_ref = 0 by default).")
      .def(
          "__init__",
          [](AccelerationCost* self, const Robot& robot, nb::handle weight,
             const std::optional<Vector>& reference) {
            new (self) AccelerationCost(robot, toWeight(weight, robot.nv()),
                                        optionalVector(reference, "AccelerationCost reference"));
          },
          "robot"_a, "weight"_a, "reference"_a = nb::none());
  nb::class_<TorqueCost, TangentCost>(
      m, "TorqueCost", "0.5 |u - u_ref|²_W; u_ref e.g. robot.gravity_torque(q_ref) (0 by default).")
      .def(
          "__init__",
          [](TorqueCost* self, const Robot& robot, nb::handle weight,
             const std::optional<Vector>& reference) {
            new (self) TorqueCost(robot, toWeight(weight, robot.nv()),
                                  optionalVector(reference, "TorqueCost reference"));
          },
          "robot"_a, "weight"_a, "reference"_a = nb::none());

  nb::class_<FrameCost, CostTerm>(m, "FrameCost", "Base of the costs on a frame of the robot.")
      .def_prop_ro("frame", &FrameCost::frameName, "Name of the frame.");

  nb::class_<FramePositionCost, FrameCost>(m, "FramePositionCost",
                                           "0.5 |p_frame(q) - p_ref|²_W, position of a frame in the world.")
      .def(
          "__init__",
          [](FramePositionCost* self, const Robot& robot, const std::string& frame, nb::handle weight,
             const Vector& reference) {
            new (self) FramePositionCost(robot, frame, toWeight(weight, 3), reference);
          },
          "robot"_a, "frame"_a, "weight"_a, "reference"_a)
      .def_prop_rw("reference", &FramePositionCost::reference, &FramePositionCost::setReference);

  nb::class_<FramePlacementCost, FrameCost>(
      m, "FramePlacementCost",
      "0.5 |log6(M_ref⁻¹ M_frame(q))|²_W, placement of a frame in SE(3); weight order (linear, angular).")
      .def(
          "__init__",
          [](FramePlacementCost* self, const Robot& robot, const std::string& frame, nb::handle weight,
             nb::handle reference) {
            new (self) FramePlacementCost(robot, frame, toWeight(weight, 6), toPlacement(reference));
          },
          "robot"_a, "frame"_a, "weight"_a, "reference"_a, "reference: a pinocchio.SE3 or a 4x4 matrix.")
      .def_prop_rw(
          "reference",
          [](const FramePlacementCost& c) { return Eigen::Matrix4d(c.reference().toHomogeneousMatrix()); },
          [](FramePlacementCost& c, nb::handle M) { c.setReference(toPlacement(M)); },
          "The target placement as a 4x4 homogeneous matrix (a pinocchio.SE3 is accepted when setting).");

  nb::class_<FrameVelocityCost, FrameCost>(
      m, "FrameVelocityCost",
      "0.5 |v_frame(q, v) - v_ref|²_W, a frame's spatial velocity (linear, angular) with the frame's axes\n"
      "('local') or the world's ('world_aligned'); depends on q and v.")
      .def(
          "__init__",
          [](FrameVelocityCost* self, const Robot& robot, const std::string& frame, nb::handle weight,
             const Vector& reference, const std::string& axes) {
            if (axes != "local" && axes != "world_aligned")
              throw std::invalid_argument(
                  "FrameVelocityCost: axes must be 'local' or 'world_aligned', not '" + axes + "'");
            new (self) FrameVelocityCost(robot, frame, toWeight(weight, 6), reference,
                                         axes == "local" ? pinocchio::LOCAL : pinocchio::LOCAL_WORLD_ALIGNED);
          },
          "robot"_a, "frame"_a, "weight"_a, "reference"_a, "axes"_a = "local")
      .def_prop_rw("reference", &FrameVelocityCost::reference, &FrameVelocityCost::setReference);

  nb::class_<Problem> problem(
      m, "Problem",
      "Optimal control problem: horizon T [s], N stages (Δτ = T/N, 1 <= N <= Problem.max_stages), initial\n"
      "state (q0, v0), running costs l(y_i) Δτ and terminal costs φ(q_N, v_N).");
  problem.attr("max_stages") = Problem::kMaxStages;
  problem.attr("min_time_step") = Problem::kMinTimeStep;
  problem
      .def(
          "__init__",
          [](Problem* self, std::shared_ptr<Robot> robot, double T, int N) {
            new (self) Problem(robot, T, N);
          },
          "robot"_a, "T"_a, "N"_a)
      .def(
          "add_running_cost",
          [](Problem& p, std::shared_ptr<CostTerm> cost, std::optional<int> stage) {
            if (stage)
              p.addRunningCost(cost, *stage);
            else
              p.addRunningCost(cost);
          },
          "cost"_a, "stage"_a = nb::none(),
          "Adds a cost to every running stage, or to one stage (0 <= stage < N) for stage-wise references.")
      .def(
          "add_terminal_cost", [](Problem& p, std::shared_ptr<CostTerm> cost) { p.addTerminalCost(cost); },
          "cost"_a, "Adds a terminal cost (on q or v only).")
      .def("clear_costs", &Problem::clearCosts)
      .def(
          "add_running_constraint",
          [](Problem& p, std::shared_ptr<Inequality> c, std::optional<int> stage) {
            if (stage)
              p.addRunningConstraint(c, *stage);
            else
              p.addRunningConstraint(c);
          },
          "constraint"_a, "stage"_a = nb::none(),
          "Adds an inequality to every running stage, or to one stage (0 <= stage < N) for per-stage bounds.")
      .def(
          "add_terminal_constraint",
          [](Problem& p, std::shared_ptr<Inequality> c) { p.addTerminalConstraint(c); }, "constraint"_a,
          "Adds an inequality on (q_N, v_N).")
      .def("clear_constraints", &Problem::clearConstraints)
      .def("num_inequalities", &Problem::numInequalities, "stage"_a,
           "Scalar inequalities at a stage (0 <= stage <= N; N: terminal).")
      .def("set_initial_state", &Problem::setInitialState, "q0"_a, "v0"_a, "Initial state (q̄, v̄) of (3).")
      .def_prop_ro("robot", [](const Problem& p) { return std::const_pointer_cast<Robot>(p.robotPtr()); })
      .def_prop_ro("N", &Problem::numStages)
      .def_prop_ro("T", &Problem::horizon)
      .def_prop_ro("dt", &Problem::timeStep)
      .def_prop_ro("q0", &Problem::initialConfiguration)
      .def_prop_ro("v0", &Problem::initialVelocity)
      .def("num_running_costs", &Problem::numRunningCosts, "stage"_a,
           "Running costs of a stage (0 <= stage < N).")
      .def_prop_ro("num_terminal_costs", [](const Problem& p) { return p.terminalCosts().size(); })
      .def(
          "running_costs",
          [](const Problem& p, int stage) {
            if (stage < 0 || stage >= p.numStages()) {
              std::ostringstream msg;
              msg << "Problem.running_costs: stage " << stage
                  << " is not a running stage (0 <= stage < N = " << p.numStages() << ")";
              throw std::invalid_argument(msg.str());
            }
            return mutableCosts(p.runningCosts(stage));
          },
          "stage"_a,
          "The cost terms of a running stage, in the order they were added (the objects themselves: "
          "changing\n"
          "a reference or weight changes the problem).")
      .def_prop_ro(
          "terminal_costs", [](const Problem& p) { return mutableCosts(p.terminalCosts()); },
          "The terminal cost terms (the objects themselves).");
  bindContactProblem(m, problem);
}

}  // namespace kido::python
