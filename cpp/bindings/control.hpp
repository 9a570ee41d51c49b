// The kernels' controller for Python (module flexjoint._native_kernels, kernels.cpp): the
// core's controller tick (cpp/include/flexjoint/controller.hpp) behind pybind11. The
// Python step stays the reference (tests/test_native_control.py pins the two together).
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "controller.hpp"
#include "py_arrays.hpp"

namespace py = pybind11;
using namespace fj;

// The compiled controller for Python (flexjoint.controllers.native_step): fj::Controller
// (cpp/include/flexjoint/controller.hpp) built from the stages' NativeSpec arrays (a dict),
// and one tick read from a Python Measurement and ControllerState fields.
class NativeController : public Controller {
 public:
  NativeController(const SystemDescription& system, MotionKind kind, bool rotor_feedback,
                   double period, const py::dict& motion)
      : Controller(system, kind, rotor_feedback, period, motion_arrays(motion, kind)) {
    for (Vec* v : {&in_q_, &in_dq_, &in_ts_, &in_dts_}) v->resize(n_);
    for (Vec* v : {&in_lam_, &in_lamd_, &in_dlam_}) v->resize(k_);
    q_names_ = {py::str(rotor_ ? "qm" : "q"), py::str(rotor_ ? "dqm" : "dq"), py::str("tau_s"),
                py::str("dtau_s"), py::str("lam"), py::str("t"), py::str("dlam")};
  }

  // Controller::set_torque from the torque stage's NativeSpec arrays (a dict).
  void set_torque_arrays(TorqueLaw law, const py::dict& torque) {
    TorqueArrays a;
    a.flexible = named<std::vector<int>>(torque, "flexible");
    a.B_m_rigid = named<Vec>(torque, "B_m_rigid");
    a.law.P_t = named<Vec>(torque, "P_t");
    a.law.K_tD = named<Vec>(torque, "K_tD");
    a.law.Lambda_t = named<Vec>(torque, "Lambda_t");
    if (law != PLAIN) {
      a.law.rho = named<Vec>(torque, "rho");
      a.law.epsilon = named<Vec>(torque, "epsilon");
    }
    set_torque(law, a);
    in_ts_.resize(nf_);
    in_dts_.resize(nf_);
  }

  // One tick for Python: m the Measurement; ref: reference.motion(t) (>= 3 rows of n1) or
  // None for the native reference; lam_d: reference.force(t); the state's z, P_hat (None
  // if not adaptive), tau_sd_prev, tau_sd_dot_prev (None before the first difference).
  // Returns the OUTPUT, EXTRAS and next MEMORY blocks one after the other (one array), or
  // None if dPsi/dq^2 is singular.
  // With model derivatives, `jets` holds lambda_d at t + s_1 and t + s_2 (jet_offset) and,
  // where the reference is evaluated in Python, reference.motion(t + s_j) too:
  // (lam_d_1, lam_d_2, ref_1 or None, ref_2 or None); else None.
  py::object step(const py::handle& m, const py::handle& ref, const py::handle& lam_d,
                  const py::handle& z, const py::handle& P, const py::handle& tau_sd_prev,
                  const py::handle& tau_sd_dot_prev, const py::handle& jets) {
    if (!has_layouts_) throw std::invalid_argument("step needs set_layouts(...) first");
    const StepFields& f = sf_;
    read_vec(m.attr(q_names_[0]), in_q_, "q");
    read_vec(m.attr(q_names_[1]), in_dq_, "dq");
    read_vec(m.attr(q_names_[4]), in_lam_, "lam");
    read_vec(lam_d, in_lamd_, "lam_d");
    memory_.setZero(f.memory);
    read_vec(z, z_, "z");
    memory_.segment(f.mz.start, k_) = z_;
    if (kind_ == ADAPTIVE) {
      read_vec(P, P_, "P_hat");
      memory_.segment(f.mP.start, r_par_) = P_;
    }
    TickInput in{m.attr(q_names_[5]).cast<double>(), &in_q_, &in_dq_, &in_lam_, &in_lamd_,
                 &in_ts_, &in_dts_, !ref.is_none()};
    if (in.reference_given) read_reference(ref, n1_, ref0_, ref1_, ref2_);
    if (deriv_ != DIFFERENCE) {
      if (jets.is_none()) throw std::invalid_argument("model derivatives need the jets' inputs");
      const py::tuple j = jets.cast<py::tuple>();
      if (j.size() != 4)
        throw std::invalid_argument("jets must be (lam_d_1, lam_d_2, ref_1, ref_2)");
      for (int i = 0; i < 2; ++i) {
        read_vec(j[i], jet_lamd_[i], "jet lam_d");
        if (in.reference_given) {
          if (j[2 + i].is_none()) throw std::invalid_argument("the jets need the reference rows");
          read_reference(j[2 + i], n1_, jet_ref_[i][0], jet_ref_[i][1], jet_ref_[i][2]);
        }
      }
      read_vec(m.attr(q_names_[6]), in_dlam_, "dlam");
      in.dlam = &in_dlam_;
    }
    const bool two = two_stage();
    const bool has_prev = two && !tau_sd_prev.is_none();
    if (two) {
      read_vec(m.attr(q_names_[2]), in_ts_, "tau_s");
      read_vec(m.attr(q_names_[3]), in_dts_, "dtau_s");
      if (has_prev) {
        read_vec(tau_sd_prev, prev_tau_, "tau_sd_prev");
        read_vec(tau_sd_dot_prev, prev_d1_, "tau_sd_dot_prev");
        memory_.segment(f.mprev.start, n_) = prev_tau_;
        memory_.segment(f.mprev_d1.start, n_) = prev_d1_;
      }
    }
    Array result(f.output + f.extras + f.memory);
    double* y = result.mutable_data();
    std::fill(y, y + result.size(), 0.0);
    if (tick(in, memory_.data(), has_prev, {y, y + f.output, y + f.output + f.extras}) != OK)
      return py::none();
    return std::move(result);
  }

