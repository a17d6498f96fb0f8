#pragma once
// Legged robots and contact problems for the contact-path tests: ANYmal (free-flyer, 4 point feet) and Talos'
// legs (free-flyer, two 6D soles), from example-robot-data's URDFs and SRDFs.

#include <memory>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <string>
#include <vector>

#include "kido/ocp/contact.hpp"
#include "kido/ocp/legged_costs.hpp"
#include "legged_test_robots.hpp"

namespace kido_test {

inline std::string erdPath(const std::string& relative) { return robotsDir() + "/" + relative; }

inline const std::vector<std::string>& anymalFootNames() {
  static const std::vector<std::string> feet = {"LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"};
  return feet;
}

/// ANYmal B with a free-flyer root and its SRDF's "standing" configuration.
inline std::shared_ptr<const kido::Robot> anymalStanding() {
  static const auto robot = [] {
    auto r = std::make_shared<kido::Robot>(kido::Robot::fromUrdfFile(anymalUrdf(), {}, Vector(), true));
    r->loadReferenceConfigurations(anymalSrdf());
    return std::shared_ptr<const kido::Robot>(r);
  }();
  return robot;
}

/// Talos' legs (12 joints) under a free-flyer: every joint but the legs' locked at "half_sitting".
inline std::shared_ptr<const kido::Robot> talosLegs() {
  static const auto robot = [] {
    kido::Robot full =
        kido::Robot::fromUrdfFile(erdPath("talos_data/robots/talos_reduced.urdf"), {}, Vector(), true);
    full.loadReferenceConfigurations(erdPath("talos_data/srdf/talos.srdf"));
    std::vector<std::string> locked;
    for (const std::string& name : full.jointNames())
      if (name.rfind("leg_", 0) != 0 && name != "root_joint") locked.push_back(name);
    auto legs = std::make_shared<kido::Robot>(
        full.withLockedJoints(locked, full.referenceConfiguration("half_sitting")));
    return std::shared_ptr<const kido::Robot>(legs);
  }();
  return robot;
}

inline double pinocchioTotalMass(const kido::Robot& robot) {
  return pinocchio::computeTotalMass(robot.model());
}

/// The standing / half-sitting configuration of a legged test robot.
inline Vector standing(const kido::Robot& robot) {
  const auto names = robot.referenceConfigurationNames();
  for (const char* n : {"standing", "half_sitting"})
    for (const auto& name : names)
      if (name == n) return robot.referenceConfiguration(name);
  return robot.neutralConfiguration();
}

struct LeggedSpec {
  int N = 4;
  double T = 0.4;
  bool friction = true;
  bool limits = true;
  bool force_cost = true;
  int inactive_contact = -1;  ///< this contact is inactive at stages 1 .. N/2 (-1: none)
  /// As an MPC needs it: one ConfigurationCost per stage (a schedule moves each) and the position and
  /// velocity limits from stage 1 on ((3) fixes the measured q_0, v_0).
  bool mpc = false;
};

/// A posture problem: contacts held where they are at q_stand, the base shifted by `shift`, configuration,
/// velocity and torque costs, force regularisation towards the weight split, friction cones (μ = 0.5),
/// and joint limits on the actuated joints.
inline std::shared_ptr<kido::Problem> makeLeggedProblem(std::shared_ptr<const kido::Robot> robot,
                                                        const std::vector<std::string>& feet,
                                                        kido::ContactType type, const LeggedSpec& spec,
                                                        const Vector& shift) {
  using namespace kido;
  const int n = robot->nv();
  const Vector q_stand = standing(*robot);
  auto problem = std::make_shared<Problem>(robot, spec.T, spec.N);
  problem->setInitialState(q_stand, Vector::Zero(n));
  for (const auto& foot : feet) problem->addContact(foot, type, q_stand);
  Vector q_ref = q_stand;
  q_ref.head<3>() += shift;
  Vector wq = Vector::Constant(n, 1.0);
  wq.head<6>() << 100, 100, 100, 100, 100, 100;
  if (spec.mpc)
    for (int i = 0; i < spec.N; ++i)
      problem->addRunningCost(std::make_shared<ConfigurationCost>(*robot, wq, q_ref), i);
  else
    problem->addRunningCost(std::make_shared<ConfigurationCost>(*robot, wq, q_ref));
  problem->addTerminalCost(std::make_shared<ConfigurationCost>(*robot, wq, q_ref));
  problem->addRunningCost(std::make_shared<VelocityCost>(*robot, Vector::Constant(n, 0.1)));
  problem->addTerminalCost(std::make_shared<VelocityCost>(*robot, Vector::Constant(n, 1.0)));
  Vector wu = Vector::Constant(n, 1e-3);
  wu.head<6>().setZero();
  problem->addRunningCost(std::make_shared<TorqueCost>(*robot, wu));
  if (spec.inactive_contact >= 0)
    for (int i = 1; i <= spec.N / 2; ++i) problem->setContactActive(i, feet[spec.inactive_contact], false);
  const double weight = 9.81 * pinocchioTotalMass(*robot) / static_cast<double>(feet.size());
  for (const auto& foot : feet) {
    const int dim = kido::contactDimension(type);
    Vector f_ref = Vector::Zero(dim);
    f_ref[2] = weight;
    if (spec.force_cost)
      problem->addRunningCost(
          std::make_shared<ContactForceCost>(*problem, foot, Vector::Constant(dim, 1e-4), f_ref));
    if (spec.friction) problem->setFrictionCoefficient(foot, 0.5);
    if (spec.friction && type == kido::ContactType::Surface6D)
      problem->setCenterOfPressureLimits(foot, 0.1, 0.05);
  }
  if (spec.limits) {
    const auto position = std::make_shared<PositionLimits>(*robot);
    const auto velocity = std::make_shared<VelocityLimits>(*robot);
    for (int i = spec.mpc ? 1 : 0; i < spec.N; ++i) {
      problem->addRunningConstraint(position, i);
      problem->addRunningConstraint(velocity, i);
    }
    problem->addRunningConstraint(std::make_shared<TorqueLimits>(*robot));
  }
  return problem;
}

}  // namespace kido_test
