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

set(KIDO_BENCH_URDF "" CACHE FILEPATH "Panda URDF (default: example-robot-data's)")
if(NOT KIDO_BENCH_URDF)
  if(TARGET example-robot-data::example-robot-data)
    get_target_property(_erd_defs example-robot-data::example-robot-data INTERFACE_COMPILE_DEFINITIONS)
    foreach(_def IN LISTS _erd_defs)
      if(_def MATCHES "^EXAMPLE_ROBOT_DATA_MODEL_DIR=\"?([^\"]*)\"?$")
        set(KIDO_BENCH_URDF "${CMAKE_MATCH_1}/panda_description/urdf/panda.urdf")
      endif()
    endforeach()
  endif()
  if(NOT KIDO_BENCH_URDF OR NOT EXISTS "${KIDO_BENCH_URDF}")
    foreach(_prefix IN LISTS CMAKE_PREFIX_PATH)
      set(_candidate "${_prefix}/share/example-robot-data/robots/panda_description/urdf/panda.urdf")
      if(EXISTS "${_candidate}")
        set(KIDO_BENCH_URDF "${_candidate}")
        break()
      endif()
    endforeach()
  endif()
endif()
if(NOT KIDO_BENCH_URDF OR NOT EXISTS "${KIDO_BENCH_URDF}")
  message(WARNING "panda.urdf not found; pass --urdf to bench_arm or set KIDO_BENCH_URDF")
  set(KIDO_BENCH_URDF "")
endif()
message(STATUS "bench: kido ${kido_VERSION} from ${kido_DIR}")
message(STATUS "bench: crocoddyl ${crocoddyl_VERSION} from ${crocoddyl_DIR}")
message(STATUS "bench: URDF ${KIDO_BENCH_URDF}")

# Three translation units, so the two pinocchio-heavy ones compile in parallel.
add_executable(bench_arm src/bench_arm.cpp src/croc_arm.cpp src/dynamics_floor.cpp)
target_link_libraries(bench_arm PRIVATE kido::kido crocoddyl::crocoddyl)
target_compile_options(bench_arm PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(bench_arm PRIVATE
  KIDO_BENCH_DEFAULT_JSON="${CMAKE_CURRENT_BINARY_DIR}/bench_arm.json"
  KIDO_BENCH_DEFAULT_URDF="${KIDO_BENCH_URDF}"
  KIDO_BENCH_KIDO_VERSION="${kido_VERSION}"
  KIDO_BENCH_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
# libcrocoddyl has no RUNPATH to urdfdom & co.: with old-style RPATH the executable's path list also serves
# the libraries it loads (toolchain.md).
target_link_options(bench_arm PRIVATE -Wl,--disable-new-dtags)
