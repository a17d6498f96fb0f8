// bench: kido against crocoddyl 3.2.1 in one C++ process. bench/run.sh builds and runs it.
#include <cstdio>
#include <iostream>

#include "harness.hpp"

namespace bench {  // the experiments: sweep.cpp (and --legged), robustness.cpp, constrained.cpp
int runSweep(Options& options, bool legged);
int runRobustness(Options& options);
int runConstrained(Options& options);
}  // namespace bench

const char* const kUsage =
    R"(usage: bench [--robustness | --constrained | --legged] [--quick] [options]; every experiment:
       --seed 20210530 --max-iterations M --robots-dir DIR --json PATH
 (default)      the Fig. 1 sweep: --robots panda,iiwa,baxter,talos --horizons 50,100 --threads 1,2 --states 5
                --repeats 30 --min-repeats 3 --budget 8 (seconds per cell: repeats = as many as fit, within
                [min-repeats, repeats]) --max-iterations 100 --v-scale 10 (v0 in [-V, V]) --iiwa-urdf PATH;
                quick: 1 state, 1 repeat, no warm-up, cells at N = 50. --profile kido|kido-noLS|fddp|ddp|intro
                [--profile-N 50] [--profile-solves 200]: one solver's solves on the first robot for perf/callgrind
 --robustness   the Fig. 2 trials: --trials 200 (quick: 5), max 300 iterations, --urdf PATH
 --constrained  the constrained arm: --states 5 --repeats 20 (quick: 2, 2), max 300 iterations
 --legged       the sweep on the Fig. 3 posture problem: its options, but --robots anymal --horizons 20,50
                --repeats 20 --max-iterations 300 --v-scale 0.2 (from standing); quick: cells at N = 20
Every run checks correctness, never timing: exit status 1 if a check fails, 2 on bad arguments.
)";

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress visible when piped to a file
  // Eigen built with OpenMP runs large products (the 32-DOF Riccati and backward-pass products) on its own
  // thread team, behind the solvers' thread settings: pinned to one, so that a cell's threads are the
  // solvers' own. The setting is a function-local static of an inline function, shared with libkido and
  // libcrocoddyl.
  Eigen::setNbThreads(1);
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "-h" || std::string(argv[i]) == "--help") return std::printf("%s", kUsage), 0;
  bench::Options options(argc, argv);
  try {
    if (options.flag("robustness")) return bench::runRobustness(options);
    if (options.flag("constrained")) return bench::runConstrained(options);
    if (options.flag("legged")) return bench::runSweep(options, true);
    return bench::runSweep(options, false);
  } catch (const std::invalid_argument& e) {
    return std::cerr << "bench: " << e.what() << "\n" << kUsage, 2;
  } catch (const std::exception& e) {
    return std::cerr << "bench: " << e.what() << "\n", 2;
  }
}
