// flexjoint._native_control: one control tick of the two-stage controller
// (flexjoint/controllers/two_stage.py, "difference" derivatives) and of the rigid
// baseline (rigid.py), with the motion stages of motion.py (known, rigid, adaptive)
// and the torque stages of torque.py (plain (20), robust (28) with law (40) or (30)).
//
// Each function mirrors the Python method named in its comment; the Python step
// stays the reference (tests/test_native_control.py pins the two together).
// Every Pinocchio call takes plain Vec / Mat arguments: one template instance each.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <pinocchio/algorithm/aba.hpp>

#include <cstring>

#include "system.hpp"

namespace py = pybind11;
using namespace fj;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Motion stages (motion.py) and torque laws (torque.py); codes shared with
// flexjoint/controllers/native_step.py.
enum MotionKind { KNOWN = 0, RIGID = 1, ADAPTIVE = 2 };
enum TorqueLaw { NO_TORQUE = -1, PLAIN = 0, PER_PARAMETER = 1, SINGLE = 2 };

namespace {

// A C-contiguous float64 view of `obj` (converted if needed) with `size` entries.
Array as_array(const py::handle& obj, py::ssize_t size, const char* what) {
  Array a = Array::ensure(obj);
  if (!a || a.size() != size)
    throw std::invalid_argument(std::string(what) + " must have " + std::to_string(size) +
                                " float entries");
  return a;
}

// Copy `obj` (out.size() floats) into `out`; float64 C-contiguous arrays without a conversion.
void read_vec(const py::handle& obj, Vec& out, const char* what) {
  if (Array::check_(obj)) {
    const auto a = py::reinterpret_borrow<Array>(obj);
    if (a.size() == out.size()) {
      if (out.size()) std::memcpy(out.data(), a.data(), sizeof(double) * out.size());
      return;
    }
  }
  const Array a = as_array(obj, out.size(), what);
  if (out.size()) std::memcpy(out.data(), a.data(), sizeof(double) * out.size());
}

}  // namespace

class NativeController {
 public:
  // System (copied), motion kind, feedback (false: q_l, true: q_m as "q"), MotionGains,
  // period T [s], rotor inertia I_m and damping B_m of the motion stage's model (n,).
  NativeController(System system, int kind, bool rotor_feedback, Vec K_lD, Vec Lambda_l,
                   Vec k_I, double period, Vec I_m, Vec B_m)
      : sys_(std::move(system)),
        n_(sys_.n()),
        k_(sys_.kappa()),
        n1_(sys_.n_free()),
        kind_(kind),
        rotor_(rotor_feedback),
        KlD_(std::move(K_lD)),
        Lam_l_(std::move(Lambda_l)),
        kI_(std::move(k_I)),
        T_(period),
        Im_(std::move(I_m)),
        Bm_(std::move(B_m)),
        q_(n_), dq_(n_), tau_s_(n_), dtau_s_(n_), lam_(k_), lamd_(k_), z_(k_),
        ref0_(n1_), ref1_(n1_), ref2_(n1_),
        q1_(n1_), dq1_(n1_), v1_(n1_), dv1_(n1_), r_(n1_),
        w_(n_), dw_(n_), ff_(n_), b_(n_), tau_sd_(n_), Lr_(n_), gamma_(k_), ddq_(n_),
        d1_(n_), d2_(n_), prev_tau_(n_), prev_d1_(n_), zero_(Vec::Zero(n_)),
        C_(n_, n_), Y_(n_, 10 * n_), G_(n_) {
    if (kind < KNOWN || kind > ADAPTIVE) throw std::invalid_argument("unknown motion kind");
    if (KlD_.size() != n_ || Lam_l_.size() != n1_ || kI_.size() != k_ || Im_.size() != n_ ||
        Bm_.size() != n_)
      throw std::invalid_argument("gains or rotor arrays do not fit the system");
    q_names_ = {py::str(rotor_ ? "qm" : "q"), py::str(rotor_ ? "dqm" : "dq"), py::str("tau_s"),
                py::str("dtau_s"), py::str("lam"), py::str("t")};
  }

