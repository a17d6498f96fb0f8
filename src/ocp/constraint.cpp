#include "kido/ocp/constraint.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kido {

Inequality::Inequality(std::string name, int nv, int dimension)
    : name_(std::move(name)), nv_(nv), dimension_(dimension) {}

std::unique_ptr<ConstraintData> Inequality::createData() const {
  return std::make_unique<ConstraintData>(dimension_);
}

Matrix Inequality::denseJacobian(const ConstraintData& data, int ny) const {
  Matrix J = Matrix::Zero(dimension_, ny);
  Vector row(ny), w = Vector::Zero(dimension_);
  for (int k = 0; k < dimension_; ++k) {
    row.setZero();
    w[k] = 1;
    addJacobianTransposeTimes(data, w, 1.0, row);
    w[k] = 0;
    J.row(k) = row.transpose();
  }
  return J;
}

// --- BoxConstraint ----------------------------------------------------------------------------------

int BoxConstraint::countFinite(const Vector& lower, const Vector& upper) {
  // Runs before the constructor's size checks (it sizes the Inequality base): with sizes that differ it
  // must not read past the shorter vector; the checks then throw.
  if (lower.size() != upper.size()) return 0;
  int m = 0;
  for (Eigen::Index j = 0; j < lower.size(); ++j) m += std::isfinite(lower[j]) + std::isfinite(upper[j]);
  return m;
}

void BoxConstraint::checkBounds(const Vector& lower, const Vector& upper) const {
  const std::string what = "kido." + name();
  const int n = nv();
  if (lower.size() != n || upper.size() != n) {
    std::ostringstream msg;
    msg << what << ": lower and upper must have size nv = " << n << ", got " << lower.size() << " and "
        << upper.size();
    throw std::invalid_argument(msg.str());
  }
  for (int j = 0; j < n; ++j) {
    if (std::isnan(lower[j]) || std::isnan(upper[j]) || lower[j] == INFINITY || upper[j] == -INFINITY) {
      std::ostringstream msg;
      msg << what << ": bound " << j << " is NaN or an infinite bound on the wrong side (lower " << lower[j]
          << ", upper " << upper[j] << "); use -inf/+inf for no bound";
      throw std::invalid_argument(msg.str());
    }
    if (lower[j] > upper[j]) {
      std::ostringstream msg;
      msg << what << ": infeasible bounds at entry " << j << ": lower " << lower[j] << " > upper "
          << upper[j];
      throw std::invalid_argument(msg.str());
    }
  }
}

namespace {
/// A floating base's q = (base position, quaternion, joints) has nq = nv + 1: bounds on q of size nq are
/// mapped to the tangent indices (joint j at q index j + 1); the base's 7 entries must be unbounded.
bool floatingBaseQ(const Robot& robot, StageVariable variable) {
  return variable == StageVariable::q && robot.hasFloatingBase() && robot.hasEuclideanJointTangent() &&
         robot.nq() == robot.nv() + 1;
}

Vector toTangentIndices(const std::string& what, const Vector& bound, const Robot& robot) {
  if (bound.size() != robot.nq()) {
    std::ostringstream msg;
    msg << what << ": bounds on q of a floating-base robot have size nq = " << robot.nq() << ", got "
        << bound.size();
    throw std::invalid_argument(msg.str());
  }
  if (std::isfinite(bound.head<7>().maxCoeff()) || std::isfinite(bound.head<7>().minCoeff()))
    throw std::invalid_argument(what +
                                ": the free-flyer's 7 entries of q must be unbounded (±inf); "
                                "bound the base through a cost or an affine constraint on its placement");
  Vector t(robot.nv());
  t.head<6>() = bound.head<6>();  // ±inf
  t.tail(robot.nv() - 6) = bound.tail(robot.nq() - 7);
  return t;
}
}  // namespace

