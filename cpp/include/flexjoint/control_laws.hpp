// flexjoint native kernels: the pieces of one control tick that need no model: the
// polynomial and spline references q_d^1(t), the backward differences of tau_sd, the torque laws
// (20), (28), (30), (40), and the expansion of a base-parameter estimate. control.hpp
// composes them with the motion laws (17), (25), (31) and the q'' estimate (15).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "system.hpp"

namespace fj {

// The motion stages the kernel reproduces (flexjoint/controllers/motion.py); Python reads
// the names from the module (NativeSpec.kind of a stage's native_spec()).
enum MotionKind { KNOWN = 0, RIGID = 1, ADAPTIVE = 2 };
// The torque laws (flexjoint/controllers/torque.py); NO_TORQUE: the rigid baseline u = tau_sd.
enum TorqueLaw { NO_TORQUE = -1, PLAIN = 0, PER_PARAMETER = 1, SINGLE = 2 };
// Where tau_sd' and tau_sd'' come from (TwoStageController's `derivatives`): backward
// differences of tau_sd over the ticks, or the chain rule through the model, central
// (MODEL: jets at +h, -h) or one-sided (MODEL_BACKWARD: jets at -h, -2h).
enum Derivatives { DIFFERENCE = 0, MODEL = 1, MODEL_BACKWARD = 2 };

// The reference q_d^1(t) of (17) (C^4 by A2) of a flexjoint.controllers.trajectories.Polynomial
// (Polynomial.evaluate):
// rows (>= 3, order + 1) = Polynomial._derivative_rows, q_d^1 = start + s(t / T) (goal - start).
struct PolynomialReference {
  bool active = false;
  Mat rows;
  Vec start, goal, delta, powers;
  double duration = 1.0;

  void set(const RowMat& r, Vec s, Vec g, double T, Eigen::Index n1) {
    if (r.rows() < 3 || s.size() != n1 || g.size() != n1 || !(T > 0))
      throw std::invalid_argument("polynomial reference does not fit the system");
    active = true;
    rows = Mat(r);
    start = std::move(s);
    goal = std::move(g);
    delta = goal - start;
    duration = T;
    powers.resize(rows.cols());
  }

  // q_d^1, q_d^1', q_d^1'' at t [s] into r0, r1, r2 (held at the ends).
  void evaluate(double t, Vec& r0, Vec& r1, Vec& r2) {
    if (t <= 0 || t >= duration) {
      r0 = t <= 0 ? start : goal;
      r1.setZero();
      r2.setZero();
      return;
    }
    const double x = t / duration;
    for (int j = 0; j < powers.size(); ++j) powers[j] = std::pow(x, static_cast<double>(j));
    const double s0 = rows.row(0).dot(powers), s1 = rows.row(1).dot(powers),
                 s2 = rows.row(2).dot(powers);
    r0 = s0 * delta + start;
    r1 = s1 * delta;
    r2 = s2 * delta;
  }
};

// The reference q_d^1(t) of a flexjoint.controllers.trajectories.Spline (Spline.evaluate, rows 0..2):
// piece i on [breaks_i, breaks_i+1) is sum_j c_ij (t - breaks_i)^j / j!, c_ij its j-th
// derivative at breaks_i (Spline.pieces(): (P, k, n1) stacked as (P k, n1)); held at the
// first / last sample outside (t0, t1).
struct SplineReference {
  bool active = false;
  std::vector<double> breaks;
  Mat taylor;  // (P k, n1): piece i in rows i k .. i k + k - 1
  Vec first, last, w, inv_fact;
  double t0 = 0.0, t1 = 0.0;
  Eigen::Index k = 0;

  void set(const Vec& b, const RowMat& c, Vec f, Vec l, double start, double end,
           Eigen::Index n1) {
    const Eigen::Index P = b.size();
    if (P < 1 || c.rows() % P != 0 || c.rows() / P < 3 || c.cols() != n1 || f.size() != n1 ||
        l.size() != n1 || !(end > start))
      throw std::invalid_argument("spline reference does not fit the system");
    active = true;
    breaks.assign(b.data(), b.data() + P);
    taylor = Mat(c);
    first = std::move(f);
    last = std::move(l);
    t0 = start;
    t1 = end;
    k = c.rows() / P;
    w.resize(k);
    inv_fact.resize(k);
    double fact = 1.0;
    for (Eigen::Index j = 0; j < k; ++j) {
      if (j) fact *= static_cast<double>(j);
      inv_fact[j] = 1.0 / fact;
    }
  }

