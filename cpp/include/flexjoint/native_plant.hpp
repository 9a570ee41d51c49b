// The kernels' plant (bound in module flexjoint._native_kernels by bind_plant.cpp): the
// plant's derivative, the integrators between ticks and the A1 measurements
// (flexjoint/plant/plant.py), on the native model of system.hpp. Each function names the
// paper's equation it computes. No Python here: the bindings are cpp/bindings/.
#pragma once
#include <pinocchio/algorithm/aba.hpp>

#include <cmath>
#include <vector>

#include "friction.hpp"
#include "layout.hpp"
#include "small_cholesky.hpp"
#include "system.hpp"

namespace fj {

using CRef = Eigen::Ref<const Vec>;

// How the plant integrates one interval with the input held
// (flexjoint.plant.integrators.KernelIntegrator): method RK4 (`steps` steps of h), DOPRI5
// (Dormand-Prince 5(4) over `duration` with the tableau A, B, E, rtol, atol and at most
// max_steps steps) or ERK (`steps` explicit Runge-Kutta steps of h with the tableau A, B).
enum IntegratorMethod { RK4 = 0, DOPRI5 = 1, ERK = 2 };
struct IntegratorSettings {
  int method = RK4;
  double duration = 0.0, h = 0.0;
  int steps = 1;
  RowMat A;
  Vec B, E;
  double rtol = 1e-9, atol = 1e-11;
  int max_steps = 100000;
};
// What an advance returned.
enum AdvanceStatus { ADVANCED = 0, ADVANCE_NONFINITE = 1, ADVANCE_STEP_LIMIT = 2 };

// The flexible-joint robot (1)-(3) under the constraint (4) with force (8) (Plant.derivative /
// link_dynamics / measure), and the RK4 loop of integrators.rk4_step.
// Rigid joints (docs/rigid_joints.md): `flexible` lists the n_f joints with a spring; the state
// is (q, q' (n,), q_m, q_m' (n_f,)), K (n_f,), and a rigid joint's link gets u - B_m q' (its
// rotor inertia is the model's armature, so crba/aba include it).
class NativePlant {
 public:
  NativePlant(System system, Vec stiffness, Vec damping, Vec inertia, double rate,
              std::vector<int> flexible)
      : sys_(std::move(system)),
        n_(sys_.n()),
        nf_(static_cast<int>(flexible.size())),
        N_(2 * sys_.n() + 2 * static_cast<int>(flexible.size())),
        kappa_(sys_.kappa()),
        flex_(std::move(flexible)),
        K_(std::move(stiffness)),
        Bm_(damping),
        Bmf_(flex_.size()),
        Im_inv_(flex_.size()),
        rate_(rate),
        gamma_(sys_.kappa()),
        lam_(sys_.kappa()),
        a_(sys_.n()),
        k1_(N_), k2_(N_), k3_(N_), k4_(N_),
        tmp_(N_),
        q_(sys_.n()),
        v_(sys_.n()),
        tau_(sys_.n()),
        ts_(flex_.size()),
        chol_(sys_.n()),
        chol_S_(sys_.kappa()),
        DiJt_(sys_.n(), sys_.kappa()),
        S_(sys_.kappa(), sys_.kappa()) {
    if (K_.size() != nf_ || damping.size() != n_ || inertia.size() != n_)
      throw std::invalid_argument("stiffness must be (n_f,), damping and inertia (n,)");
    rigid_.assign(n_, true);
    for (int k = 0; k < nf_; ++k) {
      const int i = flex_[k];
      if (i < 0 || i >= n_ || !rigid_[i])
        throw std::invalid_argument("flexible must list distinct joint indices in [0, n)");
      rigid_[i] = false;
      Bmf_[k] = damping[i];
      Im_inv_[k] = 1.0 / inertia[i];
    }
  }

  int n() const { return n_; }
  int kappa() const { return kappa_; }
  int n_flexible() const { return nf_; }
  int size() const { return N_; }  // of the state, 2 n + 2 n_f
  const std::vector<int>& flexible() const { return flex_; }

