#pragma once
// Inequality constraints g(y) <= 0 of one stage, the paper's (6), componentwise on the stage variables
// y = (q, v, a, u) (terminal stage: (q, v)). The solver handles them by the primal-dual interior point
// method: a slack s > 0 and a dual ν > 0 per component, g + s = 0 (7) and s∘ν = ε (12). A constraint only
// evaluates g and applies its Jacobian; slacks, duals and the barrier live in the solver.

#include <memory>
#include <string>
#include <vector>

#include "kido/ocp/cost.hpp"

namespace kido {

struct ConstraintData {
  explicit ConstraintData(int dimension) : g(Vector::Zero(dimension)) {}
  virtual ~ConstraintData() = default;
  Vector g;  ///< g(y), of size dimension()
};

/// g(y) <= 0 with an affine or nonlinear g. The Jacobian J = ∂g/∂y is never formed by the solver: it is
/// applied through the three products below, so box constraints cost O(m), not O(m · 4n).
class Inequality {
 public:
  Inequality(std::string name, int nv, int dimension);
  virtual ~Inequality() = default;

  const std::string& name() const { return name_; }
  int nv() const { return nv_; }
  int dimension() const { return dimension_; }  ///< m, the number of scalar inequalities
  /// true if g depends on a or u: such a constraint cannot be attached to the terminal stage.
  virtual bool dependsOnControls() const = 0;
  /// true if J^T D J couples u with (q, v, a): the condensing then needs the general form of (21).
  virtual bool couplesControls() const { return false; }
  /// The variables whose rows and columns addWeightedGramian writes (all, unless a constraint says less).
  virtual unsigned hessianVariables() const { return kAllStageVariables; }
  /// true if J^T D J only touches one diagonal block of the stage Hessian (g depends on one variable).
  bool hasBlockDiagonalGramian() const {
    const unsigned v = hessianVariables();
    return v != 0 && (v & (v - 1)) == 0;
  }

  virtual std::unique_ptr<ConstraintData> createData() const;
  /// data.g = g(y).
  virtual void calc(ConstraintData& data, const Robot& robot, const StagePoint& y) const = 0;
  /// gradient += scale · J^T w (stage layout (q, v, a, u) or (q, v)).
  virtual void addJacobianTransposeTimes(const ConstraintData& data, const ConstVectorRef& w, double scale,
                                         VectorRef gradient) const = 0;
  /// H += scale · J^T diag(d) J: the barrier Hessian of the condensed slacks and duals.
  virtual void addWeightedGramian(const ConstraintData& data, const ConstVectorRef& d, double scale,
                                  MatrixRef H) const = 0;
  /// out = J Δy, Δy given per variable (Δa, Δu empty on the terminal stage).
  virtual void jacobianTimes(const ConstraintData& data, const StagePoint& dy, VectorRef out) const = 0;

  /// J as a dense m x ny matrix (ny = 4 nv, or 2 nv on the terminal stage), from addJacobianTransposeTimes:
  /// for tests and the dense reference solver, not for the solver's loop.
  Matrix denseJacobian(const ConstraintData& data, int ny) const;

 private:
  std::string name_;
  int nv_, dimension_;
};

using ConstraintPtr = std::shared_ptr<const Inequality>;

/// lower <= y_k <= upper for one stage variable y_k (q, v, a or u), entries ±inf meaning "no bound".
/// Rows of g: the finite upper bounds y_j - upper_j first, then the finite lower bounds lower_j - y_j.
class BoxConstraint : public Inequality {
 public:
  /// Throws std::invalid_argument on wrong sizes, NaN, lower > upper, or a q bound on a robot whose q is not
  /// a plain vector (continuous joints: nq != nv). A floating base is the exception: its q bounds have size
  /// nq with the free-flyer's 7 entries ±inf (as Robot's limits are), and lower()/upper() then return them
  /// by velocity index (size nv, the base's 6 entries ±inf).
  BoxConstraint(std::string name, const Robot& robot, StageVariable variable, const Vector& lower,
                const Vector& upper);

