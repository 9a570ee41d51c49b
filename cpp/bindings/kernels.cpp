// flexjoint._native_kernels: the compiled plant (plant.hpp), controller step (control.hpp)
// and whole-run loop (run.hpp) in one module and one translation unit. They share the
// Pinocchio instances of system.hpp, so one unit compiles in about the time of one of
// them (three modules compiled the same templates three times: docs/architecture.md).
#include "run.hpp"
#include "bind_layout.hpp"
#include "bind_system.hpp"

namespace {

// The bindings of plant.hpp.
void bind_plant(py::module_& m) {
  py::enum_<JointKind>(m, "JointKind", "Joint kinds of the native link model (system.hpp)")
      .value("RX", RX)
      .value("RY", RY)
      .value("RZ", RZ)
      .value("RU", RU)
      .value("PX", PX)
      .value("PY", PY)
      .value("PZ", PZ)
      .value("PU", PU);
  py::enum_<Status>(m, "Status", "Results of the partition and sigma kernels (system.hpp)")
      .value("OK", OK)
      .value("SINGULAR", SINGULAR)
      .value("UNREACHABLE", UNREACHABLE);
  bind_system_description(m);
  bind_layouts(m);
  py::class_<System>(m, "System", "Constraint kinematics (5)-(11) and sigma (10) of a system")
      .def(py::init(&make_system), py::arg("description"),
           "The native model of a SystemDescription.")
      .def_property_readonly("n", &System::n, "Number of joints n.")
      .def_property_readonly("kappa", &System::kappa, "Number of constraint rows kappa.")
      .def(
          "kinematics",
          [](System& s, const CRef& q, const CRef& v) {
            const Vec qv(q), vv(v);
            s.kinematics(qv, &vv);
            return py::make_tuple(s.psi, s.J, s.Jdot);
          },
          py::arg("q"), py::arg("v"), "eqs. (6)-(7): (Psi, J_c, J_c') at (q, q').")
      .def(
          "reduced_kinematics",
          [](System& s, const CRef& q, const CRef& v) {
            const int status = s.reduced_kinematics(Vec(q), Vec(v));
            return py::make_tuple(status, s.J, s.Jdot, s.L, s.Ld);
          },
          py::arg("q"), py::arg("v"), "eqs. (7), (11): (Status, J_c, J_c', L, L').")
      .def(
          "psi",
          [](System& s, const CRef& q) {
            s.kinematics(Vec(q), nullptr);
            return s.psi;
          },
          py::arg("q"), "eq. (6): Psi(q) (kappa,).")
      .def(
          "sigma_path",
          [](System& s, const RowMat& Q1, const CRef& guess, double tol,
             int max_iter) -> py::tuple {
            // eq. (10) along rows of Q1, each warm-started from the previous q2
            // (ConstrainedReference.full_configurations)
            RowMat Q2(Q1.rows(), s.kappa());
            Vec q2(guess);
            double residual = 0.0;
            int nudges = 0;
            for (Eigen::Index i = 0; i < Q1.rows(); ++i) {
              const Vec q1 = Q1.row(i).transpose();
              const int status = s.sigma(q1, q2, tol, max_iter, residual, nudges);
              if (status != OK)
                return py::make_tuple(status, Q2, static_cast<int>(i), residual, nudges);
              Q2.row(i) = q2.transpose();
            }
            return py::make_tuple(static_cast<int>(OK), Q2, static_cast<int>(Q1.rows()),
                                  residual, nudges);
          },
          py::arg("Q1"), py::arg("guess"), py::arg("tol"), py::arg("max_iter"),
          "eq. (10) along the rows of Q1: (Status, Q2, rows done, |Psi|, nudges).")
      .def(
          "sigma",
          [](System& s, const CRef& q1, const CRef& guess, double tol, int max_iter) {
            Vec q2(guess);
            double residual;
            int nudges;
            const int status = s.sigma(Vec(q1), q2, tol, max_iter, residual, nudges);
            return py::make_tuple(status, q2, residual, nudges);
          },
          py::arg("q1"), py::arg("guess"), py::arg("tol"), py::arg("max_iter"),
          "eq. (10): q2 = sigma(q1) by Newton's method: (Status, q2, |Psi|, nudges).");
  py::class_<NativePlant>(m, "Plant", "The plant (1)-(3) under the constraint (4)")
      .def(py::init([](System& s, const Vec& K, const Vec& Bm, const Vec& Im, double rate,
                       std::vector<int> flexible) {
             return NativePlant(s, K, Bm, Im, rate, std::move(flexible));
           }),
           py::arg("system"), py::arg("stiffness"), py::arg("damping"), py::arg("inertia"),
           py::arg("rate"), py::arg("flexible"),
           "Drives K (n_f,), B_m, I_m (n,), the Baumgarte rate w [1/s] of the constraint rows "
           "and the indices of the n_f flexible joints.")
      .def("set_link_friction", &NativePlant::set_link_friction, py::arg("damping"),
           py::arg("coulomb"), py::arg("width"),
           "Link friction d q' + f_c tanh(q'/w) (n,), (n,), w [rad/s] (URDF <dynamics>).")
      .def("set_motor_friction", &NativePlant::set_motor_friction, py::arg("coulomb"),
           py::arg("static_level"), py::arg("stribeck_velocity"), py::arg("width"),
           "Motor Coulomb + Stribeck friction F_c, F_s, v_s, w (n,) of the rotor equation.")
      .def("set_torque_limit", &NativePlant::set_torque_limit, py::arg("limit"),
           "Motor torque limits (n,) [N m] (inf: none): the plant applies clip(u).")
      .def("derivative", &NativePlant::derivative, py::arg("x"), py::arg("u"),
           "eqs. (1)-(3): x' (2 n + 2 n_f,) at state x and input u (n,).")
      .def("constraint_force", &NativePlant::constraint_force, py::arg("x"), py::arg("u"),
           "eq. (8): lambda (kappa,) at state x and input u (n,).")
      .def("set_layout", &NativePlant::set_layout, py::arg("measurement"),
           "The layout of measure()'s output (flexjoint.native.schema.MEASUREMENT).")
      .def("measure", &NativePlant::measure, py::arg("x"), py::arg("u"), py::arg("fd_step"),
           "A1 measurements (tau_s, tau_s', lambda, lambda') and Psi in the set layout.")
      .def(
          "advance",
          [](NativePlant& p, Eigen::Ref<Vec> x, const CRef& u, const IntegratorSettings& s) {
            return static_cast<int>(p.advance(x, u, s));
          },
          py::arg("x").noconvert(), py::arg("u"), py::arg("settings"),
          "One interval with u held by the integrator of `settings`; x advances in place. "
          "0: done, 1: the state is not finite, 2: dopri5 hit its step limit.")
      .def(
          "psi",
          [](NativePlant& p, const CRef& q) {
            p.system().kinematics(Vec(q), nullptr);
            return p.system().psi;
          },
          py::arg("q"), "eq. (6): Psi(q) (kappa,).");
}

// The bindings of control.hpp.
void bind_control(py::module_& m) {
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
      .def("set_layouts", &NativeController::set_layouts, py::arg("output"), py::arg("extras"),
           py::arg("memory"),
           "The layouts of a tick's OUTPUT, EXTRAS and MEMORY (flexjoint.native.schema).")
      .def_property_readonly("robust_terms", &NativeController::robust_terms,
                             "Entries of the robust term delta_u (0: none).")
      .def_property_readonly("n", &NativeController::n, "Number of joints n.")
      .def_property_readonly("kappa", &NativeController::kappa, "Constraint rows kappa.")
      .def_property_readonly("parameters", &NativeController::parameters,
                             "Size r of the parameter estimate (0 if not adaptive).")
      .def("step", &NativeController::step, py::arg("measurement"), py::arg("reference"),
           py::arg("lam_d"), py::arg("z"), py::arg("P_hat"), py::arg("tau_sd_prev"),
           py::arg("tau_sd_dot_prev"),
           "One tick from the given state: its OUTPUT, EXTRAS and next MEMORY blocks in one "
           "array, or None if dPsi/dq^2 is singular.");
}

// The bindings of run.hpp.
void bind_run(py::module_& m) {
  py::class_<RunSettings>(m, "RunSettings", "The settings of a run (run.hpp), by name")
      .def(py::init<>())
      .def_readwrite("period", &RunSettings::period)
      .def_readwrite("integrator", &RunSettings::integrator)
      .def_readwrite("rotor", &RunSettings::rotor)
      .def_readwrite("limits", &RunSettings::limits)
      .def_readwrite("lam_d", &RunSettings::lam_d)
      .def_readwrite("lam_profile", &RunSettings::lam_profile)
      .def_readwrite("u_const", &RunSettings::u_const)
      .def_readwrite("check_every", &RunSettings::check_every);
  py::class_<RunLayouts>(m, "RunLayouts", "The layouts a run reads and writes, by name")
      .def(py::init<>())
      .def_readwrite("row", &RunLayouts::row)
      .def_readwrite("extras", &RunLayouts::extras)
      .def_readwrite("memory", &RunLayouts::memory)
      .def_readwrite("counters", &RunLayouts::counters)
      .def_readwrite("lanes", &RunLayouts::lanes);
  py::class_<SensorSettings>(m, "SensorSettings", "A run's sensor lanes (Lanes.arrays), by name")
      .def(py::init<>())
      .def_readwrite("seed", &SensorSettings::seed)
      .def_readwrite("noise", &SensorSettings::noise)
      .def_readwrite("bias", &SensorSettings::bias)
      .def_readwrite("step", &SensorSettings::step)
      .def_readwrite("pole", &SensorSettings::pole)
      .def_readwrite("delay", &SensorSettings::delay)
      .def_readwrite("source", &SensorSettings::source)
      .def_readwrite("rate_pole", &SensorSettings::rate_pole)
      .def_readwrite("fd_step", &SensorSettings::fd_step);
  py::class_<NativeRun>(m, "Run", "The closed loop of simulate over many ticks")
      .def(py::init<RunSettings, RunLayouts>(), py::arg("settings"), py::arg("layouts"),
           "A run with these settings over arrays of these layouts.")
      .def("set_sensors", &NativeRun::set_sensors, py::arg("sensors"),
           "Feed the controller the readings of this sensor pipeline (flexjoint.sensors.lanes).")
      .def("sensor_state", &NativeRun::sensor_state,
           "The sensor pipeline's run state (empty without sensors).")
      .def(
          "run",
          [](NativeRun& r, NativePlant& plant, NativeController* ctrl, const py::dict& arrays,
             int start, int N, const py::object& callback) {
            RunArrays a{vector_of(arrays, "x"),         vector_of(arrays, "u"),
                        vector_of(arrays, "memory"),    counters_of(arrays, "counters"),
                        table_of(arrays, "table"),      table_of(arrays, "tau_sd"),
                        table_of(arrays, "lam_des"),    table_of(arrays, "q_des"),
                        table_of(arrays, "extras"),     table_of(arrays, "readings")};
            py::gil_scoped_release release;  // pure C++ between two checks
            r.run(plant, ctrl, a, start, N, [&callback](double t) {
              py::gil_scoped_acquire acquire;
              if (!callback.is_none()) callback(t);
              if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            });
          },
          py::arg("plant"), py::arg("controller"), py::arg("arrays"), py::arg("start"),
          py::arg("N"), py::arg("callback"),
          "Ticks start .. N - 1 into the named arrays (x, u, memory, counters, table, tau_sd, "
          "lam_des, q_des, extras, readings).");
  m.attr("COMPLETED") = static_cast<int>(RUN_COMPLETED);
  m.attr("SINGULAR") = static_cast<int>(RUN_SINGULAR);
  m.attr("DIVERGED") = static_cast<int>(RUN_DIVERGED);
  m.attr("NONFINITE") = static_cast<int>(RUN_NONFINITE);
  m.attr("DOPRI5") = static_cast<int>(RUN_DOPRI5);
}

}  // namespace

PYBIND11_MODULE(_native_kernels, m) {
  m.doc() =
      "flexjoint's compiled kernels: the plant and constraint kinematics (flexjoint.native), "
      "the controller step (flexjoint.controllers.native_step) and the whole-run loop "
      "(flexjoint.loop.native_loop)";
  bind_plant(m);
  bind_control(m);
  bind_run(m);
}
