cmake_minimum_required(VERSION 3.22)
project(kido_bench LANGUAGES CXX)

# Standalone benchmark project: kido (installed package) against crocoddyl 3.2.1 (cmeel wheel), in C++.
# Configure with -DCMAKE_PREFIX_PATH="<kido prefix>;<cmeel prefix>"; see bench/run.sh.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# -O3, and no -march=native: any AVX flag breaks Eigen's alignment ABI with the wheels (toolchain.md).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(kido CONFIG REQUIRED)
find_package(crocoddyl CONFIG REQUIRED)
find_package(example-robot-data CONFIG QUIET)

# example-robot-data's robots/ directory (URDFs of the Panda, Baxter, Talos).
set(KIDO_BENCH_ERD_ROBOTS_DIR "" CACHE PATH "example-robot-data's robots directory (default: found package)")
if(NOT KIDO_BENCH_ERD_ROBOTS_DIR)
  if(TARGET example-robot-data::example-robot-data)
    get_target_property(_erd_defs example-robot-data::example-robot-data INTERFACE_COMPILE_DEFINITIONS)
    foreach(_def IN LISTS _erd_defs)
      if(_def MATCHES "^EXAMPLE_ROBOT_DATA_MODEL_DIR=\"?([^\"]*)\"?$")
        set(KIDO_BENCH_ERD_ROBOTS_DIR "${CMAKE_MATCH_1}")
      endif()
    endforeach()
  endif()
  if(NOT KIDO_BENCH_ERD_ROBOTS_DIR OR NOT EXISTS "${KIDO_BENCH_ERD_ROBOTS_DIR}/panda_description")
    foreach(_prefix IN LISTS CMAKE_PREFIX_PATH)
      if(EXISTS "${_prefix}/share/example-robot-data/robots/panda_description")
        set(KIDO_BENCH_ERD_ROBOTS_DIR "${_prefix}/share/example-robot-data/robots")
        break()
      endif()
    endforeach()
  endif()
endif()
if(NOT KIDO_BENCH_ERD_ROBOTS_DIR OR NOT EXISTS "${KIDO_BENCH_ERD_ROBOTS_DIR}")
  message(WARNING "example-robot-data's robots directory not found; pass --robots-dir to bench_sweep")
  set(KIDO_BENCH_ERD_ROBOTS_DIR "")
endif()
# The Panda URDF on its own (kept for targets that take one URDF).
set(KIDO_BENCH_URDF "" CACHE FILEPATH "Panda URDF (default: example-robot-data's)")
if(NOT KIDO_BENCH_URDF AND KIDO_BENCH_ERD_ROBOTS_DIR)
  set(KIDO_BENCH_URDF "${KIDO_BENCH_ERD_ROBOTS_DIR}/panda_description/urdf/panda.urdf")
endif()
message(STATUS "bench: kido ${kido_VERSION} from ${kido_DIR}")
message(STATUS "bench: crocoddyl ${crocoddyl_VERSION} from ${crocoddyl_DIR}")
message(STATUS "bench: example-robot-data robots in ${KIDO_BENCH_ERD_ROBOTS_DIR}")

set(KIDO_BENCH_WARNINGS -Wall -Wextra -Wpedantic)
# libcrocoddyl has no RUNPATH to urdfdom & co.: with old-style RPATH the executable's path list also serves
# the libraries it loads (toolchain.md).
set(KIDO_BENCH_LINK_OPTIONS -Wl,--disable-new-dtags)

# Shared by the benchmark executables: crocoddyl problems, the dynamics floor.
add_library(kido_bench_common STATIC src/croc_arm.cpp src/dynamics_floor.cpp)
target_include_directories(kido_bench_common PUBLIC src)
target_link_libraries(kido_bench_common PUBLIC kido::kido crocoddyl::crocoddyl)
target_compile_options(kido_bench_common PRIVATE ${KIDO_BENCH_WARNINGS})

# The Fig. 1 sweep (bench/run.sh). One concept per translation unit; the pinocchio/crocoddyl-heavy ones
# (robots, croc_*, checks) compile in parallel.
add_executable(bench_sweep
  src/bench_sweep.cpp src/args.cpp src/machine.cpp src/robots.cpp src/cases.cpp src/croc_runner.cpp
  src/croc_invdyn.cpp src/sweep.cpp src/checks.cpp src/goals.cpp src/report.cpp src/json_report.cpp
  src/profile_mode.cpp src/arm_problem.cpp)
target_link_libraries(bench_sweep PRIVATE kido_bench_common)
target_compile_options(bench_sweep PRIVATE ${KIDO_BENCH_WARNINGS})
target_compile_definitions(bench_sweep PRIVATE
  KIDO_BENCH_DEFAULT_JSON="${CMAKE_CURRENT_BINARY_DIR}/bench_sweep.json"
  KIDO_BENCH_ERD_ROBOTS_DIR="${KIDO_BENCH_ERD_ROBOTS_DIR}"
  KIDO_BENCH_KIDO_VERSION="${kido_VERSION}"
  KIDO_BENCH_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
target_link_options(bench_sweep PRIVATE ${KIDO_BENCH_LINK_OPTIONS})

# The paper's Fig. 2 robustness experiment (bench/run.sh --robustness; bench/plot_robustness.py plots it).
add_executable(bench_robustness
  src/bench_robustness.cpp src/robustness_croc.cpp src/robustness_kido.cpp src/robustness_checks.cpp
  src/robustness_trial.cpp src/robustness_summary.cpp src/arm_problem.cpp)
target_link_libraries(bench_robustness PRIVATE kido_bench_common)
target_compile_options(bench_robustness PRIVATE ${KIDO_BENCH_WARNINGS})
target_compile_definitions(bench_robustness PRIVATE
  KIDO_BENCH_ROBUSTNESS_JSON="${CMAKE_CURRENT_BINARY_DIR}/bench_robustness.json"
  KIDO_BENCH_DEFAULT_URDF="${KIDO_BENCH_URDF}"
  KIDO_BENCH_KIDO_VERSION="${kido_VERSION}"
  KIDO_BENCH_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
target_link_options(bench_robustness PRIVATE ${KIDO_BENCH_LINK_OPTIONS})

# The constrained arm of issue 4 (bench/run.sh --constrained): kido's interior point against crocoddyl BoxFDDP.
add_executable(bench_constrained
  src/bench_constrained.cpp src/constrained_setup.cpp src/constrained_croc.cpp src/constrained_checks.cpp
  src/constrained_run.cpp src/constrained_verify.cpp src/constrained_report.cpp src/robots.cpp
  src/machine.cpp src/robustness_checks.cpp)
target_link_libraries(bench_constrained PRIVATE kido_bench_common)
target_compile_options(bench_constrained PRIVATE ${KIDO_BENCH_WARNINGS})
target_compile_definitions(bench_constrained PRIVATE
  KIDO_BENCH_CONSTRAINED_JSON="${CMAKE_CURRENT_BINARY_DIR}/bench_constrained.json"
  KIDO_BENCH_ERD_ROBOTS_DIR="${KIDO_BENCH_ERD_ROBOTS_DIR}"
  KIDO_BENCH_KIDO_VERSION="${kido_VERSION}"
  KIDO_BENCH_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
target_link_options(bench_constrained PRIVATE ${KIDO_BENCH_LINK_OPTIONS})
