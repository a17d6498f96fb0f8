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

# example-robot-data's robots/ directory (URDFs of the Panda, Baxter, Talos), in the cmeel prefix.
set(KIDO_BENCH_ERD_ROBOTS_DIR "" CACHE PATH "example-robot-data's robots directory (default: the prefix's)")
foreach(_prefix IN LISTS CMAKE_PREFIX_PATH)
  if(NOT KIDO_BENCH_ERD_ROBOTS_DIR AND EXISTS "${_prefix}/share/example-robot-data/robots/panda_description")
    set(KIDO_BENCH_ERD_ROBOTS_DIR "${_prefix}/share/example-robot-data/robots")
  endif()
endforeach()
if(NOT KIDO_BENCH_ERD_ROBOTS_DIR)
  message(WARNING "example-robot-data's robots directory not found; pass --robots-dir to bench")
  set(KIDO_BENCH_ERD_ROBOTS_DIR "")
endif()
message(STATUS "bench: kido ${kido_VERSION} from ${kido_DIR}, crocoddyl ${crocoddyl_VERSION} from ${crocoddyl_DIR}")
message(STATUS "bench: example-robot-data robots in ${KIDO_BENCH_ERD_ROBOTS_DIR}")

# One executable; the pinocchio/crocoddyl-heavy translation units are croc.cpp and arm.cpp.
add_executable(bench src/main.cpp src/harness.cpp src/report.cpp src/arm.cpp src/croc.cpp src/sweep.cpp
                     src/robustness.cpp src/constrained.cpp)
target_link_libraries(bench PRIVATE kido::kido crocoddyl::crocoddyl)
target_compile_options(bench PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench PRIVATE
  KIDO_BENCH_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  KIDO_BENCH_ERD_ROBOTS_DIR="${KIDO_BENCH_ERD_ROBOTS_DIR}"
  KIDO_BENCH_KIDO_VERSION="${kido_VERSION}"
  KIDO_BENCH_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
# libcrocoddyl has no RUNPATH to urdfdom & co.: with old-style RPATH the executable's path list also serves the
# libraries it loads (toolchain.md).
target_link_options(bench PRIVATE -Wl,--disable-new-dtags)
