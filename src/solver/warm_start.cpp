// The solver's receding-horizon operations: the time shift of the warm start, the MPC's Newton step and
// the torque feedback gain into a caller's matrix. Everything here runs every control period, so nothing
// allocates once the iterate has its sizes.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "kido/solver/contact_stage.hpp"
#include "kido/solver/solver.hpp"

namespace kido {

namespace {

// Where stage i of the shifted horizon lies on the old grid: between old stages j and j + 1 at fraction θ.
struct GridPoint {
  int j;
  double theta;
};

GridPoint shiftedPoint(int i, double shift_in_stages, int last) {
  const double x = i + shift_in_stages;
  if (x >= last) return {last, 0.0};
  // A whole number of stages up to round-off (k Δτ / Δτ) is that number: an exact copy of the stages.
  const int j = static_cast<int>(std::floor(x + 1e-9));
  return {j, std::max(0.0, x - j)};
}

// to[i] = (1 - θ) from[j] + θ from[j + 1] for every stage of a vector-valued variable (the last entry held);
// a stage whose size differs from its sources' (another contact set) keeps its own value from[i].
void shiftVectors(const std::vector<Vector>& from, std::vector<Vector>& to, double shift_in_stages) {
  const int last = static_cast<int>(from.size()) - 1;
  for (int i = 0; i <= last; ++i) {
    const GridPoint g = shiftedPoint(i, shift_in_stages, last);
    const Vector& a = from[g.j];
    const Vector& b = from[std::min(g.j + 1, last)];
    if (a.size() == to[i].size() && b.size() == to[i].size())
      to[i] = (1.0 - g.theta) * a + g.theta * b;
    else
      to[i] = from[i];
  }
}

bool sameSizes(const std::vector<Vector>& a, const std::vector<Vector>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].size() != b[i].size()) return false;
  return true;
}

bool sameStructure(const Solution& a, const Solution& b) {
  return sameSizes(a.q, b.q) && sameSizes(a.a, b.a) && sameSizes(a.s, b.s) && sameSizes(a.f, b.f) &&
         sameSizes(a.mu, b.mu) && sameSizes(a.p, b.p) && sameSizes(a.beta, b.beta);
}

bool allFinite(const std::vector<Vector>& xs) {
  for (const Vector& x : xs)
    if (!x.allFinite()) return false;
  return true;
}

bool allFinite(const Solution& s) {
  return allFinite(s.q) && allFinite(s.v) && allFinite(s.a) && allFinite(s.u) && allFinite(s.f) &&
         allFinite(s.lambda) && allFinite(s.gamma) && allFinite(s.beta) && allFinite(s.mu) &&
         allFinite(s.s) && allFinite(s.nu);
}

}  // namespace

void Solver::shiftInTime(double elapsed) {
  if (!(elapsed >= 0) || !std::isfinite(elapsed))
    throw std::invalid_argument("kido.Solver.shiftInTime: the elapsed time must be finite and >= 0");
  rebuildIfProblemChanged();
  if (elapsed == 0) return;
  evaluated_ = false;
  if (!sameStructure(solution_, trial_)) trial_ = solution_;  // sizes only change with the problem's
  const double shift = elapsed / problem_->timeStep();
  const Robot& robot = problem_->robot();
  const int N = problem_->numStages();
  for (int i = 0; i <= N; ++i) {  // configurations: q_j ⊕ θ (q_{j+1} ⊖ q_j) on the manifold
    const GridPoint g = shiftedPoint(i, shift, N);
    const int next = std::min(g.j + 1, N);
    robot.subtract(solution_.q[next], solution_.q[g.j], scratch_);
    scratch_ *= g.theta;
    robot.integrate(solution_.q[g.j], scratch_, trial_.q[i]);
  }
  shiftVectors(solution_.v, trial_.v, shift);
  shiftVectors(solution_.a, trial_.a, shift);
  shiftVectors(solution_.u, trial_.u, shift);
  shiftVectors(solution_.beta, trial_.beta, shift);
  shiftVectors(solution_.lambda, trial_.lambda, shift);
  shiftVectors(solution_.gamma, trial_.gamma, shift);
  shiftVectors(solution_.s, trial_.s, shift);  // convex combinations: s, ν stay positive
  shiftVectors(solution_.nu, trial_.nu, shift);
  shiftVectors(solution_.f, trial_.f, shift);
  shiftVectors(solution_.mu, trial_.mu, shift);
  for (auto& p : trial_.p) p.setZero();
  std::swap(solution_, trial_);
}

double Solver::takeStep() {
  const double alpha = max_step_primal_;
  applyStep(problem_->robot(), solution_, direction_, alpha, max_step_dual_, trial_, scratch_, restoration_);
  if (!allFinite(trial_)) return 0.0;  // the iterate stays as it was (and finite)
  std::swap(solution_, trial_);
  if (!restoration_) safeguardDuals();
  evaluated_ = false;
  return alpha;
}

void Solver::torqueFeedbackGain(Matrix& K) const {
  const int n = problem_->robot().nv();
  if (K.rows() != n || K.cols() != 2 * n)
    throw std::invalid_argument("kido.Solver.torqueFeedbackGain: K must be nv x 2 nv");
  const StageKKTData& s0 = *stages_[0];
  if (contact_path_) {  // (19): Δu_0 = ID_x Δx_0 + ID_w Δw_0, w = (Δa, Δf)
    const Matrix& dID = s0.contact->dID;
    K = dID.leftCols(2 * n);
    K.noalias() += dID.rightCols(dID.cols() - 2 * n) * contact_riccati_->feedbackGainW();
    return;
  }
  K = s0.dID.leftCols(2 * n);
  K.noalias() += s0.dID.rightCols(n) * riccati_.factor(0).K;
}

}  // namespace kido
