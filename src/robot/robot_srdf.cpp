// Reference configurations from an SRDF (pinocchio's SRDF parser; its own TU because the parser pulls in
// Boost.PropertyTree and pinocchio's geometry headers, ~1 min to compile).
#include <fstream>
#include <pinocchio/parsers/srdf.hpp>
#include <stdexcept>

#include "kido/robot/robot.hpp"

namespace kido {

void Robot::loadReferenceConfigurations(const std::string& srdf_path) {
  if (!std::ifstream(srdf_path).good())
    throw std::invalid_argument("loadReferenceConfigurations: cannot open SRDF file '" + srdf_path + "'");
  auto model = std::make_shared<pinocchio::Model>(*model_);  // copies of this Robot keep the old model
  try {
    pinocchio::srdf::loadReferenceConfigurations(*model, srdf_path, false);
  } catch (const std::exception& e) {
    throw std::invalid_argument("loadReferenceConfigurations: cannot read '" + srdf_path + "': " + e.what());
  }
  model_ = std::move(model);
}

}  // namespace kido
