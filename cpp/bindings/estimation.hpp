// The kernels' estimator (module flexjoint._native_kernels): the bindings of the Kalman
// filter of cpp/include/flexjoint/kalman.hpp (flexjoint.estimation.kalman builds it from
// the same gains and calls estimate once a tick; tests/test_estimation_native.py pins the
// two filters together).
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "kalman.hpp"
#include "py_arrays.hpp"

namespace py = pybind11;

namespace fj {

// KalmanCore for Python: the readings are copied into preallocated vectors.
class PyKalman {
 public:
  PyKalman(const SystemDescription& system, const py::dict& a)
      : core_(system, settings(a)),
        q_(core_.n()), dq_(core_.n()), ts_(core_.n()), dts_(core_.n()), lam_(core_.kappa()),
        x_(core_.state_size()), sent_((core_.delay() + 1) * core_.n()) {}

  // One tick: the estimate (q, q', tau_s, tau_s', lambda, lambda') and the next x in one
  // array (4 n + 2 kappa + state_size()), or None where dPsi/dq^2 is singular.
  py::object estimate(int tick, const py::handle& q, const py::handle& dq,
                      const py::handle& tau_s, const py::handle& dtau_s, const py::handle& lam,
                      const py::handle& x, const py::handle& sent) {
    if (tick < 0) throw std::invalid_argument("tick must be >= 0");
    read_vec(q, q_, "q");
    read_vec(dq, dq_, "dq");
    read_vec(tau_s, ts_, "tau_s");
    read_vec(dtau_s, dts_, "dtau_s");
    read_vec(lam, lam_, "lam");
    read_vec(x, x_, "x");
    read_vec(sent, sent_, "sent");
    const int n = core_.n(), k = core_.kappa();
    Array out(4 * n + 2 * k + core_.state_size());
    double* y = out.mutable_data();
    const KalmanReadings r{&q_, &dq_, &ts_, &dts_, &lam_};
    if (core_.estimate(tick, r, x_.data(), sent_.data(), y, y + 4 * n + 2 * k) != OK)
      return py::none();
    return std::move(out);
  }

  int n() const { return core_.n(); }
  int kappa() const { return core_.kappa(); }
  int state_size() const { return core_.state_size(); }
  int delay() const { return core_.delay(); }

 private:
  static KalmanSettings settings(const py::dict& a) {
    KalmanSettings s;
    s.K = named<Vec>(a, "K_s");
    s.Im = named<Vec>(a, "I_m");
    s.Bm = named<Vec>(a, "B_m");
    s.joint_gain = named<RowMat>(a, "joint_gain");
    s.force_gain = named<Vec>(a, "force_gain");
    s.size = named<int>(a, "size");
    s.delay = named<int>(a, "delay");
    s.period = named<double>(a, "period");
    read_link_friction(a, s);
    return s;
  }

  KalmanCore core_;
  Vec q_, dq_, ts_, dts_, lam_, x_, sent_;
};

// bind_kalman: the bindings of this header.
inline void bind_kalman(py::module_& m) {
  py::class_<PyKalman>(m, "KalmanFilter", "The model-based estimator (kalman.hpp)")
      .def(py::init<const SystemDescription&, const py::dict&>(), py::arg("system"),
           py::arg("arrays"),
           "The filter on the model `system` with its drives, gains, size, delay and period.")
      .def("estimate", &PyKalman::estimate, py::arg("tick"), py::arg("q"), py::arg("dq"),
           py::arg("tau_s"), py::arg("dtau_s"), py::arg("lam"), py::arg("x"), py::arg("sent"),
           "One tick: the estimate and the next x in one array, or None if singular.")
      .def_property_readonly("n", &PyKalman::n, "Number of joints n.")
      .def_property_readonly("kappa", &PyKalman::kappa, "Constraint rows kappa.")
      .def_property_readonly("state_size", &PyKalman::state_size, "Entries of x.")
      .def_property_readonly("delay", &PyKalman::delay, "D [ticks].");
}

}  // namespace fj
