// Bound violations of the constrained arm's trajectories.
#include "constrained_checks.hpp"

#include <algorithm>
#include <cmath>

namespace bench {

namespace {

using Eigen::VectorXd;

double outside(const VectorXd& y, const VectorXd& lower, const VectorXd& upper) {
  const double d = std::max((y - upper).maxCoeff(), (lower - y).maxCoeff());
  return std::isfinite(d) ? std::max(d, 0.0) : INFINITY;
}

double symmetricViolation(const std::vector<VectorXd>& ys, std::size_t count, const VectorXd& limit) {
  double worst = 0;
  for (std::size_t i = 0; i < std::min(count, ys.size()); ++i)
    worst = std::max(worst, outside(ys[i], -limit, limit));
  return worst;
}

}  // namespace

BoundViolation boundViolation(const Limits& limits, const std::vector<VectorXd>& q,
                              const std::vector<VectorXd>& v, const std::vector<VectorXd>& u) {
  BoundViolation b;
  b.torque = symmetricViolation(u, u.size(), limits.torque);
  b.velocity = symmetricViolation(v, u.size(), limits.velocity);  // running stages i < N
  for (const VectorXd& qi : q)
    b.position = std::max(b.position, outside(qi, limits.position_lower, limits.position_upper));
  return b;
}

void splitStates(const std::vector<VectorXd>& xs, int nq, std::vector<VectorXd>& q,
                 std::vector<VectorXd>& v) {
  q.clear();
  v.clear();
  for (const VectorXd& x : xs) {
    q.push_back(x.head(nq));
    v.push_back(x.tail(x.size() - nq));
  }
}

double boxViolation(const std::vector<VectorXd>& us, const VectorXd& lower, const VectorXd& upper) {
  double worst = 0;
  for (const VectorXd& u : us) worst = std::max(worst, outside(u, lower, upper));
  return worst;
}

}  // namespace bench
