#pragma once
// Receiving and returning pinocchio.Model objects of pinocchio's Boost.Python bindings.

#include <nanobind/nanobind.h>

#include <pinocchio/multibody.hpp>

namespace kido::python {

/// The C++ model behind a Python pinocchio.Model (no copy). Throws nb::type_error if obj is not one, or if
/// the installed pinocchio module does not match the one kido was built against.
const pinocchio::Model& modelFromPython(nanobind::handle obj);
/// A new Python pinocchio.Model holding a copy of model.
nanobind::object modelToPython(const pinocchio::Model& model);

}  // namespace kido::python
