#include "kido/ocp/cost.hpp"

#include <sstream>
#include <stdexcept>

namespace kido {

const Vector& emptyVector() {
  static const Vector empty;
  return empty;
}

const std::vector<int>& emptyOffsets() {
  static const std::vector<int> empty;
  return empty;
}

void checkVector(const ConstVectorRef& v, int size, const std::string& what) {
  if (v.size() != size) {
    std::ostringstream msg;
    msg << what << ": expected size " << size << ", got size " << v.size();
    throw std::invalid_argument(msg.str());
  }
  if (!v.allFinite()) throw std::invalid_argument(what + ": contains NaN or infinite entries");
}

CostData::CostData(int residual_size, int nv)
    : r(Vector::Zero(residual_size)),
      J(Matrix::Zero(residual_size, nv)),
      weighted(Vector::Zero(residual_size)),
      JtW(Matrix::Zero(nv, residual_size)) {}

CostTerm::CostTerm(std::string name, StageVariable variable, int residual_size, const Vector& weight)
    : name_(std::move(name)), variable_(variable) {
  weight_ = Vector::Zero(residual_size);
  setWeight(weight);
}

void CostTerm::setWeight(const Vector& weight) {
  checkVector(weight, static_cast<int>(weight_.size()), name_ + " weight");
  if ((weight.array() < 0).any()) throw std::invalid_argument(name_ + " weight: entries must be >= 0");
  weight_ = weight;
}

std::unique_ptr<CostData> CostTerm::createData(const Robot& robot) const {
  auto data = std::make_unique<CostData>(residualSize(), robot.nv());
  // calcDiff skips residualJacobian for identity Jacobians; J must still be what it documents.
  if (hasIdentityJacobian()) data->J.setIdentity();
  return data;
}

double CostTerm::calc(CostData& data, const Robot& robot, RobotData& robot_data, const StagePoint& x) const {
  residual(data, robot, robot_data, x);
  data.weighted.noalias() = weight_.cwiseProduct(data.r);
  return 0.5 * data.r.dot(data.weighted);
}

void CostTerm::calcDiff(CostData& data, const Robot& robot, RobotData& robot_data, const StagePoint& x,
                        double scale, VectorRef gradient, MatrixRef hessian) const {
  const int offset = variableOffset(robot.nv(), x);
  if (offset < 0) return;
  const int nv = static_cast<int>(data.J.cols());  // the variable's tangent size
  auto g = gradient.segment(offset, nv);
  auto H = hessian.block(offset, offset, nv, nv);
  if (hasIdentityJacobian()) {
    g.noalias() += scale * data.weighted;
    H.diagonal().noalias() += scale * weight_;
    return;
  }
  residualJacobian(data, robot, robot_data, x);
  data.JtW.noalias() = data.J.transpose() * weight_.asDiagonal();
  g.noalias() += scale * data.JtW * data.r;
  H.noalias() += scale * data.JtW * data.J;
}

double CostTerm::calcAndDiff(CostData& data, const Robot& robot, RobotData& robot_data, const StagePoint& x,
                             double scale, Vector& gradient, Matrix& hessian) const {
  if (!hasIdentityJacobian()) {
    const double value = calc(data, robot, robot_data, x);
    calcDiff(data, robot, robot_data, x, scale, gradient, hessian);
    return value;
  }
  // Identity Jacobian (residual = variable - reference): gradient W r and diagonal Hessian W, in one pass
  // over the residual (the solver calls this for every stage and iteration).
  const int offset = variableOffset(robot.nv(), x);
  if (offset < 0) return 0;
  residual(data, robot, robot_data, x);
  const int nv = residualSize();
  double twice_value = 0;
  for (int j = 0; j < nv; ++j) {
    const double wr = weight_[j] * data.r[j];
    data.weighted[j] = wr;
    twice_value += data.r[j] * wr;
    gradient[offset + j] += scale * wr;
    hessian(offset + j, offset + j) += scale * weight_[j];
  }
  return 0.5 * twice_value;
}

void CostTerm::residualJacobian(CostData& data, const Robot&, RobotData&, const StagePoint&) const {
  data.J.setIdentity();
}

}  // namespace kido
