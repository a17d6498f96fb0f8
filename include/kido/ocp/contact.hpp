#pragma once
// Rigid contacts of a problem (the paper's Section III): which frames may touch the environment, how (a
// point with a 3D force, or a surface with a 6D wrench), where, and at which stages. An active contact at
// stage i adds its force f to y_i = (q, v, a, u, f) (it enters the inverse dynamics (2) as an external
// force) and a Baumgarte equality to (5); an inactive one adds neither. The active set may differ from stage
// to stage (gaits), so every stage has its own variable layout.

#include <pinocchio/spatial/se3.hpp>
#include <string>
#include <vector>

#include "kido/robot/contact.hpp"
#include "kido/robot/contact_kinematics.hpp"

namespace kido {

const char* toString(ContactType type);

/// One contact as declared on a problem (ContactType and its frames: robot/contact.hpp).
struct ContactDeclaration {
  std::string frame_name;
  pinocchio::FrameIndex frame = 0;
  ContactType type = ContactType::Point3D;
  /// Where the contact holds: Point3D uses the translation (world position of the frame origin) and takes
  /// the rotation as the contact surface's frame (its z axis is the friction cone's normal; identity for
  /// horizontal ground, which Problem::addContact(frame, type, q) sets); Surface6D uses the whole placement
  /// of the frame in the world.
  pinocchio::SE3 reference = pinocchio::SE3::Identity();
  double friction = 0;  ///< μ of the friction cone (0: no cone, see Problem::setFrictionCoefficient)
  double cop_half_length_x = 0, cop_half_length_y = 0;  ///< Surface6D: CoP rectangle (0: no limit)
  int dimension() const { return contactDimension(type); }
};

/// The contacts of a problem and which are active at each running stage 0..N-1.
class ContactSchedule {
 public:
  explicit ContactSchedule(int num_stages = 1);

  /// Declares a contact, active at every stage; returns its index. Throws std::invalid_argument for an
  /// unknown frame, a frame declared twice, or a reference that is not finite with a rotation block.
  int add(const Robot& robot, const std::string& frame, ContactType type, const pinocchio::SE3& reference);
  int size() const { return static_cast<int>(contacts_.size()); }
  const ContactDeclaration& contact(int k) const { return contacts_[k]; }
  ContactDeclaration& contact(int k) { return contacts_[k]; }
  /// Index of the contact on `frame`; throws std::invalid_argument naming the declared ones if none.
  int index(const std::string& frame) const;

  void setActive(int stage, int contact, bool active);
  /// status[k]: contact k active at `stage`. Throws unless status has one entry per declared contact.
  void setStatus(int stage, const std::vector<bool>& status);
  bool active(int stage, int contact) const { return status_[stage][contact]; }
  /// active(stage, k) for every declared contact k; throws std::invalid_argument unless 0 <= stage < N.
  std::vector<bool> status(int stage) const;
  /// Indices of the contacts active at `stage`, in declaration order (the order of f_i's blocks).
  const std::vector<int>& activeContacts(int stage) const { return active_[stage]; }
  /// nf_i: the size of f_i at `stage` (0 at the terminal stage N); throws std::invalid_argument unless
  /// 0 <= stage <= N.
  int numForces(int stage) const;
  /// Offset of contact k's block in f_i, or -1 if it is inactive at `stage`.
  int forceOffset(int stage, int contact) const { return offsets_[stage][contact]; }
  /// forceOffset(stage, k) for every declared contact k (what StagePoint::force_offsets holds).
  const std::vector<int>& forceOffsets(int stage) const { return offsets_[stage]; }
  bool empty() const { return contacts_.empty(); }

 private:
  void checkStage(int stage) const;
  void refreshActive(int stage);
  int num_stages_;
  std::vector<ContactDeclaration> contacts_;
  std::vector<std::vector<bool>> status_;  // [stage][contact]
  std::vector<std::vector<int>> active_;   // [stage] -> active contact indices
  std::vector<std::vector<int>> offsets_;  // [stage][contact] -> offset in f_i, or -1
};

/// Gains of critically damped contact-error dynamics e'' + k_v e' + k_p e = 0 with both poles at
/// -1/time_constant: k_v = 2 / t_c, k_p = 1 / t_c². With forward Euler the discrete velocity error is stable
/// for k_v Δτ < 2, i.e. t_c > Δτ; a few Δτ is the sensible range. Throws unless t_c is finite and > 0 and
/// k_p is finite (t_c above ~1e-154 s).
BaumgarteGains baumgarteGainsFromTimeConstant(double time_constant);

}  // namespace kido
