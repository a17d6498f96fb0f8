#pragma once
// Contacts: which frames touch the environment, what each transmits (the f_k of the inverse dynamics (2))
// and in which frame, and where each is held (p_ref of the Baumgarte equality (5)). The algorithms on
// them are in contact_kinematics.hpp.

#include <string>
#include <vector>

#include "kido/robot/robot.hpp"

namespace kido {

enum class ContactType {
  /// A point contact (a quadruped's foot): a 3D force in LOCAL_WORLD_ALIGNED axes, i.e. world axes at the
  /// frame origin, so a friction cone around a world normal is a constant linear function of f_k. Its
  /// Baumgarte equality holds the frame origin: 3 rows, in the same world axes.
  Point3D,
  /// A flat contact (a humanoid's sole): a 6D wrench (force, torque) in the LOCAL frame of the contact
  /// frame, so the centre of pressure in the sole's rectangle is a constant linear function of f_k. Its
  /// Baumgarte equality holds the frame's placement: 6 rows (linear, angular), in the same LOCAL frame.
  Surface6D
};

/// Rows of f_k (and of the contact's Baumgarte residual): 3 or 6.
inline int contactDimension(ContactType type) { return type == ContactType::Point3D ? 3 : 6; }

/// A contact before it is resolved against a robot.
struct Contact {
  std::string frame;
  ContactType type = ContactType::Point3D;
};

/// The active contacts of one stage, resolved against a robot. Contact k owns rows offset .. offset + dim - 1
/// of the stacked force f (size dimension()) and, in the same frame, of the Baumgarte residual.
class ContactSet {
 public:
  struct Item {
    std::string name;
    ContactType type;
    int dim;     ///< 3 or 6
    int offset;  ///< first row in f and in the residual
    pinocchio::FrameIndex frame;
    pinocchio::JointIndex joint;  ///< parent joint of the frame
    pinocchio::SE3 placement;     ///< the frame in its parent joint (jMf)
    pinocchio::SE3 reference;     ///< oMref of the position term; Point3D reads its translation only
  };

  ContactSet() = default;  ///< no contact (free motion: f is empty)
  /// Resolves frame names (std::invalid_argument naming an unknown frame and suggesting close names).
  /// Refuses frames fixed to the universe (zero Jacobian) and a frame listed twice (a singular KKT).
  /// References start at the frames' placements in the neutral configuration.
  ContactSet(const Robot& robot, const std::vector<Contact>& contacts);

  int size() const { return static_cast<int>(items_.size()); }
  bool empty() const { return items_.empty(); }
  /// nf: the size of f, 3 per Point3D and 6 per Surface6D contact.
  int dimension() const { return dimension_; }
  const Item& operator[](int k) const { return items_[static_cast<std::size_t>(k)]; }
  bool hasPoint3D() const { return has_point_; }

  /// Where contact k is held: the world placement oMref (Surface6D) or its translation (Point3D). Throws
  /// std::invalid_argument unless 0 <= k < size() and the placement is finite with a rotation block
  /// (checkPlacement), or p_ref finite.
  void setReference(int k, const pinocchio::SE3& oMref);
  void setReferencePosition(int k, const Eigen::Vector3d& p_ref);
  /// Every reference from the contact frames' placements at q: the contacts are held where they are at q.
  void setReferencesFromConfiguration(const Robot& robot, RobotData& data, const ConstVectorRef& q);

  /// Throws std::invalid_argument unless this set was resolved against a robot of this model's sizes
  /// (allocation-free when it passes).
  void checkRobot(const Robot& robot, const char* what) const;

 private:
  void checkIndex(int k, const char* what) const;
  std::vector<Item> items_;
  int dimension_ = 0;
  bool has_point_ = false;
  int nv_ = -1, nframes_ = -1;  // of the robot it was resolved against; -1: any (empty set)
};

}  // namespace kido
