// ContactSet: contact frames resolved against a robot, their rows in f, their references.
#include <sstream>
#include <stdexcept>

#include "kido/robot/contact.hpp"

namespace kido {

ContactSet::ContactSet(const Robot& robot, const std::vector<Contact>& contacts)
    : nv_(robot.nv()), nframes_(static_cast<int>(robot.model().nframes)) {
  const pinocchio::Model& model = robot.model();
  RobotData data = robot.createData();
  robot.framesForwardKinematics(data, robot.neutralConfiguration());
  for (const auto& contact : contacts) {
    Item item;
    item.name = contact.frame;
    item.type = contact.type;
    item.dim = contactDimension(contact.type);
    item.offset = dimension_;
    item.frame = robot.frameId(contact.frame);
    item.joint = model.frames[item.frame].parentJoint;
    item.placement = model.frames[item.frame].placement;
    item.reference = data.pin.oMf[item.frame];
    if (item.joint == 0)
      throw std::invalid_argument("contact frame '" + contact.frame +
                                  "' is fixed to the universe: it cannot move, so it cannot be a contact");
    for (const auto& other : items_)
      if (other.frame == item.frame)
        throw std::invalid_argument("contact frame '" + contact.frame +
                                    "' is listed twice (its equalities would be dependent)");
    dimension_ += item.dim;
    has_point_ = has_point_ || contact.type == ContactType::Point3D;
    items_.push_back(item);
  }
}

void ContactSet::checkIndex(int k, const char* what) const {
  if (k >= 0 && k < size()) return;
  std::ostringstream msg;
  msg << what << ": contact index " << k << " out of range ";
  if (empty())
    msg << "(the set has no contacts)";
  else
    msg << "[0, " << size() - 1 << "]";
  throw std::invalid_argument(msg.str());
}

void ContactSet::setReference(int k, const pinocchio::SE3& oMref) {
  checkIndex(k, "ContactSet::setReference");
  checkPlacement(oMref, "ContactSet::setReference: the reference placement");
  items_[static_cast<std::size_t>(k)].reference = oMref;
}

void ContactSet::setReferencePosition(int k, const Eigen::Vector3d& p_ref) {
  checkIndex(k, "ContactSet::setReferencePosition");
  if (!p_ref.allFinite())
    throw std::invalid_argument("ContactSet::setReferencePosition: p_ref contains NaN or infinite entries");
  items_[static_cast<std::size_t>(k)].reference.translation() = p_ref;
}

void ContactSet::setReferencesFromConfiguration(const Robot& robot, RobotData& data,
                                                const ConstVectorRef& q) {
  checkRobot(robot, "ContactSet::setReferencesFromConfiguration");
  robot.checkConfiguration(q, "ContactSet::setReferencesFromConfiguration(q)");
  robot.framesForwardKinematics(data, q);
  for (auto& item : items_) item.reference = data.pin.oMf[item.frame];
}

void ContactSet::checkRobot(const Robot& robot, const char* what) const {
  if (nv_ < 0 || (nv_ == robot.nv() && nframes_ == static_cast<int>(robot.model().nframes))) return;
  std::ostringstream msg;
  msg << what << ": this ContactSet was built for a robot with nv = " << nv_ << " and " << nframes_
      << " frames, not for '" << robot.name() << "' (nv = " << robot.nv() << ", " << robot.model().nframes
      << " frames)";
  throw std::invalid_argument(msg.str());
}

}  // namespace kido