  // JointTorqueController / RobustTorqueController: law, P_t (4 n + 1,), K_tD, Lambda_t (n,),
  // rho, epsilon ((4 n + 1,) per-parameter, (1,) single, empty plain).
  void set_torque(int law, Vec P_t, Vec K_tD, Vec Lambda_t, Vec rho, Vec epsilon) {
    const int p = 4 * n_ + 1;
    const int m = law == SINGLE ? 1 : law == PER_PARAMETER ? p : 0;
    if (law < PLAIN || law > SINGLE || P_t.size() != p || K_tD.size() != n_ ||
        Lambda_t.size() != n_ || rho.size() != m || epsilon.size() != m)
      throw std::invalid_argument("torque stage arrays do not fit the system");
    o_.clear();
    law_ = law;
    Pt_ = std::move(P_t);
    KtD_ = std::move(K_tD);
    Lam_t_ = std::move(Lambda_t);
    rho_ = std::move(rho);
    eps_ = std::move(epsilon);
    v_t_.resize(n_);
    dv_t_.resize(n_);
    r_t_.resize(n_);
    wt_.resize(p);
    du_.resize(law == PLAIN ? 0 : p);
    P_law_.resize(p);
  }

  // AdaptiveMotionController: P0 (10 n,), Gamma^-1 (r,), and BaseParameters
  // (independent, dependent, beta (r, 10 n - r)) or empty ones for the full parameters.
  void set_adaptive(Vec P0, Vec gamma_inv, std::vector<int> independent,
                    std::vector<int> dependent, RowMat beta) {
    if (kind_ != ADAPTIVE) throw std::invalid_argument("not an adaptive motion stage");
    o_.clear();
    basis_ = !independent.empty();
    const int r = basis_ ? static_cast<int>(independent.size()) : 10 * n_;
    if (P0.size() != 10 * n_ || gamma_inv.size() != r ||
        (basis_ && (independent.size() + dependent.size() != std::size_t(10 * n_) ||
                    beta.rows() != r || beta.cols() != static_cast<int>(dependent.size()))))
      throw std::invalid_argument("adaptive stage arrays do not fit the system");
    P0_ = std::move(P0);
    gamma_inv_ = std::move(gamma_inv);
    bind_ = std::move(independent);
    bdep_ = std::move(dependent);
    beta_ = Mat(beta);
    P0dep_.resize(static_cast<int>(bdep_.size()));
    for (std::size_t j = 0; j < bdep_.size(); ++j) P0dep_[j] = P0_[bdep_[j]];
    r_par_ = r;
    P_.resize(r);
    P_post_.resize(r);
    rate_.resize(r);
    Yb_.resize(n_, r);
    P_full_.resize(10 * n_);
  }

  // Polynomial.evaluate of the reference q_d^1 (rows 0..2) in here: rows (5, order + 1)
  // = Polynomial._derivative_rows, start, goal (n1,), duration [s].
  void set_polynomial(RowMat rows, Vec start, Vec goal, double duration) {
    if (rows.rows() < 3 || start.size() != n1_ || goal.size() != n1_ || !(duration > 0))
      throw std::invalid_argument("polynomial reference does not fit the system");
    poly_ = true;
    rows_ = Mat(rows);
    start_ = std::move(start);
    goal_ = std::move(goal);
    delta_ = goal_ - start_;
    duration_ = duration;
    powers_.resize(rows_.cols());
  }

  // AdaptiveMotionController._sync_model on the native model (P_hat: base or full).
  void set_parameters(const Vec& P_hat) {
    if (kind_ != ADAPTIVE || P_hat.size() != r_par_)
      throw std::invalid_argument("parameters do not fit the adaptive stage");
    sync_model(P_hat);
  }

  void reset() { has_prev_ = false; }

  // TwoStageController._prev: (has one, tau_sd, tau_sd')
  py::tuple get_prev() const { return py::make_tuple(has_prev_, prev_tau_, prev_d1_); }
  void set_prev(bool has, const Vec& tau, const Vec& d1) {
    if (tau.size() != n_ || d1.size() != n_) throw std::invalid_argument("prev sizes");
    has_prev_ = has;
    prev_tau_ = tau;
    prev_d1_ = d1;
  }

