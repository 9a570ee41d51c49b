// flexjoint._native_kernels: the controller step (control.hpp) and the estimator
// (estimation.hpp), one translation unit of the module (kernels.cpp) compiled beside the
// others. The Pinocchio instances they call are compiled once, in
// cpp/src/pinocchio_instances.cpp (declared extern in
// cpp/include/flexjoint/pinocchio_instances.hpp). The bindings themselves are
// bind_native_controller of control.hpp and bind_kalman of estimation.hpp, beside the
// classes they bind.
#include "control.hpp"
#include "estimation.hpp"
#include "kernels.hpp"

void fj_bind::bind_control(py::module_& m) {
  bind_native_controller(m);
  fj::bind_kalman(m);
}
