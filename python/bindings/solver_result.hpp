#pragma once
// What Solver.solve() and MPC.init() hand to Python: the C++ result plus copies of the trajectories and
// feedback gains (kido.SolverResult).
#include <nanobind/eigen/dense.h>

#include <vector>

#include "kido/solver/solver.hpp"

namespace kido::python {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// One row per stage.
RowMatrix stack(const std::vector<Vector>& rows);

struct PyResult {
  SolverResult result;
  RowMatrix q, v, a, u, beta, lambda, gamma;
  Matrix K_a, K_u;
  std::vector<Vector> s, nu;
  std::vector<Vector> f, mu;
};

PyResult makeResult(const Solver& solver, SolverResult r);

}  // namespace kido::python