  // The layout of measure()'s output (flexjoint.native.schema.MEASUREMENT), sizes checked.
  void set_layout(const Layout& measurement) {
    measured_ = MeasurementFields::of(measurement, Dims{n_, nf_, kappa_});
    has_layout_ = true;
  }

  // The spring torques K (q_m - q) of (3) and their rates (n_f,) at state x.
  void spring_torques(const Vec& x, Vec& tau_s, Vec& dtau_s) const {
    const int n = n_, nf = nf_;
    tau_s.resize(nf);
    dtau_s.resize(nf);
    for (int f = 0; f < nf; ++f) {
      const int j = flex_[f];
      tau_s[f] = K_[f] * (x[2 * n + f] - x[j]);
      dtau_s[f] = K_[f] * (x[2 * n + nf + f] - x[n + j]);
    }
  }

  // What the log keeps of state x with input u (docs/rigid_joints.md): the (4 n,) state,
  // a rigid rotor at its link, and the link torques (Plant.joint_torque: the springs, and
  // u - B_m q' clipped less the motor friction on rigid joints); tau_s: the spring torques.
  void logged_state(const Vec& x, const Vec& u, const Vec& tau_s, Vec& full, Vec& tau) {
    const int n = n_, nf = nf_;
    full.resize(4 * n);
    if (nf == n) {
      full = x;
      tau = tau_s;
      return;
    }
    full.segment(0, 2 * n) = x.head(2 * n);
    full.segment(2 * n, 2 * n) = x.head(2 * n);
    for (int f = 0; f < nf; ++f) {
      full[2 * n + flex_[f]] = x[2 * n + f];
      full[3 * n + flex_[f]] = x[2 * n + nf + f];
    }
    joint_torque(x, motor_torque(x, tl_.applied(u)));
    tau = tau_;
  }

  // (1)-(3) over one interval with u held by the integrator of `s` (Plant.advance); x
  // advances in place.
  AdvanceStatus advance(Eigen::Ref<Vec> x, const CRef& u, const IntegratorSettings& s) {
    if (s.method == RK4) return rk4(x, u, s.h, s.steps) ? ADVANCED : ADVANCE_NONFINITE;
    if (s.method == ERK) return erk(x, u, s.h, s.steps, s.A, s.B) ? ADVANCED : ADVANCE_NONFINITE;
    if (s.method != DOPRI5) throw std::invalid_argument("unknown integrator method");
    if (dopri5(x, u, s) >= 0)
      return x.allFinite() ? ADVANCED : ADVANCE_NONFINITE;
    return x.allFinite() ? ADVANCE_STEP_LIMIT : ADVANCE_NONFINITE;
  }

  // eq. (1) with (8): the link accelerations a_ and multipliers lam_ at (q, v) with
  // spring torque tau_s (Plant._accelerations). The same KKT
  // system as Plant._link_dynamics_reference, from two Pinocchio passes (crba in the WORLD
  // convention for M, the placements and the joint Jacobians; nonLinearEffects for
  // C q' + G and the velocities) and a Cholesky solve with the Schur complement. The
  // drift acceleration that the frame terms need is RNEA's a_gf without gravity:
  // a_gf[0] = -g, so a = a_gf + oMi^-1 g (only at the constraint frames' joints).
  // Every Pinocchio call takes plain Vec arguments: one template instance each.
  void accelerations(const Vec& q, const Vec& v, const Vec& tau_in) {
    auto& model = sys_.model();
    auto& data = sys_.data();
    if (lf_.active) lf_.subtract_from(v, tau_in, ftau_);  // link friction (friction.hpp)
    const Vec& tau_s = lf_.active ? ftau_ : tau_in;
    if (kappa_ == 0) {
      a_ = pin::aba(model, data, q, v, tau_s, pin::Convention::WORLD);  // faster than LOCAL
      return;
    }
    pin::crba(model, data, q, pin::Convention::WORLD);
    pin::nonLinearEffects(model, data, q, v);
    for (const auto fid : sys_.constraints().frames) {
      const auto j = model.frames[fid].parentJoint;
      data.a[j] = data.a_gf[j] + data.oMi[j].actInv(model.gravity);
    }
    sys_.stabilized_terms(data, v, rate_, gamma_);
    // in place, on preallocated workspaces (no heap allocation per call)
    chol_.compute(data.M);  // crba fills the upper triangle
    a_ = tau_s - data.nle;
    chol_.solve_in_place(a_);
    for (int c = 0; c < kappa_; ++c) {  // D^-1 J^T, a column at a time
      DiJt_.col(c) = sys_.J.row(c).transpose();
      chol_.solve_in_place(DiJt_.col(c));
    }
    S_.noalias() = sys_.J * DiJt_;
    chol_S_.compute(S_);
    lam_ = -gamma_;
    lam_.noalias() -= sys_.J * a_;
    chol_S_.solve_in_place(lam_);
    a_.noalias() += DiJt_ * lam_;
  }

