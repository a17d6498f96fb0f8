# The Python extension module kido._kido (nanobind). Boost.Python is linked only to receive a
# pinocchio.Model from pinocchio's own (Boost.Python) bindings.
find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)
set(Boost_USE_DEBUG_RUNTIME OFF)  # the wheel ships the release variant only
find_package(boost_python 1.90.0 EXACT CONFIG REQUIRED)

nanobind_add_module(_kido NB_STATIC
  module.cpp
  bind_robot.cpp
  bind_contacts.cpp
  pinocchio_interop.cpp
  bind_ocp.cpp
  bind_contact_problem.cpp
  bind_solver.cpp
  bind_mpc.cpp)
target_link_libraries(_kido PRIVATE kido::kido Boost::python)
# The wheel places pinocchio's and boost's libraries in site-packages/cmeel.prefix/lib.
set_target_properties(_kido PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _kido LIBRARY DESTINATION .)

nanobind_add_stub(_kido_stub
  MODULE _kido
  OUTPUT _kido.pyi
  PYTHON_PATH $<TARGET_FILE_DIR:_kido>
  DEPENDS _kido)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_kido.pyi DESTINATION .)
