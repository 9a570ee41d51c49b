// flexjoint core: one control tick of the two-stage controller (two_stage.py) and of the
// rigid baseline (rigid.py), with the motion stages of motion.py (known (17), rigid,
// adaptive (25) with (31)) and the torque stages of torque.py ((20), robust (28) with law
// (40) or (30), in control_laws.hpp); tau_sd', tau_sd'' by differences or by the chain rule
// through the model (model_derivatives).
//
// No Python here: the stages' arrays come in named structs (MotionArrays, TorqueArrays),
// the tick's inputs and outputs as TickInput / TickOutput over the named layouts of
// layout.hpp. The kernel holds no run state: each tick takes the controller state (z,
// P_hat, the previous tau_sd and tau_sd') in and returns the next one. The adaptive
// stage's Pinocchio inertias are a cache of the last P_hat given (refreshed when it
// differs). Each function names the paper's equation it computes and the Python method it
// mirrors; the Python step stays the reference (tests/test_native_control.py,
// tests/test_native_model_derivatives.py pin the two together). The Python bindings
// (cpp/bindings/control.hpp) and the whole-run loop (cpp/bindings/run.hpp) drive it. Every
// Pinocchio call takes plain Vec / Mat arguments: one template instance each.
#pragma once

#include <pinocchio/algorithm/aba.hpp>

#include <Eigen/Dense>

#include <stdexcept>
#include <utility>
#include <vector>

#include "control_laws.hpp"
#include "friction.hpp"
#include "layout.hpp"
#include "system.hpp"

namespace fj {

// What one controller tick reads: the time t [s], what the controller feeds back (q, q':
// link or rotor angles), the measured force lambda and spring torques tau_s, tau_s' (n_f,),
// and lambda_d. reference_given: the reference rows were set (else the kernel evaluates
// its Polynomial or Spline at t).
struct TickInput {
  double t = 0.0;
  const Vec* q = nullptr;
  const Vec* dq = nullptr;
  const Vec* lam = nullptr;
  const Vec* lam_d = nullptr;
  const Vec* tau_s = nullptr;
  const Vec* dtau_s = nullptr;
  bool reference_given = false;
  const Vec* dlam = nullptr;  // lambda' (kappa,): with model derivatives only
};

// Where one tick writes (flexjoint.native.schema): its OUTPUT (u, tau_sd), its EXTRAS and
// the next MEMORY (which may be the memory it read: every input is read first).
struct TickOutput {
  double* output = nullptr;
  double* extras = nullptr;
  double* memory = nullptr;
};

// The arrays of a motion stage (its NativeSpec.arrays, flexjoint/controllers/motion.py):
// the gains of (17) and, by kind, the rotor arrays or the adaptive stage's.
struct MotionArrays {
  Vec K_lD, Lambda_l, k_I;               // (n,), (n - kappa,), (kappa,)
  Vec I_m, B_m;                          // RIGID: (n,)
  Vec P0, gamma_inv;                     // ADAPTIVE: (10 n,), (r,)
  std::vector<int> independent, dependent;  // ADAPTIVE: the base parameters (or empty)
  RowMat beta;                           // ADAPTIVE: (r, 10 n - r) (or empty)
  bool link_friction = false;            // the model's URDF link friction
  Vec link_damping, link_coulomb;        // (n,)
  double link_width = 0.1;
};

// The arrays of a torque stage (its NativeSpec.arrays, flexjoint/controllers/torque.py)
// with the flexible joints it acts on and the rotor damping of the rigid ones.
struct TorqueArrays {
  TorqueStageArrays law;          // P_t (4 n_f + 1,), K_tD, Lambda_t (n_f,), rho, epsilon
  std::vector<int> flexible;      // the n_f flexible joints
  Vec B_m_rigid;                  // (n,): u = tau_sd + B_m q' on the rigid joints
};

class Controller {
 public:
  // The motion stage `kind` ((17), its rigid variant, or (25) with (31)) on the system, with
  // its NativeSpec arrays: K_lD (n,), Lambda_l (n - kappa,), k_I (kappa,); RIGID: I_m, B_m
  // (n,); ADAPTIVE: P0 (10 n,), gamma_inv (r,), independent, dependent, beta
  // (BaseParameters, or empty ones). rotor_feedback: the rigid baseline's "q" is q_m;
  // period T [s].
  Controller(const SystemDescription& system, MotionKind kind, bool rotor_feedback,
             double period, const MotionArrays& motion)
      : sys_(make_system(system)),
        n_(sys_.n()),
        k_(sys_.kappa()),
        n1_(sys_.n_free()),
        kind_(kind),
        rotor_(rotor_feedback),
        T_(period),
        q_(n_), dq_(n_), tau_s_(n_), dtau_s_(n_), lam_(k_), lamd_(k_), z_(k_),
        ref0_(n1_), ref1_(n1_), ref2_(n1_),
        q1_(n1_), dq1_(n1_), v1_(n1_), dv1_(n1_), r_(n1_),
        w_(n_), dw_(n_), ff_(n_), b_(n_), tau_sd_(n_), Lr_(n_), gamma_(k_), ddq_(n_),
        d1_(n_), d2_(n_), prev_tau_(n_), prev_d1_(n_), zero_(Vec::Zero(n_)),
        C_(n_, n_), Y_(n_, 10 * n_), G_(n_) {
    if (kind < KNOWN || kind > ADAPTIVE) throw std::invalid_argument("unknown motion kind");
    KlD_ = motion.K_lD;
    Lam_l_ = motion.Lambda_l;
    kI_ = motion.k_I;
    if (KlD_.size() != n_ || Lam_l_.size() != n1_ || kI_.size() != k_)
      throw std::invalid_argument("motion gains do not fit the system");
    if (kind == RIGID) {
      Im_ = motion.I_m;
      Bm_ = motion.B_m;
      if (Im_.size() != n_ || Bm_.size() != n_)
        throw std::invalid_argument("rotor arrays I_m, B_m do not fit the system");
    }
    if (kind == ADAPTIVE) set_adaptive(motion);
    if (motion.link_friction)  // the model's URDF friction (MotionStage arrays)
      lf_.set(motion.link_damping, motion.link_coulomb, motion.link_width, n_);
    // rigid joints (docs/rigid_joints.md): their rotor inertia is the model's armature
    mixed_ = (sys_.model().armature.array() != 0.0).any();
  }