  const Mat& jacobian() const { return sys_.J; }
  int n() const { return n_; }
  int kappa() const { return k_; }
  int parameters() const { return r_par_; }

  // Layout of step's output: offsets of u, tau_sd, d1, d2, z (pre), z (post), delta_u,
  // P_hat (pre), P_hat (post), end. Rigid baseline: u == tau_sd, no d1, d2, delta_u.
  std::vector<int> layout() const {
    const bool two = law_ != NO_TORQUE;
    std::vector<int> o(10);
    o[0] = 0;                                  // u
    o[1] = two ? n_ : 0;                       // tau_sd
    o[2] = o[1] + n_;                          // d1
    o[3] = o[2] + (two ? n_ : 0);              // d2
    o[4] = o[3] + (two ? n_ : 0);              // z pre
    o[5] = o[4] + k_;                          // z post
    o[6] = o[5] + k_;                          // delta_u
    o[7] = o[6] + static_cast<int>(du_.size());  // P pre
    o[8] = o[7] + r_par_;                      // P post
    o[9] = o[8] + r_par_;                      // end
    return o;
  }

  // One tick: TwoStageController.step (torque stage set) or RigidBaselineController.step.
  // m: the Measurement; ref: reference.motion(t) (>= 3 rows of n1) or None for the native
  // polynomial; lam_d: reference.force(t); z, P: the stage's z and P_hat (None if not
  // adaptive). Returns the flat output of `layout`, or None if dPsi/dq^2 is singular
  // (then nothing changed).
  py::object step(const py::handle& m, const py::handle& ref, const py::handle& lam_d,
                  const py::handle& z, const py::handle& P) {
    read_vec(m.attr(q_names_[0]), q_, "q");
    read_vec(m.attr(q_names_[1]), dq_, "dq");
    read_vec(m.attr(q_names_[4]), lam_, "lam");
    read_vec(lam_d, lamd_, "lam_d");
    read_vec(z, z_, "z");
    if (kind_ == ADAPTIVE) read_vec(P, P_, "P_hat");
    if (ref.is_none()) {
      if (!poly_) throw std::invalid_argument("no native reference: pass reference.motion(t)");
      polynomial(m.attr(q_names_[5]).cast<double>());
    } else {
      const Array a = Array::ensure(ref);
      if (!a || a.ndim() != 2 || a.shape(0) < 3 || a.shape(1) != n1_)
        throw std::invalid_argument("reference.motion(t) must have >= 3 rows of n - kappa");
      const double* p = a.data();
      if (n1_) {
        std::memcpy(ref0_.data(), p, sizeof(double) * n1_);
        std::memcpy(ref1_.data(), p + n1_, sizeof(double) * n1_);
        std::memcpy(ref2_.data(), p + 2 * n1_, sizeof(double) * n1_);
      }
    }
    const bool two = law_ != NO_TORQUE;
    if (two) {
      read_vec(m.attr(q_names_[2]), tau_s_, "tau_s");
      read_vec(m.attr(q_names_[3]), dtau_s_, "dtau_s");
    }
    if (desired_torque() != OK) return py::none();
    if (o_.empty()) o_ = layout();
    const std::vector<int>& o = o_;
    Array out(o[9]);
    double* y = out.mutable_data();
    auto put = [y](int at, const Vec& v) {
      if (v.size()) std::memcpy(y + at, v.data(), sizeof(double) * v.size());
    };
    put(o[1], tau_sd_);
    put(o[4], z_);
    if (kind_ == ADAPTIVE) {
      put(o[7], P_);
      parameter_rate();
    }
    if (two) {
      link_acceleration();
      difference_derivatives();
      control();
      put(o[0], u_);
      put(o[2], d1_);
      put(o[3], d2_);
      put(o[6], du_);
    }
    advance();
    put(o[5], z_);
    if (kind_ == ADAPTIVE) put(o[8], P_post_);
    return std::move(out);
  }

