#include "args.hpp"

#include <cstdlib>
#include <iostream>
#include <sstream>

#ifndef KIDO_BENCH_DEFAULT_JSON
#define KIDO_BENCH_DEFAULT_JSON "build/bench/bench_sweep.json"
#endif
#ifndef KIDO_BENCH_ERD_ROBOTS_DIR
#define KIDO_BENCH_ERD_ROBOTS_DIR ""
#endif
#ifndef KIDO_BENCH_IIWA_URDF
#define KIDO_BENCH_IIWA_URDF ""
#endif

namespace bench {

namespace {

template <typename T, typename Parse>
std::vector<T> parseList(const std::string& text, Parse parse) {
  std::vector<T> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(parse(item));
  return out;
}

[[noreturn]] void usage(const char* prog, int code) {
  (code == 0 ? std::cout : std::cerr)
      << "usage: " << prog
      << " [--quick] [--json PATH] [--robots panda,iiwa,baxter,talos] [--horizons 50,100] [--threads 1,2]\n"
         "          [--repeats R] [--min-repeats R] [--budget SECONDS] [--states S] [--seed K]\n"
         "          [--max-iterations M] [--v-scale V] [--robots-dir DIR] [--iiwa-urdf PATH]\n"
         "          [--profile kido|kido-noLS|fddp|ddp|intro|phases --robots R [--profile-N N] "
         "[--profile-solves "
         "K]]\n"
         "  --quick       1 repeat, no warm-up, 1 initial state, cells at N = 50 only (checks at 50 and "
         "100):\n"
         "                correctness checks for every robot, exit\n"
         "                status 1 if one fails (timings printed but meaningless)\n"
         "  --repeats     timed repeats per (solver, state), at most (default 30); --budget: seconds per "
         "cell\n"
         "                (default 8) that decide how many fit, never fewer than --min-repeats (default 3)\n"
         "  --v-scale     initial velocities uniform in [-V, V] (default 10, as in the paper)\n"
         "  --iiwa-urdf   the KUKA iiwa URDF (e.g. pybullet_data/kuka_iiwa/model.urdf); skipped if absent\n"
         "  --profile     only K solves (default 200, 1 thread) of one solver on the first robot given, for\n"
         "                perf/callgrind; no table, no JSON. --profile phases: kido's evaluate() and\n"
         "                computeDirection() timed apart at each --threads count (K repeats, at "
         "--profile-N)\n";
  std::exit(code);
}

}  // namespace

Args parseArgs(int argc, char** argv) {
  Args a;
  a.json = KIDO_BENCH_DEFAULT_JSON;
  a.robots_dir = KIDO_BENCH_ERD_ROBOTS_DIR;
  a.iiwa_urdf = KIDO_BENCH_IIWA_URDF;
  bool json_given = false, repeats_given = false, states_given = false, horizons_given = false;
  auto toInt = [](const std::string& s) { return std::stoi(s); };
  auto toString = [](const std::string& s) { return s; };
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string s = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) usage(argv[0], 2);
        return argv[++i];
      };
      if (s == "--quick") {
        a.quick = true;
      } else if (s == "--json") {
        a.json = value();
        json_given = true;
      } else if (s == "--robots") {
        a.robots = parseList<std::string>(value(), toString);
      } else if (s == "--horizons") {
        a.horizons = parseList<int>(value(), toInt);
        horizons_given = true;
      } else if (s == "--threads") {
        a.threads = parseList<int>(value(), toInt);
      } else if (s == "--repeats") {
        a.max_repeats = std::stoi(value());
        repeats_given = true;
      } else if (s == "--min-repeats") {
        a.min_repeats = std::stoi(value());
      } else if (s == "--budget") {
        a.budget_seconds = std::stod(value());
      } else if (s == "--states") {
        a.states = std::stoi(value());
        states_given = true;
      } else if (s == "--seed") {
        a.seed = static_cast<unsigned>(std::stoul(value()));
      } else if (s == "--max-iterations") {
        a.max_iterations = std::stoi(value());
      } else if (s == "--v-scale") {
        a.v_scale = std::stod(value());
      } else if (s == "--robots-dir") {
        a.robots_dir = value();
      } else if (s == "--iiwa-urdf") {
        a.iiwa_urdf = value();
      } else if (s == "--profile") {
        a.profile = value();
      } else if (s == "--profile-N") {
        a.profile_N = std::stoi(value());
      } else if (s == "--profile-solves") {
        a.profile_solves = std::stoi(value());
      } else if (s == "-h" || s == "--help") {
        usage(argv[0], 0);
      } else {
        std::cerr << "unknown argument " << s << "\n";
        usage(argv[0], 2);
      }
    }
  } catch (const std::exception&) {
    std::cerr << "bad number in the arguments\n";
    usage(argv[0], 2);
  }
  if (horizons_given) a.check_horizons = a.horizons;
  if (a.quick) {
    if (!repeats_given) a.max_repeats = 1;
    a.min_repeats = std::min(a.min_repeats, a.max_repeats);
    if (!states_given) a.states = 1;
    if (!horizons_given) a.horizons = {50};  // the checks still cover N = 50 and 100
    if (!json_given) {
      const std::string suffix = ".json";
      if (a.json.size() > suffix.size() &&
          a.json.compare(a.json.size() - suffix.size(), suffix.size(), suffix) == 0)
        a.json = a.json.substr(0, a.json.size() - suffix.size()) + "_quick.json";
    }
  }
  bool ok = a.max_repeats >= 1 && a.min_repeats >= 1 && a.states >= 1 && a.max_iterations >= 1 &&
            a.profile_N >= 1 && a.profile_solves >= 1 && !a.horizons.empty() && !a.threads.empty() &&
            !a.robots.empty() && a.budget_seconds >= 0;
  for (int x : a.horizons) ok = ok && x >= 1;
  for (int x : a.threads) ok = ok && x >= 1;
  for (const std::string& r : a.robots)
    ok = ok && (r == "panda" || r == "iiwa" || r == "baxter" || r == "talos");
  if (!a.profile.empty())
    ok = ok && (a.profile == "kido" || a.profile == "kido-noLS" || a.profile == "fddp" ||
                a.profile == "ddp" || a.profile == "intro" || a.profile == "phases");
  if (!ok) usage(argv[0], 2);
  return a;
}

}  // namespace bench