  // tau_sd' and tau_sd'' by the chain rule through the model (MODEL, MODEL_BACKWARD), with
  // jet step h [s], or by differences (DIFFERENCE); a two-stage controller on flexible
  // joints only (TwoStageController refuses the model's derivatives with rigid joints).
  void set_derivatives(Derivatives mode, double h) {
    if (mode < DIFFERENCE || mode > MODEL_BACKWARD)
      throw std::invalid_argument("unknown derivatives");
    if (mode != DIFFERENCE && !(h > 0)) throw std::invalid_argument("jet step must be > 0");
    if (mode != DIFFERENCE && (!two_stage() || nf_ != n_))
      throw std::invalid_argument("model derivatives need a torque stage on every joint");
    deriv_ = mode;
    h_ = h;
    for (Vec* v : {&jq_, &jv_, &jt_, &ap_, &am_, &dddq_, &sv_q_, &sv_dq_, &sv_tsd_, &sv_ddq_,
                   &rhs_, &f1_, &f2_})
      v->resize(n_);
    for (Vec* v : {&dz_, &sv_z_, &sv_lamd_}) v->resize(k_);
    dq1j_.resize(n1_);
    for (int j = 0; j < 2; ++j) {
      jet_lamd_[j].resize(k_);
      for (int r = 0; r < 3; ++r) jet_ref_[j][r].resize(n1_);
    }
    for (int r = 0; r < 3; ++r) sv_ref_[r].resize(n1_);
  }
  Derivatives derivatives() const { return deriv_; }
  // The time offset s_j [s] of jet j (MODEL: h, -h; MODEL_BACKWARD: -h, -2h).
  double jet_offset(int j) const {
    if (deriv_ == MODEL) return j == 0 ? h_ : -h_;
    return j == 0 ? -h_ : -2.0 * h_;
  }