 private:
  // Polynomial.evaluate(t), rows 0..2, into ref0_..ref2_.
  void polynomial(double t) {
    if (t <= 0) {
      ref0_ = start_;
      ref1_.setZero();
      ref2_.setZero();
      return;
    }
    if (t >= duration_) {
      ref0_ = goal_;
      ref1_.setZero();
      ref2_.setZero();
      return;
    }
    const double x = t / duration_;
    for (int j = 0; j < powers_.size(); ++j) powers_[j] = std::pow(x, static_cast<double>(j));
    const double s0 = rows_.row(0).dot(powers_), s1 = rows_.row(1).dot(powers_),
                 s2 = rows_.row(2).dot(powers_);
    ref0_ = s0 * delta_ + start_;
    ref1_ = s1 * delta_;
    ref2_ = s2 * delta_;
  }

  // ConstrainedMotionController.desired_torque (with each stage's feedforward).
  int desired_torque() {
    const int status = sys_.reduced_kinematics(q_, dq_);
    if (status != OK) return status;
    auto& model = sys_.model();
    auto& data = sys_.data();
    const Mat& L = sys_.L;
    const Mat& Ld = sys_.Ld;
    const auto& ind = sys_.independent();
    for (int i = 0; i < n1_; ++i) {
      q1_[i] = q_[ind[i]];
      dq1_[i] = dq_[ind[i]];
    }
    v1_ = ref1_ - Lam_l_.cwiseProduct(q1_ - ref0_);
    dv1_ = ref2_ - Lam_l_.cwiseProduct(dq1_ - ref1_);
    r_ = dq1_ - v1_;
    w_.noalias() = L * v1_;
    dw_.noalias() = L * dv1_;
    dw_.noalias() += Ld * v1_;
    if (kind_ == ADAPTIVE) {
      slotine_li_regressor();
      const Mat& Y = basis_ ? Yb_ : Y_;
      ff_.noalias() = Y * P_;
    } else {
      // feedforward: D w' + C w + G; crba last so that data.M is D for link_acceleration
      C_ = pin::computeCoriolisMatrix(model, data, q_, dq_);
      G_ = pin::computeGeneralizedGravity(model, data, q_);
      pin::crba(model, data, q_);
      data.M.triangularView<Eigen::StrictlyLower>() =
          data.M.transpose().triangularView<Eigen::StrictlyLower>();
      ff_.noalias() = data.M * dw_;
      ff_.noalias() += C_ * w_;
      ff_ += G_;
      b_.noalias() = C_ * dq_;
      b_ += G_;
      if (kind_ == RIGID) ff_ = ff_ + Im_.cwiseProduct(dw_) + Bm_.cwiseProduct(w_);
    }
    Lr_.noalias() = L * r_;
    tau_sd_ = ff_ - KlD_.cwiseProduct(Lr_);
    if (k_) tau_sd_.noalias() -= sys_.J.transpose() * (lamd_ - kI_.cwiseProduct(z_));
    return OK;
  }

  // flexjoint.regressors.slotine_li_regressor by the exact 3-call polarization
  // Y = [R(q' + w, 2 w') - R(q' - w, -2 w')] / 4 + R(0, 0) (Y_ (n, 10 n), Yb_ its columns).
  void slotine_li_regressor() {
    auto& model = sys_.model();
    auto& data = sys_.data();
    va_ = dq_ + w_;
    aa_ = 2.0 * dw_;
    Y_ = 0.25 * pin::computeJointTorqueRegressor(model, data, q_, va_, aa_);
    va_ = dq_ - w_;
    aa_ = -2.0 * dw_;
    Y_ -= 0.25 * pin::computeJointTorqueRegressor(model, data, q_, va_, aa_);
    Y_ += pin::computeJointTorqueRegressor(model, data, q_, zero_, zero_);
    if (basis_)
      for (int c = 0; c < r_par_; ++c) Yb_.col(c) = Y_.col(bind_[c]);
  }

  // AdaptiveMotionController.parameter_rate: -Gamma^-1 Y^T L r_l (31).
  void parameter_rate() {
    const Mat& Y = basis_ ? Yb_ : Y_;
    rate_.noalias() = Y.transpose() * Lr_;
    rate_ = -gamma_inv_.cwiseProduct(rate_);
  }

