#include "kido/riccati/constrained_riccati.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "constrained_riccati_step.hpp"

namespace kido {

namespace {

int maxOver(const std::vector<ConstrainedStageSize>& sizes, int (*f)(const ConstrainedStageSize&)) {
  int best = 0;
  for (const auto& s : sizes) best = std::max(best, f(s));
  return best;
}

// A C string: the message is built only when it is thrown (backward() checks sizes on every call).
void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("ConstrainedRiccati: ") + what);
}

bool hasSize(const Eigen::MatrixXd& M, int rows, int cols) { return M.rows() == rows && M.cols() == cols; }

bool isFailure(StageSolveStatus status) {
  return status != StageSolveStatus::schur && status != StageSolveStatus::kkt_lu;
}

}  // namespace

const char* toString(StageSolveStatus status) {
  switch (status) {
    case StageSolveStatus::not_solved:
      return "not solved";
    case StageSolveStatus::schur:
      return "Schur complement";
    case StageSolveStatus::kkt_lu:
      return "KKT LU";
    case StageSolveStatus::singular:
      return "singular stage KKT matrix (rank-deficient D_w? raise the dual regularisation)";
    case StageSolveStatus::not_convex:
      return "Q_ww is not positive definite on the null space of D_w";
    case StageSolveStatus::not_finite:
      return "NaN or infinity in the stage data or the result";
  }
  return "unknown";
}

ConstrainedLQStage::ConstrainedLQStage(int n_, int nb_, ConstrainedStageSize size)
    : n(n_), nb(nb_), nf(size.nf), c(size.c) {
  const int m = n + nf;
  H = Eigen::MatrixXd::Zero(2 * n + m, 2 * n + m);
  h = Eigen::VectorXd::Zero(2 * n + m);
  b = Eigen::VectorXd::Zero(2 * n);
  Dx = Eigen::MatrixXd::Zero(c, 2 * n);
  Dw = Eigen::MatrixXd::Zero(c, m);
  d = Eigen::VectorXd::Zero(c);
  G = Eigen::MatrixXd::Identity(nb, nb);
  F = Eigen::MatrixXd::Zero(nb, nb);
}

ConstrainedLQTerminal::ConstrainedLQTerminal(int n)
    : H(Eigen::MatrixXd::Zero(2 * n, 2 * n)), h(Eigen::VectorXd::Zero(2 * n)) {}

