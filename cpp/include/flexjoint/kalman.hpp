// flexjoint core: the model-based estimator, a steady-state Kalman filter on the
// controller's own model (flexjoint/estimation/kalman.py, KalmanEstimator; docs/estimation.md).
//
// Per joint the state is (q_l, q_l', tau_s, tau_s') and, with the acceleration bias, the
// model's error d in q_l''; per constraint row the error b of the model's multiplier.
// One period of the prediction is one classical Runge-Kutta step of the model: q_l'' from
// the KKT system of (1) with (8) (the q_l'' of (15), Remark 2; model_dynamics of
// flexjoint/system/projected.py) and tau_s'' from the rotor equation (16). The gains are
// the steady-state ones Python computes (flexjoint/estimation/linear.py): this header only
// runs the filter. A delay of D ticks is compensated as the Python filter does: update the
// estimate of tick k - D, then predict D periods with the torques sent since.
// No Python here: the bindings are cpp/bindings/estimation.hpp; tests/test_estimation_native.py
// pins this filter to the Python one, cpp/tests/test_kalman.cpp to closed forms (CTest).
#pragma once

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/contact-dynamics.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <Eigen/Dense>

#include <stdexcept>
#include <utility>

#include "description.hpp"
#include "friction.hpp"
#include "system.hpp"

namespace fj {

// What the filter needs beyond the model: the drives of (16), its gains and its delay.
struct KalmanSettings {
  Vec K, Im, Bm;        // K_s [N m/rad], I_m [kg m^2], B_m [N m s/rad] (n,), link side
  RowMat joint_gain;    // (n * size, 2): joint i's steady-state gain is rows i*size..
  Vec force_gain;       // (kappa,): each constraint row's gain
  int size = 4;         // states per joint: 4, or 5 with the acceleration bias
  int delay = 0;        // D [ticks] it predicts over
  double period = 1e-3;  // T [s]
  // the model's link friction tau_fl (URDF damping and Coulomb), if it has one
  Vec link_damping, link_coulomb;
  double link_width = 0.1;
  bool link_friction = false;
};

// The readings of one tick (each of the sensor's tick k - D).
struct KalmanReadings {
  const Vec* q = nullptr;
  const Vec* dq = nullptr;
  const Vec* tau_s = nullptr;
  const Vec* dtau_s = nullptr;
  const Vec* lam = nullptr;
};

class KalmanCore {
 public:
  KalmanCore(const SystemDescription& d, KalmanSettings s)
      : sys_(make_system(d)), set_(std::move(s)), n_(sys_.n()), k_(sys_.kappa()) {
    const int m = set_.size;
    if (m != 4 && m != 5) throw std::invalid_argument("the filter has 4 or 5 states per joint");
    if (set_.K.size() != n_ || set_.Im.size() != n_ || set_.Bm.size() != n_)
      throw std::invalid_argument("the drives K_s, I_m, B_m must have n entries");
    if (set_.joint_gain.rows() != n_ * m || set_.joint_gain.cols() != 2)
      throw std::invalid_argument("the joint gains must be (n * size, 2)");
    if (set_.force_gain.size() != k_)
      throw std::invalid_argument("the force gains must have kappa entries");
    if (set_.delay < 0 || !(set_.period > 0))
      throw std::invalid_argument("the delay must be >= 0 ticks and the period > 0");
    if (set_.link_friction)
      lf_.set(set_.link_damping, set_.link_coulomb, set_.link_width, n_);
    for (Vec* v : {&q_, &dq_, &tau_, &net_, &a_}) v->resize(n_);
    dq1_.resize(n_ - k_);
    for (Vec* v : {&gamma_, &lam_, &plus_, &minus_, &b_, &lamf_, &dlam_}) v->resize(k_);
    for (RowMat* M : {&k1_, &k2_, &k3_, &k4_, &tmp_, &s_})
      M->resize(n_, m);
  }

  int n() const { return n_; }
  int kappa() const { return k_; }
  int size() const { return set_.size; }
  int delay() const { return set_.delay; }
  // Entries of the filter's own vector x: its lagged joint states, then b.
  int state_size() const { return set_.size * n_ + k_; }

  // q_l'' (n,) into `ddq` and lambda (kappa,) into `lam` of the model at (q, q', tau_s)
  // (flexjoint.system.projected.model_dynamics): Pinocchio's KKT solve with J q'' = -gamma,
  // gamma = -(J L' q^1'); ABA without constraints. Returns OK or SINGULAR.
  int model_dynamics(const Vec& q, const Vec& dq, const Vec& tau_s, Vec& ddq, Vec& lam) {
    Model& model = sys_.model();
    Data& data = sys_.data();
    const Vec* tau = &tau_s;
    if (lf_.active) {  // the model's link equation has tau_s - tau_fl(q')
      lf_.subtract_from(dq, tau_s, net_);
      tau = &net_;
    }
    if (k_ == 0) {
      ddq = pin::aba(model, data, q, dq, *tau);
      return OK;
    }
    const int status = sys_.reduced_kinematics(q, dq);
    if (status != OK) return status;
    const auto& ind = sys_.independent();
    for (int i = 0; i < n_ - k_; ++i) dq1_[i] = dq[ind[i]];
    gamma_.noalias() = -(sys_.J * (sys_.Ld * dq1_));
    pin::crba(model, data, q, pin::Convention::WORLD);
    pin::nonLinearEffects(model, data, q, dq);
    ddq = pin::forwardDynamics(model, data, *tau, sys_.J, gamma_, 0.0);
    lam = data.lambda_c;
    return OK;
  }

