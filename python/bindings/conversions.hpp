#pragma once
// Conversions from Python objects shared by the binding files: weights (scalar or vector) and placements
// (pinocchio.SE3 or 4x4 matrix).

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include <pinocchio/spatial/se3.hpp>
#include <stdexcept>

#include "kido/robot/robot.hpp"

namespace kido::python {

namespace nb = nanobind;

/// A weight given as a scalar (same for every entry) or as a vector.
inline Vector toWeight(nb::handle weight, int size) {
  if (PyFloat_Check(weight.ptr()) || PyLong_Check(weight.ptr()))
    return Vector::Constant(size, nb::cast<double>(weight));
  Vector w;
  if (!nb::try_cast(weight, w)) throw nb::type_error("weight must be a float or a 1-D array of floats");
  return w;
}

/// A placement given as a pinocchio.SE3 or a 4x4 homogeneous matrix.
inline pinocchio::SE3 toPlacement(nb::handle placement) {
  nb::object obj = nb::borrow(placement);
  if (nb::hasattr(obj, "homogeneous")) obj = obj.attr("homogeneous");
  Eigen::Matrix4d M;
  if (!nb::try_cast(obj, M)) throw nb::type_error("reference must be a pinocchio.SE3 or a 4x4 array");
  if (!M.allFinite())
    throw std::invalid_argument("reference placement: contains NaN or infinite entries");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw std::invalid_argument("reference placement: the 3x3 block is not a rotation matrix");
  return pinocchio::SE3(R, M.topRightCorner<3, 1>());
}

}  // namespace kido::python