  // q_d^1, q_d^1', q_d^1'' at t [s] into r0, r1, r2.
  void evaluate(double t, Vec& r0, Vec& r1, Vec& r2) {
    if (t <= t0 || t >= t1) {
      r0 = t <= t0 ? first : last;
      r1.setZero();
      r2.setZero();
      return;
    }
    const auto at = std::upper_bound(breaks.begin(), breaks.end(), t) - breaks.begin() - 1;
    const double s = t - breaks[static_cast<std::size_t>(at)];
    for (Eigen::Index j = 0; j < k; ++j) w[j] = std::pow(s, static_cast<double>(j)) * inv_fact[j];
    const auto c = taylor.middleRows(at * k, k);
    r0.noalias() = c.transpose() * w;
    r1.noalias() = c.bottomRows(k - 1).transpose() * w.head(k - 1);
    r2.noalias() = c.bottomRows(k - 2).transpose() * w.head(k - 2);
  }
};

// The inputs tau_sd' and tau_sd'' of (20)/(28) as backward differences over the period T from
// the previous tick's
// tau_sd and tau_sd' (zero on the first tick, prev == nullptr): the "difference" source of
// the torque stage's inputs (TwoStageController._difference_derivatives).
inline void backward_differences(const Vec& tau_sd, const Vec* prev_tau, const Vec* prev_d1,
                                 double T, Vec& d1, Vec& d2) {
  if (prev_tau == nullptr) {
    d1.setZero();
    d2.setZero();
    return;
  }
  d1 = (tau_sd - *prev_tau) / T;
  d2 = (d1 - *prev_d1) / T;
}

// The torque stage's parameters: law, P_t = [I_ts, B_ts, I_m, B_m, 1] (4 n + 1,), K_tD,
// Lambda_t (n,), and the robust bounds rho, epsilon ((4 n + 1,) for (40), (1,) for (30)).
struct TorqueStageArrays {
  int law = NO_TORQUE;
  Vec P_t, K_tD, Lambda_t, rho, epsilon;
};

// Work vectors and outputs of torque_input.
struct TorqueWork {
  Vec v_t, dv_t, r_t, w, du, P_law, u;
  void resize(int n, int p, bool robust) {
    v_t.resize(n);
    dv_t.resize(n);
    r_t.resize(n);
    w.resize(p);
    du.resize(robust ? p : 0);
    P_law.resize(p);
    u.resize(n);
  }
};

// eq. (20): u = Y_t(v_t', v_t, q'', q', tau_s) P_t - K_tD r_t with v_t = tau_sd' - Lambda_t e_t,
// e_t = tau_s - tau_sd, r_t = tau_s' - v_t; eq. (28): the same with P_t + Delta_u, where
// Delta_u is law (40) per parameter (rho_i, epsilon_i) or law (30) with one bound, from
// w = Y_t^T r_t (JointTorqueStage.control / RobustTorqueStage.control, _law, delta_u).
inline void torque_input(const TorqueStageArrays& a, const Vec& tau_s, const Vec& dtau_s,
                         const Vec& dq, const Vec& ddq, const Vec& tau_sd, const Vec& d1,
                         const Vec& d2, TorqueWork& k) {
  const auto n = tau_s.size();
  k.v_t = d1 - a.Lambda_t.cwiseProduct(tau_s - tau_sd);
  k.dv_t = d2 - a.Lambda_t.cwiseProduct(dtau_s - d1);
  k.r_t = dtau_s - k.v_t;
  const Vec* P = &a.P_t;
  if (a.law != PLAIN) {
    k.w.segment(0, n) = k.dv_t.cwiseProduct(k.r_t);
    k.w.segment(n, n) = k.v_t.cwiseProduct(k.r_t);
    k.w.segment(2 * n, n) = ddq.cwiseProduct(k.r_t);
    k.w.segment(3 * n, n) = dq.cwiseProduct(k.r_t);
    k.w[4 * n] = tau_s.dot(k.r_t);
    if (a.law == SINGLE) {  // (30)
      const double norm = k.w.norm(), rho = a.rho[0], eps = a.epsilon[0];
      if (norm > eps)
        k.du = (-rho * k.w) / norm;
      else
        k.du = -(rho / eps) * k.w;
    } else {  // (40)
      for (int i = 0; i < k.w.size(); ++i) {
        const double abs_w = std::abs(k.w[i]);
        const double sign = k.w[i] > 0 ? 1.0 : (k.w[i] < 0 ? -1.0 : 0.0);
        k.du[i] = abs_w > a.epsilon[i] ? -a.rho[i] * sign : -(a.rho[i] / a.epsilon[i]) * k.w[i];
      }
    }
    k.P_law = a.P_t + k.du;
    P = &k.P_law;
  }
  const Vec& p = *P;
  k.u = p.segment(0, n).cwiseProduct(k.dv_t) + p.segment(n, n).cwiseProduct(k.v_t) +
        p.segment(2 * n, n).cwiseProduct(ddq) + p.segment(3 * n, n).cwiseProduct(dq) +
        p[4 * n] * tau_s - a.K_tD.cwiseProduct(k.r_t);
}

// The full inertial parameters (10 n,) that an estimate P_hat of (25) stands for
// (AdaptiveMotionStage.
// full_parameters): P_hat itself, or BaseParameters.expand with the dependent entries of P0.
struct ParameterBasis {
  bool base = false;
  std::vector<int> independent, dependent;
  Mat beta;    // (r, 10 n - r)
  Vec P0_dep;  // P0 at the dependent entries

  void expand(const Vec& P_hat, Vec& P_full) const {
    if (!base) {
      P_full = P_hat;
      return;
    }
    for (std::size_t j = 0; j < dependent.size(); ++j) P_full[dependent[j]] = P0_dep[j];
    const Vec Pi = P_hat - beta * P0_dep;
    for (std::size_t c = 0; c < independent.size(); ++c) P_full[independent[c]] = Pi[c];
  }
};

}  // namespace fj
