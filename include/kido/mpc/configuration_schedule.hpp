#pragma once
// A posture schedule: configuration targets that switch at given times (the paper's Fig. 3 scenario).
#include <vector>

#include "kido/robot/robot.hpp"

namespace kido {

/// Piecewise constant: at(t) is the target of the last entry whose time is <= t (the first entry's
/// before it).
class ConfigurationSchedule {
 public:
  ConfigurationSchedule() = default;
  /// Appends a target from `time` on. Times must increase strictly; q must be a finite configuration of
  /// the robot (size nq, unit quaternions). Throws std::invalid_argument otherwise.
  void add(const Robot& robot, double time, const Vector& q);
  bool empty() const { return targets_.empty(); }
  int size() const { return static_cast<int>(targets_.size()); }
  const Vector& at(double t) const;
  const std::vector<double>& times() const { return times_; }
  const std::vector<Vector>& targets() const { return targets_; }

 private:
  std::vector<double> times_;
  std::vector<Vector> targets_;
};

}  // namespace kido
