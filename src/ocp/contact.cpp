#include "kido/ocp/contact.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kido {

const char* toString(ContactType type) { return type == ContactType::Point3D ? "point3d" : "surface6d"; }

BaumgarteGains baumgarteGainsFromTimeConstant(double time_constant) {
  if (!(time_constant > 0) || !std::isfinite(time_constant)) {
    std::ostringstream msg;
    msg << "kido.Problem: the Baumgarte time constant must be finite and > 0 seconds, got " << time_constant;
    throw std::invalid_argument(msg.str());
  }
  BaumgarteGains gains;
  // (1 / t_c)², not 1 / t_c²: t_c² underflows to 0 for t_c < 1e-162, where 1 / t_c is still finite.
  const double rate = 1.0 / time_constant;
  gains.k_p = rate * rate;
  gains.k_v = 2.0 * rate;
  if (!std::isfinite(gains.k_p)) {
    std::ostringstream msg;
    msg << "kido.Problem: the Baumgarte time constant " << time_constant
        << " s is too small: its gain k_p = 1 / t_c² overflows";
    throw std::invalid_argument(msg.str());
  }
  return gains;
}

ContactSchedule::ContactSchedule(int num_stages)
    : num_stages_(num_stages), status_(num_stages), active_(num_stages), offsets_(num_stages) {}

int ContactSchedule::add(const Robot& robot, const std::string& frame, ContactType type,
                         const pinocchio::SE3& reference) {
  ContactDeclaration c;
  c.frame_name = frame;
  c.frame = robot.frameId(frame);  // throws on an unknown frame
  c.type = type;
  for (const ContactDeclaration& other : contacts_)
    if (other.frame == c.frame)
      throw std::invalid_argument("kido.Problem: a contact on frame '" + frame + "' is declared already");
  checkPlacement(reference, ("kido.Problem: the reference placement of contact '" + frame + "'").c_str());
  c.reference = reference;
  contacts_.push_back(c);
  for (int i = 0; i < num_stages_; ++i) {
    status_[i].push_back(true);
    refreshActive(i);
  }
  return size() - 1;
}

int ContactSchedule::index(const std::string& frame) const {
  for (int k = 0; k < size(); ++k)
    if (contacts_[k].frame_name == frame) return k;
  std::ostringstream msg;
  msg << "kido.Problem: no contact on frame '" << frame << "' (declared:";
  for (const ContactDeclaration& c : contacts_) msg << " " << c.frame_name;
  msg << (contacts_.empty() ? " none)" : ")");
  throw std::invalid_argument(msg.str());
}

void ContactSchedule::checkStage(int stage) const {
  if (stage < 0 || stage >= num_stages_) {
    std::ostringstream msg;
    msg << "kido.Problem: contact status of stage " << stage << ": stages with contacts are 0.."
        << num_stages_ - 1 << " (the terminal stage has no forces)";
    throw std::invalid_argument(msg.str());
  }
}

void ContactSchedule::setActive(int stage, int contact, bool active) {
  checkStage(stage);
  if (contact < 0 || contact >= size()) {
    std::ostringstream msg;
    msg << "kido.Problem: contact index " << contact << " out of range [0, " << size() - 1 << "]";
    throw std::invalid_argument(msg.str());
  }
  status_[stage][contact] = active;
  refreshActive(stage);
}

void ContactSchedule::setStatus(int stage, const std::vector<bool>& status) {
  checkStage(stage);
  if (static_cast<int>(status.size()) != size()) {
    std::ostringstream msg;
    msg << "kido.Problem: contact status of stage " << stage << " has " << status.size()
        << " entries, expected one per declared contact (" << size() << ")";
    throw std::invalid_argument(msg.str());
  }
  status_[stage] = status;
  refreshActive(stage);
}

void ContactSchedule::refreshActive(int stage) {
  active_[stage].clear();
  offsets_[stage].assign(size(), -1);
  int offset = 0;
  for (int k = 0; k < size(); ++k) {
    if (!status_[stage][k]) continue;
    active_[stage].push_back(k);
    offsets_[stage][k] = offset;
    offset += contacts_[k].dimension();
  }
}

std::vector<bool> ContactSchedule::status(int stage) const {
  checkStage(stage);
  return status_[stage];
}

int ContactSchedule::numForces(int stage) const {
  if (stage < 0 || stage > num_stages_) {
    std::ostringstream msg;
    msg << "kido.Problem: number of forces of stage " << stage << ": stage out of range [0, " << num_stages_
        << "] (" << num_stages_ << ": the terminal stage)";
    throw std::invalid_argument(msg.str());
  }
  if (stage == num_stages_) return 0;
  int nf = 0;
  for (int k : active_[stage]) nf += contacts_[k].dimension();
  return nf;
}

}  // namespace kido