  StageVariable variable() const { return variable_; }
  const Vector& lower() const { return lower_; }
  const Vector& upper() const { return upper_; }
  /// New bound values (e.g. per MPC period). The set of finite entries must stay the same (it fixes m).
  void setBounds(const Vector& lower, const Vector& upper);

  bool dependsOnControls() const override {
    return variable_ == StageVariable::a || variable_ == StageVariable::u;
  }
  unsigned hessianVariables() const override { return variableBit(variable_); }
  void calc(ConstraintData& data, const Robot& robot, const StagePoint& y) const override;
  void addJacobianTransposeTimes(const ConstraintData& data, const ConstVectorRef& w, double scale,
                                 VectorRef gradient) const override;
  void addWeightedGramian(const ConstraintData& data, const ConstVectorRef& d, double scale,
                          MatrixRef H) const override;
  void jacobianTimes(const ConstraintData& data, const StagePoint& dy, VectorRef out) const override;

 private:
  static int countFinite(const Vector& lower, const Vector& upper);
  void checkBounds(const Vector& lower, const Vector& upper) const;
  const Vector& select(const StagePoint& y) const;
  StageVariable variable_;
  Vector lower_, upper_;                        // tangent-indexed (size nv)
  std::vector<int> upper_index_, lower_index_;  // entries with a finite bound
  int q_index_shift_ = 0;                       // 1 for q bounds of a floating base: joint j sits at q[j + 1]
};

/// Joint position limits on q (running or terminal); without bounds, the URDF's.
class PositionLimits : public BoxConstraint {
 public:
  explicit PositionLimits(const Robot& robot);
  PositionLimits(const Robot& robot, const Vector& lower, const Vector& upper);
};

/// Joint velocity limits on v (running or terminal); without bounds, the URDF's.
class VelocityLimits : public BoxConstraint {
 public:
  explicit VelocityLimits(const Robot& robot);
  VelocityLimits(const Robot& robot, const Vector& lower, const Vector& upper);
};

/// Joint acceleration bounds on a.
class AccelerationLimits : public BoxConstraint {
 public:
  AccelerationLimits(const Robot& robot, const Vector& lower, const Vector& upper);
};

/// Torque limits on u = ID(q, v, a): they act through the condensing, without u in the Riccati recursion.
/// Without bounds, the URDF's effort limits.
class TorqueLimits : public BoxConstraint {
 public:
  explicit TorqueLimits(const Robot& robot);
  TorqueLimits(const Robot& robot, const Vector& lower, const Vector& upper);
};

/// C y <= d for user-defined limits; C is m x 4nv over (q, v, a, u), or m x 2nv over (q, v) (only then may it
/// also be a terminal constraint).
class AffineInequality : public Inequality {
 public:
  AffineInequality(const Robot& robot, const Matrix& C, const Vector& d);
  std::unique_ptr<ConstraintData> createData() const override;
  const Matrix& C() const { return C_; }
  const Vector& d() const { return d_; }
  void setBound(const Vector& d);

  /// By shape: C over (q, v, a, u) (4 nv columns) needs a running stage, even where its a and u columns
  /// are zero (at the terminal stage its Jacobian would not fit the (q, v) layout).
  bool dependsOnControls() const override { return C_.cols() == 4 * nv(); }
  bool couplesControls() const override { return couples_controls_; }
  void calc(ConstraintData& data, const Robot& robot, const StagePoint& y) const override;
  void addJacobianTransposeTimes(const ConstraintData& data, const ConstVectorRef& w, double scale,
                                 VectorRef gradient) const override;
  void addWeightedGramian(const ConstraintData& data, const ConstVectorRef& d, double scale,
                          MatrixRef H) const override;
  void jacobianTimes(const ConstraintData& data, const StagePoint& dy, VectorRef out) const override;

 private:
  Matrix C_;
  Vector d_;
  bool couples_controls_ = false;
};

}  // namespace kido
