// The whole closed-loop run of flexjoint/loop/simulation.py `simulate` in C++
// (flexjoint/loop/native_loop.py drives it): at each control tick the A1 measurements of the
// plant (Plant.measure), one controller tick (NativeController::tick, with the reference
// q_d^1(t) the kernel evaluates and lambda_d), the logged row and its divergence bounds,
// then the plant integrated over the period with u held (zero-order hold, NativePlant::advance).
// Every packed array is read and written through the named layouts of
// flexjoint/native/schema.py (layout.hpp). The Python loop stays the reference:
// tests/test_native_loop.py pins the two together.
#pragma once
#include "bind_layout.hpp"
#include "control.hpp"
#include "plant.hpp"
#include "sensors.hpp"

#include <cstdint>
#include <memory>

// What stopped a run (flexjoint/loop/native_loop.py reads the same numbers).
enum RunStatus {
  RUN_COMPLETED = 0,  // all ticks done
  RUN_SINGULAR = 1,   // dPsi/dq^2 singular at tick `done`: Python runs the rest
  RUN_DIVERGED = 2,   // the row of tick `done` broke its bounds (row written)
  RUN_NONFINITE = 3,  // the state after the advance of tick `done - 1` is not finite
  RUN_DOPRI5 = 4,     // dopri5 hit its step limit in the advance of tick `done - 1`
};

// The settings of a run: period T [s], the integrator between ticks, rotor (the controller
// reads q_m, q_m'), limits (row width,): the bound of each entry of a logged row; lam_d
// (kappa,) constant, or with lam_profile lambda_d(t_i) read from row i of lam_des; u_const
// (n,): the input of a ConstantTorque (a run without a controller); check_every: ticks
// between signal checks (and calls of the progress callback).
struct RunSettings {
  double period = 1e-3;
  IntegratorSettings integrator;
  bool rotor = false;
  Vec limits, lam_d;
  bool lam_profile = false;
  Vec u_const;
  int check_every = 200;
};

// The layouts a run reads and writes (flexjoint.native.schema ROW, EXTRAS, MEMORY,
// COUNTERS and, with sensors, SENSOR_LANES).
struct RunLayouts {
  Layout row, extras, memory, counters, lanes;
};

// The sensors' lanes (flexjoint.sensors.lanes.Lanes.arrays) and the step [s] of the central
// difference that gives lambda'.
struct SensorSettings {
  std::uint64_t seed = 0;
  std::vector<double> noise, bias, step, pole;
  std::vector<std::int64_t> delay, source;
  std::vector<double> rate_pole;
  double fd_step = 1e-6;
};

// simulate's arrays, by name (native_loop.py hands them over; the binding checks them):
// the state x (2 n + 2 n_f,) and held input u (n,) (both advance in place), the controller
// memory (MEMORY), the counters (COUNTERS, int64), and the tables of N rows: table (ROW),
// tau_sd (n), lam_des (>= kappa), q_des (n), extras (>= EXTRAS, at least one column),
// readings (SENSOR_LANES, with sensors).
struct RunArrays {
  Eigen::Map<Vec> x, u, memory;
  Eigen::Map<Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> counters;
  Eigen::Map<RowMat> table, tau_sd, lam_des, q_des, extras, readings;
};

class NativeRun {
 public:
  NativeRun(RunSettings settings, RunLayouts layouts)
      : s_(std::move(settings)), layouts_(std::move(layouts)) {
    if (s_.check_every < 1) s_.check_every = 1;
    counted_ = CounterFields::of(layouts_.counters);
  }

  // Sensors (flexjoint.sensors, docs/sensors.md): from now on the controller gets the readings
  // of this pipeline (period T) instead of the truth, and run() writes them into its
  // `readings` table; lambda' joins the truth the sensors read.
  void set_sensors(SensorSettings s) {
    sensors_ = std::make_unique<fj_sensors::Pipeline>(
        s.seed, s_.period, std::move(s.noise), std::move(s.bias), std::move(s.step),
        std::move(s.pole), std::move(s.delay), std::move(s.source), std::move(s.rate_pole));
    fd_step_ = s.fd_step;
    truth_.assign(sensors_->size(), 0.0);
  }

  // The sensor pipeline's run state (fj_sensors::Pipeline::state), for a run Python goes on
  // with; empty without sensors.
  std::vector<double> sensor_state() const {
    return sensors_ ? sensors_->state() : std::vector<double>();
  }

  // Ticks start .. N - 1 into `a` (see RunArrays); controller nullptr: the constant input
  // u_const, whose q_des is the measured q (ConstantTorque.step). check(t) every
  // check_every ticks, with the arrays and counters up to date (it may throw: Ctrl-C).
  template <typename Check>
  void run(NativePlant& plant, NativeController* ctrl, RunArrays& a, int start, int N,
           const Check& check) {
    prepare(plant, ctrl, a, N);
    TickState st{Vec(a.x), Vec(a.u), Vec(a.memory), a.counters[counted_.has_differences] != 0};
    const auto save = [&](int done, int status) {
      a.x = st.x;
      a.u = st.u;
      a.memory = st.memory;
      a.counters[counted_.done] = done;
      a.counters[counted_.has_differences] = st.has_prev ? 1 : 0;
      a.counters[counted_.status] = status;
    };
    int i = start;
    while (i < N) {
      const int stop = std::min(N, i + s_.check_every);
      int status = RUN_COMPLETED, done = i;
      status = ticks(plant, ctrl, a, st, {i, stop, N}, done);
      i = status == RUN_COMPLETED ? stop : done;
      save(status == RUN_COMPLETED ? i : done, status);
      if (status != RUN_COMPLETED) return;
      check(static_cast<double>(i - 1) * s_.period);
    }
  }

