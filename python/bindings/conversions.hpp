#pragma once
// Conversions from Python objects shared by the binding files: weights (scalar or vector), placements
// (pinocchio.SE3 or 4x4 matrix) and optional vectors.

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include <optional>
#include <pinocchio/spatial/se3.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "kido/robot/robot.hpp"

namespace kido::python {

namespace nb = nanobind;

/// A weight given as a scalar (same for every entry) or as a vector. A Python int beyond the range of a
/// double is a ValueError naming the weight, not nanobind's bad_cast.
inline Vector toWeight(nb::handle weight, int size) {
  if (PyFloat_Check(weight.ptr()) || PyLong_Check(weight.ptr())) {
    const double w =
        PyFloat_Check(weight.ptr()) ? PyFloat_AsDouble(weight.ptr()) : PyLong_AsDouble(weight.ptr());
    if (w == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw std::invalid_argument(
          "weight: the integer is too large for a float; weights must be finite and >= 0");
    }
    return Vector::Constant(size, w);
  }
  Vector w;
  if (!nb::try_cast(weight, w)) throw nb::type_error("weight must be a float or a 1-D array of floats");
  return w;
}

/// A placement given as a pinocchio.SE3 or a 4x4 homogeneous matrix, finite with a rotation block.
inline pinocchio::SE3 toPlacement(nb::handle placement) {
  nb::object obj = nb::borrow(placement);
  if (nb::hasattr(obj, "homogeneous")) obj = obj.attr("homogeneous");
  Eigen::Matrix4d M;
  if (!nb::try_cast(obj, M)) throw nb::type_error("reference must be a pinocchio.SE3 or a 4x4 array");
  const pinocchio::SE3 X(Eigen::Matrix3d(M.topLeftCorner<3, 3>()), Eigen::Vector3d(M.topRightCorner<3, 1>()));
  checkPlacement(X, "reference placement");
  return X;
}

/// An optional vector argument: None means "not given" (the C++ API's empty default), but an array the
/// caller gave must not be mistaken for it when it happens to be empty.
inline Vector optionalVector(const std::optional<Vector>& v, const char* what) {
  if (v && v->size() == 0)
    throw std::invalid_argument(std::string(what) +
                                ": got an empty array (size 0); pass None (or omit it) for the default");
  return v ? *v : Vector();
}

/// An enum option spelled as one of a few names in Python: its {name, value} pairs.
template <typename E, std::size_t K>
using Choices = std::pair<const char*, E>[K];

template <typename E, std::size_t K>
const char* choiceName(E value, const Choices<E, K>& choices) {
  for (const auto& [name, e] : choices)
    if (e == value) return name;
  return "unknown";
}

/// The value named v, or std::invalid_argument (ValueError) "<what>: 'a', 'b' or 'c', got 'v'".
template <typename E, std::size_t K>
E parseChoice(const std::string& v, const Choices<E, K>& choices, const char* what) {
  std::string names;
  for (std::size_t k = 0; k < K; ++k) {
    if (v == choices[k].first) return choices[k].second;
    names += std::string(k == 0 ? "" : k + 1 == K ? " or " : ", ") + "'" + choices[k].first + "'";
  }
  throw std::invalid_argument(std::string(what) + ": " + names + ", got '" + v + "'");
}

}  // namespace kido::python
