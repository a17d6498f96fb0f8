#pragma once
// Command line of bench_sweep.

#include <string>
#include <vector>

namespace bench {

struct Args {
  bool quick = false;
  std::string json;        ///< default: KIDO_BENCH_DEFAULT_JSON (full) or its _quick variant
  std::string robots_dir;  ///< example-robot-data's robots/ directory
  std::string iiwa_urdf;   ///< optional
  std::vector<std::string> robots = {"panda", "iiwa", "baxter", "talos"};
  std::vector<int> horizons = {50, 100};        ///< of the timed cells
  std::vector<int> check_horizons = {50, 100};  ///< of the per-robot correctness checks
  std::vector<int> threads = {1, 2};
  int max_repeats = 30;
  int min_repeats = 3;
  double budget_seconds = 8;
  int states = 5;
  unsigned seed = 20210530;
  int max_iterations = 100;
  double v_scale = 10.0;  ///< v̄ uniform in [−v_scale, v_scale] (the paper: 10)
  std::string profile;    ///< kido | kido-noLS | fddp | ddp | intro: loop that solver's solves only
  int profile_N = 50;
  int profile_solves = 200;
};

/// Exits with status 2 (and usage) on bad arguments, 0 on --help.
Args parseArgs(int argc, char** argv);

}  // namespace bench
