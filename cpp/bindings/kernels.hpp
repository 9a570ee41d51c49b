// flexjoint._native_kernels: the binding functions of its translation units (bind_plant.cpp,
// bind_control.cpp, bind_run.cpp), called by the module's init in kernels.cpp.
#pragma once

#include <pybind11/pybind11.h>

namespace fj_bind {

// The enums, SystemDescription, System and Plant (plant.hpp).
void bind_plant(pybind11::module_& m);
// The controller step (control.hpp).
void bind_control(pybind11::module_& m);
// The whole-run loop (run.hpp).
void bind_run(pybind11::module_& m);

}  // namespace fj_bind
