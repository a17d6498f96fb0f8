#include "kido/ocp/contact_constraints.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kido {

namespace {
/// The cone's data remembers where the contact's force block sits in the stage layout (it depends on the
/// stage's active contacts): calc reads it from the StagePoint, the Jacobian products reuse it.
struct ContactWrenchConeData : ConstraintData {
  ContactWrenchConeData(int m, int nf) : ConstraintData(m), scaled_G(Matrix::Zero(m, nf)) {}
  int column = -1;
  mutable Matrix scaled_G;  // diag(d) G, workspace of addWeightedGramian (keeps it allocation-free)
};

int coneRows(const ContactDeclaration& c, double half_x, double half_y) {
  return 5 + (c.type == ContactType::Surface6D && (half_x > 0 || half_y > 0) ? 4 : 0);
}
}  // namespace

ContactWrenchCone::ContactWrenchCone(const Robot& robot, int contact, const ContactDeclaration& declaration,
                                     double friction, double half_x, double half_y)
    : Inequality("ContactWrenchCone(" + declaration.frame_name + ")", robot.nv(),
                 coneRows(declaration, half_x, half_y)),
      contact_(contact),
      dimension_of_force_(declaration.dimension()),
      friction_(friction) {
  if (!(friction > 0) || !std::isfinite(friction)) {
    std::ostringstream msg;
    msg << "kido.Problem: the friction coefficient of contact '" << declaration.frame_name
        << "' must be finite and > 0, got " << friction;
    throw std::invalid_argument(msg.str());
  }
  if (!(half_x >= 0) || !(half_y >= 0) || !std::isfinite(half_x) || !std::isfinite(half_y)) {
    std::ostringstream msg;
    msg << "kido.Problem: the centre-of-pressure rectangle of contact '" << declaration.frame_name
        << "' needs finite half lengths >= 0, got " << half_x << " x " << half_y;
    throw std::invalid_argument(msg.str());
  }
  if (declaration.type == ContactType::Point3D && (half_x > 0 || half_y > 0))
    throw std::invalid_argument("kido.Problem: contact '" + declaration.frame_name +
                                "' is a point contact: it has no centre of pressure (use Surface6D)");
  // Rows over the force in the surface frame: t1, t2, n = columns of R.
  const Eigen::Matrix3d R = declaration.type == ContactType::Point3D ? declaration.reference.rotation()
                                                                     : Eigen::Matrix3d::Identity();
  const Eigen::RowVector3d t1 = R.col(0).transpose(), t2 = R.col(1).transpose(), nz = R.col(2).transpose();
  const double mu = friction / std::sqrt(2.0);
  G_ = Matrix::Zero(dimension(), dimension_of_force_);
  G_.block<1, 3>(0, 0) = t1 - mu * nz;
  G_.block<1, 3>(1, 0) = -t1 - mu * nz;
  G_.block<1, 3>(2, 0) = t2 - mu * nz;
  G_.block<1, 3>(3, 0) = -t2 - mu * nz;
  G_.block<1, 3>(4, 0) = -nz;
  if (dimension() == 9) {  // wrench (f, τ) in the contact frame: τ_y ∓ X f_z, τ_x ∓ Y f_z
    G_(5, 4) = 1, G_(5, 2) = -half_x;
    G_(6, 4) = -1, G_(6, 2) = -half_x;
    G_(7, 3) = 1, G_(7, 2) = -half_y;
    G_(8, 3) = -1, G_(8, 2) = -half_y;
  }
}

int ContactWrenchCone::forceColumn(const StagePoint& y) const {
  const int offset = y.forceOffset(contact_);
  if (offset < 0)
    throw std::logic_error("kido: " + name() + " is attached to a stage at which its contact is inactive");
  return 4 * nv() + offset;
}

std::unique_ptr<ConstraintData> ContactWrenchCone::createData() const {
  return std::make_unique<ContactWrenchConeData>(dimension(), dimension_of_force_);
}

void ContactWrenchCone::calc(ConstraintData& data, const Robot&, const StagePoint& y) const {
  const int column = forceColumn(y);
  static_cast<ContactWrenchConeData&>(data).column = column;
  data.g.noalias() = G_ * y.f.segment(column - 4 * nv(), dimension_of_force_);
}

void ContactWrenchCone::addJacobianTransposeTimes(const ConstraintData& data, const ConstVectorRef& w,
                                                  double scale, VectorRef gradient) const {
  const int column = static_cast<const ContactWrenchConeData&>(data).column;
  gradient.segment(column, dimension_of_force_).noalias() += G_.transpose() * (scale * w);
}

void ContactWrenchCone::addWeightedGramian(const ConstraintData& data, const ConstVectorRef& d, double scale,
                                           MatrixRef H) const {
  const auto& cone = static_cast<const ContactWrenchConeData&>(data);
  const int nf = dimension_of_force_;
  cone.scaled_G.noalias() = (scale * d).asDiagonal() * G_;
  H.block(cone.column, cone.column, nf, nf).noalias() += G_.transpose() * cone.scaled_G;
}

void ContactWrenchCone::jacobianTimes(const ConstraintData&, const StagePoint& dy, VectorRef out) const {
  out.noalias() = G_ * dy.f.segment(dy.forceOffset(contact_), dimension_of_force_);
}

}  // namespace kido
