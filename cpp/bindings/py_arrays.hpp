// flexjoint native kernels: reading Python arguments into preallocated Eigen vectors
// without copies where possible (control.hpp's per-tick inputs).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "system.hpp"

namespace fj {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A C-contiguous float64 view of `obj` (converted if needed) with `size` entries.
inline Array as_array(const py::handle& obj, py::ssize_t size, const char* what) {
  Array a = Array::ensure(obj);
  if (!a || a.size() != size)
    throw std::invalid_argument(std::string(what) + " must have " + std::to_string(size) +
                                " float entries");
  return a;
}

// Copy `obj` (out.size() floats) into `out`; float64 C-contiguous arrays without a conversion.
inline void read_vec(const py::handle& obj, Vec& out, const char* what) {
  if (Array::check_(obj)) {
    const auto a = py::reinterpret_borrow<Array>(obj);
    if (a.size() == out.size()) {
      if (out.size()) std::memcpy(out.data(), a.data(), sizeof(double) * out.size());
      return;
    }
  }
  const Array a = as_array(obj, out.size(), what);
  if (out.size()) std::memcpy(out.data(), a.data(), sizeof(double) * out.size());
}

// The array `name` of a stage's NativeSpec.arrays (ValueError naming it if missing).
template <typename T>
T named(const py::dict& arrays, const char* name) {
  if (!arrays.contains(name))
    throw std::invalid_argument(std::string("the stage's native arrays lack '") + name + "'");
  return arrays[name].cast<T>();
}

// The model's link friction in a stage's arrays (the keys of
// flexjoint.native.losses.link_friction_arrays; none without friction) into `a`, a struct
// with the fields link_friction, link_damping, link_coulomb, link_width.
template <typename Arrays>
void read_link_friction(const py::dict& arrays, Arrays& a) {
  if (!arrays.contains("link_damping")) return;
  a.link_friction = true;
  a.link_damping = named<Vec>(arrays, "link_damping");
  a.link_coulomb = named<Vec>(arrays, "link_coulomb");
  a.link_width = named<double>(arrays, "link_width");
}

// reference.motion(t): rows q_d^1, q_d^1', q_d^1'' of (17) (>= 3 rows of n1) into r0..r2.
inline void read_reference(const py::handle& ref, Eigen::Index n1, Vec& r0, Vec& r1, Vec& r2) {
  const Array a = Array::ensure(ref);
  if (!a || a.ndim() != 2 || a.shape(0) < 3 || a.shape(1) != n1)
    throw std::invalid_argument("reference.motion(t) must have >= 3 rows of n - kappa");
  const double* p = a.data();
  if (n1) {
    std::memcpy(r0.data(), p, sizeof(double) * n1);
    std::memcpy(r1.data(), p + n1, sizeof(double) * n1);
    std::memcpy(r2.data(), p + 2 * n1, sizeof(double) * n1);
  }
}

}  // namespace fj
