// flexjoint._native_kernels: the whole-run loop (run.hpp),
// one translation unit of the module (kernels.cpp) compiled beside the others. The
// Pinocchio instances it calls are compiled once, in cpp/src/pinocchio_instances.cpp
// (declared extern in cpp/include/flexjoint/pinocchio_instances.hpp). The bindings
// themselves are bind_native_run of run.hpp, beside the classes they bind.
#include "run.hpp"
#include "kernels.hpp"

void fj_bind::bind_run(py::module_& m) { bind_native_run(m); }
