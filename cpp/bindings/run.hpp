// The whole closed-loop run of flexjoint/loop/simulation.py `simulate` in C++
// (flexjoint/loop/native_loop.py drives it): at each control tick the A1 measurements of the
// plant (Plant.measure), one controller tick (NativeController::step's arithmetic, with the
// reference q_d^1(t) the kernel evaluates and a constant lambda_d), the logged row and its
// divergence bounds, then the plant integrated over the period with u held (zero-order
// hold; RK4 steps or dopri5, Plant.advance). The plant and controller are the objects of
// plant.hpp and control.hpp, bound in the same module (kernels.cpp).
// The Python loop stays the reference: tests/test_native_loop.py pins the two together.
#pragma once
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

class NativeRun {
 public:
  // period T [s]; method 0: `steps` RK4 steps of h [s], 1: dopri5 with the tableau A, B, E,
  // rtol, atol, max_steps, 2: `steps` explicit Runge-Kutta steps of h with the tableau A, B
  // (rk8); rotor: the controller reads q_m, q_m';
  // limits (width,): the bound of each entry of a logged row; lam_d (kappa,) constant, or,
  // with lam_profile, lambda_d(t_i) read from row i of the lam_des table run() is given;
  // check_every: ticks between signal checks (and calls of the progress callback).
  // u_const (n,): the input of a ConstantTorque controller (run without a controller).
  NativeRun(double period, int method, double h, int steps, RowMat A, Vec B, Vec E,
            double rtol, double atol, int max_steps, bool rotor, Vec limits, Vec lam_d,
            bool lam_profile, Vec u_const, int check_every)
      : T_(period), method_(method), h_(h), steps_(steps), A_(std::move(A)), B_(std::move(B)),
        E_(std::move(E)), rtol_(rtol), atol_(atol), max_steps_(max_steps), rotor_(rotor),
        limits_(std::move(limits)), lamd_(std::move(lam_d)), lam_given_(lam_profile),
        u_const_(std::move(u_const)),
        every_(check_every < 1 ? 1 : check_every) {}

  // Sensors (flexjoint.sensors, docs/sensors.md): from now on the controller gets the readings
  // of this pipeline (the lanes of flexjoint.sensors.lanes, period T) instead of the truth,
  // and run() writes them into its `readings` table; lambda' (a central difference of step
  // fd_step [s] along x', as Plant.measure) joins the truth the sensors read.
  void set_sensors(std::uint64_t seed, std::vector<double> noise, std::vector<double> bias,
                   std::vector<double> step, std::vector<double> pole,
                   std::vector<std::int64_t> delay, std::vector<std::int64_t> source,
                   std::vector<double> rate_pole, double fd_step) {
    sensors_ = std::make_unique<fj_sensors::Pipeline>(seed, T_, std::move(noise),
                                                      std::move(bias), std::move(step),
                                                      std::move(pole), std::move(delay),
                                                      std::move(source), std::move(rate_pole));
    fd_step_ = fd_step;
    truth_.assign(sensors_->size(), 0.0);
  }

  // The sensor pipeline's run state (fj_sensors::Pipeline::state), for a run Python goes on
  // with; empty without sensors.
  std::vector<double> sensor_state() const {
    return sensors_ ? sensors_->state() : std::vector<double>();
  }

