#include "pinocchio_interop.hpp"

#include <boost/python.hpp>

namespace nb = nanobind;
namespace bp = boost::python;

namespace kido::python {

const pinocchio::Model& modelFromPython(nb::handle obj) {
  // pinocchio's Python module registers its Model in Boost.Python's converter registry, which lives in
  // the shared libboost_python that kido links too; extract<Model&> then returns the live C++ object.
  bp::object py_obj{bp::handle<>(bp::borrowed(obj.ptr()))};
  bp::extract<pinocchio::Model&> model(py_obj);
  if (!model.check()) {
    PyErr_Clear();
    throw nb::type_error(
        "expected a pinocchio.Model (from `import pinocchio`, version 4.0.0, as kido was built against); "
        "got an object of another type");
  }
  return model();
}

nb::object modelToPython(const pinocchio::Model& model) {
  bp::object py_model{model};  // copies through pinocchio's registered to-python converter
  return nb::borrow(py_model.ptr());
}

}  // namespace kido::python