BoxConstraint::BoxConstraint(std::string name, const Robot& robot, StageVariable variable,
                             const Vector& lower, const Vector& upper)
    : Inequality(std::move(name), robot.nv(), countFinite(lower, upper)),  // the base's entries are ±inf
      variable_(variable) {
  const bool floating_q = floatingBaseQ(robot, variable);
  if (variable == StageVariable::q && robot.nq() != robot.nv() && !floating_q)
    throw std::invalid_argument(
        "kido." + this->name() +
        ": bounds on q need a robot whose configuration is a plain vector (nq == nv), or a free-flyer root "
        "followed by such joints; this one has continuous or spherical joints");
  q_index_shift_ = floating_q ? 1 : 0;
  const Vector lo = floating_q ? toTangentIndices("kido." + this->name(), lower, robot) : lower;
  const Vector up = floating_q ? toTangentIndices("kido." + this->name(), upper, robot) : upper;
  checkBounds(lo, up);
  lower_ = lo;
  upper_ = up;
  for (int j = 0; j < nv(); ++j)
    if (std::isfinite(upper_[j])) upper_index_.push_back(j);
  for (int j = 0; j < nv(); ++j)
    if (std::isfinite(lower_[j])) lower_index_.push_back(j);
}

void BoxConstraint::setBounds(const Vector& lower_given, const Vector& upper_given) {
  Vector lower = lower_given, upper = upper_given;
  if (q_index_shift_ == 1 && lower.size() == nv() + 1) {  // nq-sized bounds of a floating base
    // Joints from q index 7 on; the base stays unbounded (a finite base bound would change m anyway).
    lower = Vector::Constant(nv(), -INFINITY);
    upper = Vector::Constant(nv(), INFINITY);
    lower.tail(nv() - 6) = lower_given.tail(nv() - 6);
    upper.tail(nv() - 6) = upper_given.tail(nv() - 6);
  }
  checkBounds(lower, upper);
  for (int j = 0; j < nv(); ++j)
    if (std::isfinite(lower[j]) != std::isfinite(lower_[j]) ||
        std::isfinite(upper[j]) != std::isfinite(upper_[j]))
      throw std::invalid_argument(
          "kido." + name() +
          ".set_bounds: the set of finite bounds must not change (it fixes the number of "
          "constraints); build a new constraint instead");
  lower_ = lower;
  upper_ = upper;
}

const Vector& BoxConstraint::select(const StagePoint& y) const {
  switch (variable_) {
    case StageVariable::q:
      return y.q;
    case StageVariable::v:
      return y.v;
    case StageVariable::a:
      return y.a;
    case StageVariable::u:
      return y.u;
    case StageVariable::f:
      break;
  }
  return y.q;
}

void BoxConstraint::calc(ConstraintData& data, const Robot&, const StagePoint& y) const {
  const Vector& x = select(y);
  // A floating base's bounded joints sit one entry further in q than in v (the quaternion has 4 entries).
  const int shift = variable_ == StageVariable::q ? q_index_shift_ : 0;
  int k = 0;
  for (int j : upper_index_) data.g[k++] = x[j + shift] - upper_[j];
  for (int j : lower_index_) data.g[k++] = lower_[j] - x[j + shift];
}

void BoxConstraint::addJacobianTransposeTimes(const ConstraintData&, const ConstVectorRef& w, double scale,
                                              VectorRef gradient) const {
  const int offset = static_cast<int>(variable_) * nv();
  int k = 0;
  for (int j : upper_index_) gradient[offset + j] += scale * w[k++];
  for (int j : lower_index_) gradient[offset + j] -= scale * w[k++];
}

void BoxConstraint::addWeightedGramian(const ConstraintData&, const ConstVectorRef& d, double scale,
                                       MatrixRef H) const {
  const int offset = static_cast<int>(variable_) * nv();
  int k = 0;
  for (int j : upper_index_) H(offset + j, offset + j) += scale * d[k++];
  for (int j : lower_index_) H(offset + j, offset + j) += scale * d[k++];
}

void BoxConstraint::jacobianTimes(const ConstraintData&, const StagePoint& dy, VectorRef out) const {
  const Vector& dx = select(dy);
  int k = 0;
  for (int j : upper_index_) out[k++] = dx[j];
  for (int j : lower_index_) out[k++] = -dx[j];
}

PositionLimits::PositionLimits(const Robot& robot)
    : PositionLimits(robot, robot.lowerPositionLimit(), robot.upperPositionLimit()) {}
PositionLimits::PositionLimits(const Robot& robot, const Vector& lower, const Vector& upper)
    : BoxConstraint("PositionLimits", robot, StageVariable::q, lower, upper) {}

VelocityLimits::VelocityLimits(const Robot& robot)
    : VelocityLimits(robot, robot.lowerVelocityLimit(), robot.upperVelocityLimit()) {}