  // The torque stage (20), or (28) with (40) / (30): law and its NativeSpec arrays P_t
  // (4 n_f + 1,), K_tD, Lambda_t (n_f,), and for PER_PARAMETER / SINGLE rho, epsilon; the
  // n_f flexible joints `flexible` and the rotor damping B_m (n,) whose rigid entries give
  // u = tau_sd + B_m q' on the rigid joints (TwoStageController._step_python).
  void set_torque(TorqueLaw law, const TorqueArrays& torque) {
    flex_ = torque.flexible;
    Bmr_ = torque.B_m_rigid;
    nf_ = static_cast<int>(flex_.size());
    if (Bmr_.size() != n_) throw std::invalid_argument("B_m_rigid must have n entries");
    rigid_.assign(n_, true);
    for (const int i : flex_) {
      if (i < 0 || i >= n_ || !rigid_[i])
        throw std::invalid_argument("flexible must list distinct joint indices in [0, n)");
      rigid_[i] = false;
    }
    tau_s_.resize(nf_);
    dtau_s_.resize(nf_);
    tsd_f_.resize(nf_);
    d1_f_.resize(nf_);
    d2_f_.resize(nf_);
    dq_f_.resize(nf_);
    ddq_f_.resize(nf_);
    tau_link_.resize(n_);
    u_.resize(n_);
    const int p = 4 * nf_ + 1;
    if (law < PLAIN || law > SINGLE) throw std::invalid_argument("unknown torque law");
    TorqueStageArrays a = torque.law;
    a.law = law;
    const int m = law == SINGLE ? 1 : law == PER_PARAMETER ? p : 0;
    if (a.P_t.size() != p || a.K_tD.size() != nf_ || a.Lambda_t.size() != nf_ ||
        a.rho.size() != m || a.epsilon.size() != m)
      throw std::invalid_argument("torque stage arrays do not fit the system");
    ts_ = std::move(a);
    tw_.resize(nf_, p, law != PLAIN);
  }

  // The reference q_d^1 of (17) evaluated in here (Polynomial / Spline.evaluate, rows 0..2).
  void set_polynomial(const RowMat& rows, Vec start, Vec goal, double duration) {
    poly_.set(rows, std::move(start), std::move(goal), duration, n1_);
    spline_.active = false;
  }
  void set_spline(const Vec& breaks, const RowMat& taylor, Vec first, Vec last, double t0,
                  double t1) {
    spline_.set(breaks, taylor, std::move(first), std::move(last), t0, t1, n1_);
    poly_.active = false;
  }

  const Mat& jacobian() const { return sys_.J; }
  int n() const { return n_; }
  int kappa() const { return k_; }
  int parameters() const { return r_par_; }
  bool two_stage() const { return ts_.law != NO_TORQUE; }
  int robust_terms() const { return static_cast<int>(tw_.du.size()); }
  bool evaluates_reference() const { return poly_.active || spline_.active; }

  // The layouts of a tick's output, extras and memory (flexjoint.native.schema OUTPUT,
  // EXTRAS, MEMORY), their sizes checked against this controller; after set_torque.
  void set_layouts(const Layout& output, const Layout& extras, const Layout& memory) {
    const Dims d{n_, nf_ ? nf_ : n_, k_, r_par_, robust_terms(), two_stage()};
    sf_ = StepFields::of(output, extras, memory, d);
    has_layouts_ = true;
  }
  const StepFields& fields() const { return sf_; }

