cmake_minimum_required(VERSION 3.22)
project(kido_tests LANGUAGES CXX)

# C++ tests of kido and its C++ example, built against the INSTALLED kido package (find_package), as a user
# would. Configure with -DCMAKE_PREFIX_PATH="<kido install prefix>;<cmeel prefix>".

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(kido CONFIG REQUIRED)  # brings pinocchio (pinocchio_DIR) and OpenMP
find_package(GTest REQUIRED)
include(GoogleTest)
enable_testing()

# The Panda URDF of example-robot-data, found next to the pinocchio package of the cmeel prefix.
get_filename_component(_kido_default_urdf
  "${pinocchio_DIR}/../../../share/example-robot-data/robots/panda_description/urdf/panda.urdf" ABSOLUTE)
set(KIDO_TEST_URDF "${_kido_default_urdf}" CACHE FILEPATH "Panda URDF used by the tests")
if(NOT EXISTS "${KIDO_TEST_URDF}")
  message(FATAL_ERROR "KIDO_TEST_URDF='${KIDO_TEST_URDF}' does not exist; pass -DKIDO_TEST_URDF=/path/to/panda.urdf")
endif()
message(STATUS "kido tests: Panda URDF ${KIDO_TEST_URDF}")
# example-robot-data's robots/ folder (ANYmal, Talos for the floating-base and contact tests).
get_filename_component(_kido_default_robots "${KIDO_TEST_URDF}/../../.." ABSOLUTE)
set(KIDO_TEST_ROBOTS_DIR "${_kido_default_robots}" CACHE PATH "example-robot-data robots/ folder used by the tests")
if(NOT EXISTS "${KIDO_TEST_ROBOTS_DIR}/anymal_b_simple_description/robots/anymal.urdf")
  message(FATAL_ERROR "KIDO_TEST_ROBOTS_DIR='${KIDO_TEST_ROBOTS_DIR}' has no anymal_b_simple_description; pass -DKIDO_TEST_ROBOTS_DIR=.../example-robot-data/robots")
endif()

function(kido_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE kido::kido GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE KIDO_TEST_URDF="${KIDO_TEST_URDF}"
                                                KIDO_TEST_ROBOTS_DIR="${KIDO_TEST_ROBOTS_DIR}")
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

kido_add_test(test_derivatives)
kido_add_test(test_constraints)
kido_add_test(test_newton_direction)
kido_add_test(test_solver)
kido_add_test(test_allocation)
kido_add_test(test_constrained_riccati)
kido_add_test(test_contact_solver)
kido_add_test(test_floating_base)
kido_add_test(test_contact_kinematics)
kido_add_test(test_mpc)

# The C++ example: the paper's Fig. 2 reaching problem; exits 0 on convergence.
add_executable(arm_reaching ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/cpp/arm_reaching.cpp)
target_link_libraries(arm_reaching PRIVATE kido::kido)
target_compile_options(arm_reaching PRIVATE -Wall -Wextra -Wpedantic)
add_test(NAME example_arm_reaching COMMAND arm_reaching "${KIDO_TEST_URDF}")
set_tests_properties(example_arm_reaching PROPERTIES TIMEOUT 120)

# The C++ MPC loop example: exits 0 when the arm reaches its scheduled goal within its torque limits.
add_executable(arm_mpc ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/cpp/arm_mpc.cpp)
target_link_libraries(arm_mpc PRIVATE kido::kido)
target_compile_options(arm_mpc PRIVATE -Wall -Wextra -Wpedantic)
add_test(NAME example_arm_mpc COMMAND arm_mpc "${KIDO_TEST_URDF}")
set_tests_properties(example_arm_mpc PROPERTIES TIMEOUT 120)