  // The link torques tau_ (n,) at state x with input u (Plant.joint_torque): the spring
  // torques ts_ = K (q_m - q_f) (n_f,) on flexible joints, u - B_m q' on rigid ones.
  void joint_torque(const Eigen::Ref<const Vec>& x, const Vec& u) {
    const int n = n_;
    q_ = x.segment(0, n);
    v_ = x.segment(n, n);
    for (int k = 0; k < nf_; ++k) ts_[k] = K_[k] * (x[2 * n + k] - q_[flex_[k]]);
    for (int i = 0; i < n; ++i)
      if (rigid_[i]) tau_[i] = u[i] - Bm_[i] * v_[i];
    for (int k = 0; k < nf_; ++k) tau_[flex_[k]] = ts_[k];
  }

  // eqs. (1)-(3): x' = (q', q'', q_m', q_m'') into out (2 n + 2 n_f,) (Plant.derivative), with
  // tau_s = K (q_m - q) and I_m q_m'' + B_m q_m' + tau_s = u on the flexible joints.
  void derivative_into(const Eigen::Ref<const Vec>& x, const Vec& u, Vec& out) {
    const int n = n_, nf = nf_;
    const Vec& um = motor_torque(x, u);  // u (clipped by the caller) less the motor friction
    joint_torque(x, um);
    accelerations(q_, v_, tau_);
    out.segment(0, n) = v_;
    out.segment(n, n) = a_;
    out.segment(2 * n, nf) = x.segment(2 * n + nf, nf);
    for (int k = 0; k < nf; ++k)
      out[2 * n + nf + k] =
          Im_inv_[k] * (um[flex_[k]] - Bmf_[k] * x[2 * n + nf + k] - ts_[k]);
  }

  // The motor torque on each joint after the motor friction (friction.hpp): u - tau_fm at each
  // rotor's velocity (q_m' on flexible joints, q' on rigid ones); u itself when there is none.
  const Vec& motor_torque(const Eigen::Ref<const Vec>& x, const Vec& u) {
    if (!mf_.active) return u;
    const int n = n_;
    w_ = x.segment(n, n);
    for (int k = 0; k < nf_; ++k) w_[flex_[k]] = x[2 * n + nf_ + k];
    um_ = u;
    mf_.subtract_from(w_, um_);
    return um_;
  }

  // Friction and torque limits (friction.hpp; docs/friction.md); none until set.
  void set_link_friction(const Vec& d, const Vec& fc, double w) { lf_.set(d, fc, w, n_); }
  void set_motor_friction(const Vec& Fc, const Vec& Fs, const Vec& vs, const Vec& w) {
    mf_.set(Fc, Fs, vs, w, n_);
  }
  void set_torque_limit(const Vec& limit) { tl_.set(limit, n_); }

  // eqs. (1)-(3): x' (2 n + 2 n_f,) of a checked state and input.
  Vec derivative(const CRef& x, const CRef& u) {
    check(x, u);
    Vec out(N_);
    derivative_into(x, tl_.applied(u), out);
    return out;
  }