  // One tick of (17)/(25), (15), (20)/(28), (31) (TwoStageController._step_python with a
  // torque stage, else RigidBaselineController._step_python) from `in` and the memory
  // (z, P_hat, and with has_prev the previous tau_sd, tau_sd'): writes the output, the
  // extras and the next memory of `out`. Returns OK, or SINGULAR where dPsi/dq^2 is (then
  // nothing is written).
  int tick(const TickInput& in, const double* memory, bool has_prev, const TickOutput& out) {
    if (!has_layouts_) throw std::invalid_argument("tick needs set_layouts(...) first");
    const StepFields& f = sf_;
    const bool two = two_stage();
    q_ = *in.q;
    dq_ = *in.dq;
    lam_ = *in.lam;
    lamd_ = *in.lam_d;
    z_ = Eigen::Map<const Vec>(memory + f.mz.start, k_);
    if (kind_ == ADAPTIVE) P_ = Eigen::Map<const Vec>(memory + f.mP.start, r_par_);
    if (!in.reference_given) {
      if (poly_.active) poly_.evaluate(in.t, ref0_, ref1_, ref2_);
      else if (spline_.active) spline_.evaluate(in.t, ref0_, ref1_, ref2_);
      else throw std::invalid_argument("no native reference: pass reference.motion(t)");
    }
    const bool prev = two && has_prev;
    if (two) {
      tau_s_ = *in.tau_s;
      dtau_s_ = *in.dtau_s;
      if (prev) {
        prev_tau_ = Eigen::Map<const Vec>(memory + f.mprev.start, n_);
        prev_d1_ = Eigen::Map<const Vec>(memory + f.mprev_d1.start, n_);
      }
    }
    if (deriv_ != DIFFERENCE) {
      if (in.dlam == nullptr) throw std::invalid_argument("model derivatives need lambda'");
      dlam_ = in.dlam;
      ref_given_ = in.reference_given;
    }
    const Vec* u = compute(prev, in.t);
    if (u == nullptr) return SINGULAR;
    const auto put = [](double* base, const Slice& at, const Vec& v) {
      if (at.size) Eigen::Map<Vec>(base + at.start, at.size) = v;
    };
    put(out.output, f.tau_sd, tau_sd_);
    put(out.extras, f.z, z_);
    if (kind_ == ADAPTIVE) put(out.extras, f.P, P_);
    if (two) {
      put(out.output, f.u, *u);
      put(out.extras, f.d1, d1_);
      put(out.extras, f.d2, d2_);
      put(out.extras, f.du, tw_.du);
    }
    advance();
    put(out.memory, f.mz, z_);
    if (kind_ == ADAPTIVE) put(out.memory, f.mP, P_post_);
    if (two) {
      put(out.memory, f.mprev, tau_sd_);
      put(out.memory, f.mprev_d1, d1_);
    } else if (out.memory != memory) {  // the rigid baseline keeps no differences
      Eigen::Map<Vec>(out.memory + f.mprev.start, n_) =
          Eigen::Map<const Vec>(memory + f.mprev.start, n_);
      Eigen::Map<Vec>(out.memory + f.mprev_d1.start, n_) =
          Eigen::Map<const Vec>(memory + f.mprev_d1.start, n_);
    }
    return OK;
  }

 protected:
  // One tick's arithmetic once its inputs are set (q_, dq_, lam_, lamd_, z_, P_, the
  // reference rows and, with a torque stage, tau_s_, dtau_s_, prev_tau_, prev_d1_): tau_sd_
  // of (17)/(25), the parameter rate of (31) and, with a torque stage, q''_hat of (15), the
  // differences d1_, d2_ of tau_sd and u of (20)/(28). Returns u (tau_sd_ without a torque
  // stage), or nullptr where dPsi/dq^2 is singular (tick() runs it, then advance()).
  const Vec* compute(bool has_prev, double t) {
    if (desired_torque() != OK) return nullptr;
    if (kind_ == ADAPTIVE) parameter_rate();
    if (ts_.law == NO_TORQUE) return &tau_sd_;
    link_acceleration();
    if (deriv_ == DIFFERENCE)
      backward_differences(tau_sd_, has_prev ? &prev_tau_ : nullptr,
                           has_prev ? &prev_d1_ : nullptr, T_, d1_, d2_);
    else if (model_derivatives(t) != OK)
      return nullptr;
    return &torque_stage_input();
  }

