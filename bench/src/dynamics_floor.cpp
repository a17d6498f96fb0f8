#include "dynamics_floor.hpp"

#include <cmath>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <random>
#include <vector>

namespace bench {

namespace {

Eigen::VectorXd randomConfiguration(const pinocchio::Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd q(model.nq);
  for (int j = 0; j < model.nq; ++j) {
    const double lo = model.lowerPositionLimit[j], hi = model.upperPositionLimit[j];
    q[j] = (std::isfinite(lo) && std::isfinite(hi)) ? lo + 0.5 * (unit(rng) + 1.0) * (hi - lo) : unit(rng);
  }
  return q;
}

}  // namespace

struct FloorSampler::Impl {
  Impl(const pinocchio::Model& m, unsigned seed) : model(m), data(m) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int k = 0; k < 64; ++k) {
      qs.push_back(randomConfiguration(model, rng));
      vs.push_back(10 * Eigen::VectorXd::NullaryExpr(model.nv, [&] { return unit(rng); }));
      as.push_back(10 * Eigen::VectorXd::NullaryExpr(model.nv, [&] { return unit(rng); }));
    }
    data.dtau_dq.setZero();
    data.dtau_dv.setZero();
    data.M.setZero();
  }
  const pinocchio::Model& model;
  pinocchio::Data data;
  std::vector<Eigen::VectorXd> qs, vs, as;
  std::size_t next = 0;
  double sink = 0;
};

FloorSampler::FloorSampler(const pinocchio::Model& model, unsigned seed)
    : impl_(std::make_unique<Impl>(model, seed)) {}
FloorSampler::~FloorSampler() = default;

void FloorSampler::sample(int batches, int batch) {
  Impl& s = *impl_;
  for (int b = 0; b < batches; ++b) {
    auto start = Clock::now();
    for (int k = 0; k < batch; ++k) {
      const std::size_t i = (s.next + k) % s.qs.size();
      s.sink += pinocchio::rnea(s.model, s.data, s.qs[i], s.vs[i], s.as[i])[0];
    }
    rnea_us_.push_back(1e3 * millisecondsSince(start) / batch);
    start = Clock::now();
    for (int k = 0; k < batch; ++k) {
      const std::size_t i = (s.next + k) % s.qs.size();
      pinocchio::computeRNEADerivatives(s.model, s.data, s.qs[i], s.vs[i], s.as[i]);
      s.sink += s.data.dtau_dq(0, 0);
    }
    drnea_us_.push_back(1e3 * millisecondsSince(start) / batch);
    s.next += batch;
  }
  if (!std::isfinite(s.sink)) rnea_us_.back() = NAN;  // keeps the calls observable to the optimiser
}

Summary timeRneaPairPerStage(const pinocchio::Model& model, int num_stages, int samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<pinocchio::Data> datas;
  std::vector<Eigen::VectorXd> qs, vs, as;
  datas.reserve(num_stages);
  for (int i = 0; i < num_stages; ++i) {
    datas.emplace_back(model);
    datas.back().dtau_dq.setZero();
    datas.back().dtau_dv.setZero();
    datas.back().M.setZero();
    qs.push_back(randomConfiguration(model, rng));
    vs.push_back(10 * Eigen::VectorXd::NullaryExpr(model.nv, [&] { return unit(rng); }));
    as.push_back(10 * Eigen::VectorXd::NullaryExpr(model.nv, [&] { return unit(rng); }));
  }
  double sink = 0;
  const Summary s = timePerCallMicroseconds(
      [&](int) {
        for (int i = 0; i < num_stages; ++i) {
          sink += pinocchio::rnea(model, datas[i], qs[i], vs[i], as[i])[0];
          pinocchio::computeRNEADerivatives(model, datas[i], qs[i], vs[i], as[i]);
          sink += datas[i].dtau_dq(0, 0);
        }
      },
      samples, 1);
  Summary per_stage = s;
  for (double* x : {&per_stage.median, &per_stage.q1, &per_stage.q3, &per_stage.min, &per_stage.max})
    *x /= num_stages;
  if (!std::isfinite(sink)) per_stage.median = NAN;
  return per_stage;
}

DynamicsTimings timeDynamics(const pinocchio::Model& model, int samples, int batch, unsigned seed) {
  constexpr int kStates = 64;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int k = 0; k < kStates; ++k) {
    qs.push_back(randomConfiguration(model, rng));
    vs.push_back(10 * Eigen::VectorXd::NullaryExpr(model.nv, [&] { return unit(rng); }));
    as.push_back(10 * Eigen::VectorXd::NullaryExpr(model.nv, [&] { return unit(rng); }));
  }
  pinocchio::Data data(model);
  // Entries outside the kinematic-tree sparsity are never written by the derivative algorithms.
  data.dtau_dq.setZero();
  data.dtau_dv.setZero();
  data.M.setZero();
  data.ddq_dq.setZero();
  data.ddq_dv.setZero();
  data.Minv.setZero();
  double sink = 0;
  DynamicsTimings t;
  t.rnea = timePerCallMicroseconds(
      [&](int b) {
        const int k = b % kStates;
        sink += pinocchio::rnea(model, data, qs[k], vs[k], as[k])[0];
      },
      samples, batch);
  t.rnea_derivatives = timePerCallMicroseconds(
      [&](int b) {
        const int k = b % kStates;
        pinocchio::computeRNEADerivatives(model, data, qs[k], vs[k], as[k]);
        sink += data.dtau_dq(0, 0);
      },
      samples, batch);
  // as[] doubles as a torque sample for the forward dynamics.
  t.aba = timePerCallMicroseconds(
      [&](int b) {
        const int k = b % kStates;
        sink += pinocchio::aba(model, data, qs[k], vs[k], as[k])[0];
      },
      samples, batch);
  t.aba_derivatives = timePerCallMicroseconds(
      [&](int b) {
        const int k = b % kStates;
        pinocchio::computeABADerivatives(model, data, qs[k], vs[k], as[k]);
        sink += data.ddq_dq(0, 0);
      },
      samples, batch);
  if (!std::isfinite(sink)) t.rnea.median = NAN;  // keeps the calls observable to the optimiser
  return t;
}

}  // namespace bench
