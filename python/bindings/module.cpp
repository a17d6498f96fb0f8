// kido._kido: Python bindings of the C++ core. Numpy arrays in and out; C++ std::invalid_argument
// becomes ValueError.
#include <nanobind/nanobind.h>

#include "kido/build_info.hpp"

namespace nb = nanobind;

namespace kido::python {
void bindRobot(nb::module_& m);
void bindContacts(nb::module_& m);
void bindOcp(nb::module_& m);
void bindSolver(nb::module_& m);
void bindMpc(nb::module_& m);
}  // namespace kido::python

NB_MODULE(_kido, m) {
  m.doc() = "kido: inverse-dynamics based optimal control for rigid-body robots (C++ core)";
  kido::python::bindRobot(m);
  kido::python::bindContacts(m);
  kido::python::bindOcp(m);
  kido::python::bindSolver(m);
  kido::python::bindMpc(m);
  m.def(
      "simd_instruction_set", &kido::simdInstructionSet,
      "The vector instruction set the C++ core was compiled for ('avx2-fma' or 'default'); set at build time "
      "by the CMake option KIDO_SIMD (auto, avx2, off).");
}
