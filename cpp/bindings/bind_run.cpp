// flexjoint._native_kernels: the whole-run loop (run.hpp),
// one translation unit of the module (kernels.cpp) compiled beside the others. The
// Pinocchio instances it calls are compiled once, in cpp/src/pinocchio_instances.cpp
// (declared extern in cpp/include/flexjoint/pinocchio_instances.hpp).
#include "run.hpp"
#include "kernels.hpp"

// The bindings of run.hpp.
void fj_bind::bind_run(py::module_& m) {
  py::class_<NativeRun>(m, "Run", "The closed loop of simulate over many ticks")
      .def(py::init<double, int, double, int, RowMat, Vec, Vec, double, double, int, bool, Vec,
                    Vec, bool, Vec, int>(),
           py::arg("period"), py::arg("method"), py::arg("h"), py::arg("steps"), py::arg("A"),
           py::arg("B"), py::arg("E"), py::arg("rtol"), py::arg("atol"), py::arg("max_steps"),
           py::arg("rotor"), py::arg("limits"), py::arg("lam_d"), py::arg("lam_profile"),
           py::arg("u_const"),
           py::arg("check_every"),
           "The loop's settings: period T [s], integrator (0 RK4 with `steps` of h, 1 "
           "dopri5, 2 explicit Runge-Kutta of tableau A, B with `steps` of h), rotor "
           "feedback, row bounds, lambda_d (constant, or each tick's row of lam_des with "
           "lam_profile), ConstantTorque's u.")
      .def("set_sensors", &NativeRun::set_sensors, py::arg("seed"), py::arg("noise"),
           py::arg("bias"), py::arg("step"), py::arg("pole"), py::arg("delay"),
           py::arg("source"), py::arg("rate_pole"), py::arg("fd_step"),
           "Feed the controller the readings of this sensor pipeline (flexjoint.sensors.lanes).")
      .def("sensor_state", &NativeRun::sensor_state,
           "The sensor pipeline's run state (empty without sensors).")
      .def("run", &NativeRun::run, py::arg("plant"), py::arg("controller"),
           py::arg("x").noconvert(), py::arg("u").noconvert(), py::arg("state").noconvert(),
           py::arg("counters").noconvert(), py::arg("table").noconvert(),
           py::arg("tau_sd").noconvert(), py::arg("lam_des").noconvert(),
           py::arg("q_des").noconvert(), py::arg("extras").noconvert(),
           py::arg("readings").noconvert(), py::arg("start"),
           py::arg("N"), py::arg("callback"),
           "Ticks start .. N - 1 into the given arrays; counters = (done, has_prev, status).");
  m.attr("COMPLETED") = static_cast<int>(RUN_COMPLETED);
  m.attr("SINGULAR") = static_cast<int>(RUN_SINGULAR);
  m.attr("DIVERGED") = static_cast<int>(RUN_DIVERGED);
  m.attr("NONFINITE") = static_cast<int>(RUN_NONFINITE);
  m.attr("DOPRI5") = static_cast<int>(RUN_DOPRI5);
}
