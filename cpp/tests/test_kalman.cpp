// kalman.hpp: the model-based filter's pieces against closed forms and an independent
// integration: the model's q_l'' and lambda (a pendulum; the planar two-link arm with its tip
// on a line, checked through the equations of motion it must satisfy), the rotor equation
// (16), one Runge-Kutta period, and the update and the prediction over a delay of estimate().
#include <cmath>
#include <functional>

#include <pinocchio/algorithm/rnea.hpp>

#include "check.hpp"
#include "kalman.hpp"
#include "planar.hpp"

using fj::RowMat;
using fj::Vec;

namespace {

using fj_test::kG;
using fj_test::planar;

// The pendulum of test_system.cpp with a flexible joint: link side M q'' = tau_s - G(q).
constexpr double kM = 2.0, kC = 0.3, kIzz = 0.02, kArm = 0.05;
constexpr double kK = 500.0, kIm = 0.4, kBm = 1.5, kT = 1e-3;

double inertia() { return kIzz + kM * kC * kC + kArm; }

// s' of the pendulum's filter state (q, q', tau_s, tau_s') under u, written out.
Vec closed_rate(const Vec& s, double u) {
  const double a = (s[2] - kM * kG * kC * std::cos(s[0])) / inertia();
  Vec ds(4);
  ds << s[1], a, s[3],
      (kK / kIm) * (u - kIm * a - kBm * s[1] - s[2]) - (kBm / kIm) * s[3];
  return ds;
}

fj::KalmanSettings pendulum_settings(double gain_q, double gain_t, int delay) {
  fj::KalmanSettings k;
  k.K = Vec::Constant(1, kK);
  k.Im = Vec::Constant(1, kIm);
  k.Bm = Vec::Constant(1, kBm);
  k.joint_gain = RowMat::Zero(4, 2);
  k.joint_gain.col(0).setConstant(gain_q);
  k.joint_gain.col(1).setConstant(gain_t);
  k.force_gain = Vec::Zero(0);
  k.delay = delay;
  k.period = kT;
  return k;
}

fj::KalmanCore pendulum(double gain_q = 0.0, double gain_t = 0.0, int delay = 0) {
  return fj::KalmanCore(planar({0.6}, {kM}, {kC}, {kIzz}, false, 0.0),
                        pendulum_settings(gain_q, gain_t, delay));
}

// One classical RK4 period of f, h = T (the test's own, on the closed form).
Vec rk4(const std::function<Vec(const Vec&)>& f, const Vec& s, double h) {
  const Vec k1 = f(s), k2 = f(s + 0.5 * h * k1), k3 = f(s + 0.5 * h * k2), k4 = f(s + h * k3);
  return s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

RowMat row(const Vec& s) { return RowMat(s.transpose()); }

void test_rate_is_the_pendulum_and_the_rotor_equation() {
  fj::KalmanCore f = pendulum();
  Vec s(4);
  s << 0.4, -0.7, 3.1, 12.0;
  RowMat ds(1, 4);
  Vec lam(0);
  const Vec u = Vec::Constant(1, 5.5);
  CHECK(f.rate(row(s), u, ds, lam) == fj::OK);
  const Vec want = closed_rate(s, 5.5);
  for (int j = 0; j < 4; ++j) CHECK_NEAR(ds(0, j), want[j], 1e-11 * (1.0 + std::abs(want[j])));
}

void test_one_period_is_one_runge_kutta_step_of_the_model() {
  fj::KalmanCore f = pendulum();
  Vec s(4);
  s << 0.4, -0.7, 3.1, 12.0;
  RowMat x = row(s);
  CHECK(f.predict(x, Vec::Constant(1, 5.5)) == fj::OK);
  const auto f_u = [](const Vec& y) { return closed_rate(y, 5.5); };
  const Vec want = rk4(f_u, s, kT);
  for (int j = 0; j < 4; ++j) CHECK_NEAR(x(0, j), want[j], 1e-11 * (1.0 + std::abs(want[j])));
  // and one period of the model to the accuracy of RK4 at T (a fine integration, 1000 steps)
  Vec fine = s;
  for (int i = 0; i < 1000; ++i) fine = rk4(f_u, fine, kT / 1000);
  for (int j = 0; j < 4; ++j) CHECK_NEAR(x(0, j), fine[j], 1e-7 * (1.0 + std::abs(fine[j])));
}

void test_estimate_updates_then_predicts_over_the_delay() {
  const double gq = 0.3, gt = 0.05;
  const int D = 2;
  fj::KalmanCore f = pendulum(gq, gt, D);
  CHECK(f.state_size() == 4 && f.delay() == D);
  Vec q(1), dq(1), ts(1), dts(1), lam(0);
  q << 0.41;
  dq << -0.69;
  ts << 3.2;
  dts << 11.0;
  const fj::KalmanReadings r{&q, &dq, &ts, &dts, &lam};
  Vec sent(3);  // the torques of ticks k-2, k-1, k (oldest first)
  sent << 5.0, 5.5, 6.0;
  double est[4], lagged[4];
  // tick 0: the readings are the estimate of tick 0, predicted 0 periods
  CHECK(f.estimate(0, r, nullptr, sent.data(), est, lagged) == fj::OK);
  CHECK_NEAR(est[0], 0.41, 0.0);
  CHECK_NEAR(est[2], 3.2, 0.0);
  CHECK_NEAR(lagged[1], -0.69, 0.0);
  // tick 5 (> D): predict the lagged state with sent[0], add the gains times the innovation,
  // then predict D periods with sent[1], sent[2]
  Vec x(4);
  x << 0.4, -0.7, 3.1, 12.0;
  CHECK(f.estimate(5, r, x.data(), sent.data(), est, lagged) == fj::OK);
  Vec s = rk4([](const Vec& y) { return closed_rate(y, 5.0); }, x, kT);
  const double e_q = q[0] - s[0], e_t = ts[0] - s[2];
  s.array() += gq * e_q + gt * e_t;
  for (int j = 0; j < 4; ++j) CHECK_NEAR(lagged[j], s[j], 1e-11 * (1.0 + std::abs(s[j])));
  s = rk4([](const Vec& y) { return closed_rate(y, 5.5); }, s, kT);
  s = rk4([](const Vec& y) { return closed_rate(y, 6.0); }, s, kT);
  for (int j = 0; j < 4; ++j) CHECK_NEAR(est[j], s[j], 1e-11 * (1.0 + std::abs(s[j])));
  // tick 1 (<= D): no new reading yet; the lagged state stays, predicted 1 period ahead
  CHECK(f.estimate(1, r, x.data(), sent.data(), est, lagged) == fj::OK);
  for (int j = 0; j < 4; ++j) CHECK_NEAR(lagged[j], x[j], 0.0);
  const Vec ahead = rk4([](const Vec& y) { return closed_rate(y, 6.0); }, x, kT);
  for (int j = 0; j < 4; ++j) CHECK_NEAR(est[j], ahead[j], 1e-11 * (1.0 + std::abs(ahead[j])));
}

void test_the_constrained_model_satisfies_its_equations_of_motion() {
  // two links, the tip on y = y0: M q'' + C q' + G = tau_s + J^T lambda and J q'' + J' q' = 0
  const fj::SystemDescription d = planar({1.0, 0.7}, {1.0, 0.8}, {0.5, 0.35}, {0.05, 0.03},
                                         true, 0.5);
  fj::KalmanSettings k = pendulum_settings(0.0, 0.0, 0);
  k.K = Vec::Constant(2, kK);
  k.Im = Vec::Constant(2, kIm);
  k.Bm = Vec::Constant(2, kBm);
  k.joint_gain = RowMat::Zero(8, 2);
  k.force_gain = Vec::Constant(1, 0.1);
  fj::KalmanCore f(d, k);
  CHECK(f.n() == 2 && f.kappa() == 1 && f.state_size() == 9);
  fj::System s = fj::make_system(d);  // an independent copy of the model
  Vec q(2), v(2), tau(2), a(2), lam(1);
  q << 0.3, -0.8;
  s.kinematics(q, nullptr);
  v << 0.7, -0.7 * s.J(0, 0) / s.J(0, 1);  // a velocity along the line: J_c q' = 0
  tau << 4.0, -1.5;
  CHECK(f.model_dynamics(q, v, tau, a, lam) == fj::OK);
  s.kinematics(q, &v);
  CHECK_NEAR((s.J * v)[0], 0.0, 1e-14);
  const Vec residual = pinocchio::rnea(s.model(), s.data(), q, v, a) - tau -
                       s.J.transpose() * lam;
  CHECK_NEAR(residual.cwiseAbs().maxCoeff(), 0.0, 1e-10);
  CHECK_NEAR((s.J * a + s.Jdot * v)[0], 0.0, 1e-10);
}

void test_bad_settings_are_refused() {
  const fj::SystemDescription d = planar({0.6}, {kM}, {kC}, {kIzz}, false, 0.0);
  fj::KalmanSettings k = pendulum_settings(0.0, 0.0, 0);
  k.size = 3;
  CHECK_THROWS(fj::KalmanCore(d, k), std::invalid_argument);
  k = pendulum_settings(0.0, 0.0, -1);
  CHECK_THROWS(fj::KalmanCore(d, k), std::invalid_argument);
  k = pendulum_settings(0.0, 0.0, 0);
  k.joint_gain = RowMat::Zero(5, 2);
  CHECK_THROWS(fj::KalmanCore(d, k), std::invalid_argument);
}

}  // namespace

int main() {
  test_rate_is_the_pendulum_and_the_rotor_equation();
  test_one_period_is_one_runge_kutta_step_of_the_model();
  test_estimate_updates_then_predicts_over_the_delay();
  test_the_constrained_model_satisfies_its_equations_of_motion();
  test_bad_settings_are_refused();
  return fj_test::finish("test_kalman");
}
