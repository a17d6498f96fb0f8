// ConstrainedRiccati (issue 10) against a dense KKT solve of the whole LQ problem, with rank-deficient
// constraints, its failure reports, and against the fixed-base RiccatiRecursion.

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "constrained_lq_testing.hpp"
#include "kido/riccati/constrained_riccati.hpp"
#include "kido/riccati/riccati.hpp"
#include "test_common.hpp"

namespace {

using namespace kido_test;
using kido::ConstrainedRiccati;
using kido::ConstrainedRiccatiOptions;
using kido::ConstrainedStageSize;
using kido::StageFactorization;
using kido::StageSolveStatus;

/// Rows [begin, end) of the dense vectors: the primal part (x, w) or the multipliers (π, μ) separately.
double relativeErrorOf(const Vector& a, const Vector& b, int begin, int end) {
  return relativeError(a.segment(begin, end - begin), b.segment(begin, end - begin));
}

struct Case {
  int n, nb, N;
  bool singular_force_cost;
  double delta;
  StageFactorization factorization;
  std::string name() const {
    return "n=" + std::to_string(n) + " nb=" + std::to_string(nb) + " N=" + std::to_string(N) +
           (singular_force_cost ? " zero force cost" : " SPD") + " delta=" + std::to_string(delta) +
           (factorization == StageFactorization::kkt_lu ? " LU" : " auto");
  }
};

LQSpec specFor(const Case& c) {
  // (nf, c) along the horizon: contacts on and off, stages without constraints or without forces.
  std::vector<ConstrainedStageSize> pattern;
  if (c.n == 18)
    pattern = {{12, 18}, {6, 12}, {0, 0}, {0, 6}, {12, 0}, {3, 9}};
  else
    pattern = {{6, 9}, {3, 3}, {0, 0}, {0, 4}, {6, 0}, {3, 7}};
  if (c.singular_force_cost) pattern.erase(pattern.begin() + 4);  // needs c >= nf
  LQSpec spec;
  spec.n = c.n;
  spec.nb = c.nb;
  spec.sizes = cycleSizes(pattern, c.N);
  spec.singular_force_cost = c.singular_force_cost;
  return spec;
}

/// Which route each stage must have taken.
StageSolveStatus expectedRoute(const Case& c, const kido::ConstrainedLQStage& s) {
  if (c.factorization == StageFactorization::kkt_lu) return StageSolveStatus::kkt_lu;
  return c.singular_force_cost && s.nf > 0 ? StageSolveStatus::kkt_lu : StageSolveStatus::schur;
}

void checkAgainstDense(const Case& c, std::mt19937& rng) {
  SCOPED_TRACE(c.name());
  const RandomLQ lq = randomLQ(specFor(c), rng);
  ConstrainedRiccatiOptions options;
  options.dual_regularization = c.delta;
  options.factorization = c.factorization;
  ConstrainedRiccati r = makeSolver(lq, options);
  // Only the upper triangle of H is read: poison the rest.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < lq.N(); ++i) r.stage(i).H.triangularView<Eigen::StrictlyLower>().setConstant(nan);
  r.terminal().H.triangularView<Eigen::StrictlyLower>().setConstant(nan);
  ASSERT_EQ(r.backward(), -1) << toString(r.factor(0).status);
  for (int i = 0; i < lq.N(); ++i) {
    EXPECT_EQ(r.factor(i).status, expectedRoute(c, lq.stages[i])) << "stage " << i;
    // The laws are matrices only where needed (the feedback gain, the LU route); elsewhere the forward
    // pass applies the Schur factors, and the comparison below checks it at every stage.
    EXPECT_EQ(r.factor(i).explicit_law, i == 0 || r.factor(i).status == StageSolveStatus::kkt_lu) << i;
  }
  r.forward(lq.x0);

  Matrix K;
  Vector rhs;
  denseKkt(lq, c.delta, K, rhs);
  // With the sensitivities to x̄_0, which enters rhs as -x̄_0 in the π_0 rows: the stage-0 laws.
  const DenseLayout at(lq);
  Matrix rhs_and_unit = Matrix::Zero(at.size, 1 + 2 * c.n);
  rhs_and_unit.col(0) = rhs;
  rhs_and_unit.block(at.pi[0], 1, 2 * c.n, 2 * c.n) = -Matrix::Identity(2 * c.n, 2 * c.n);
  const Matrix solved = denseSolve(K, rhs_and_unit);
  const Vector dense = solved.col(0);
  const Matrix sensitivity = solved.rightCols(2 * c.n);
  ASSERT_LT((K * dense - rhs).norm(), 1e-10 * std::max(1.0, rhs.norm()));  // the reference itself
  const Vector mine = stacked(lq, r);
  EXPECT_LT(relativeErrorOf(mine, dense, 0, at.w[0]), 1e-10) << "states";
  EXPECT_LT(relativeErrorOf(mine, dense, at.w[0], at.primal), 1e-10) << "controls";
  EXPECT_LT(relativeErrorOf(mine, dense, at.primal, at.mu[0]), 1e-10) << "costates";
  EXPECT_LT(relativeErrorOf(mine, dense, at.mu[0], at.size), 1e-10) << "equality multipliers";
  EXPECT_MATRIX_NEAR(Matrix(r.feedbackGainW()), sensitivity.middleRows(at.w[0], r.factor(0).m), 1e-10);
  EXPECT_MATRIX_NEAR(Matrix(r.feedbackGainMu()), sensitivity.middleRows(at.mu[0], r.factor(0).c), 1e-10);
}

TEST(ConstrainedRiccati, MatchesDenseKktSolve) {
  std::mt19937 rng(11);
  for (int n : {7, 18})
    for (int nb : {0, 6})
      for (int N : {1, 3, 10})
        for (bool singular : {false, true})
          for (double delta : {0.0, 1e-9, 1e-4})
            for (auto f : {StageFactorization::automatic, StageFactorization::kkt_lu})
              checkAgainstDense({n, nb, N, singular, delta, f}, rng);
}

}  // namespace