ConstrainedRiccatiFactor::ConstrainedRiccatiFactor(int n, int m_, int c_)
    : m(m_),
      c(c_),
      P(Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      p(Eigen::VectorXd::Zero(2 * n)),
      law(Eigen::MatrixXd::Zero(m_ + c_, 2 * n + 1)),
      Linv(Eigen::MatrixXd::Zero(m_, m_)),
      ZV(Eigen::MatrixXd::Zero(m_, 2 * n + 1 + c_)),
      Minv(Eigen::MatrixXd::Zero(c_, c_)),
      Y(Eigen::MatrixXd::Zero(c_, 2 * n + 1)) {}

ConstrainedRiccatiWorkspace::ConstrainedRiccatiWorkspace(int n, int max_m, int max_c, int max_kkt)
    : T(Eigen::MatrixXd::Zero(n, n)),
      Y(Eigen::MatrixXd::Zero(n, n)),
      U(Eigen::MatrixXd::Zero(n, n)),
      c(Eigen::VectorXd::Zero(2 * n)),
      kkt(Eigen::MatrixXd::Zero(max_kkt, max_kkt)),
      rhs(Eigen::MatrixXd::Zero(max_kkt, 2 * n + 1)),
      L(Eigen::MatrixXd::Zero(max_m, max_m)),
      S(Eigen::MatrixXd::Zero(max_c, max_c)),
      mu_rhs(Eigen::MatrixXd::Zero(max_c, 2 * n + 1)),
      w_rhs(Eigen::MatrixXd::Zero(max_m, 2 * n + 1)),
      w_x(Eigen::VectorXd::Zero(max_m)),
      mu_x(Eigen::VectorXd::Zero(max_c)),
      visited(max_kkt, 0) {}

ConstrainedRiccati::ConstrainedRiccati(int n, int nb, double dt,
                                       const std::vector<ConstrainedStageSize>& sizes,
                                       const ConstrainedRiccatiOptions& options)
    : n_(n),
      nb_(nb),
      dt_(dt),
      options_(options),
      terminal_(n),
      work_(n, n + maxOver(sizes, [](const ConstrainedStageSize& s) { return s.nf; }),
            maxOver(sizes, [](const ConstrainedStageSize& s) { return s.c; }),
            n + maxOver(sizes, [](const ConstrainedStageSize& s) { return s.nf + s.c; })) {
  require(n > 0 && nb >= 0 && nb <= n, "need n > 0 and 0 <= nb <= n");
  require(dt > 0 && options.dual_regularization >= 0, "need dt > 0 and a dual regularisation >= 0");
  const int N = static_cast<int>(sizes.size());
  stages_.reserve(N);
  factors_.reserve(N + 1);
  for (const auto& size : sizes) {
    require(size.nf >= 0 && size.c >= 0, "nf and c must be >= 0");
    stages_.emplace_back(n, nb, size);
    stages_.back().F.diagonal().setConstant(dt);  // a vector space until the stage says otherwise
    factors_.emplace_back(n, n + size.nf, size.c);
    // One LU per distinct KKT size: a PartialPivLU built for one size computes another without allocating.
    const int kkt_size = n + size.nf + size.c;
    auto same =
        std::find_if(work_.lu.begin(), work_.lu.end(), [&](const auto& lu) { return lu.rows() == kkt_size; });
    lu_index_.push_back(static_cast<int>(same - work_.lu.begin()));
    if (same == work_.lu.end()) work_.lu.emplace_back(kkt_size);
    w_.push_back(Eigen::VectorXd::Zero(n + size.nf));
    mu_.push_back(Eigen::VectorXd::Zero(size.c));
  }
  factors_.emplace_back(n, 0, 0);
  x_.assign(N + 1, Eigen::VectorXd::Zero(2 * n));
  pi_.assign(N + 1, Eigen::VectorXd::Zero(2 * n));
}

void ConstrainedRiccati::checkSizes() const {
  const int nx = 2 * n_;
  require(hasSize(terminal_.H, nx, nx) && terminal_.h.size() == nx, "the terminal data was resized");
  for (const auto& s : stages_) {
    const int m = s.controlDimension(), nz = nx + m;
    require(hasSize(s.H, nz, nz) && s.h.size() == nz && s.b.size() == nx && hasSize(s.Dx, s.c, nx) &&
                hasSize(s.Dw, s.c, m) && s.d.size() == s.c && hasSize(s.G, nb_, nb_) &&
                hasSize(s.F, nb_, nb_),
            "a stage's data was resized (sizes are fixed at construction)");
  }
}

int ConstrainedRiccati::backward() {
  checkSizes();
  const int N = numStages();
  for (auto& f : factors_) f.status = StageSolveStatus::not_solved;
  // Terminal: P_N = H_N (from its upper triangle), p_N = h_N.
  ConstrainedRiccatiFactor& last = factors_[N];
  last.P.triangularView<Eigen::Upper>() = terminal_.H;
  last.P.triangularView<Eigen::StrictlyLower>() = last.P.transpose();
  last.p = terminal_.h;
  for (int i = N - 1; i >= 0; --i) {
    factors_[i].status = backwardStep(i);
    if (isFailure(factors_[i].status)) return i;
  }
  return -1;
}

StageSolveStatus ConstrainedRiccati::backwardStep(int i) {
  const ConstrainedLQStage& s = stages_[i];
  ConstrainedRiccatiFactor& f = factors_[i];
  const double delta = options_.dual_regularization;
  internal::formStageQ(s, dt_, factors_[i + 1].P, factors_[i + 1].p, f.P, f.p, work_);
  StageSolveStatus status = StageSolveStatus::not_solved;
  const bool feedback_stage = i == 0;  // its K_w is the MPC's feedback gain
  if (options_.factorization == StageFactorization::automatic)
    status = internal::solveBySchurComplement(s, delta, work_, f, /*form_law=*/feedback_stage);
  if (status == StageSolveStatus::schur) {
    f.explicit_law = feedback_stage;
    return internal::updateValueFunctionBySchur(s, f);
  }
  if (status == StageSolveStatus::not_solved)
    status = internal::solveByKktLu(s, delta, work_.lu[lu_index_[i]], work_, f.law);
  f.explicit_law = status == StageSolveStatus::kkt_lu;
  if (isFailure(status)) return status;
  return internal::updateValueFunction(s, work_, f.law, f.P, f.p, status);
}

void ConstrainedRiccati::stageLaws(int i, const Eigen::VectorXd& x) {
  const ConstrainedRiccatiFactor& f = factors_[i];
  if (f.explicit_law) {
    w_[i] = f.kw();
    w_[i].noalias() += f.Kw() * x;
    mu_[i] = f.kmu();
    mu_[i].noalias() += f.Kmu() * x;
    return;
  }
  // The Schur factors applied to x̃ = (x, 1): μ = M⁻ᵀ Y x̃, w = L⁻ᵀ (Z x̃ - V μ).
  const int nx = 2 * n_, m = f.m, c = f.c;
  const auto Z = f.ZV.leftCols(nx + 1), V = f.ZV.rightCols(c);
  auto w_x = work_.w_x.head(m);
  w_x = Z.col(nx);
  w_x.noalias() += Z.leftCols(nx) * x;
  if (c > 0) {
    auto mu_x = work_.mu_x.head(c);
    mu_x = f.Y.col(nx);
    mu_x.noalias() += f.Y.leftCols(nx) * x;
    mu_[i].noalias() = f.Minv.transpose() * mu_x;
    w_x.noalias() -= V * mu_[i];
  }
  w_[i].noalias() = f.Linv.transpose() * w_x;
}

void ConstrainedRiccati::forward(const Eigen::VectorXd& x0) {
  require(x0.size() == 2 * n_, "x0 must have size 2n");
  const int N = numStages(), n = n_, nb = nb_, nr = n_ - nb_;
  x_[0] = x0;
  for (int i = 0; i < N; ++i) {
    const ConstrainedRiccatiFactor& f = factors_[i];
    const ConstrainedLQStage& s = stages_[i];
    const Eigen::VectorXd& x = x_[i];
    stageLaws(i, x);
    pi_[i] = f.p;
    pi_[i].noalias() += f.P * x;
    // x_{i+1} = A x + B w + b, written out: q' = A_qq x_q + A_qv x_v + b_q, v' = x_v + Δτ Δa + b_v.
    const auto xq = x.head(n), xv = x.tail(n);
    auto next_q = x_[i + 1].head(n);
    next_q.tail(nr) = xq.tail(nr) + dt_ * xv.tail(nr) + s.b.segment(nb, nr);
    next_q.head(nb) = s.b.head(nb);
    next_q.head(nb).noalias() += s.G * xq.head(nb);
    next_q.head(nb).noalias() += s.F * xv.head(nb);
    x_[i + 1].tail(n) = xv + dt_ * w_[i].head(n) + s.b.tail(n);
  }
  pi_[N] = factors_[N].p;
  pi_[N].noalias() += factors_[N].P * x_[N];
}

}  // namespace kido
