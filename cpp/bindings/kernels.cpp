// flexjoint._native_kernels: the compiled plant (plant.hpp), controller step (control.hpp)
// and whole-run loop (run.hpp) in one module and one translation unit. They share the
// Pinocchio instances of system.hpp, so one unit compiles in about the time of one of
// them (three modules compiled the same templates three times: docs/architecture.md).
// Each header binds its own classes (bind_native_plant, bind_native_controller,
// bind_native_run); this file only makes the module.
#include "run.hpp"

PYBIND11_MODULE(_native_kernels, m) {
  m.doc() =
      "flexjoint's compiled kernels: the plant and constraint kinematics (flexjoint.native), "
      "the controller step (flexjoint.controllers.native_step) and the whole-run loop "
      "(flexjoint.loop.native_loop)";
  bind_native_plant(m);
  bind_native_controller(m);
  bind_native_run(m);
}