namespace {

/// A free-flyer problem whose stages with c >= 2 have their equality 1 a copy of equality 0 (consistent,
/// so the problem stays feasible, but D_w loses rank).
RandomLQ duplicatedConstraints(std::mt19937& rng, bool singular_force_cost) {
  Case c{18, 6, 10, singular_force_cost, 0.0, StageFactorization::automatic};
  RandomLQ lq = randomLQ(specFor(c), rng);
  for (auto& s : lq.stages) {
    if (s.c < 2) continue;
    s.Dx.row(1) = s.Dx.row(0);
    s.Dw.row(1) = s.Dw.row(0);
    s.d[1] = s.d[0];
  }
  return lq;
}

int lastStageWithDuplicates(const RandomLQ& lq) {
  for (int i = lq.N() - 1; i >= 0; --i)
    if (lq.stages[i].c >= 2) return i;
  return -1;
}

// With δ > 0 a rank-deficient D_w is solved as D_x x + D_w w + d = δ μ: in the original (δ = 0) KKT equations
// only the equality rows have a residual, δ μ, and the split of μ between duplicated rows is the minimum-norm
// one. Measured (n = 18, nb = 6, N = 10, |μ| = 4.1, both factorisations): the equality residual is δ|μ| to
// 3 digits for δ = 1e-9, 1e-7 and 1e-5 (4.1e-9 ... 4.1e-5), the stationarity rows stay at 2e-14 ... 5e-14;
// x, w, π agree with the regularised dense solve to 8e-15, μ to a few eps/δ (2e-7 ... 1.2e-6 at δ = 1e-9,
// 2e-11 ... 1.2e-10 at 1e-5): rounding in the duplicated direction, amplified by 1/δ, in both solves.
TEST(ConstrainedRiccati, RankDeficientConstraintsStayFiniteWithRegularisation) {
  std::mt19937 rng(12);
  for (bool singular : {false, true}) {
    const RandomLQ lq = duplicatedConstraints(rng, singular);
    Matrix K0;
    Vector rhs0;
    denseKkt(lq, 0.0, K0, rhs0);
    const DenseLayout at(lq);
    for (double delta : {1e-9, 1e-7, 1e-5}) {
      for (auto f : {StageFactorization::automatic, StageFactorization::kkt_lu}) {
        SCOPED_TRACE((Case{18, 6, 10, singular, delta, f}.name()));
        ConstrainedRiccatiOptions options;
        options.dual_regularization = delta;
        options.factorization = f;
        ConstrainedRiccati r = makeSolver(lq, options);
        ASSERT_EQ(r.backward(), -1);
        r.forward(lq.x0);
        const Vector z = stacked(lq, r);
        ASSERT_TRUE(z.allFinite());
        const Vector residual = K0 * z - rhs0;
        const double mu_norm = z.tail(at.size - at.mu[0]).norm();
        const double stationarity = residual.head(at.mu[0]).norm();
        const double equalities = residual.tail(at.size - at.mu[0]).norm();
        EXPECT_LT(stationarity, 1e-9) << "the regularisation touches only the equality rows";
        EXPECT_NEAR(equalities, delta * mu_norm, 0.01 * delta * mu_norm) << "the residual is δ μ";
        // The regularised dense system agrees in x, w and π (μ only up to the ill-determined split).
        Matrix K;
        Vector rhs;
        denseKkt(lq, delta, K, rhs);
        const Vector dense = denseSolve(K, rhs);
        EXPECT_LT(relativeErrorOf(z, dense, 0, at.mu[0]), 1e-12);
        EXPECT_LT(relativeErrorOf(z, dense, at.mu[0], at.size), 1e3 * 2.2e-16 / delta);
      }
    }
  }
}

TEST(ConstrainedRiccati, ReportsSingularStageWithoutRegularisation) {
  std::mt19937 rng(13);
  for (bool singular : {false, true}) {
    for (auto f : {StageFactorization::automatic, StageFactorization::kkt_lu}) {
      const RandomLQ lq = duplicatedConstraints(rng, singular);
      ConstrainedRiccatiOptions options;
      options.dual_regularization = 0;
      options.factorization = f;
      ConstrainedRiccati r = makeSolver(lq, options);
      const int failing = lastStageWithDuplicates(lq);
      EXPECT_EQ(r.backward(), failing);
      EXPECT_EQ(r.factor(failing).status, StageSolveStatus::singular) << toString(r.factor(failing).status);
    }
  }
}

TEST(ConstrainedRiccati, ReportsNonConvexAndNonFiniteStages) {
  std::mt19937 rng(14);
  const Case c{7, 6, 6, false, 1e-9, StageFactorization::automatic};
  const RandomLQ lq = randomLQ(specFor(c), rng);
  for (int k : {0, 3, 5}) {
    // Negative curvature along a direction u of null(D_w): Q_ww indefinite on the null space.
    ConstrainedRiccati r = makeSolver(lq);
    auto& s = r.stage(k);
    const int m = s.controlDimension(), nx = 2 * s.n;
    Vector u = Vector::Ones(m);
    if (s.c > 0) u = s.Dw.fullPivLu().kernel().col(0);
    s.H.bottomRightCorner(m, m) -= 100 * u * u.transpose() / u.squaredNorm();
    EXPECT_EQ(r.backward(), k);
    EXPECT_EQ(r.factor(k).status, StageSolveStatus::not_convex) << toString(r.factor(k).status);
    // A NaN in the gradient.
    ConstrainedRiccati r2 = makeSolver(lq);
    r2.stage(k).h[nx] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(r2.backward(), k);
    EXPECT_EQ(r2.factor(k).status, StageSolveStatus::not_finite) << toString(r2.factor(k).status);
  }
  ConstrainedRiccati r = makeSolver(lq);
  r.stage(2).d.resize(1);
  EXPECT_TRUE(throwsInvalidArgument([&] { r.backward(); }, "resized"));
}

// nb = 0, nf = 0, c = 0 is the fixed-base problem: the existing kernel (padded layout, filled block by block)
// must give the same direction.
TEST(ConstrainedRiccati, ReproducesFixedBaseRiccatiRecursion) {
  std::mt19937 rng(15);
  for (int n : {7, 18}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const int N = 10;
    LQSpec spec;
    spec.n = n;
    spec.sizes.assign(N, ConstrainedStageSize{0, 0});
    const RandomLQ lq = randomLQ(spec, rng);
    kido::RiccatiRecursion fixed(n, N, spec.dt);
    const int np = fixed.stage(0).np;
    for (int i = 0; i < N; ++i) {
      kido::LQStage& s = fixed.stage(i);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
          s.H.block(r * np, c * np, n, n) = lq.stages[i].H.block(r * n, c * n, n, n);
        s.h.segment(r * np, n) = lq.stages[i].h.segment(r * n, n);
        if (r < 2) s.offsetSegment(r) = lq.stages[i].b.segment(r * n, n);
      }
    }
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c)
        fixed.terminal().hessianBlock(r, c) = lq.terminal.H.block(r * n, c * n, n, n);
      fixed.terminal().gradientSegment(r) = lq.terminal.h.segment(r * n, n);
    }
    ASSERT_EQ(fixed.backward(), -1);
    std::vector<Vector> xq(N + 1), xv(N + 1), w(N), cq(N + 1), cv(N + 1);
    fixed.forward(lq.x0, xq, xv, w, cq, cv);

    ConstrainedRiccati r = makeSolver(lq);
    ASSERT_EQ(r.backward(), -1);
    r.forward(lq.x0);
    for (int i = 0; i <= N; ++i) {
      SCOPED_TRACE("stage " + std::to_string(i));
      EXPECT_MATRIX_NEAR(r.state(i), Vector((Vector(2 * n) << xq[i], xv[i]).finished()), 1e-12);
      EXPECT_MATRIX_NEAR(r.costate(i), Vector((Vector(2 * n) << cq[i], cv[i]).finished()), 1e-12);
      if (i < N) {
        EXPECT_MATRIX_NEAR(r.control(i), w[i], 1e-12);
      }
    }
    EXPECT_MATRIX_NEAR(Matrix(r.feedbackGainW()), fixed.factor(0).K, 1e-12);
  }
}

}  // namespace