  // Ticks start .. N - 1 from state x (2 n + 2 n_f,) and held input u (n,) (both advance in
  // place),
  // the controller state `state` = (z (kappa,), P_hat (r,), tau_sd_prev (n,),
  // tau_sd_dot_prev (n,)) in and out, counters = (done, has_prev, status) in and out.
  // Writes row i of table (N, width) = (x, tau_s, lambda, u, Psi), tau_sd (N, n),
  // lam_des (N, >= kappa) and extras (N, >= e) = (z, tau_sd', tau_sd'', delta_u, P_hat)
  // (the entries the controller has; arrays of no column are given one) and, with sensors,
  // readings (N, 6 n + 2 kappa); controller None: the constant input u_const, whose
  // q_des (N, n) is the measured q (ConstantTorque.step). callback(t) (or None) every
  // check_every ticks; a pending Python signal (Ctrl-C) raises there, with the counters and
  // arrays up to date.
  void run(NativePlant& plant, NativeController* ctrl, Eigen::Ref<Vec> x, Eigen::Ref<Vec> u,
           Eigen::Ref<Vec> state, py::array_t<std::int64_t> counters, Eigen::Ref<RowMat> table,
           Eigen::Ref<RowMat> tau_sd, Eigen::Ref<RowMat> lam_des, Eigen::Ref<RowMat> q_des,
           Eigen::Ref<RowMat> extras, Eigen::Ref<RowMat> readings, int start, int N,
           const py::object& callback) {
    const int n = plant.n(), k = plant.kappa();
    if (ctrl == nullptr) {
      if (u_const_.size() != n ||
          q_des.cols() != n || q_des.rows() < N)
        throw std::invalid_argument("the constant input does not fit the plant");
    } else if (ctrl->n_ != n || ctrl->k_ != k) {
      throw std::invalid_argument("the controller does not fit the plant");
    } else if (!ctrl->poly_.active && !ctrl->spline_.active) {
      throw std::invalid_argument("the controller's reference is not evaluated natively");
    }
    if (rotor_ && plant.nf_ != n)
      throw std::invalid_argument("rotor feedback needs every joint flexible");
    if (sensors_ && (plant.nf_ != n || ctrl == nullptr ||
                     static_cast<int>(sensors_->size()) != 6 * n + 2 * k ||
                     readings.cols() != 6 * n + 2 * k || readings.rows() < N))
      throw std::invalid_argument(
          "the sensors need every joint flexible, a controller, and readings (N, 6 n + 2 kappa)");
    const int r = ctrl ? ctrl->r_par_ : 0;
    const bool two = ctrl && ctrl->ts_.law != NO_TORQUE;
    const int ndu = ctrl ? static_cast<int>(ctrl->tw_.du.size()) : 0;
    const int width = 6 * n + 2 * k;
    const int ne = ctrl ? k + (two ? 2 * n + ndu : 0) + (ctrl->kind_ == ADAPTIVE ? r : 0) : 0;
    const auto fits = [](bool ok, const char* what) {
      if (!ok) throw std::invalid_argument(std::string("the run's ") + what + " does not fit");
    };
    fits(x.size() == plant.N_ && u.size() == n, "state x or input u");
    fits(state.size() == k + r + 2 * n && counters.size() == 3, "controller state or counters");
    fits(table.cols() == width && limits_.size() == width && table.rows() >= N, "table");
    fits(tau_sd.cols() == n && tau_sd.rows() >= N, "tau_sd");
    fits(lam_des.cols() >= k && lam_des.rows() >= N && lamd_.size() == k, "lam_des");
    fits(extras.cols() >= ne && extras.rows() >= N && start >= 0, "extras or start");
    auto cnt = counters.mutable_unchecked<1>();
    Vec xv(x), uv(u);
    Vec z = state.segment(0, k), P = state.segment(k, r);
    Vec prev_tau = state.segment(k + r, n), prev_d1 = state.segment(k + r + n, n);
    bool has_prev = cnt(1) != 0;
    auto save = [&](int done, int status) {
      x = xv;
      u = uv;
      state.segment(0, k) = z;
      state.segment(k, r) = P;
      state.segment(k + r, n) = prev_tau;
      state.segment(k + r + n, n) = prev_d1;
      cnt(0) = done;
      cnt(1) = has_prev ? 1 : 0;
      cnt(2) = status;
    };
    int i = start;
    while (i < N) {
      const int stop = std::min(N, i + every_);
      int status = RUN_COMPLETED, done = i;
      {
        py::gil_scoped_release release;  // pure C++ until the next check
        for (; i < stop; ++i) {
          status = tick(plant, ctrl, i, N, xv, uv, z, P, prev_tau, prev_d1, has_prev, table,
                        tau_sd, lam_des, q_des, extras, readings, two, ndu, done);
          if (status != RUN_COMPLETED) break;
        }
      }
      save(status == RUN_COMPLETED ? i : done, status);
      if (status != RUN_COMPLETED) return;
      if (!callback.is_none()) callback(static_cast<double>(i - 1) * T_);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }

 private:
  // Tick i: measure, control, log, bound check, advance (the body of simulate's loop).
  int tick(NativePlant& plant, NativeController* ctrl, int i, int N, Vec& x, Vec& u, Vec& z,
           Vec& P, Vec& prev_tau, Vec& prev_d1, bool& has_prev, Eigen::Ref<RowMat>& table,
           Eigen::Ref<RowMat>& tau_sd, Eigen::Ref<RowMat>& lam_des, Eigen::Ref<RowMat>& q_des,
           Eigen::Ref<RowMat>& extras, Eigen::Ref<RowMat>& readings, bool two, int ndu,
           int& done) {
    const int n = plant.n_, nf = plant.nf_, k = plant.kappa_;
    const double t = static_cast<double>(i) * T_;
    // The A1 measurements the controllers read (Plant.measure): tau_s = K (q_m - q) of (3),
    // tau_s' = K (q_m' - q'), lambda of (8) at x and Psi of (6), from one solve. lambda', a
    // central difference of two more solves, only with sensors (they read and log it; no
    // controller of this loop does).
    Vec lam, dlam, psi;
    if (sensors_) {
      const Vec m = plant.measure(x, u, fd_step_);  // (tau_s, tau_s', lambda, lambda', Psi)
      lam = m.segment(2 * n, k);
      dlam = m.segment(2 * n + k, k);
      psi = m.segment(2 * n + 2 * k, k);
    } else {
      lam = plant.constraint_force(x, u);
      psi = k ? plant.system().psi : Vec(0);
    }
    // on the n_f flexible joints (all joints but rigid ones: docs/rigid_joints.md)
    Vec tau_s(nf), dtau_s(nf);
    for (int f = 0; f < nf; ++f) {
      const int j = plant.flex_[f];
      tau_s[f] = plant.K_[f] * (x[2 * n + f] - x[j]);
      dtau_s[f] = plant.K_[f] * (x[2 * n + nf + f] - x[n + j]);
    }
    if (lam_given_)  // lambda_d(t_i) of a force trajectory, evaluated by Python beforehand
      lamd_ = lam_des.row(i).head(k).transpose();
    else
      lam_des.row(i).head(k) = lamd_.transpose();
    if (ctrl == nullptr) {  // ConstantTorque.step
      u = u_const_;
      tau_sd.row(i) = u.transpose();
      q_des.row(i) = x.segment(0, n).transpose();
    } else {
      // what the controller reads: the truth, or the sensors' readings of it (the log keeps
      // the truth): lanes (q, q', tau_s, tau_s', lambda, lambda', q_m, q_m') of sensors.lanes
      Vec q = x.segment(rotor_ ? 2 * n : 0, n), dq = x.segment(rotor_ ? 3 * n : n, n);
      Vec ts = tau_s, dts = dtau_s, lm = lam;
      if (sensors_) {
        fj_sensors::assemble_truth(n, k, x.data(), tau_s.data(), dtau_s.data(), lam.data(),
                                   dlam.data(), truth_.data());
        auto y = readings.row(i);
        sensors_->step(i, truth_.data(), y.data());
        const int qa = rotor_ ? 4 * n + 2 * k : 0, va = rotor_ ? 5 * n + 2 * k : n;
        q = y.segment(qa, n).transpose();
        dq = y.segment(va, n).transpose();
        ts = y.segment(2 * n, n).transpose();
        dts = y.segment(3 * n, n).transpose();
        lm = y.segment(4 * n, k).transpose();
      }
      if (control(*ctrl, t, i, q, dq, lm, ts, dts, u, z, P, prev_tau, prev_d1, has_prev,
                  tau_sd, extras, two, ndu) != OK) {
        done = i;
        return RUN_SINGULAR;
      }
    }
    // the logged row (x, tau_s, lambda, u, Psi) and its bounds (NaN fails too)
    auto row = table.row(i);
    if (nf == n) {
      row.segment(0, 4 * n) = x.transpose();
      row.segment(4 * n, n) = tau_s.transpose();
    } else {  // the log's (4 n,) layout, a rigid rotor at its link, and the link torques
      // (Plant.joint_torque: spring torques, and u - B_m q' clipped less friction on rigid ones)
      row.segment(0, 2 * n) = x.head(2 * n).transpose();
      row.segment(2 * n, 2 * n) = x.head(2 * n).transpose();
      for (int f = 0; f < nf; ++f) {
        row[2 * n + plant.flex_[f]] = x[2 * n + f];
        row[3 * n + plant.flex_[f]] = x[2 * n + nf + f];
      }
      plant.joint_torque(x, plant.motor_torque(x, plant.tl_.applied(u)));
      row.segment(4 * n, n) = plant.tau_.transpose();
    }
    row.segment(5 * n, k) = lam.transpose();
    row.segment(5 * n + k, n) = u.transpose();
    row.segment(6 * n + k, k) = psi.transpose();
    for (int j = 0; j < row.size(); ++j)
      if (!(std::abs(row[j]) <= limits_[j])) {
        done = i;
        return RUN_DIVERGED;
      }
    done = i + 1;
    if (i == N - 1) return RUN_COMPLETED;
    // zero-order hold: u held over the period (Plant.advance)
    if (method_ == 0) {
      if (!plant.rk4(x, u, h_, steps_)) return RUN_NONFINITE;
    } else if (method_ == 2) {
      if (!plant.erk(x, u, h_, steps_, A_, B_)) return RUN_NONFINITE;
    } else {
      const int s = plant.dopri5(x, u, T_, A_, B_, E_, rtol_, atol_, max_steps_);
      if (s < 0) return x.allFinite() ? RUN_DOPRI5 : RUN_NONFINITE;
    }
    if (!x.allFinite()) return RUN_NONFINITE;
    return RUN_COMPLETED;
  }

  // One tick of NativeController::step on these values: u, tau_sd and extras row i, the
  // next state (z, P, prev_tau, prev_d1, has_prev); SINGULAR where dPsi/dq^2 is.
  // q, q' are what the controller feeds back (link or rotor angles), lam, tau_s, tau_s' the
  // measured force and spring torques.
  int control(NativeController& c, double t, int i, const Vec& q, const Vec& dq, const Vec& lam,
              const Vec& tau_s, const Vec& dtau_s, Vec& u, Vec& z, Vec& P, Vec& prev_tau,
              Vec& prev_d1, bool& has_prev, Eigen::Ref<RowMat>& tau_sd,
              Eigen::Ref<RowMat>& extras, bool two, int ndu) {
    const int n = c.n_, k = c.k_, r = c.r_par_;
    c.q_ = q;
    c.dq_ = dq;
    c.lam_ = lam;
    c.lamd_ = lamd_;
    c.z_ = z;
    if (c.kind_ == ADAPTIVE) c.P_ = P;
    if (c.poly_.active)
      c.poly_.evaluate(t, c.ref0_, c.ref1_, c.ref2_);
    else
      c.spline_.evaluate(t, c.ref0_, c.ref1_, c.ref2_);
    const bool prev = two && has_prev;
    if (two) {
      c.tau_s_ = tau_s;
      c.dtau_s_ = dtau_s;
      if (prev) {
        c.prev_tau_ = prev_tau;
        c.prev_d1_ = prev_d1;
      }
    }
    const Vec* input = c.compute(prev);
    if (input == nullptr) return SINGULAR;
    u = *input;
    auto ex = extras.row(i);
    int at = 0;
    ex.segment(at, k) = c.z_.transpose();
    at += k;
    tau_sd.row(i) = c.tau_sd_.transpose();
    if (two) {
      ex.segment(at, n) = c.d1_.transpose();
      ex.segment(at + n, n) = c.d2_.transpose();
      ex.segment(at + 2 * n, ndu) = c.tw_.du.transpose();
      at += 2 * n + ndu;
    }
    if (c.kind_ == ADAPTIVE) ex.segment(at, r) = c.P_.transpose();
    c.advance();
    z = c.z_;
    if (c.kind_ == ADAPTIVE) P = c.P_post_;
    if (two) {
      prev_tau = c.tau_sd_;
      prev_d1 = c.d1_;
      has_prev = true;
    }
    return OK;
  }

  double T_;
  int method_;
  double h_;
  int steps_;
  RowMat A_;
  Vec B_, E_;
  double rtol_, atol_;
  int max_steps_;
  bool rotor_;
  Vec limits_, lamd_;
  bool lam_given_;
  Vec u_const_;
  int every_;
  std::unique_ptr<fj_sensors::Pipeline> sensors_;  // none: the controller reads the truth
  double fd_step_ = 1e-6;
  std::vector<double> truth_;  // the pipeline's input z of a tick
};
