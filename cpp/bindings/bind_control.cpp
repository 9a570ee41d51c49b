// flexjoint._native_kernels: the controller step (control.hpp),
// one translation unit of the module (kernels.cpp) compiled beside the others. The
// Pinocchio instances it calls are compiled once, in cpp/src/pinocchio_instances.cpp
// (declared extern in cpp/include/flexjoint/pinocchio_instances.hpp). The bindings
// themselves are bind_native_controller of control.hpp, beside the classes they bind.
#include "control.hpp"
#include "kernels.hpp"

void fj_bind::bind_control(py::module_& m) { bind_native_controller(m); }
