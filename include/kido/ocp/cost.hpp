#pragma once
// Cost terms: weighted least-squares residuals 0.5 r(y)^T W r(y) of one stage variable (q, v, a or u),
// W = diag(weight). calc gives the value, calcDiff the gradient and Gauss-Newton Hessian J^T W J
// (the paper's Section III-A approximation).

#include <memory>
#include <string>
#include <vector>

#include "kido/robot/robot.hpp"

namespace kido {

/// Which stage variable a cost term depends on. Stage layout of gradients/Hessians: (q, v, a, u), nv each,
/// then f (the stacked forces of the stage's active contacts, nf_i) on stages with contacts.
enum class StageVariable { q = 0, v = 1, a = 2, u = 3, f = 4 };
/// A set of stage variables as bits (bit k: StageVariable k).
constexpr unsigned variableBit(StageVariable v) { return 1u << static_cast<unsigned>(v); }
constexpr unsigned kAllStageVariables = 0x1fu;

/// An empty vector: a and u of the terminal stage, f of a stage without contacts.
const Vector& emptyVector();
const std::vector<int>& emptyOffsets();

/// The point a cost is evaluated at. a and u are empty on the terminal stage, f without active contacts.
/// force_offsets[k]: where contact k's block starts in f at this stage, -1 if k is inactive (or empty).
struct StagePoint {
  const Vector& q;
  const Vector& v;
  const Vector& a;
  const Vector& u;
  const Vector& f = emptyVector();
  const std::vector<int>& force_offsets = emptyOffsets();
  /// Offset of contact k's force in f, or -1 if it has none at this stage.
  int forceOffset(int k) const { return k < static_cast<int>(force_offsets.size()) ? force_offsets[k] : -1; }
};

struct CostData {
  CostData(int residual_size, int nv);
  virtual ~CostData() = default;
  Vector r;         ///< residual
  Matrix J;         ///< residual Jacobian with respect to the cost's variable (residual_size x nv)
  Vector weighted;  ///< W r
  Matrix JtW;       ///< J^T W
};

class CostTerm {
 public:
  /// weight: diagonal of W, size residual_size, finite and >= 0 (throws std::invalid_argument otherwise).
  CostTerm(std::string name, StageVariable variable, int residual_size, const Vector& weight);
  virtual ~CostTerm() = default;

  virtual std::unique_ptr<CostData> createData(const Robot& robot) const;
  /// Value 0.5 r^T W r; fills data.r.
  double calc(CostData& data, const Robot& robot, RobotData& robot_data, const StagePoint& x) const;
  /// Adds scale * J^T W r to the gradient and scale * J^T W J to the Hessian (stage layout), after calc.
  void calcDiff(CostData& data, const Robot& robot, RobotData& robot_data, const StagePoint& x, double scale,
                VectorRef gradient, MatrixRef hessian) const;

  /// calc and calcDiff in one call, as the solver's stage loop uses them: returns the value (unscaled) and
  /// adds the scaled derivatives to the stage's gradient and Hessian.
  double calcAndDiff(CostData& data, const Robot& robot, RobotData& robot_data, const StagePoint& x,
                     double scale, Vector& gradient, Matrix& hessian) const;

  const std::string& name() const { return name_; }
  StageVariable variable() const { return variable_; }
  /// The model of the robot the cost was built for, where the cost depends on more of it than nv (frame
  /// indices, nq); null otherwise. Problem accepts the cost only for a robot of the same structure.
  const std::shared_ptr<const pinocchio::Model>& robotModel() const { return robot_model_; }
  int residualSize() const { return static_cast<int>(weight_.size()); }
  const Vector& weight() const { return weight_; }
  void setWeight(const Vector& weight);
  /// True if calcDiff adds only to the diagonal of the Hessian (identity residual Jacobian: W itself).
  bool hasDiagonalHessian() const { return hasIdentityJacobian(); }
  /// The variables whose rows and columns of the stage Hessian calcDiff writes (their blocks among
  /// themselves): the cost's own variable unless a cost depends on several.
  virtual unsigned hessianVariables() const { return variableBit(variable_); }
  /// Frame costs need joint placements and Jacobians computed before calc/calcDiff.
  virtual bool needsKinematics() const { return false; }
  /// First row of the cost's variable in the stage layout (q, v, a, u, f); -1 if the cost has no variable at
  /// this stage (a force cost of an inactive contact), then it adds nothing.
  virtual int variableOffset(int nv, const StagePoint& x) const {
    (void)x;
    return static_cast<int>(variable_) * nv;
  }

 protected:
  virtual void residual(CostData& data, const Robot& robot, RobotData& robot_data,
                        const StagePoint& x) const = 0;
  /// Jacobian of the residual; the default is the identity (residual = variable - reference).
  virtual bool hasIdentityJacobian() const { return true; }
  virtual void residualJacobian(CostData& data, const Robot& robot, RobotData& robot_data,
                                const StagePoint& x) const;

  std::string name_;
  StageVariable variable_;
  Vector weight_;
  std::shared_ptr<const pinocchio::Model> robot_model_;  // set by costs that depend on the robot's structure
};

/// Throws std::invalid_argument unless v has the given size and finite entries.
void checkVector(const ConstVectorRef& v, int size, const std::string& what);

}  // namespace kido
