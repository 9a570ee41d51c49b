// flexjoint._native_kernels: the system, its description and the plant (plant.hpp),
// one translation unit of the module (kernels.cpp) compiled beside the others. The
// Pinocchio instances it calls are compiled once, in cpp/src/pinocchio_instances.cpp
// (declared extern in cpp/include/flexjoint/pinocchio_instances.hpp). The bindings
// themselves are bind_native_plant of plant.hpp, beside the classes they bind.
#include "plant.hpp"
#include "kernels.hpp"

void fj_bind::bind_plant(py::module_& m) { bind_native_plant(m); }
