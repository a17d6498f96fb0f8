#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "conversions.hpp"
#include "kido/robot/robot.hpp"
#include "pinocchio_interop.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace kido::python {

namespace {

Robot fromModel(nb::handle model, const std::vector<std::string>& locked, const std::optional<Vector>& q) {
  Robot robot(modelFromPython(model));
  const Vector q_lock = optionalVector(q, "locked_configuration");
  return locked.empty() ? robot : robot.withLockedJoints(locked, q_lock);
}

}  // namespace

void bindRobot(nb::module_& m) {
  nb::class_<Robot>(m, "Robot",
                    "A rigid-body robot: a pinocchio model plus the algorithms kido needs (RNEA and its "
                    "derivatives, configuration-space difference/integrate and their Jacobians, frames).")
      .def(
          "__init__",
          [](Robot* self, nb::handle model, const std::vector<std::string>& locked_joints,
             const std::optional<Vector>& locked_configuration) {
            new (self) Robot(fromModel(model, locked_joints, locked_configuration));
          },
          "model"_a, "locked_joints"_a = std::vector<std::string>(), "locked_configuration"_a = nb::none(),
          "From a pinocchio.Model built in Python (copied). Joints in locked_joints are fixed at\n"
          "locked_configuration (the neutral configuration by default).")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::vector<std::string>& locked, const std::optional<Vector>& q,
             bool floating_base) {
            return Robot::fromUrdfFile(path, locked, optionalVector(q, "locked_configuration"),
                                       floating_base);
          },
          "path"_a, "locked_joints"_a = std::vector<std::string>(), "locked_configuration"_a = nb::none(),
          "floating_base"_a = false,
          "Parses a URDF file; floating_base=True adds a free-flyer root joint (q = position, quaternion\n"
          "x y z w, joints), as example-robot-data does for legged robots.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::vector<std::string>& locked, const std::optional<Vector>& q,
             bool floating_base) {
            return Robot::fromUrdfString(xml, locked, optionalVector(q, "locked_configuration"),
                                         floating_base);
          },
          "xml"_a, "locked_joints"_a = std::vector<std::string>(), "locked_configuration"_a = nb::none(),
          "floating_base"_a = false, "Parses a URDF given as an XML string (see from_urdf).")
      .def(
          "with_locked_joints",
          [](const Robot& r, const std::vector<std::string>& joints, const std::optional<Vector>& q) {
            return r.withLockedJoints(joints, optionalVector(q, "with_locked_joints configuration"));
          },
          "joints"_a, "configuration"_a = nb::none(), "A copy with the named joints fixed.")
      .def_prop_ro("nq", &Robot::nq, "Size of a configuration vector.")
      .def_prop_ro("nv", &Robot::nv, "Size of a velocity/acceleration/torque vector.")
      .def_prop_ro("name", &Robot::name)
      .def_prop_ro("joint_names", &Robot::jointNames)
      .def_prop_ro("frame_names", &Robot::frameNames)
      .def_prop_ro("has_floating_base", &Robot::hasFloatingBase, "True with a free-flyer root joint.")
      .def_prop_ro("num_passive_joints", &Robot::numPassiveJoints,
                   "Unactuated velocity entries: 6 with a floating base (the first 6 of v and u), else 0.")
      .def_prop_ro("num_actuated_joints", &Robot::numActuatedJoints, "nv - num_passive_joints.")
      .def_prop_ro("actuated_velocity_indices", &Robot::actuatedVelocityIndices)
      .def_prop_ro("reference_configuration_names", &Robot::referenceConfigurationNames,
                   "Names of the model's reference configurations (from an SRDF), sorted.")
      .def("reference_configuration", &Robot::referenceConfiguration, "name"_a,
           "A named reference configuration (e.g. 'standing', 'half_sitting'), normalised.")
      .def("load_reference_configurations", &Robot::loadReferenceConfigurations, "srdf_path"_a,
           "Adds the SRDF's group states as reference configurations.")
      // Limits: copies; a floating base's entries are -inf/+inf (unbounded base, zero base torque by
      // equality).
      .def_prop_ro("lower_position_limit", [](const Robot& r) { return Vector(r.lowerPositionLimit()); })
      .def_prop_ro("upper_position_limit", [](const Robot& r) { return Vector(r.upperPositionLimit()); })
      .def_prop_ro("lower_velocity_limit", [](const Robot& r) { return Vector(r.lowerVelocityLimit()); })
      .def_prop_ro("upper_velocity_limit", [](const Robot& r) { return Vector(r.upperVelocityLimit()); })
      .def_prop_ro("lower_effort_limit", [](const Robot& r) { return Vector(r.lowerEffortLimit()); })
      .def_prop_ro("upper_effort_limit", [](const Robot& r) { return Vector(r.upperEffortLimit()); })
      .def(
          "normalize", [](const Robot& r, const Vector& q) { return r.normalize(q); }, "q"_a,
          "q with unit quaternions (and unit complex numbers of continuous joints).")
      .def(
          "check_configuration", [](const Robot& r, const Vector& q) { r.checkConfiguration(q, "q"); }, "q"_a,
          "Raises ValueError unless q has size nq, finite entries and unit quaternions (1e-6).")
      .def_prop_ro(
          "model", [](const Robot& r) { return modelToPython(r.model()); },
          "A copy of the underlying model as a pinocchio.Model.")
      .def("neutral_configuration", &Robot::neutralConfiguration)
      .def("random_configuration", &Robot::randomConfiguration)
      .def(
          "rnea",
          [](const Robot& r, const Vector& q, const Vector& v, const Vector& a) {
            r.checkConfiguration(q, "rnea(q)");
            r.checkTangent(v, "rnea(v)");
            r.checkTangent(a, "rnea(a)");
            RobotData data = r.createData();
            r.rnea(data, q, v, a);
            return Vector(data.pin.tau);
          },
          "q"_a, "v"_a, "a"_a, "Inverse dynamics ID(q, v, a) = M(q) a + h(q, v) (RNEA).")
      .def(
          "rnea_derivatives",
          [](const Robot& r, const Vector& q, const Vector& v, const Vector& a) {
            r.checkConfiguration(q, "rnea_derivatives(q)");
            r.checkTangent(v, "rnea_derivatives(v)");
            r.checkTangent(a, "rnea_derivatives(a)");
            RobotData data = r.createData();
            r.rneaDerivatives(data, q, v, a);
            return std::make_tuple(Vector(data.pin.tau), Matrix(data.pin.dtau_dq), Matrix(data.pin.dtau_dv),
                                   Matrix(data.pin.M));
          },
          "q"_a, "v"_a, "a"_a, "(tau, dtau_dq, dtau_dv, dtau_da = M(q)).")
      .def("gravity_torque", &Robot::gravityTorque, "q"_a, "Gravity compensation torque g(q) = ID(q, 0, 0).")
      .def("forward_dynamics", &Robot::forwardDynamics, "q"_a, "v"_a, "tau"_a, "Forward dynamics (ABA).")
      .def(
          "difference",
          [](const Robot& r, const Vector& q0, const Vector& q1) {
            r.checkConfiguration(q0, "difference(q0)");
            r.checkConfiguration(q1, "difference(q1)");
            Vector out(r.nv());
            r.subtract(q1, q0, out);
            return out;
          },
          "q0"_a, "q1"_a,
          "q1 ⊖ q0, the tangent vector w with integrate(q0, w) = q1 (pinocchio's difference).")
      .def(
          "difference_jacobians",
          [](const Robot& r, const Vector& q0, const Vector& q1) {
            r.checkConfiguration(q0, "difference_jacobians(q0)");
            r.checkConfiguration(q1, "difference_jacobians(q1)");
            Matrix d0 = Matrix::Zero(r.nv(), r.nv()), d1 = Matrix::Zero(r.nv(), r.nv());
            r.subtractJacobians(q1, q0, d1, d0);
            return std::make_tuple(d0, d1);
          },
          "q0"_a, "q1"_a, "Jacobians of difference(q0, q1) with respect to q0 and q1.")
      .def(
          "integrate",
          [](const Robot& r, const Vector& q, const Vector& dv) {
            r.checkConfiguration(q, "integrate(q)");
            r.checkTangent(dv, "integrate(dv)");
            Vector out(r.nq());
            r.integrate(q, dv, out);
            return out;
          },
          "q"_a, "dv"_a, "q ⊕ dv.")
      .def(
          "integrate_jacobians",
          [](const Robot& r, const Vector& q, const Vector& dv) {
            r.checkConfiguration(q, "integrate_jacobians(q)");
            r.checkTangent(dv, "integrate_jacobians(dv)");
            Matrix dq = Matrix::Zero(r.nv(), r.nv()), ddv = Matrix::Zero(r.nv(), r.nv());
            r.integrateJacobians(q, dv, dq, ddv);
            return std::make_tuple(dq, ddv);
          },
          "q"_a, "dv"_a, "Jacobians of integrate(q, dv) with respect to q and dv.")
      .def(
          "frame_placement",
          [](const Robot& r, const Vector& q, const std::string& frame) {
            r.checkConfiguration(q, "frame_placement(q)");
            const auto id = r.frameId(frame);
            RobotData data = r.createData();
            r.framesForwardKinematics(data, q);
            return Eigen::Matrix4d(data.pin.oMf[id].toHomogeneousMatrix());
          },
          "q"_a, "frame"_a, "World placement of a frame as a 4x4 homogeneous matrix.")
      .def(
          "center_of_mass",
          [](const Robot& r, const Vector& q) {
            r.checkConfiguration(q, "center_of_mass(q)");
            RobotData data = r.createData();
            return Eigen::Vector3d(r.centerOfMass(data, q));
          },
          "q"_a, "Centre of mass in the world.")
      .def(
          "center_of_mass_jacobian",
          [](const Robot& r, const Vector& q) {
            r.checkConfiguration(q, "center_of_mass_jacobian(q)");
            RobotData data = r.createData();
            Matrix J(3, r.nv());
            r.centerOfMassJacobian(data, q, J);
            return J;
          },
          "q"_a, "3 x nv Jacobian of the centre of mass (world axes, tangent-space derivative).")
      .def("__repr__", [](const Robot& r) {
        return "kido.Robot('" + r.name() + "', nq=" + std::to_string(r.nq()) +
               ", nv=" + std::to_string(r.nv()) + ")";
      });
}

}  // namespace kido::python