 private:
  struct TickState {
    Vec x, u, memory;
    bool has_prev;
  };
  struct Span {
    int from, to, N;
  };

  // The layouts resolved for this plant and controller, and the arrays' shapes checked.
  void prepare(NativePlant& plant, NativeController* ctrl, RunArrays& a, int N) {
    const int n = plant.n(), k = plant.kappa(), nf = plant.n_flexible();
    const Dims d{n, n, k, ctrl ? ctrl->parameters() : 0, ctrl ? ctrl->robust_terms() : 0,
                 ctrl && ctrl->two_stage()};
    if (ctrl == nullptr) {
      if (s_.u_const.size() != n || a.q_des.cols() != n || a.q_des.rows() < N)
        throw std::invalid_argument("the constant input does not fit the plant");
    } else if (ctrl->n() != n || ctrl->kappa() != k) {
      throw std::invalid_argument("the controller does not fit the plant");
    } else if (!ctrl->evaluates_reference()) {
      throw std::invalid_argument("the controller's reference is not evaluated natively");
    }
    if (s_.rotor && nf != n) throw std::invalid_argument("rotor feedback needs every joint flexible");
    row_ = RowFields::of(layouts_.row, d);
    const Layout& mem = layouts_.memory;
    if (sensors_) {
      lanes_ = LaneFields::of(layouts_.lanes, d);
      if (nf != n || ctrl == nullptr || static_cast<int>(sensors_->size()) != lanes_.width ||
          a.readings.cols() != lanes_.width || a.readings.rows() < N)
        throw std::invalid_argument(
            "the sensors need every joint flexible, a controller, and readings (N, lanes)");
    }
    const int ne = ctrl ? ctrl->fields().extras : 0;
    if (ctrl) out_.setZero(ctrl->fields().output);
    const auto fits = [](bool ok, const char* what) {
      if (!ok) throw std::invalid_argument(std::string("the run's ") + what + " does not fit");
    };
    fits(a.x.size() == plant.size() && a.u.size() == n, "state x or input u");
    fits(a.memory.size() == mem.width() && a.counters.size() == counted_.width,
         "controller memory or counters");
    fits(a.table.cols() == row_.width && s_.limits.size() == row_.width && a.table.rows() >= N,
         "table");
    fits(a.tau_sd.cols() == n && a.tau_sd.rows() >= N, "tau_sd");
    fits(a.lam_des.cols() >= k && a.lam_des.rows() >= N && s_.lam_d.size() == k, "lam_des");
    fits(a.extras.cols() >= ne && a.extras.rows() >= N, "extras");
  }

  // Ticks span.from .. span.to - 1, without Python (the GIL may be released around it).
  int ticks(NativePlant& plant, NativeController* ctrl, RunArrays& a, TickState& st, Span span,
            int& done) {
    for (int i = span.from; i < span.to; ++i) {
      const int status = tick(plant, ctrl, a, st, {i, i + 1, span.N}, done);
      if (status != RUN_COMPLETED) return status;
    }
    return RUN_COMPLETED;
  }