  // tau_sd' and tau_sd'' into d1_, d2_ by the chain rule through the model
  // (TwoStageController._model_derivatives): the third derivative j of q from the model's
  // link accelerations at the jets (q +- h q' + h^2/2 q'', q' +- h q'', tau_s +- h tau_s'),
  // then tau_sd of (17)/(25) at the states s_1, s_2 along the cubic (q, q', q'', j), z
  // along lambda - lambda_d and lambda', P_hat along its rate; central or one-sided
  // quotients. Every member the rest of the tick reads is restored. Returns OK or SINGULAR.
  int model_derivatives(double t) {
    const double h = h_;
    sv_q_ = q_;
    sv_dq_ = dq_;
    sv_z_ = z_;
    sv_tsd_ = tau_sd_;
    sv_ddq_ = ddq_;
    sv_lamd_ = lamd_;
    sv_ref_[0] = ref0_;
    sv_ref_[1] = ref1_;
    sv_ref_[2] = ref2_;
    if (kind_ == ADAPTIVE) sv_P_ = P_;
    jq_ = sv_q_ + h * sv_dq_ + (0.5 * h * h) * sv_ddq_;
    jv_ = sv_dq_ + h * sv_ddq_;
    jt_ = tau_s_ + h * dtau_s_;
    if (reduced_acceleration(jq_, jv_, jt_, ap_) != OK) return SINGULAR;
    jq_ = sv_q_ - h * sv_dq_ + (0.5 * h * h) * sv_ddq_;
    jv_ = sv_dq_ - h * sv_ddq_;
    jt_ = tau_s_ - h * dtau_s_;
    if (reduced_acceleration(jq_, jv_, jt_, am_) != OK) return SINGULAR;
    dddq_ = (ap_ - am_) / (2.0 * h);
    dz_ = lam_ - sv_lamd_;
    int status = OK;
    for (int j = 0; j < 2 && status == OK; ++j) {
      const double s = jet_offset(j);
      q_ = sv_q_ + s * sv_dq_ + (s * s / 2) * sv_ddq_ + (s * s * s / 6) * dddq_;
      dq_ = sv_dq_ + s * sv_ddq_ + (s * s / 2) * dddq_;
      z_ = sv_z_ + s * dz_ + (s * s / 2) * (*dlam_);
      if (kind_ == ADAPTIVE) P_ = sv_P_ + s * rate_;
      if (!ref_given_ && poly_.active) {
        poly_.evaluate(t + s, ref0_, ref1_, ref2_);
      } else if (!ref_given_ && spline_.active) {
        spline_.evaluate(t + s, ref0_, ref1_, ref2_);
      } else {
        ref0_ = jet_ref_[j][0];
        ref1_ = jet_ref_[j][1];
        ref2_ = jet_ref_[j][2];
      }
      lamd_ = jet_lamd_[j];
      status = desired_torque();
      (j == 0 ? f1_ : f2_) = tau_sd_;
    }
    q_ = sv_q_;
    dq_ = sv_dq_;
    z_ = sv_z_;
    tau_sd_ = sv_tsd_;
    ddq_ = sv_ddq_;
    lamd_ = sv_lamd_;
    ref0_ = sv_ref_[0];
    ref1_ = sv_ref_[1];
    ref2_ = sv_ref_[2];
    if (kind_ == ADAPTIVE) P_ = sv_P_;
    if (status != OK) return status;
    if (deriv_ == MODEL_BACKWARD) {  // s = 0, -h, -2h: never past the tick
      d1_ = (3.0 * tau_sd_ - 4.0 * f1_ + f2_) / (2.0 * h);
      d2_ = (tau_sd_ - 2.0 * f1_ + f2_) / (h * h);
    } else {
      d1_ = (f1_ - f2_) / (2.0 * h);
      d2_ = (f1_ - 2.0 * tau_sd_ + f2_) / (h * h);
    }
    return OK;
  }

  // The model's q_l'' (n,) at (q, q', tau_s) from scratch, by (15)'s reduced form:
  // q^1'' = (L^T D L)^-1 L^T (tau_s - tau_fl - D L' q^1' - C q' - G), q'' = L q^1'' + L' q^1'
  // (ConstrainedMotionStage.link_acceleration without terms); ABA when kappa = 0.
  int reduced_acceleration(const Vec& q, const Vec& dq, const Vec& tau, Vec& out) {
    auto& model = sys_.model();
    auto& data = sys_.data();
    if (kind_ == ADAPTIVE) sync_model(P_);  // the inertias of this tick's estimate
    const Vec* t = &tau;
    if (lf_.active) {
      lf_.subtract_from(dq, tau, tau_net_);
      t = &tau_net_;
    }
    if (k_ == 0) {
      out = pin::aba(model, data, q, dq, *t);
      return OK;
    }
    if (sys_.reduced_kinematics(q, dq) != OK) return SINGULAR;
    const auto& ind = sys_.independent();
    for (int i = 0; i < n1_; ++i) dq1j_[i] = dq[ind[i]];
    pin::crba(model, data, q);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    pin::nonLinearEffects(model, data, q, dq);
    const Mat& L = sys_.L;
    const Vec Lddq = sys_.Ld * dq1j_;
    rhs_ = *t - data.M * Lddq - data.nle;
    const Mat LtDL = L.transpose() * data.M * L;
    const Vec ddq1 = LtDL.partialPivLu().solve(L.transpose() * rhs_);
    out = L * ddq1 + Lddq;
    return OK;
  }

