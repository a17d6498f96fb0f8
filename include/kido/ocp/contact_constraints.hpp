#pragma once
// Inequalities on the contact forces, handled by the interior point like every g(y) <= 0 of (6): the
// linearised friction cone and the unilateral normal force of a contact, and for a surface contact also the
// centre of pressure inside the foot's rectangle. Affine in f, so their Jacobians are constant.

#include "kido/ocp/constraint.hpp"
#include "kido/ocp/contact.hpp"

namespace kido {

/// For contact k (its force block found through StagePoint::force_offsets, so one object serves every
/// stage at which the contact is active), with the force f_s = Rᵀ f in the surface frame R (z the normal):
///   f_n >= 0 and |f_t1|, |f_t2| <= (μ / √2) f_n  (5 rows: a pyramid inscribed in |f_t| <= μ f_n)
/// and for Surface6D, whose wrench is in the contact frame (R = I, the sole's z is the normal), also
///   |CoP_x| <= X, |CoP_y| <= Y  with CoP = (-τ_y, τ_x) / f_n, i.e. |τ_y| <= X f_n, |τ_x| <= Y f_n  (4 rows)
/// For Point3D, R is the rotation of the contact's reference placement (identity: a horizontal ground).
class ContactWrenchCone : public Inequality {
 public:
  /// Throws std::invalid_argument unless μ > 0 is finite and the half sizes are finite and >= 0 (0: no CoP
  /// rows, for Point3D they must be 0).
  ContactWrenchCone(const Robot& robot, int contact, const ContactDeclaration& declaration, double friction,
                    double half_length_x = 0, double half_length_y = 0);

  int contact() const { return contact_; }
  double friction() const { return friction_; }

  bool dependsOnControls() const override { return true; }
  unsigned hessianVariables() const override { return variableBit(StageVariable::f); }
  std::unique_ptr<ConstraintData> createData() const override;
  void calc(ConstraintData& data, const Robot& robot, const StagePoint& y) const override;
  void addJacobianTransposeTimes(const ConstraintData& data, const ConstVectorRef& w, double scale,
                                 VectorRef gradient) const override;
  void addWeightedGramian(const ConstraintData& data, const ConstVectorRef& d, double scale,
                          MatrixRef H) const override;
  void jacobianTimes(const ConstraintData& data, const StagePoint& dy, VectorRef out) const override;

 private:
  int forceColumn(const StagePoint& y) const;  // first column of the force block in the stage layout
  int contact_, dimension_of_force_;
  double friction_;
  Matrix G_;  // g = G f_k, m x dim(f_k)
};

}  // namespace kido