  // Tick span.from: measure, control, log, bound check, advance (the body of PythonLoop.run).
  int tick(NativePlant& plant, NativeController* ctrl, RunArrays& a, TickState& st, Span span,
           int& done) {
    const int i = span.from, n = plant.n(), k = plant.kappa();
    const double t = static_cast<double>(i) * s_.period;
    Vec& x = st.x;
    Vec& u = st.u;
    // The A1 measurements the controllers read (Plant.measure): tau_s = K (q_m - q) of (3),
    // tau_s' = K (q_m' - q'), lambda of (8) at x and Psi of (6), from one solve. lambda', a
    // central difference of two more solves, only with sensors (they read and log it; no
    // controller of this loop does).
    Vec lam, dlam, psi, tau_s, dtau_s;
    if (sensors_) {
      lam = plant.constraint_force(x, u);
      psi = k ? plant.system().psi : Vec(0);
      const Vec xd = plant.derivative(x, u);
      const Vec lp = plant.constraint_force(x + fd_step_ * xd, u);
      const Vec lm = plant.constraint_force(x - fd_step_ * xd, u);
      dlam = k ? Vec((lp - lm) / (2 * fd_step_)) : Vec(0);
    } else {
      lam = plant.constraint_force(x, u);
      psi = k ? plant.system().psi : Vec(0);
    }
    plant.spring_torques(x, tau_s, dtau_s);  // on the n_f flexible joints
    if (s_.lam_profile)  // lambda_d(t_i) of a force trajectory, evaluated by Python beforehand
      s_.lam_d = a.lam_des.row(i).head(k).transpose();
    else
      a.lam_des.row(i).head(k) = s_.lam_d.transpose();
    if (ctrl == nullptr) {  // ConstantTorque.step
      u = s_.u_const;
      a.tau_sd.row(i) = u.transpose();
      a.q_des.row(i) = x.segment(0, n).transpose();
    } else if (control(*ctrl, a, st, {t, i}, {&lam, &dlam, &tau_s, &dtau_s}) != OK) {
      done = i;
      return RUN_SINGULAR;
    }
    // the logged row (ROW) and its bounds (NaN fails too)
    plant.logged_state(x, u, tau_s, full_, tau_);
    auto row = a.table.row(i);
    const auto put = [&row](const Slice& at, const Vec& v, int from) {
      row.segment(at.start, at.size) = v.segment(from, at.size).transpose();
    };
    put(row_.q, full_, 0);
    put(row_.dq, full_, n);
    put(row_.qm, full_, 2 * n);
    put(row_.dqm, full_, 3 * n);
    put(row_.tau_s, tau_, 0);
    put(row_.lam, lam, 0);
    put(row_.u, u, 0);
    put(row_.psi, psi, 0);
    row[row_.drift.start] = k ? psi.cwiseAbs().maxCoeff() : 0.0;
    for (int j = 0; j < row.size(); ++j)
      if (!(std::abs(row[j]) <= s_.limits[j])) {
        done = i;
        return RUN_DIVERGED;
      }
    done = i + 1;
    if (i == span.N - 1) return RUN_COMPLETED;
    // zero-order hold: u held over the period (Plant.advance)
    const AdvanceStatus s = plant.advance(x, u, s_.integrator);
    if (s == ADVANCE_STEP_LIMIT) return RUN_DOPRI5;
    if (s != ADVANCED || !x.allFinite()) return RUN_NONFINITE;
    return RUN_COMPLETED;
  }

  struct Measured {
    const Vec *lam, *dlam, *tau_s, *dtau_s;
  };
  struct When {
    double t;
    int i;
  };

  // One controller tick at row `when.i`: what it reads (the truth, or the sensors' readings
  // of it; the log keeps the truth), its output u and tau_sd, extras row i and the next
  // memory (in place). SINGULAR where dPsi/dq^2 is.
  int control(NativeController& c, RunArrays& a, TickState& st, When when, Measured m) {
    const int n = c.n(), i = when.i;
    const Vec& x = st.x;
    Vec q = x.segment(s_.rotor ? 2 * n : 0, n), dq = x.segment(s_.rotor ? 3 * n : n, n);
    Vec ts = *m.tau_s, dts = *m.dtau_s, lm = *m.lam;
    if (sensors_) {  // the truth in the lanes of SENSOR_LANES, then the readings
      Eigen::Map<Vec> z(truth_.data(), lanes_.width);
      const auto lane = [&z](const Slice& at, const Vec& v, int from) {
        z.segment(at.start, at.size) = v.segment(from, at.size);
      };
      lane(lanes_.q, x, 0);
      lane(lanes_.dq, x, n);
      lane(lanes_.tau_s, *m.tau_s, 0);
      lane(lanes_.dtau_s, *m.dtau_s, 0);
      lane(lanes_.lam, *m.lam, 0);
      lane(lanes_.dlam, *m.dlam, 0);
      lane(lanes_.qm, x, 2 * n);
      lane(lanes_.dqm, x, 3 * n);
      auto y = a.readings.row(i);
      sensors_->step(i, truth_.data(), y.data());
      const auto read = [&y](const Slice& at) { return Vec(y.segment(at.start, at.size)); };
      q = read(s_.rotor ? lanes_.qm : lanes_.q);
      dq = read(s_.rotor ? lanes_.dqm : lanes_.dq);
      ts = read(lanes_.tau_s);
      dts = read(lanes_.dtau_s);
      lm = read(lanes_.lam);
    }
    const TickInput in{when.t, &q, &dq, &lm, &s_.lam_d, &ts, &dts, false};
    const StepFields& f = c.fields();
    double* mem = st.memory.data();
    if (c.tick(in, mem, st.has_prev, {out_.data(), a.extras.row(i).data(), mem}) != OK)
      return SINGULAR;
    a.tau_sd.row(i) = out_.segment(f.tau_sd.start, n).transpose();
    st.u = c.two_stage() ? Vec(out_.segment(f.u.start, n)) : Vec(out_.segment(f.tau_sd.start, n));
    if (c.two_stage()) st.has_prev = true;
    return OK;
  }

  RunSettings s_;
  RunLayouts layouts_;
  RowFields row_;
  LaneFields lanes_;
  CounterFields counted_;
  std::unique_ptr<fj_sensors::Pipeline> sensors_;  // none: the controller reads the truth
  double fd_step_ = 1e-6;
  std::vector<double> truth_;  // the pipeline's input z of a tick
  Vec out_, full_, tau_;       // a tick's OUTPUT, the logged state and link torques
};

// bind_native_run: the bindings of run.hpp.
inline void bind_native_run(py::module_& m) {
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
