// Python bindings of contacts (ocp/contact.hpp), the contact cones and the legged costs.
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "conversions.hpp"
#include "kido/ocp/legged_costs.hpp"
#include "kido/ocp/problem.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace kido::python {

namespace {

ContactType toContactType(const std::string& type) {
  if (type == "point" || type == "point3d") return ContactType::Point3D;
  if (type == "surface" || type == "surface6d") return ContactType::Surface6D;
  throw std::invalid_argument("contact type must be 'point' (3D force) or 'surface' (6D wrench), got '" +
                              type + "'");
}

/// add_contact(frame, type, reference=None, q=None): exactly one of reference (SE3, 4x4, or for a point a
/// 3-vector position) and q (the configuration whose frame placement becomes the reference).
int addContact(Problem& p, const std::string& frame, const std::string& type, nb::handle reference,
               const std::optional<Vector>& q) {
  const ContactType t = toContactType(type);
  if (reference.is_none() == !q.has_value())
    throw std::invalid_argument(
        "add_contact: give exactly one of reference= (placement) and q= (configuration)");
  if (q) return p.addContact(frame, t, *q);
  Eigen::Vector3d position;
  if (t == ContactType::Point3D && nb::try_cast(reference, position)) {
    if (!position.allFinite()) throw std::invalid_argument("add_contact: reference contains NaN or inf");
    return p.addContact(frame, t, pinocchio::SE3(Eigen::Matrix3d::Identity(), position));
  }
  return p.addContact(frame, t, toPlacement(reference));
}

}  // namespace

void bindContactProblem(nb::module_& m, nb::class_<Problem>& problem) {
  problem
      .def("add_contact", &addContact, "frame"_a, "type"_a = "point", "reference"_a = nb::none(),
           "q"_a = nb::none(),
           "Declares a contact on a frame, active at every running stage; returns its index.\n"
           "type: 'point' (3D force in world axes) or 'surface' (6D wrench in the frame's axes).\n"
           "reference: where it holds (pinocchio.SE3 or 4x4; a 3-vector position for a point), or q: a\n"
           "configuration whose frame placement is taken.")
      .def("set_contact_active", &Problem::setContactActive, "stage"_a, "frame"_a, "active"_a)
      .def("set_contact_status", &Problem::setContactStatus, "stage"_a, "status"_a,
           "status: one bool per declared contact (declaration order).")
      .def(
          "contact_status", [](const Problem& p, int stage) { return p.contacts().status(stage); }, "stage"_a,
          "One bool per declared contact (declaration order): active at the stage (0 <= stage < N).")
      .def_prop_ro("contact_frames",
                   [](const Problem& p) {
                     std::vector<std::string> names;
                     for (int k = 0; k < p.contacts().size(); ++k)
                       names.push_back(p.contacts().contact(k).frame_name);
                     return names;
                   })
      .def(
          "contact_reference",
          [](const Problem& p, const std::string& frame) {
            return Eigen::Matrix4d(
                p.contacts().contact(p.contacts().index(frame)).reference.toHomogeneousMatrix());
          },
          "frame"_a, "The contact's reference placement as a 4x4 matrix.")
      .def(
          "set_contact_reference",
          [](Problem& p, const std::string& frame, nb::handle reference) {
            p.setContactReference(p.contacts().index(frame), toPlacement(reference));
          },
          "frame"_a, "reference"_a)
      .def(
          "num_forces", [](const Problem& p, int stage) { return p.contacts().numForces(stage); }, "stage"_a,
          "Size of f_i: the stacked forces of the contacts active at the stage (0 <= stage <= N; 0 at N).")
      .def("num_equalities", &Problem::numEqualities, "stage"_a,
           "Equalities (5) of the stage: passive joints plus the active contacts' dimensions.")
      .def("set_friction_coefficient", &Problem::setFrictionCoefficient, "frame"_a, "friction"_a,
           "Linearised friction cone (inscribed pyramid) and f_n >= 0 on the contact, by the interior point.")
      .def("set_center_of_pressure_limits", &Problem::setCenterOfPressureLimits, "frame"_a, "half_length_x"_a,
           "half_length_y"_a, "CoP of a surface contact inside [-X, X] x [-Y, Y] of its frame.")
      .def("set_baumgarte_gains", &Problem::setBaumgarteGains, "kp"_a, "kv"_a,
           "Gains of acc + kv vel + kp err = 0 per contact (default: time constant 4 dt).")
      .def("set_baumgarte_time_constant", &Problem::setBaumgarteTimeConstant, "time_constant"_a,
           "kv = 2 / tc, kp = 1 / tc² (critically damped); forward Euler needs tc > dt.")
      .def_prop_ro("baumgarte_gains", [](const Problem& p) {
        return std::make_pair(p.baumgarteGains().k_p, p.baumgarteGains().k_v);
      });

  nb::class_<CenterOfMassCost, CostTerm>(m, "CenterOfMassCost", "0.5 |c(q) - c_ref|²_W, centre of mass.")
      .def(
          "__init__",
          [](CenterOfMassCost* self, const Robot& robot, nb::handle weight, const Vector& reference) {
            new (self) CenterOfMassCost(robot, toWeight(weight, 3), reference);
          },
          "robot"_a, "weight"_a, "reference"_a)
      .def_prop_rw("reference", &CenterOfMassCost::reference, &CenterOfMassCost::setReference);
  nb::class_<ContactForceCost, CostTerm>(
      m, "ContactForceCost",
      "0.5 |f_k - f_ref|²_W on one contact's force (nothing at stages where it is inactive).")
      .def(
          "__init__",
          [](ContactForceCost* self, const Problem& problem, const std::string& frame, nb::handle weight,
             const Vector& reference) {
            const int dim = problem.contacts().contact(problem.contacts().index(frame)).dimension();
            new (self) ContactForceCost(problem, frame, toWeight(weight, dim), reference);
          },
          "problem"_a, "frame"_a, "weight"_a, "reference"_a)
      .def_prop_rw("reference", &ContactForceCost::reference, &ContactForceCost::setReference);
}

}  // namespace kido::python
