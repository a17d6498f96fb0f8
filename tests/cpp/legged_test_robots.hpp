#pragma once
// Floating-base robots of the contact tests (example-robot-data's URDFs with a free-flyer root, as its
// Python loaders build them), their contact sets, random states and finite differences on the manifold.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "kido/robot/contact_kinematics.hpp"
#include "test_common.hpp"

#ifndef KIDO_TEST_ROBOTS_DIR
#error "KIDO_TEST_ROBOTS_DIR (example-robot-data's robots/ folder) must be defined by the build"
#endif

namespace kido_test {

using kido::Contact;
using kido::ContactSet;
using kido::ContactType;

inline std::string robotsDir() { return KIDO_TEST_ROBOTS_DIR; }
inline std::string anymalUrdf() { return robotsDir() + "/anymal_b_simple_description/robots/anymal.urdf"; }
inline std::string anymalSrdf() { return robotsDir() + "/anymal_b_simple_description/srdf/anymal.srdf"; }
inline std::string talosUrdf() { return robotsDir() + "/talos_data/robots/talos_reduced.urdf"; }

/// ANYmal B (nq 19, nv 18), free-flyer root.
inline std::shared_ptr<const kido::Robot> anymal() {
  static const auto robot =
      std::make_shared<const kido::Robot>(kido::Robot::fromUrdfFile(anymalUrdf(), {}, Vector(), true));
  return robot;
}

/// Talos reduced (nq 39, nv 38), free-flyer root, with a nonzero armature on the actuated joints (as
/// example-robot-data's loader sets from the SRDF's rotor parameters): pinocchio 4.0.0's RNEA derivatives
/// with external forces mishandle it, which kido corrects.
inline std::shared_ptr<const kido::Robot> talos() {
  static const auto robot = [] {
    pinocchio::Model model = kido::Robot::fromUrdfFile(talosUrdf(), {}, Vector(), true).model();
    model.armature.tail(model.nv - 6) = Vector::LinSpaced(model.nv - 6, 0.05, 0.3);
    return std::make_shared<const kido::Robot>(model);
  }();
  return robot;
}

inline std::vector<Contact> anymalFeet() {
  return {{"LF_FOOT", ContactType::Point3D},
          {"RF_FOOT", ContactType::Point3D},
          {"LH_FOOT", ContactType::Point3D},
          {"RH_FOOT", ContactType::Point3D}};
}

inline std::vector<Contact> talosFeet() {
  return {{"left_sole_link", ContactType::Surface6D}, {"right_sole_link", ContactType::Surface6D}};
}

struct ContactCase {
  std::string label;
  std::shared_ptr<const kido::Robot> robot;
  std::vector<Contact> contacts;
  bool independent = true;  ///< J_c has full row rank (a KKT system with it is regular)
};

/// Point, surface and mixed sets; two contacts on one joint (LF_FOOT and LF_ADAPTER on LF_KFE) check that
/// their wrenches add up (a dependent set: not for the KKT test); a fixed-base arm checks the path without a
/// base.
inline std::vector<ContactCase> contactCases() {
  return {
      {"anymal, 4 point feet", anymal(), anymalFeet()},
      {"talos, 2 surface feet", talos(), talosFeet()},
      {"talos, mixed: 2 surface feet + point hand",
       talos(),
       {{"left_sole_link", ContactType::Surface6D},
        {"gripper_left_base_link", ContactType::Point3D},
        {"right_sole_link", ContactType::Surface6D}}},
      {"anymal, two contacts on one joint, surface and point",
       anymal(),
       {{"LF_FOOT", ContactType::Point3D},
        {"LF_ADAPTER", ContactType::Surface6D},
        {"RH_FOOT", ContactType::Surface6D}},
       false},  // 9 rows on one 6-DOF link
      {"panda, fixed base, point hand + surface link",
       panda(),
       {{"panda_hand", ContactType::Point3D}, {"panda_link5", ContactType::Surface6D}},
       false},  // 9 rows on 7 joints
      {"panda, fixed base, surface hand", panda(), {{"panda_hand", ContactType::Surface6D}}},
  };
}

/// A random configuration of any robot: neutral ⊕ uniform tangent (base position within ±1 m).
inline Vector randomManifoldConfiguration(const kido::Robot& robot, Rng& rng) {
  return integrate(robot, robot.neutralConfiguration(), uniform(rng, robot.nv(), -1.0, 1.0));
}

constexpr double kFdStep = 1e-6;
using VectorFunction = std::function<Vector(const Vector&)>;

/// d f(q ⊕ w) / dw at w = 0, by central differences in the tangent space.
inline Matrix fdTangent(const kido::Robot& robot, const Vector& q, const VectorFunction& f) {
  const int n = robot.nv();
  Matrix J(f(q).size(), n);
  for (int k = 0; k < n; ++k) {
    const Vector e = kFdStep * Vector::Unit(n, k);
    J.col(k) = (f(integrate(robot, q, e)) - f(integrate(robot, q, -e))) / (2 * kFdStep);
  }
  return J;
}

/// d f(x) / dx for x in a vector space.
inline Matrix fdVector(const Vector& x, const VectorFunction& f) {
  Matrix J(f(x).size(), x.size());
  for (int k = 0; k < x.size(); ++k) {
    const Vector e = kFdStep * Vector::Unit(x.size(), k);
    J.col(k) = (f(x + e) - f(x - e)) / (2 * kFdStep);
  }
  return J;
}

}  // namespace kido_test
