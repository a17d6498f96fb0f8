#pragma once
// Per-call times of the rigid-body algorithms that bound an iteration from below: RNEA and its analytic
// derivatives (what kido evaluates per stage), ABA and its derivatives (what crocoddyl evaluates).

#include <memory>
#include <pinocchio/multibody/model.hpp>
#include <vector>

#include "bench_common.hpp"

namespace bench {

struct DynamicsTimings {
  Summary rnea, rnea_derivatives, aba, aba_derivatives;  ///< microseconds per call
};

/// Random states (q uniform in the joint limits, v, a, tau uniform), fixed seed; `samples` batches of
/// `batch` calls per algorithm, all on one pinocchio::Data (hot caches: the floor of the benchmark).
DynamicsTimings timeDynamics(const pinocchio::Model& model, int samples, int batch, unsigned seed);

/// The floor sampled in small slices between solver runs, so that it sees the same machine noise as the
/// solver timings it is compared with (a shared VM's speed drifts by tens of percent over minutes).
class FloorSampler {
 public:
  FloorSampler(const pinocchio::Model& model, unsigned seed);
  ~FloorSampler();
  FloorSampler(const FloorSampler&) = delete;
  FloorSampler& operator=(const FloorSampler&) = delete;
  /// Appends `batches` per-call times (us) of RNEA and of RNEA derivatives, `batch` calls each.
  void sample(int batches, int batch);
  Summary rnea() const { return summarize(rnea_us_); }
  Summary rneaDerivatives() const { return summarize(drnea_us_); }
  const std::vector<double>& rneaSamples() const { return rnea_us_; }
  const std::vector<double>& rneaDerivativesSamples() const { return drnea_us_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<double> rnea_us_, drnea_us_;
};

/// RNEA + RNEA derivatives per stage (microseconds) when, as in a solver, every one of `num_stages` stages
/// has its own pinocchio::Data and state: one sample sweeps all stages once. Shows the cache cost of the
/// working set, which the single-Data floor hides.
Summary timeRneaPairPerStage(const pinocchio::Model& model, int num_stages, int samples, unsigned seed);

}  // namespace bench
