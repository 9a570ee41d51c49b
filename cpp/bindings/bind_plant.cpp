// flexjoint._native_kernels: the system, its description and the plant (plant.hpp),
// one translation unit of the module (kernels.cpp) compiled beside the others. The
// Pinocchio instances it calls are compiled once, in cpp/src/pinocchio_instances.cpp
// (declared extern in cpp/include/flexjoint/pinocchio_instances.hpp).
#include "plant.hpp"
#include "bind_system.hpp"
#include "kernels.hpp"

// The bindings of plant.hpp.
void fj_bind::bind_plant(py::module_& m) {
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
      .def("rk4", &NativePlant::rk4, py::arg("x").noconvert(), py::arg("u"), py::arg("h"),
           py::arg("steps"), "RK4 steps of (1)-(3) with u held; x advances in place.")
      .def("erk", &NativePlant::erk, py::arg("x").noconvert(), py::arg("u"), py::arg("h"),
           py::arg("steps"), py::arg("A"), py::arg("B"),
           "Explicit Runge-Kutta steps (tableau A, weights B) with u held; x advances in place.")
      .def("dopri5", &NativePlant::dopri5, py::arg("x").noconvert(), py::arg("u"), py::arg("T"),
           py::arg("A"), py::arg("B"), py::arg("E"), py::arg("rtol"), py::arg("atol"),
           py::arg("max_steps"), "Dormand-Prince 5(4) over T with u held; x advances in place.")
      .def("constraint_force", &NativePlant::constraint_force, py::arg("x"), py::arg("u"),
           "eq. (8): lambda (kappa,) at state x and input u (n,).")
      .def("measure", &NativePlant::measure, py::arg("x"), py::arg("u"), py::arg("fd_step"),
           "A1 measurements (tau_s, tau_s', lambda, lambda') and Psi, stacked.")
      .def(
          "psi",
          [](NativePlant& p, const CRef& q) {
            p.system().kinematics(Vec(q), nullptr);
            return p.system().psi;
          },
          py::arg("q"), "eq. (6): Psi(q) (kappa,).");
}
