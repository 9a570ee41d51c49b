// The bindings of the seam's named structs (flexjoint/native/schema.py, layout.hpp, run.hpp):
// Layout, IntegratorSettings, RunSettings, RunLayouts, and simulate's arrays read by name.
// Each is built from Python by keyword, its sizes checked where a kernel takes it.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <string>
#include <utility>

#include "layout.hpp"
#include "native_plant.hpp"

namespace fj {

namespace py = pybind11;

// Layout(schema, {name: (start, size)}) and IntegratorSettings (keywords), module-local.
inline void bind_layouts(py::module_& m) {
  py::class_<Layout>(m, "Layout", py::module_local(),
                     "A named layout of a packed vector (flexjoint.native.schema.Layout)")
      .def(py::init([](std::string schema, const std::map<std::string, std::pair<int, int>>& f) {
             std::map<std::string, Slice> fields;
             for (const auto& [name, s] : f) fields[name] = Slice{s.first, s.second};
             return Layout(std::move(schema), std::move(fields));
           }),
           py::arg("schema"), py::arg("fields"), "From {name: (start, size)}.")
      .def_property_readonly("schema", &Layout::schema)
      .def_property_readonly("width", &Layout::width)
      .def_property_readonly("fields", [](const Layout& l) {
        std::map<std::string, std::pair<int, int>> out;
        for (const auto& [name, s] : l.fields()) out[name] = {s.start, s.size};
        return out;
      });
  using I = IntegratorSettings;
  py::class_<I>(m, "IntegratorSettings", py::module_local(),
                "How the plant integrates an interval (flexjoint.plant.integrators."
                "KernelIntegrator): set each field by name")
      .def(py::init<>())
      .def_readwrite("method", &I::method)
      .def_readwrite("duration", &I::duration)
      .def_readwrite("h", &I::h)
      .def_readwrite("steps", &I::steps)
      .def_readwrite("A", &I::A)
      .def_readwrite("B", &I::B)
      .def_readwrite("E", &I::E)
      .def_readwrite("rtol", &I::rtol)
      .def_readwrite("atol", &I::atol)
      .def_readwrite("max_steps", &I::max_steps);
}

// A float64 C-contiguous writeable array of `arrays` (named), with `ndim` dimensions.
inline py::array_t<double> named_array(const py::dict& arrays, const char* name, int ndim) {
  if (!arrays.contains(name))
    throw std::invalid_argument(std::string("the run's arrays lack '") + name + "'");
  const py::handle obj = arrays[name];
  if (!py::array_t<double>::check_(obj))
    throw std::invalid_argument(std::string("the run's ") + name + " must be a float64 array");
  auto a = py::reinterpret_borrow<py::array_t<double>>(obj);
  if (a.ndim() != ndim || !(a.flags() & py::array::c_style) || !a.writeable())
    throw std::invalid_argument(std::string("the run's ") + name + " must be a writeable " +
                                std::to_string(ndim) + "-D C-contiguous array");
  return a;
}

inline Eigen::Map<Vec> vector_of(const py::dict& arrays, const char* name) {
  auto a = named_array(arrays, name, 1);
  return Eigen::Map<Vec>(a.mutable_data(), a.shape(0));
}

inline Eigen::Map<Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> counters_of(
    const py::dict& arrays, const char* name) {
  if (!arrays.contains(name) || !py::array_t<std::int64_t>::check_(arrays[name]))
    throw std::invalid_argument(std::string("the run's ") + name + " must be an int64 array");
  auto a = py::reinterpret_borrow<py::array_t<std::int64_t>>(arrays[name]);
  if (a.ndim() != 1 || !(a.flags() & py::array::c_style) || !a.writeable())
    throw std::invalid_argument(std::string("the run's ") + name + " must be writeable, 1-D");
  return {a.mutable_data(), a.shape(0)};
}

inline Eigen::Map<RowMat> table_of(const py::dict& arrays, const char* name) {
  auto a = named_array(arrays, name, 2);
  return Eigen::Map<RowMat>(a.mutable_data(), a.shape(0), a.shape(1));
}

}  // namespace fj