  // (1)-(3) integrated over `steps` RK4 steps of h with u held
  // (integrators.integrate_interval(method="rk4")).
  // x is advanced in place; returns false as soon as the state is not finite.
  bool rk4(Eigen::Ref<Vec> x, const CRef& u_in, double h, int steps) {
    check(x, u_in);
    const Vec u = tl_.applied(u_in);
    Vec y(x);
    for (int s = 0; s < steps; ++s) {
      derivative_into(y, u, k1_);
      tmp_ = y + (0.5 * h) * k1_;
      derivative_into(tmp_, u, k2_);
      tmp_ = y + (0.5 * h) * k2_;
      derivative_into(tmp_, u, k3_);
      tmp_ = y + h * k3_;
      derivative_into(tmp_, u, k4_);
      y = y + (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
      if (!y.allFinite()) {
        x = y;
        return false;
      }
    }
    x = y;
    return true;
  }

  // (1)-(3) integrated over `steps` steps of h with u held by the explicit Runge-Kutta
  // method of tableau A (s, s) (strictly lower triangular) and weights B (s,)
  // (integrators.integrate_interval(method="rk8"): the order-8 formula of DOP853, s = 12).
  // x is advanced in place; returns false as soon as the state is not finite.
  bool erk(Eigen::Ref<Vec> x, const CRef& u_in, double h, int steps, const RowMat& A,
           const Vec& B) {
    check(x, u_in);
    const int s = static_cast<int>(B.size());
    if (A.rows() != s || A.cols() != s || s < 1)
      throw std::invalid_argument("erk needs a tableau A (s, s) and weights B (s,)");
    const Vec u = tl_.applied(u_in);
    if (static_cast<int>(stages_.size()) != s) stages_.assign(s, Vec(N_));
    Vec y(x);
    for (int step = 0; step < steps; ++step) {
      for (int i = 0; i < s; ++i) {
        tmp_ = y;
        for (int j = 0; j < i; ++j)
          if (A(i, j) != 0.0) tmp_ += (h * A(i, j)) * stages_[j];
        derivative_into(tmp_, u, stages_[i]);
      }
      for (int i = 0; i < s; ++i)
        if (B[i] != 0.0) y += (h * B[i]) * stages_[i];
      if (!y.allFinite()) {
        x = y;
        return false;
      }
    }
    x = y;
    return true;
  }

  // (1)-(3) integrated over settings.duration T with u held
  // (integrators.integrate_interval(method="dopri5")): Dormand-Prince 5(4) with the tableau of
  // SciPy's RK45 (A (6, 5), B (6,), E (7,), in the settings) and its error norm (RMS of the error
  // over atol + rtol max(|y|, |y_new|)) and step control (safety 0.9, factor within
  // [0.2, 10], no growth right after a rejection). Each call starts with one step over the
  // whole interval, so a tick does not depend on earlier ones. x advances in place; returns
  // the number of steps, or -1 if the error turned non-finite or max_steps was reached.
  int dopri5(Eigen::Ref<Vec> x, const CRef& u_in, const IntegratorSettings& settings) {
    check(x, u_in);
    const double T = settings.duration, rtol = settings.rtol, atol = settings.atol;
    const int max_steps = settings.max_steps;
    const RowMat& A = settings.A;
    const Vec &B = settings.B, &E = settings.E;
    if (A.rows() < 6 || A.cols() < 5 || B.size() < 6 || E.size() < 7)
      throw std::invalid_argument("dopri5 needs the tableau A (6, 5), B (6,), E (7,)");
    const Vec u = tl_.applied(u_in);
    const int N = N_;
    Vec y(x), ynew(N), err(N);
    std::vector<Vec> K(7, Vec(N));
    derivative_into(y, u, K[0]);
    double t = 0.0, h = T;
    bool rejected = false;
    int steps = 0;
    while (T - t > 1e-12 * T) {
      if (steps >= max_steps) {
        x = y;
        return -1;
      }
      ++steps;
      h = std::min(h, T - t);
      for (int s = 1; s < 6; ++s) {
        tmp_ = y;
        for (int j = 0; j < s; ++j)
          if (A(s, j) != 0.0) tmp_ += (h * A(s, j)) * K[j];
        derivative_into(tmp_, u, K[s]);
      }
      ynew = y;
      for (int j = 0; j < 6; ++j)
        if (B[j] != 0.0) ynew += (h * B[j]) * K[j];
      derivative_into(ynew, u, K[6]);
      err.setZero();
      for (int j = 0; j < 7; ++j)
        if (E[j] != 0.0) err += (h * E[j]) * K[j];
      const Vec scale = (atol + rtol * y.cwiseAbs().cwiseMax(ynew.cwiseAbs()).array()).matrix();
      const double norm = std::sqrt(err.cwiseQuotient(scale).squaredNorm() / N);
      if (!std::isfinite(norm)) {
        x = ynew;
        return -1;
      }
      if (norm <= 1.0) {
        double factor = norm == 0.0 ? 10.0 : std::min(10.0, 0.9 * std::pow(norm, -0.2));
        if (rejected) factor = std::min(1.0, factor);
        t += h;
        y = ynew;
        K[0] = K[6];
        h *= factor;
        rejected = false;
      } else {
        h *= std::max(0.2, 0.9 * std::pow(norm, -0.2));
        rejected = true;
      }
    }
    x = y;
    return steps;
  }

  // eq. (8): the multipliers lambda of the contact force J_c^T lambda (Plant.constraint_force);
  // u matters only on rigid joints.
  Vec constraint_force(const CRef& x, const CRef& u) {
    check(x, u);
    const Vec uv = tl_.applied(u);
    joint_torque(x, motor_torque(x, uv));
    accelerations(q_, v_, tau_);
    return kappa_ ? lam_ : Vec(0);
  }

  // The A1 measurements (tau_s = K (q_m - q) of (3), its rate, lambda of (8) and lambda' by a
  // central difference along x') and Psi of (6): Plant.measure's numbers in the layout of
  // set_layout (flexjoint.native.schema.MEASUREMENT).
  Vec measure(const CRef& x_in, const CRef& u, double fd_step) {
    check(x_in, u);
    if (!has_layout_) throw std::invalid_argument("measure needs set_layout(MEASUREMENT) first");
    const MeasurementFields& m = measured_;
    const Vec x(x_in), uv(tl_.applied(u));
    Vec xd(N_);
    derivative_into(x, uv, xd);
    Vec out = Vec::Zero(m.width);
    Vec ts, dts;
    spring_torques(x, ts, dts);
    out.segment(m.tau_s.start, nf_) = ts;
    out.segment(m.dtau_s.start, nf_) = dts;
    if (kappa_) {
      out.segment(m.psi.start, kappa_) = sys_.psi;  // of the solve at x
      out.segment(m.lam.start, kappa_) = lam_;
      const Vec lp = constraint_force(x + fd_step * xd, uv);
      const Vec lm = constraint_force(x - fd_step * xd, uv);
      out.segment(m.dlam.start, kappa_) = (lp - lm) / (2 * fd_step);
    }
    return out;
  }

  System& system() { return sys_; }

 private:
  void check(const Eigen::Ref<const Vec>& x, const Eigen::Ref<const Vec>& u) const {
    if (x.size() != N_ || u.size() != n_)
      throw std::invalid_argument("state must have 2 n + 2 n_f entries and u n entries (n = " +
                                  std::to_string(n_) + ", n_f = " + std::to_string(nf_) + ")");
  }

  System sys_;
  int n_, nf_, N_, kappa_;
  std::vector<int> flex_;
  std::vector<bool> rigid_;
  Vec K_, Bm_, Bmf_, Im_inv_;
  double rate_;
  Vec gamma_, lam_, a_, k1_, k2_, k3_, k4_, tmp_, q_, v_, tau_, ts_;
  SmallCholesky chol_, chol_S_;
  Mat DiJt_, S_;
  LinkFriction lf_;
  MotorFriction mf_;
  TorqueLimit tl_;
  Vec ftau_, um_, w_;
  std::vector<Vec> stages_;  // erk's stages
  MeasurementFields measured_;
  bool has_layout_ = false;
};

}  // namespace fj
