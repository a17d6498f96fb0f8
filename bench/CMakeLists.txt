cmake_minimum_required(VERSION 3.22)
project(kido_bench LANGUAGES CXX)
# Standalone benchmark project: kido (installed package) against crocoddyl 3.2.1 (cmeel wheel), in C++.
# Configure with -DCMAKE_PREFIX_PATH="<kido prefix>;<cmeel prefix>"; see bench/run.sh.
set(CMAKE_BUILD_TYPE Release CACHE STRING "Release: the figures are of optimised code")
set(CMAKE_CXX_STANDARD 17)
# -O3, and no -march=native: any AVX flag breaks Eigen's alignment ABI with the wheels (toolchain.md).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
find_package(kido CONFIG REQUIRED)
find_package(crocoddyl CONFIG REQUIRED)

# example-robot-data's robots/ directory (the URDFs of the Panda, Baxter, Talos) in one of the prefixes.
set(KIDO_BENCH_ERD_ROBOTS_DIR "" CACHE PATH "example-robot-data's robots directory (default: in the prefixes)")
foreach(prefix IN LISTS CMAKE_PREFIX_PATH)
  if(NOT KIDO_BENCH_ERD_ROBOTS_DIR AND EXISTS "${prefix}/share/example-robot-data/robots/panda_description")
    set(KIDO_BENCH_ERD_ROBOTS_DIR "${prefix}/share/example-robot-data/robots")
  endif()
endforeach()
message(STATUS "bench: kido ${kido_VERSION}, crocoddyl ${crocoddyl_VERSION}, robots in '${KIDO_BENCH_ERD_ROBOTS_DIR}'")

# One executable; croc.cpp and problem.cpp are the translation units heavy with crocoddyl and pinocchio.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_executable(bench ${sources})
target_link_libraries(bench PRIVATE kido::kido crocoddyl::crocoddyl)
target_compile_options(bench PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench PRIVATE KIDO_BENCH_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  KIDO_BENCH_ERD_ROBOTS_DIR="${KIDO_BENCH_ERD_ROBOTS_DIR}" KIDO_BENCH_KIDO_VERSION="${kido_VERSION}"
  KIDO_BENCH_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
# libcrocoddyl has no RUNPATH to urdfdom & co.: with old-style RPATH the executable's path list also serves the
# libraries it loads (toolchain.md).
target_link_options(bench PRIVATE -Wl,--disable-new-dtags)
