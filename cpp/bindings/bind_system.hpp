// flexjoint native kernels: the Python binding of SystemDescription (system.hpp), bound by
// bind_plant in flexjoint._native_kernels (module-local, so it meets no other module's copy).
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "system.hpp"

namespace fj {

// Bind SystemDescription: a keyword constructor with every field and read-write fields.
inline void bind_system_description(pybind11::module_& m) {
  namespace py = pybind11;
  using D = SystemDescription;
  py::class_<D>(m, "SystemDescription", py::module_local(),
                "A constrained robot as named arrays: the link model (1), the constraint "
                "forms (4) and the partition (9) (flexjoint.native.SystemDescription).")
      .def(py::init([](std::vector<int> joint_kinds, std::vector<int> parents, RowMat placements,
                       RowMat axes, RowMat inertial_parameters, Vec armature, Vec3 gravity,
                       std::vector<int> frame_parents, RowMat frame_placements,
                       std::vector<int> dims, RowMat anchors, RowMat hessians, RowMat gradients,
                       Vec constants, std::vector<int> independent, std::vector<int> dependent,
                       double singular_tol) {
             D d{std::move(joint_kinds),  std::move(parents),      std::move(placements),
                 std::move(axes),         std::move(inertial_parameters), std::move(armature),
                 gravity,                 std::move(frame_parents), std::move(frame_placements),
                 std::move(dims),         std::move(anchors),      std::move(hessians),
                 std::move(gradients),    std::move(constants),    std::move(independent),
                 std::move(dependent),    singular_tol};
             d.check();
             return d;
           }),
           py::kw_only(), py::arg("joint_kinds"), py::arg("parents"), py::arg("placements"),
           py::arg("axes"), py::arg("inertial_parameters"), py::arg("armature"),
           py::arg("gravity"), py::arg("frame_parents"), py::arg("frame_placements"),
           py::arg("dims"), py::arg("anchors"), py::arg("hessians"), py::arg("gradients"),
           py::arg("constants"), py::arg("independent"), py::arg("dependent"),
           py::arg("singular_tol"),
           "Check the shapes (ValueError naming the field) and keep the arrays.")
      .def_readonly("joint_kinds", &D::joint_kinds)
      .def_readonly("parents", &D::parents)
      .def_readonly("placements", &D::placements)
      .def_readonly("axes", &D::axes)
      .def_readonly("inertial_parameters", &D::inertial_parameters)
      .def_readonly("armature", &D::armature)
      .def_readonly("gravity", &D::gravity)
      .def_readonly("frame_parents", &D::frame_parents)
      .def_readonly("frame_placements", &D::frame_placements)
      .def_readonly("dims", &D::dims)
      .def_readonly("anchors", &D::anchors)
      .def_readonly("hessians", &D::hessians)
      .def_readonly("gradients", &D::gradients)
      .def_readonly("constants", &D::constants)
      .def_readonly("independent", &D::independent)
      .def_readonly("dependent", &D::dependent)
      .def_readonly("singular_tol", &D::singular_tol);
}

}  // namespace fj