 private:
  // MotionArrays from a motion stage's NativeSpec arrays (the keys its kind needs).
  static MotionArrays motion_arrays(const py::dict& motion, MotionKind kind) {
    MotionArrays a;
    a.K_lD = named<Vec>(motion, "K_lD");
    a.Lambda_l = named<Vec>(motion, "Lambda_l");
    a.k_I = named<Vec>(motion, "k_I");
    if (kind == RIGID) {
      a.I_m = named<Vec>(motion, "I_m");
      a.B_m = named<Vec>(motion, "B_m");
    }
    if (kind == ADAPTIVE) {
      a.P0 = named<Vec>(motion, "P0");
      a.gamma_inv = named<Vec>(motion, "gamma_inv");
      a.independent = named<std::vector<int>>(motion, "independent");
      a.dependent = named<std::vector<int>>(motion, "dependent");
      a.beta = named<RowMat>(motion, "beta");
    }
    read_link_friction(motion, a);
    return a;
  }

  std::vector<py::str> q_names_;
  Vec in_q_, in_dq_, in_lam_, in_lamd_, in_ts_, in_dts_, in_dlam_, memory_;  // step's inputs
};

// bind_native_controller: the bindings of control.hpp.
inline void bind_native_controller(py::module_& m) {
  py::enum_<MotionKind>(m, "MotionKind", "Motion stages of the kernel (NativeSpec.kind)")
      .value("KNOWN", KNOWN)
      .value("RIGID", RIGID)
      .value("ADAPTIVE", ADAPTIVE);
  py::enum_<TorqueLaw>(m, "TorqueLaw", "Torque laws of the kernel (NativeSpec.kind)")
      .value("NO_TORQUE", NO_TORQUE)
      .value("PLAIN", PLAIN)
      .value("PER_PARAMETER", PER_PARAMETER)
      .value("SINGLE", SINGLE);
  py::enum_<Derivatives>(m, "Derivatives", "Sources of tau_sd', tau_sd'' (derivatives=)")
      .value("DIFFERENCE", DIFFERENCE)
      .value("MODEL", MODEL)
      .value("MODEL_BACKWARD", MODEL_BACKWARD);
  // SystemDescription: bound once, by bind_plant
  py::class_<NativeController>(m, "Controller", "One control tick of a composed controller")
      .def(py::init<const SystemDescription&, MotionKind, bool, double, const py::dict&>(),
           py::arg("system"), py::arg("kind"), py::arg("rotor_feedback"), py::arg("period"),
           py::arg("motion"),
           "The motion stage `kind` on `system` with its NativeSpec arrays `motion`.")
      .def("set_torque", &NativeController::set_torque_arrays, py::arg("law"), py::arg("torque"),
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
      .def("set_derivatives", &NativeController::set_derivatives, py::arg("mode"),
           py::arg("jet_step"),
           "tau_sd', tau_sd'' by differences or through the model (with jet step h [s]).")
      .def("jet_offset", &NativeController::jet_offset, py::arg("j"),
           "The time offset s_j [s] of jet j (0 or 1) of the model derivatives.")
      .def("step", &NativeController::step, py::arg("measurement"), py::arg("reference"),
           py::arg("lam_d"), py::arg("z"), py::arg("P_hat"), py::arg("tau_sd_prev"),
           py::arg("tau_sd_dot_prev"), py::arg("jets") = py::none(),
           "One tick from the given state: its OUTPUT, EXTRAS and next MEMORY blocks in one "
           "array, or None if dPsi/dq^2 is singular.");
}
