// Contacts: ContactType, ContactSet and the robot-level contact algorithms (inverse dynamics with contact
// forces, Baumgarte residual, their derivatives, contact Jacobian). Each call builds its own workspace:
// convenient for tests and scripts, not for loops (the C++ API reuses RobotData).
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "conversions.hpp"
#include "kido/ocp/cost.hpp"
#include "kido/robot/contact_kinematics.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace kido::python {

namespace {

void checkState(const Robot& r, const Vector& q, const Vector& v, const Vector& a, const char* what) {
  r.checkConfiguration(q, std::string(what) + "(q)");
  r.checkTangent(v, std::string(what) + "(v)");
  r.checkTangent(a, std::string(what) + "(a)");
}

// The C++ contact algorithms check sizes only (they run in the solver's loop): the values here.
void checkForces(const ContactSet& c, const Vector& f, const char* what) {
  checkVector(f, c.dimension(), std::string(what) + "(f)");
}

}  // namespace

void bindContacts(nb::module_& m) {
  nb::enum_<ContactType>(
      m, "ContactType",
      "Point3D: 3D force in world axes at the frame origin (LOCAL_WORLD_ALIGNED); Surface6D: "
      "6D wrench (force, torque) in the frame's LOCAL frame.")
      .value("Point3D", ContactType::Point3D)
      .value("Surface6D", ContactType::Surface6D);

  nb::class_<ContactSet>(
      m, "ContactSet",
      "The active contacts of a stage: frames, types, rows in the stacked force f, and the "
      "reference placements of the Baumgarte position term.")
      .def(
          "__init__",
          [](ContactSet* self, const Robot& robot,
             const std::vector<std::pair<std::string, ContactType>>& list) {
            std::vector<Contact> contacts;
            for (const auto& [frame, type] : list) contacts.push_back({frame, type});
            new (self) ContactSet(robot, contacts);
          },
          "robot"_a, "contacts"_a, "contacts: a list of (frame name, ContactType).")
      .def_prop_ro("size", &ContactSet::size)
      .def_prop_ro("dimension", &ContactSet::dimension, "nf: 3 per Point3D, 6 per Surface6D contact.")
      .def_prop_ro("offsets",
                   [](const ContactSet& c) {
                     std::vector<int> offsets;
                     for (int k = 0; k < c.size(); ++k) offsets.push_back(c[k].offset);
                     return offsets;
                   })
      .def(
          "set_reference_position",
          [](ContactSet& c, int k, const Vector& p) {
            // A dynamic size, so that a wrong one is a ValueError saying so (a fixed 3-vector: a TypeError).
            if (p.size() != 3) checkVector(p, 3, "ContactSet.set_reference_position(p_ref)");
            c.setReferencePosition(k, Eigen::Vector3d(p));
          },
          "k"_a, "p_ref"_a)
      .def(
          "set_reference_placement",
          [](ContactSet& c, int k, nb::handle oMref) { c.setReference(k, toPlacement(oMref)); }, "k"_a,
          "oMref"_a,
          "The reference as a pinocchio.SE3 or a 4x4 homogeneous matrix (finite, its 3x3 block a rotation).")
      .def(
          "set_references_from_configuration",
          [](ContactSet& c, const Robot& r, const Vector& q) {
            RobotData data = r.createData();
            c.setReferencesFromConfiguration(r, data, q);
          },
          "robot"_a, "q"_a, "Every reference at the contact frames' placements at q.");

  m.def(
      "contact_inverse_dynamics",
      [](const Robot& r, const ContactSet& c, const Vector& q, const Vector& v, const Vector& a,
         const Vector& f) {
        checkState(r, q, v, a, "contact_inverse_dynamics");
        checkForces(c, f, "contact_inverse_dynamics");
        RobotData data = r.createData();
        inverseDynamics(r, data, c, q, v, a, f);
        return Vector(data.pin.tau);
      },
      "robot"_a, "contacts"_a, "q"_a, "v"_a, "a"_a, "f"_a, "ID(q, v, a, f) = M a + h - J_c^T f.");
  m.def(
      "contact_inverse_dynamics_derivatives",
      [](const Robot& r, const ContactSet& c, const Vector& q, const Vector& v, const Vector& a,
         const Vector& f) {
        checkState(r, q, v, a, "contact_inverse_dynamics_derivatives");
        checkForces(c, f, "contact_inverse_dynamics_derivatives");
        RobotData data = r.createData();
        Matrix dID = Matrix::Zero(r.nv(), 3 * r.nv() + c.dimension());
        inverseDynamicsDerivatives(r, data, c, q, v, a, f, dID);
        return std::make_tuple(Vector(data.pin.tau), dID);
      },
      "robot"_a, "contacts"_a, "q"_a, "v"_a, "a"_a, "f"_a, "(ID, [ID_q, ID_v, ID_a, ID_f]).");
  m.def(
      "contact_residual",
      [](const Robot& r, const ContactSet& c, const Vector& q, const Vector& v, const Vector& a, double k_p,
         double k_v) {
        checkState(r, q, v, a, "contact_residual");
        checkBaumgarteGains({k_p, k_v}, "contact_residual");
        RobotData data = r.createData();
        Vector res(c.dimension());
        contactResidual(r, data, c, BaumgarteGains{k_p, k_v}, q, v, a, res);
        return res;
      },
      "robot"_a, "contacts"_a, "q"_a, "v"_a, "a"_a, "k_p"_a = 0.0, "k_v"_a = 0.0,
      "Baumgarte residual acc + k_v vel + k_p err, stacked like f.");
  m.def(
      "contact_residual_derivatives",
      [](const Robot& r, const ContactSet& c, const Vector& q, const Vector& v, const Vector& a, double k_p,
         double k_v) {
        checkState(r, q, v, a, "contact_residual_derivatives");
        checkBaumgarteGains({k_p, k_v}, "contact_residual_derivatives");
        RobotData data = r.createData();
        Vector res(c.dimension());
        Matrix dr(c.dimension(), 3 * r.nv());
        contactResidualDerivatives(r, data, c, BaumgarteGains{k_p, k_v}, q, v, a, res, dr);
        return std::make_tuple(res, dr);
      },
      "robot"_a, "contacts"_a, "q"_a, "v"_a, "a"_a, "k_p"_a = 0.0, "k_v"_a = 0.0, "(r, [r_q, r_v, r_a]).");
  m.def(
      "contact_jacobian",
      [](const Robot& r, const ContactSet& c, const Vector& q) {
        r.checkConfiguration(q, "contact_jacobian(q)");
        RobotData data = r.createData();
        r.computeKinematicsAndJacobians(data, q);
        Matrix J(c.dimension(), r.nv());
        contactJacobian(r, data, c, J);
        return J;
      },
      "robot"_a, "contacts"_a, "q"_a, "Stacked contact Jacobian J_c (nf x nv), rows in the force frames.");
}

}  // namespace kido::python
