// flexjoint._native_kernels: the controller step (control.hpp),
// one translation unit of the module (kernels.cpp) compiled beside the others. The
// Pinocchio instances it calls are compiled once, in cpp/src/pinocchio_instances.cpp
// (declared extern in cpp/include/flexjoint/pinocchio_instances.hpp).
#include "control.hpp"
#include "kernels.hpp"

// The bindings of control.hpp.
void fj_bind::bind_control(py::module_& m) {
  py::enum_<MotionKind>(m, "MotionKind", "Motion stages of the kernel (NativeSpec.kind)")
      .value("KNOWN", KNOWN)
      .value("RIGID", RIGID)
      .value("ADAPTIVE", ADAPTIVE);
  py::enum_<TorqueLaw>(m, "TorqueLaw", "Torque laws of the kernel (NativeSpec.kind)")
      .value("NO_TORQUE", NO_TORQUE)
      .value("PLAIN", PLAIN)
      .value("PER_PARAMETER", PER_PARAMETER)
      .value("SINGLE", SINGLE);
  // SystemDescription: bound once, by bind_plant
  py::class_<NativeController>(m, "Controller", "One control tick of a composed controller")
      .def(py::init<const SystemDescription&, MotionKind, bool, double, const py::dict&>(),
           py::arg("system"), py::arg("kind"), py::arg("rotor_feedback"), py::arg("period"),
           py::arg("motion"),
           "The motion stage `kind` on `system` with its NativeSpec arrays `motion`.")
      .def("set_torque", &NativeController::set_torque, py::arg("law"), py::arg("torque"),
           "Add the torque stage `law` with its NativeSpec arrays (a two-stage controller).")
      .def("set_polynomial", &NativeController::set_polynomial, py::arg("rows"),
           py::arg("start"), py::arg("goal"), py::arg("duration"),
           "Evaluate a Polynomial reference q_d^1(t) in the kernel.")
      .def("set_spline", &NativeController::set_spline, py::arg("breaks"), py::arg("taylor"),
           py::arg("first"), py::arg("last"), py::arg("t0"), py::arg("t1"),
           "Evaluate a Spline reference q_d^1(t) in the kernel (Spline.pieces()).")
      .def("jacobian", &NativeController::jacobian, "J_c (kappa, n) of the last step.")
      .def("layout", &NativeController::layout, "Offsets of the entries of step's output.")
      .def_property_readonly("n", &NativeController::n, "Number of joints n.")
      .def_property_readonly("kappa", &NativeController::kappa, "Constraint rows kappa.")
      .def_property_readonly("parameters", &NativeController::parameters,
                             "Size r of the parameter estimate (0 if not adaptive).")
      .def("step", &NativeController::step, py::arg("measurement"), py::arg("reference"),
           py::arg("lam_d"), py::arg("z"), py::arg("P_hat"), py::arg("tau_sd_prev"),
           py::arg("tau_sd_dot_prev"),
           "One tick from the given state: the flat output of layout(), or None if "
           "dPsi/dq^2 is singular.");
}
