cmake_minimum_required(VERSION 3.22)
project(kido VERSION 0.1.0 LANGUAGES CXX)

# kido: the C++ core library (static, position independent), its CMake package, and, when built by
# scikit-build-core, the Python extension module. Tests and the C++ example are a separate CMake project
# (tests/cpp) that consumes the installed package through find_package(kido), as a user would.

if(SKBUILD)
  set(KIDO_PYTHON_DEFAULT ON)
else()
  set(KIDO_PYTHON_DEFAULT OFF)
endif()
option(KIDO_BUILD_PYTHON "Build the Python extension module" ${KIDO_PYTHON_DEFAULT})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# pinocchio, Eigen and Boost come from the pin/cmeel wheels of the Python environment that builds kido.
if(SKBUILD)
  find_package(Python COMPONENTS Interpreter REQUIRED)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
                  OUTPUT_VARIABLE KIDO_PURELIB OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND CMAKE_PREFIX_PATH "${KIDO_PURELIB}/cmeel.prefix")
endif()
find_package(pinocchio CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(kido STATIC
  src/robot/robot.cpp
  src/robot/robot_dynamics.cpp
  src/robot/robot_kinematics.cpp
  src/robot/robot_srdf.cpp
  src/robot/frame_lookup.cpp
  src/robot/contact_set.cpp
  src/robot/contact_dynamics.cpp
  src/robot/contact_kinematics.cpp
  src/ocp/cost.cpp
  src/ocp/state_costs.cpp
  src/ocp/frame_costs.cpp
  src/ocp/problem.cpp
  src/ocp/constraint.cpp
  src/ocp/contact.cpp
  src/ocp/contact_constraints.cpp
  src/ocp/legged_costs.cpp
  src/solver/stage_kkt.cpp
  src/solver/contact_stage.cpp
  src/solver/stage_inequalities.cpp
  src/solver/solution.cpp
  src/solver/solver.cpp
  src/solver/restoration.cpp
  src/solver/line_search.cpp
  src/solver/iteration_log.cpp
  src/riccati/riccati.cpp
  src/riccati/constrained_riccati.cpp
  src/riccati/constrained_riccati_step.cpp
  src/solver/dense_newton.cpp
  src/solver/warm_start.cpp
  src/mpc/configuration_schedule.cpp
  src/mpc/mpc.cpp
  src/build_info.cpp)
add_library(kido::kido ALIAS kido)
target_include_directories(kido PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(kido PUBLIC pinocchio::pinocchio OpenMP::OpenMP_CXX)
target_compile_features(kido PUBLIC cxx_std_17)
target_compile_options(kido PRIVATE -Wall -Wextra -Wpedantic)
# kido parallelises over stages itself (OpenMP, SolverOptions::threads). With OpenMP enabled Eigen would also
# spread its larger products (nv >= ~30) over every core behind the user's back: 10-30x slower iterations on
# a loaded machine, and "threads = 1" would not mean one thread.
target_compile_definitions(kido PRIVATE EIGEN_DONT_PARALLELIZE)
include(cmake/kidoSimd.cmake)
kido_configure_simd(kido)
target_compile_definitions(kido PRIVATE KIDO_SIMD_ISA="${KIDO_SIMD_ISA}" KIDO_VERSION="${PROJECT_VERSION}")
message(STATUS "kido: KIDO_SIMD=${KIDO_SIMD}, compiled for ${KIDO_SIMD_ISA}")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(KIDO_CMAKE_DIR lib/cmake/kido)
install(TARGETS kido EXPORT kidoTargets ARCHIVE DESTINATION lib)
install(DIRECTORY include/kido DESTINATION include)
install(EXPORT kidoTargets NAMESPACE kido:: DESTINATION ${KIDO_CMAKE_DIR})
configure_package_config_file(cmake/kidoConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/kidoConfig.cmake
  INSTALL_DESTINATION ${KIDO_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kidoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kidoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kidoConfigVersion.cmake
  DESTINATION ${KIDO_CMAKE_DIR})

if(KIDO_BUILD_PYTHON)
  add_subdirectory(python/bindings)
endif()
