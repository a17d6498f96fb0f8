#pragma once
// Per-call times of the rigid-body algorithms that bound an iteration from below: RNEA and its analytic
// derivatives (what kido evaluates per stage), ABA and its derivatives (what crocoddyl evaluates).

#include <pinocchio/multibody/model.hpp>

#include "bench_common.hpp"

namespace bench {

struct DynamicsTimings {
  Summary rnea, rnea_derivatives, aba, aba_derivatives;  ///< microseconds per call
};

/// Random states (q uniform in the joint limits, v, a, tau uniform), fixed seed; `samples` batches of
/// `batch` calls per algorithm, all on one pinocchio::Data (hot caches: the floor of the benchmark).
DynamicsTimings timeDynamics(const pinocchio::Model& model, int samples, int batch, unsigned seed);

/// RNEA + RNEA derivatives per stage (microseconds) when, as in a solver, every one of `num_stages` stages
/// has its own pinocchio::Data and state: one sample sweeps all stages once. Shows the cache cost of the
/// working set, which the single-Data floor hides.
Summary timeRneaPairPerStage(const pinocchio::Model& model, int num_stages, int samples, unsigned seed);

}  // namespace bench
