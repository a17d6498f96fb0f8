#include "kido/mpc/configuration_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kido {

void ConfigurationSchedule::add(const Robot& robot, double time, const Vector& q) {
  if (!std::isfinite(time)) throw std::invalid_argument("ConfigurationSchedule: the time must be finite");
  if (!times_.empty() && !(time > times_.back())) {
    std::ostringstream msg;
    msg << "ConfigurationSchedule: times must increase; the target at t = " << time
        << " s comes after the one at t = " << times_.back() << " s";
    throw std::invalid_argument(msg.str());
  }
  robot.checkConfiguration(q, "ConfigurationSchedule target");
  times_.push_back(time);
  targets_.push_back(q);
}

const Vector& ConfigurationSchedule::at(double t) const {
  if (targets_.empty()) throw std::logic_error("ConfigurationSchedule: empty");
  // The last entry with time <= t: upper_bound finds the first after t.
  const auto after = std::upper_bound(times_.begin(), times_.end(), t);
  const auto k = after == times_.begin() ? 0 : (after - times_.begin()) - 1;
  return targets_[static_cast<std::size_t>(k)];
}

}  // namespace kido