  // ConstrainedMotionController.link_acceleration with terms: the KKT solution of (15)
  // with J q'' = -gamma, gamma = -(J L' q1'); aba when kappa = 0.
  void link_acceleration() {
    auto& model = sys_.model();
    auto& data = sys_.data();
    if (k_ == 0) {
      ddq_ = pin::aba(model, data, q_, dq_, tau_s_);
      return;
    }
    gamma_.noalias() = -(sys_.J * (sys_.Ld * dq1_));
    if (kind_ == ADAPTIVE) {  // the regressor left data.M and data.nle unset
      pin::crba(model, data, q_);
      pin::nonLinearEffects(model, data, q_, dq_);
    } else {
      data.nle = b_;  // C q' + G; data.M holds D (desired_torque)
    }
    ddq_ = pin::forwardDynamics(model, data, tau_s_, sys_.J, gamma_);
  }

  // TwoStageController._difference_derivatives
  void difference_derivatives() {
    if (!has_prev_) {
      d1_.setZero();
      d2_.setZero();
    } else {
      d1_ = (tau_sd_ - prev_tau_) / T_;
      d2_ = (d1_ - prev_d1_) / T_;
    }
    prev_tau_ = tau_sd_;
    prev_d1_ = d1_;
    has_prev_ = true;
  }

  // JointTorqueController.control / RobustTorqueController.control and _law.
  void control() {
    v_t_ = d1_ - Lam_t_.cwiseProduct(tau_s_ - tau_sd_);
    dv_t_ = d2_ - Lam_t_.cwiseProduct(dtau_s_ - d1_);
    r_t_ = dtau_s_ - v_t_;
    const Vec* P = &Pt_;
    if (law_ != PLAIN) {
      const int n = n_;
      wt_.segment(0, n) = dv_t_.cwiseProduct(r_t_);
      wt_.segment(n, n) = v_t_.cwiseProduct(r_t_);
      wt_.segment(2 * n, n) = ddq_.cwiseProduct(r_t_);
      wt_.segment(3 * n, n) = dq_.cwiseProduct(r_t_);
      wt_[4 * n] = tau_s_.dot(r_t_);
      if (law_ == SINGLE) {
        const double norm = wt_.norm(), rho = rho_[0], eps = eps_[0];
        if (norm > eps)
          du_ = (-rho * wt_) / norm;
        else
          du_ = -(rho / eps) * wt_;
      } else {
        for (int i = 0; i < wt_.size(); ++i) {
          const double a = std::abs(wt_[i]);
          const double sign = wt_[i] > 0 ? 1.0 : (wt_[i] < 0 ? -1.0 : 0.0);
          du_[i] = a > eps_[i] ? -rho_[i] * sign : -(rho_[i] / eps_[i]) * wt_[i];
        }
      }
      P_law_ = Pt_ + du_;
      P = &P_law_;
    }
    const int n = n_;
    const Vec& p = *P;
    u_ = p.segment(0, n).cwiseProduct(dv_t_) + p.segment(n, n).cwiseProduct(v_t_) +
         p.segment(2 * n, n).cwiseProduct(ddq_) + p.segment(3 * n, n).cwiseProduct(dq_) +
         p[4 * n] * tau_s_ - KtD_.cwiseProduct(r_t_);
  }

  // ConstrainedMotionController.advance / AdaptiveMotionController.advance.
  void advance() {
    z_ = z_ + T_ * (lam_ - lamd_);
    if (kind_ == ADAPTIVE) {
      P_post_ = P_ + T_ * rate_;
      sync_model(P_post_);
    }
  }

  // AdaptiveMotionController._sync_model via full_parameters / BaseParameters.expand.
  void sync_model(const Vec& P_hat) {
    if (basis_) {
      for (std::size_t j = 0; j < bdep_.size(); ++j) P_full_[bdep_[j]] = P0dep_[j];
      const Vec Pi = P_hat - beta_ * P0dep_;
      for (int c = 0; c < r_par_; ++c) P_full_[bind_[c]] = Pi[c];
    } else {
      P_full_ = P_hat;
    }
    auto& model = sys_.model();
    for (int j = 1; j < model.njoints; ++j) {
      const Eigen::Matrix<double, 10, 1> pi = P_full_.segment<10>(10 * (j - 1));
      model.inertias[j] = pin::Inertia::FromDynamicParameters(pi);
    }
  }

