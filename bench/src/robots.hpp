#pragma once
// The robots of the sweep (issue 3, the paper's Fig. 1): which URDF, which joints are locked, how many DOF
// remain. Models are built here with pinocchio's URDF parser (fixed base) and buildReducedModel.

#include <pinocchio/multibody/model.hpp>
#include <string>
#include <vector>

namespace bench {

struct RobotSpec {
  std::string name;         ///< short name used on the command line and in the JSON (e.g. "panda")
  std::string description;  ///< what the model is, for the table and the JSON
  std::string urdf;         ///< absolute path; empty when not found (then the robot is skipped)
  std::vector<std::string> locked_joints;  ///< fixed at the neutral configuration
  int expected_nv = 0;                     ///< checked after reduction
  std::string missing_note;                ///< why the URDF is missing, printed when skipped
};

/// Every robot the sweep knows, in the order of the figure: panda (7), iiwa (7, optional), baxter (14),
/// talos (32). `erd_robots_dir` is example-robot-data's robots/ directory; `iiwa_urdf` may be empty.
std::vector<RobotSpec> knownRobots(const std::string& erd_robots_dir, const std::string& iiwa_urdf);

/// Parses the URDF as a fixed-base model and locks the spec's joints. Throws std::runtime_error on a parse
/// error, an unknown joint or a DOF count other than expected_nv.
pinocchio::Model buildRobotModel(const RobotSpec& spec);

}  // namespace bench
