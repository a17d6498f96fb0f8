#include "kido/solver/solution.hpp"

#include <sstream>
#include <stdexcept>

#include "kido/ocp/cost.hpp"

namespace kido {

Solution::Solution(int nq, int nv, int N)
    : q(N + 1, Vector::Zero(nq)),
      v(N + 1, Vector::Zero(nv)),
      a(N, Vector::Zero(nv)),
      u(N, Vector::Zero(nv)),
      beta(N, Vector::Zero(nv)),
      lambda(N + 1, Vector::Zero(nv)),
      gamma(N + 1, Vector::Zero(nv)),
      s(N + 1),
      nu(N + 1),
      f(N),
      mu(N),
      p(N + 1) {}

Direction::Direction(int nv, int N)
    : dq(N + 1, Vector::Zero(nv)),
      dv(N + 1, Vector::Zero(nv)),
      da(N, Vector::Zero(nv)),
      du(N, Vector::Zero(nv)),
      beta(N, Vector::Zero(nv)),
      lambda(N + 1, Vector::Zero(nv)),
      gamma(N + 1, Vector::Zero(nv)),
      ds(N + 1),
      dnu(N + 1),
      df(N),
      mu(N),
      dp(N + 1) {}

namespace {
void checkTrajectory(const std::vector<Vector>& x, std::size_t length, int size, const char* name) {
  if (x.size() != length) {
    std::ostringstream msg;
    msg << "initial guess: " << name << " has " << x.size() << " stages, expected " << length;
    throw std::invalid_argument(msg.str());
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::ostringstream what;
    what << "initial guess: " << name << "[" << i << "]";
    checkVector(x[i], size, what.str());
  }
}
}  // namespace

void checkSolution(const Solution& s, const Robot& robot, int N) {
  const std::size_t n1 = static_cast<std::size_t>(N) + 1, n = static_cast<std::size_t>(N);
  checkTrajectory(s.q, n1, robot.nq(), "q");
  checkTrajectory(s.v, n1, robot.nv(), "v");
  checkTrajectory(s.a, n, robot.nv(), "a");
  checkTrajectory(s.u, n, robot.nv(), "u");
  checkTrajectory(s.beta, n, robot.nv(), "beta");
  checkTrajectory(s.lambda, n1, robot.nv(), "lambda");
  checkTrajectory(s.gamma, n1, robot.nv(), "gamma");
}

void applyStep(const Robot& robot, const Solution& from, const Direction& d, double alpha, double alpha_dual,
               Solution& to, Vector& scratch, bool elastic) {
  const int N = from.numStages();
  const bool euclidean = robot.hasEuclideanTangent() && robot.nq() == robot.nv();
  for (int i = 0; i <= N; ++i) {
    if (euclidean) {
      to.q[i] = from.q[i] + alpha * d.dq[i];  // R^n: skips pinocchio's per-joint Lie-group dispatch
    } else {
      scratch.noalias() = alpha * d.dq[i];
      robot.integrate(from.q[i], scratch, to.q[i]);
    }
    to.v[i] = from.v[i] + alpha * d.dv[i];
    to.lambda[i] = from.lambda[i] + alpha * (d.lambda[i] - from.lambda[i]);
    to.gamma[i] = from.gamma[i] + alpha * (d.gamma[i] - from.gamma[i]);
    to.s[i] = from.s[i] + alpha * d.ds[i];
    to.nu[i] = from.nu[i] + alpha_dual * d.dnu[i];
    if (elastic) to.p[i] = from.p[i] + alpha * d.dp[i];
    if (i == N) break;
    to.a[i] = from.a[i] + alpha * d.da[i];
    to.u[i] = from.u[i] + alpha * d.du[i];
    to.beta[i] = from.beta[i] + alpha * (d.beta[i] - from.beta[i]);
    if (from.f[i].size() > 0) to.f[i] = from.f[i] + alpha * d.df[i];
    if (from.mu[i].size() > 0) to.mu[i] = from.mu[i] + alpha * (d.mu[i] - from.mu[i]);
  }
}

}  // namespace kido
