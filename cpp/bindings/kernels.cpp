// flexjoint._native_kernels: the compiled plant (plant.hpp), controller step (control.hpp)
// and whole-run loop (run.hpp) in one module of several translation units that compile side
// by side: bind_plant.cpp, bind_control.cpp, bind_run.cpp and the Pinocchio instances they
// share, compiled once in cpp/src/pinocchio_instances.cpp (CMakeLists.txt).
#include "kernels.hpp"

PYBIND11_MODULE(_native_kernels, m) {
  m.doc() =
      "flexjoint's compiled kernels: the plant and constraint kinematics (flexjoint.native), "
      "the controller step (flexjoint.controllers.native_step) and the whole-run loop "
      "(flexjoint.loop.native_loop)";
  fj_bind::bind_plant(m);
  fj_bind::bind_control(m);
  fj_bind::bind_run(m);
}
