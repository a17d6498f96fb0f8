#pragma once
// Everything about a run that is not a measurement: machine, versions, mode, settings, skipped robots.

#include <string>
#include <vector>

#include "sweep.hpp"

namespace bench {

struct RunInfo {
  std::string mode;  ///< "quick" or "full"
  std::string cpu;
  int logical_cpus = 0;
  std::string load_start, load_end;
  std::string kido_version, kido_source, pinocchio_version, crocoddyl_version, compiler, build_flags;
  int eigen_threads = 0;  ///< Eigen::nbThreads() (its own OpenMP GEMM parallelism; pinned to 1)
  std::vector<int> horizons, threads;
  int states = 0;
  double v_scale = 0;
  SweepSettings settings;
  std::vector<std::string> skipped;  ///< "robot: reason"
};

}  // namespace bench