  // The input u (n,) of the torque stage (20) / (28), after link_acceleration and the
  // differences d1_, d2_ of tau_sd: on every joint, or on the flexible ones with
  // u = tau_sd + B_m q' on the rigid ones (docs/rigid_joints.md).
  const Vec& torque_stage_input() {
    if (nf_ == n_) {
      torque_input(ts_, tau_s_, dtau_s_, dq_, ddq_, tau_sd_, d1_, d2_, tw_);
      return tw_.u;
    }
    for (int k = 0; k < nf_; ++k) {
      const int i = flex_[k];
      tsd_f_[k] = tau_sd_[i];
      d1_f_[k] = d1_[i];
      d2_f_[k] = d2_[i];
      dq_f_[k] = dq_[i];
      ddq_f_[k] = ddq_[i];
    }
    torque_input(ts_, tau_s_, dtau_s_, dq_f_, ddq_f_, tsd_f_, d1_f_, d2_f_, tw_);
    for (int i = 0; i < n_; ++i)
      if (rigid_[i]) u_[i] = tau_sd_[i] + Bmr_[i] * dq_[i];
    for (int k = 0; k < nf_; ++k) u_[flex_[k]] = tw_.u[k];
    return u_;
  }

  // The adaptive stage's arrays for (25), (31) (AdaptiveMotionStage: P0, Gamma^-1, basis).
  void set_adaptive(const MotionArrays& motion) {
    P0_ = motion.P0;
    gamma_inv_ = motion.gamma_inv;
    basis_.independent = motion.independent;
    basis_.dependent = motion.dependent;
    basis_.beta = Mat(motion.beta);
    basis_.base = !basis_.independent.empty();
    const auto& bind = basis_.independent;
    const auto& bdep = basis_.dependent;
    const int r = basis_.base ? static_cast<int>(bind.size()) : 10 * n_;
    if (P0_.size() != 10 * n_ || gamma_inv_.size() != r ||
        (basis_.base && (bind.size() + bdep.size() != std::size_t(10 * n_) ||
                         basis_.beta.rows() != r ||
                         basis_.beta.cols() != static_cast<int>(bdep.size()))))
      throw std::invalid_argument("adaptive stage arrays do not fit the system");
    basis_.P0_dep.resize(static_cast<int>(bdep.size()));
    for (std::size_t j = 0; j < bdep.size(); ++j) basis_.P0_dep[j] = P0_[bdep[j]];
    r_par_ = r;
    P_.resize(r);
    P_post_.resize(r);
    rate_.resize(r);
    Yb_.resize(n_, r);
    P_full_.resize(10 * n_);
  }

  // eq. (17): tau_sd = D L v^1' + B v^1 + G - K_lD L r_l - F_c with B = D L' + C L (12),
  // v^1 = q_d^1' - Lambda_l (q^1 - q_d^1), r_l = q^1' - v^1, F_c = J_c^T (lambda_d - k_I z);
  // RIGID: on D + I_m, C + B_m; eq. (25): the bracket as Y^1 P_hat (ADAPTIVE)
  // (ConstrainedMotionStage.desired_torque with each stage's feedforward).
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
      const Mat& Y = basis_.base ? Yb_ : Y_;
      ff_.noalias() = Y * P_;
      if (mixed_) ff_ += model.armature.cwiseProduct(dw_);  // the rigid rotors: known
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
    if (lf_.active) lf_.add_to(dq_, tau_sd_);  // + d q' + f_c tanh(q'/w) (friction.hpp)
    if (k_) tau_sd_.noalias() -= sys_.J.transpose() * (lamd_ - kI_.cwiseProduct(z_));
    return OK;
  }