  // s' (n, size) into `ds` and lambda_model (kappa,) into `lam` at the joints `s` under the
  // torque u (n,) (KalmanEstimator.rate).
  int rate(const RowMat& s, const Vec& u, RowMat& ds, Vec& lam) {
    q_ = s.col(0);
    dq_ = s.col(1);
    tau_ = s.col(2);
    const int status = model_dynamics(q_, dq_, tau_, a_, lam);
    if (status != OK) return status;
    if (set_.size == 5) a_ += s.col(4);  // the model's error in q_l'', held over the period
    ds.col(0) = s.col(1);
    ds.col(1) = a_;
    ds.col(2) = s.col(3);
    // (16): tau_s'' = (K_s / I_m)(u - I_m q_l'' - B_m q_l' - tau_s) - (B_m / I_m) tau_s'
    const auto K = set_.K.array(), Im = set_.Im.array(), Bm = set_.Bm.array();
    ds.col(3) = ((K / Im) * (u.array() - Im * a_.array() - Bm * s.col(1).array() -
                             s.col(2).array()) -
                 (Bm / Im) * s.col(3).array())
                    .matrix();
    if (set_.size == 5) ds.col(4).setZero();
    return OK;
  }

  // The joints `s` (n, size) a period on under u (n,), in place: one classical RK4 step
  // (KalmanEstimator.predict).
  int predict(RowMat& s, const Vec& u) {
    const double h = set_.period;
    int st = rate(s, u, k1_, lam_);
    tmp_ = s + (0.5 * h) * k1_;
    if (st == OK) st = rate(tmp_, u, k2_, lam_);
    tmp_ = s + (0.5 * h) * k2_;
    if (st == OK) st = rate(tmp_, u, k3_, lam_);
    tmp_ = s + h * k3_;
    if (st == OK) st = rate(tmp_, u, k4_, lam_);
    if (st != OK) return st;
    s += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    return OK;
  }

  // lambda_model and its rate (kappa,) at `s` under u: central, along s', half a period
  // either side (KalmanEstimator.force).
  int force(const RowMat& s, const Vec& u, Vec& lam, Vec& dlam) {
    int st = rate(s, u, k1_, lam);
    const double h = 0.5 * set_.period;
    tmp_ = s + h * k1_;
    if (st == OK) st = rate(tmp_, u, k2_, plus_);
    tmp_ = s - h * k1_;
    if (st == OK) st = rate(tmp_, u, k3_, minus_);
    if (st != OK) return st;
    dlam = (plus_ - minus_) / (2.0 * h);
    return OK;
  }

  // One tick (KalmanEstimator.estimate): the readings `r` at tick `tick`, the filter's
  // vector x (state_size(); not read at tick 0) and the torques sent at the last D + 1
  // ticks, `sent` ((D + 1) * n, oldest first). Writes the estimate (q, q', tau_s, tau_s', lambda,
  // lambda': 4 n + 2 kappa) to `estimate` and the next x to `lagged`. Returns OK or
  // SINGULAR (then the outputs are unspecified).
  int estimate(int tick, const KalmanReadings& r, const double* x, const double* sent,
               double* estimate, double* lagged) {
    const int n = n_, m = set_.size, D = set_.delay;
    const auto sent_row = [&](int i) { return Eigen::Map<const Vec>(sent + i * n, n); };
    Vec& b = b_;
    int st = OK;
    if (tick == 0) {  // the first reading is the estimate of tick 0
      s_.setZero();
      s_.col(0) = *r.q;
      s_.col(1) = *r.dq;
      s_.col(2) = *r.tau_s;
      s_.col(3) = *r.dtau_s;
      st = rate(s_, sent_row(D), k1_, lam_);
      if (st != OK) return st;
      b = *r.lam - lam_;
    } else {
      s_ = Eigen::Map<const RowMat>(x, n, m);
      b = Eigen::Map<const Vec>(x + n * m, k_);
      if (tick > D) {  // a reading of tick k - D: predict the lagged estimate to it, update
        st = predict(s_, sent_row(0));
        if (st != OK) return st;
        for (int i = 0; i < n; ++i) {
          const double e_q = (*r.q)[i] - s_(i, 0), e_t = (*r.tau_s)[i] - s_(i, 2);
          for (int j = 0; j < m; ++j)
            s_(i, j) += set_.joint_gain(i * m + j, 0) * e_q + set_.joint_gain(i * m + j, 1) * e_t;
        }
        st = rate(s_, sent_row(0), k1_, lam_);
        if (st != OK) return st;
        b += set_.force_gain.cwiseProduct(*r.lam - lam_ - b);
      }
    }
    Eigen::Map<RowMat>(lagged, n, m) = s_;
    Eigen::Map<Vec>(lagged + n * m, k_) = b;
    const int ahead = tick < D ? tick : D;
    for (int i = D + 1 - ahead; i <= D; ++i) {
      st = predict(s_, sent_row(i));
      if (st != OK) return st;
    }
    st = force(s_, sent_row(D), lamf_, dlam_);
    if (st != OK) return st;
    for (int j = 0; j < 4; ++j) Eigen::Map<Vec>(estimate + j * n, n) = s_.col(j);
    Eigen::Map<Vec>(estimate + 4 * n, k_) = lamf_ + b;
    Eigen::Map<Vec>(estimate + 4 * n + k_, k_) = dlam_;
    return OK;
  }

 private:
  System sys_;
  KalmanSettings set_;
  int n_, k_;
  LinkFriction lf_;
  // work, sized once: a tick allocates nothing
  Vec q_, dq_, tau_, net_, a_, dq1_, gamma_, lam_, plus_, minus_, b_, lamf_, dlam_;
  RowMat k1_, k2_, k3_, k4_, tmp_, s_;
};

}  // namespace fj
