// flexjoint._native_sensors: the sensor pipeline (sensors.hpp) for Python. No Pinocchio headers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "sensors.hpp"

namespace py = pybind11;
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

PYBIND11_MODULE(_native_sensors, m) {
  m.doc() = "flexjoint sensor pipeline (flexjoint/sensors/pipeline.py mirrored in C++)";
  m.def("normal", &fj_sensors::normal, py::arg("seed"), py::arg("tick"), py::arg("lane"),
        "The standard normal sample of (seed, tick, lane).");
  m.def("splitmix", &fj_sensors::splitmix, py::arg("x"), "One splitmix64 step.");
  py::class_<fj_sensors::Pipeline>(m, "Pipeline")
      .def(py::init<std::uint64_t, double, std::vector<double>, std::vector<double>,
                    std::vector<double>, std::vector<double>, std::vector<std::int64_t>,
                    std::vector<std::int64_t>, std::vector<double>>(),
           py::arg("seed"), py::arg("period"), py::arg("noise"), py::arg("bias"), py::arg("step"),
           py::arg("pole"), py::arg("delay"), py::arg("source"), py::arg("rate_pole"))
      .def("reset", &fj_sensors::Pipeline::reset)
      .def("state", &fj_sensors::Pipeline::state,
           "The run state (filters, delay ring, previous readings, rates) as one array.")
      .def("set_state", &fj_sensors::Pipeline::set_state, py::arg("state"),
           "Carry on from a state() (of this pipeline's lanes).")
      .def_property_readonly("size", &fj_sensors::Pipeline::size)
      .def(
          "step",
          [](fj_sensors::Pipeline& self, std::int64_t tick, const py::handle& z) {
            const auto L = static_cast<py::ssize_t>(self.size());
            Doubles in = Doubles::ensure(z);
            if (!in || in.size() != L)
              throw std::invalid_argument("sensor pipeline: z must have " + std::to_string(L) +
                                          " float entries");
            if (tick < 0) throw std::invalid_argument("sensor pipeline: tick must be >= 0");
            Doubles out(L);
            self.step(tick, in.data(), out.mutable_data());
            return out;
          },
          py::arg("tick"), py::arg("z"))
      .def(
          "step_into",
          [](fj_sensors::Pipeline& self, std::int64_t tick, const Doubles& x, const Doubles& tau_s,
             const Doubles& dtau_s, const Doubles& lam, const Doubles& dlam,
             py::array_t<double, py::array::c_style> out) {
            // z = (x[:2n], tau_s, tau_s', lambda, lambda', x[2n:]) assembled here, y into `out`
            const auto n = tau_s.size(), k = lam.size();
            const auto L = static_cast<py::ssize_t>(self.size());
            if (x.size() != 4 * n || dtau_s.size() != n || dlam.size() != k ||
                6 * n + 2 * k != L || out.size() != L)
              throw std::invalid_argument("sensor pipeline: the signals do not fit its " +
                                          std::to_string(L) + " lanes");
            if (tick < 0) throw std::invalid_argument("sensor pipeline: tick must be >= 0");
            std::vector<double>& z = self.scratch();
            fj_sensors::assemble_truth(n, k, x.data(), tau_s.data(), dtau_s.data(), lam.data(),
                                       dlam.data(), z.data());
            self.step(tick, z.data(), out.mutable_data());
          },
          py::arg("tick"), py::arg("x"), py::arg("tau_s"), py::arg("dtau_s"), py::arg("lam"),
          py::arg("dlam"), py::arg("out"));
}