  // eq. (25)'s regressor Y^1 with Y P = D w' + C(q, q') w + G, by the exact 3-call
  // polarization Y = [R(q' + w, 2 w') - R(q' - w, -2 w')] / 4 + R(0, 0) of Pinocchio's
  // torque regressor R (flexjoint.system.regressors.slotine_li_regressor; Y_ (n, 10 n), Yb_ the
  // base columns).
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
    if (basis_.base)
      for (int c = 0; c < r_par_; ++c) Yb_.col(c) = Y_.col(basis_.independent[c]);
  }

  // eq. (31): P_hat' = -Gamma^-1 Y^T L r_l (AdaptiveMotionStage.parameter_rate).
  void parameter_rate() {
    const Mat& Y = basis_.base ? Yb_ : Y_;
    rate_.noalias() = Y.transpose() * Lr_;
    rate_ = -gamma_inv_.cwiseProduct(rate_);
  }

  // eq. (15) (Remark 2): the model's q_l'' as the KKT solution with J q'' = -gamma,
  // gamma = -(J L' q1'); aba when kappa = 0 (ConstrainedMotionStage.link_acceleration).
  void link_acceleration() {
    auto& model = sys_.model();
    auto& data = sys_.data();
    if (kind_ == ADAPTIVE) sync_model(P_);  // the inertias of this tick's estimate
    // the torque on each link: tau_s on flexible joints, tau_sd on rigid ones
    const Vec* tau = &tau_s_;
    if (nf_ != n_) {
      tau_link_ = tau_sd_;
      for (int k = 0; k < nf_; ++k) tau_link_[flex_[k]] = tau_s_[k];
      tau = &tau_link_;
    }
    if (lf_.active) {  // less the model's link friction
      lf_.subtract_from(dq_, *tau, tau_net_);
      tau = &tau_net_;
    }
    if (k_ == 0) {
      ddq_ = pin::aba(model, data, q_, dq_, *tau);
      return;
    }
    gamma_.noalias() = -(sys_.J * (sys_.Ld * dq1_));
    if (kind_ == ADAPTIVE) {  // the regressor left data.M and data.nle unset
      pin::crba(model, data, q_);
      pin::nonLinearEffects(model, data, q_, dq_);
    } else {
      data.nle = b_;  // C q' + G; data.M holds D (desired_torque)
    }
    ddq_ = pin::forwardDynamics(model, data, *tau, sys_.J, gamma_);
  }

  // The state one period on, rectangle rule: z + T (lambda - lambda_d) of (17) and
  // P_hat + T P_hat' of (31) (MotionStage.advance).
  void advance() {
    z_ = z_ + T_ * (lam_ - lamd_);
    if (kind_ == ADAPTIVE) P_post_ = P_ + T_ * rate_;
  }

  // The Pinocchio inertias of the estimate P_hat (AdaptiveMotionStage.sync_model); a cache:
  // nothing to do when the model has them already.
  void sync_model(const Vec& P_hat) {
    if (synced_.size() == P_hat.size() && synced_ == P_hat) return;
    basis_.expand(P_hat, P_full_);
    auto& model = sys_.model();
    for (int j = 1; j < model.njoints; ++j) {
      const Eigen::Matrix<double, 10, 1> pi = P_full_.segment<10>(10 * (j - 1));
      model.inertias[j] = pin::Inertia::FromDynamicParameters(pi);
    }
    synced_ = P_hat;
  }

  System sys_;
  int n_, k_, n1_, kind_;
  int nf_ = 0;
  bool rotor_, mixed_ = false;
  std::vector<int> flex_;
  std::vector<bool> rigid_;
  Vec Bmr_, tsd_f_, d1_f_, d2_f_, dq_f_, ddq_f_, tau_link_, u_;
  Vec KlD_, Lam_l_, kI_;
  double T_;
  Vec Im_, Bm_;
  // torque stage
  TorqueStageArrays ts_;
  TorqueWork tw_;
  // adaptive stage
  ParameterBasis basis_;
  int r_par_ = 0;
  Vec P0_, gamma_inv_, P_, P_post_, rate_, P_full_, synced_;
  // native references (at most one active)
  PolynomialReference poly_;
  SplineReference spline_;
  // inputs and work
  Vec q_, dq_, tau_s_, dtau_s_, lam_, lamd_, z_, ref0_, ref1_, ref2_;
  Vec q1_, dq1_, v1_, dv1_, r_, w_, dw_, ff_, b_, tau_sd_, Lr_, gamma_, ddq_;
  Vec d1_, d2_, prev_tau_, prev_d1_, zero_, va_, aa_;
  Mat C_, Y_, Yb_;
  Vec G_;
  LinkFriction lf_;  // the model's link friction (inactive without one)
  Vec tau_net_;
  // model derivatives (set_derivatives): the jets' inputs and work, the tick's values saved
  Derivatives deriv_ = DIFFERENCE;
  double h_ = 0.0;
  const Vec* dlam_ = nullptr;
  bool ref_given_ = false;
  Vec jet_lamd_[2], jet_ref_[2][3], sv_ref_[3];
  Vec jq_, jv_, jt_, ap_, am_, dddq_, dz_, sv_q_, sv_dq_, sv_z_, sv_tsd_, sv_ddq_, sv_lamd_,
      sv_P_, dq1j_, rhs_, f1_, f2_;
  StepFields sf_;  // set_layouts
  bool has_layouts_ = false;
};

}  // namespace fj