  System sys_;
  int n_, k_, n1_, kind_;
  bool rotor_;
  Vec KlD_, Lam_l_, kI_;
  double T_;
  Vec Im_, Bm_;
  // torque stage
  int law_ = NO_TORQUE;
  Vec Pt_, KtD_, Lam_t_, rho_, eps_, v_t_, dv_t_, r_t_, wt_, du_, P_law_, u_;
  // adaptive stage
  bool basis_ = false;
  int r_par_ = 0;
  Vec P0_, gamma_inv_, P0dep_, P_, P_post_, rate_, P_full_;
  std::vector<int> bind_, bdep_;
  Mat beta_;
  // native polynomial reference
  bool poly_ = false;
  Mat rows_;
  Vec start_, goal_, delta_, powers_;
  double duration_ = 1.0;
  // inputs and work
  std::vector<py::str> q_names_;
  Vec q_, dq_, tau_s_, dtau_s_, lam_, lamd_, z_, ref0_, ref1_, ref2_;
  Vec q1_, dq1_, v1_, dv1_, r_, w_, dw_, ff_, b_, tau_sd_, Lr_, gamma_, ddq_;
  Vec d1_, d2_, prev_tau_, prev_d1_, zero_, va_, aa_;
  Mat C_, Y_, Yb_;
  Vec G_;
  std::vector<int> o_;  // cached layout()
  bool has_prev_ = false;
};

// make_system from the tuple of flexjoint.native.system_arrays.
static System system_from(const py::tuple& a) {
  if (a.size() != 17) throw std::invalid_argument("system_arrays gives 17 entries");
  return make_system(a[0].cast<std::vector<int>>(), a[1].cast<std::vector<int>>(),
                     a[2].cast<RowMat>(), a[3].cast<RowMat>(), a[4].cast<RowMat>(),
                     a[5].cast<Vec>(), a[6].cast<Vec3>(), a[7].cast<std::vector<int>>(),
                     a[8].cast<RowMat>(), a[9].cast<std::vector<int>>(), a[10].cast<RowMat>(),
                     a[11].cast<RowMat>(), a[12].cast<RowMat>(), a[13].cast<Vec>(),
                     a[14].cast<std::vector<int>>(), a[15].cast<std::vector<int>>(),
                     a[16].cast<double>());
}

PYBIND11_MODULE(_native_control, m) {
  m.doc() = "flexjoint's compiled controller step (see flexjoint.controllers.native_step)";
  m.attr("KNOWN") = int(KNOWN);
  m.attr("RIGID") = int(RIGID);
  m.attr("ADAPTIVE") = int(ADAPTIVE);
  m.attr("NO_TORQUE") = int(NO_TORQUE);
  m.attr("PLAIN") = int(PLAIN);
  m.attr("PER_PARAMETER") = int(PER_PARAMETER);
  m.attr("SINGLE") = int(SINGLE);
  py::class_<NativeController>(m, "Controller")
      .def(py::init([](const py::tuple& sys, int kind, bool rotor, const Vec& K_lD,
                       const Vec& Lambda_l, const Vec& k_I, double period, const Vec& I_m,
                       const Vec& B_m) {
             return NativeController(system_from(sys), kind, rotor, K_lD, Lambda_l, k_I, period,
                                     I_m, B_m);
           }),
           py::arg("system"), py::arg("kind"), py::arg("rotor_feedback"), py::arg("K_lD"),
           py::arg("Lambda_l"), py::arg("k_I"), py::arg("period"), py::arg("I_m"),
           py::arg("B_m"))
      .def("set_torque", &NativeController::set_torque)
      .def("set_adaptive", &NativeController::set_adaptive)
      .def("set_polynomial", &NativeController::set_polynomial)
      .def("set_parameters", &NativeController::set_parameters)
      .def("reset", &NativeController::reset)
      .def("get_prev", &NativeController::get_prev)
      .def("set_prev", &NativeController::set_prev)
      .def("jacobian", &NativeController::jacobian)
      .def("layout", &NativeController::layout)
      .def_property_readonly("n", &NativeController::n)
      .def_property_readonly("kappa", &NativeController::kappa)
      .def_property_readonly("parameters", &NativeController::parameters)
      .def("step", &NativeController::step);
}