VelocityLimits::VelocityLimits(const Robot& robot, const Vector& lower, const Vector& upper)
    : BoxConstraint("VelocityLimits", robot, StageVariable::v, lower, upper) {}

AccelerationLimits::AccelerationLimits(const Robot& robot, const Vector& lower, const Vector& upper)
    : BoxConstraint("AccelerationLimits", robot, StageVariable::a, lower, upper) {}

TorqueLimits::TorqueLimits(const Robot& robot)
    : TorqueLimits(robot, robot.lowerEffortLimit(), robot.upperEffortLimit()) {}
TorqueLimits::TorqueLimits(const Robot& robot, const Vector& lower, const Vector& upper)
    : BoxConstraint("TorqueLimits", robot, StageVariable::u, lower, upper) {}

// --- AffineInequality -------------------------------------------------------------------------------

namespace {
struct AffineData : ConstraintData {
  AffineData(int m, int ny) : ConstraintData(m), scaled_C(Matrix::Zero(m, ny)) {}
  mutable Matrix scaled_C;  // diag(d) C, workspace of addWeightedGramian (keeps it allocation-free)
};
}  // namespace

std::unique_ptr<ConstraintData> AffineInequality::createData() const {
  return std::make_unique<AffineData>(dimension(), static_cast<int>(C_.cols()));
}

AffineInequality::AffineInequality(const Robot& robot, const Matrix& C, const Vector& d)
    : Inequality("AffineInequality", robot.nv(), static_cast<int>(C.rows())), C_(C) {
  const int n = robot.nv();
  if (C.cols() != 4 * n && C.cols() != 2 * n) {
    std::ostringstream msg;
    msg << "kido.AffineInequality: C must have 4 nv = " << 4 * n
        << " columns (q, v, a, u) or 2 nv = " << 2 * n << " (q, v), got " << C.cols();
    throw std::invalid_argument(msg.str());
  }
  if (C.rows() < 1) throw std::invalid_argument("kido.AffineInequality: C has no rows");
  if (!C.allFinite())
    throw std::invalid_argument("kido.AffineInequality: C contains NaN or infinite entries");
  if (robot.nq() != n && !C.leftCols(n).isZero(0))
    throw std::invalid_argument(
        "kido.AffineInequality: constraints on q need a robot whose configuration is a plain vector (nq == "
        "nv)");
  setBound(d);
  if (C.cols() == 4 * n) {
    for (Eigen::Index r = 0; r < C.rows(); ++r)
      couples_controls_ =
          couples_controls_ || (!C.row(r).tail(n).isZero(0) && !C.row(r).head(3 * n).isZero(0));
  }
}

void AffineInequality::setBound(const Vector& d) {
  checkVector(d, static_cast<int>(C_.rows()), "kido.AffineInequality: d");
  d_ = d;
}

void AffineInequality::calc(ConstraintData& data, const Robot&, const StagePoint& y) const {
  const int n = nv();
  data.g = -d_;
  data.g.noalias() += C_.leftCols(n) * y.q;
  data.g.noalias() += C_.middleCols(n, n) * y.v;
  if (C_.cols() == 4 * n) {
    data.g.noalias() += C_.middleCols(2 * n, n) * y.a;
    data.g.noalias() += C_.rightCols(n) * y.u;
  }
}

void AffineInequality::addJacobianTransposeTimes(const ConstraintData&, const ConstVectorRef& w, double scale,
                                                 VectorRef gradient) const {
  gradient.head(C_.cols()).noalias() += scale * (C_.transpose() * w);
}

void AffineInequality::addWeightedGramian(const ConstraintData& data, const ConstVectorRef& d, double scale,
                                          MatrixRef H) const {
  const Eigen::Index ny = C_.cols();
  Matrix& DC = static_cast<const AffineData&>(data).scaled_C;
  DC.noalias() = (scale * d).asDiagonal() * C_;
  H.topLeftCorner(ny, ny).noalias() += C_.transpose() * DC;
}

void AffineInequality::jacobianTimes(const ConstraintData&, const StagePoint& dy, VectorRef out) const {
  const int n = nv();
  out.noalias() = C_.leftCols(n) * dy.q;
  out.noalias() += C_.middleCols(n, n) * dy.v;
  if (C_.cols() == 4 * n) {
    out.noalias() += C_.middleCols(2 * n, n) * dy.a;
    out.noalias() += C_.rightCols(n) * dy.u;
  }
}

}  // namespace kido
