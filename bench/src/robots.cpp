#include "robots.hpp"

#include <fstream>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <stdexcept>

namespace bench {

namespace {

bool readable(const std::string& path) { return !path.empty() && std::ifstream(path).good(); }

}  // namespace

std::vector<RobotSpec> knownRobots(const std::string& erd_robots_dir, const std::string& iiwa_urdf) {
  std::vector<RobotSpec> robots;
  auto erd = [&](const std::string& relative) {
    const std::string path = erd_robots_dir + "/" + relative;
    return readable(path) ? path : std::string();
  };
  const std::string erd_note =
      "example-robot-data's robots directory '" + erd_robots_dir + "' has no such file (pass --robots-dir)";

  RobotSpec panda;
  panda.name = "panda";
  panda.description = "Franka Panda (example-robot-data), panda_finger_joint1/2 locked";
  panda.urdf = erd("panda_description/urdf/panda.urdf");
  panda.locked_joints = {"panda_finger_joint1", "panda_finger_joint2"};
  panda.expected_nv = 7;
  panda.missing_note = erd_note;
  robots.push_back(panda);

  RobotSpec iiwa;
  iiwa.name = "iiwa";
  iiwa.description = "KUKA LBR iiwa (the paper's arm; pybullet_data's kuka_iiwa/model.urdf)";
  iiwa.urdf = readable(iiwa_urdf) ? iiwa_urdf : std::string();
  iiwa.expected_nv = 7;
  iiwa.missing_note = iiwa_urdf.empty()
                          ? "no iiwa URDF (pybullet not importable in the venv; pass --iiwa-urdf PATH)"
                          : "iiwa URDF '" + iiwa_urdf + "' not readable";
  robots.push_back(iiwa);

  RobotSpec baxter;
  baxter.name = "baxter";
  baxter.description =
      "Rethink Baxter (example-robot-data), both 7-joint arms; head_pan and the 4 gripper fingers locked";
  baxter.urdf = erd("baxter_description/urdf/baxter.urdf");
  baxter.locked_joints = {"head_pan", "l_gripper_l_finger_joint", "l_gripper_r_finger_joint",
                          "r_gripper_l_finger_joint", "r_gripper_r_finger_joint"};
  baxter.expected_nv = 14;
  baxter.missing_note = erd_note;
  robots.push_back(baxter);

  RobotSpec talos;
  talos.name = "talos";
  talos.description =
      "PAL Talos (example-robot-data talos_reduced.urdf) on a fixed base: 2x6 legs, 2 torso, 2x7 arms, "
      "2 grippers, 2 head joints, none locked";
  talos.urdf = erd("talos_data/robots/talos_reduced.urdf");
  talos.expected_nv = 32;
  talos.missing_note = erd_note;
  robots.push_back(talos);
  return robots;
}

pinocchio::Model buildRobotModel(const RobotSpec& spec) {
  pinocchio::Model full;
  pinocchio::urdf::buildModel(spec.urdf, full);  // no root joint: fixed base
  std::vector<pinocchio::JointIndex> locked;
  for (const std::string& name : spec.locked_joints) {
    if (!full.existJointName(name))
      throw std::runtime_error(spec.name + ": no joint '" + name + "' in " + spec.urdf);
    locked.push_back(full.getJointId(name));
  }
  pinocchio::Model model =
      locked.empty() ? full : pinocchio::buildReducedModel(full, locked, pinocchio::neutral(full));
  if (model.nv != spec.expected_nv)
    throw std::runtime_error(spec.name + ": " + std::to_string(model.nv) + " DOF after locking, expected " +
                             std::to_string(spec.expected_nv));
  return model;
}

}  // namespace bench
