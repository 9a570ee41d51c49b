// friction.hpp: link friction, motor Coulomb + Stribeck friction and torque limits against
// their formulas (docs/friction.md) evaluated here term by term.
#include <cmath>

#include "check.hpp"
#include "friction.hpp"

using fj::Vec;

static void test_link_friction() {
  fj::LinkFriction f;
  CHECK(!f.active);
  Vec d(2), fc(2), v(2), tau(2), out(2);
  d << 0.5, 2.0;
  fc << 1.0, 0.0;
  v << 0.3, -1.5;
  tau << 4.0, -2.0;
  f.set(d, fc, 0.1, 2);
  CHECK(f.active);
  f.subtract_from(v, tau, out);
  for (int i = 0; i < 2; ++i)
    CHECK_NEAR(out[i], tau[i] - d[i] * v[i] - fc[i] * std::tanh(v[i] / 0.1), 1e-15);
  Vec back = out;
  f.add_to(v, back);  // the compensation undoes the friction
  for (int i = 0; i < 2; ++i) CHECK_NEAR(back[i], tau[i], 1e-14);
  CHECK_THROWS(f.set(d, fc, 0.0, 2), std::invalid_argument);
  CHECK_THROWS(f.set(d, fc, 0.1, 3), std::invalid_argument);
}

static void test_motor_friction() {
  fj::MotorFriction f;
  Vec Fc(3), Fs(3), vs(3), w(3), v(3), u(3);
  Fc << 0.2, 0.2, 0.2;
  Fs << 0.5, 0.5, 0.5;
  vs << 0.1, 0.1, 0.1;
  w << 1e-3, 1e-3, 1e-3;
  v << 0.0, 0.1, -10.0;
  u << 1.0, 1.0, 1.0;
  f.set(Fc, Fs, vs, w, 3);
  f.subtract_from(v, u);
  CHECK_BITS(u[0], 1.0);  // at rest: tanh(0) = 0
  // at v = v_s: F_c + (F_s - F_c) e^-1, tanh(100) = 1 in binary64
  CHECK_NEAR(u[1], 1.0 - (0.2 + 0.3 * std::exp(-1.0)), 1e-15);
  // far beyond v_s: the Coulomb level, against the motion
  CHECK_NEAR(u[2], 1.0 + 0.2, 1e-15);
  CHECK_THROWS(f.set(Fc, Fs, vs, Vec(2), 3), std::invalid_argument);
}

static void test_torque_limit() {
  fj::TorqueLimit lim;
  Vec u(3);
  u << -5.0, 0.5, 7.0;
  CHECK(lim.applied(u) == u);  // inactive: untouched
  Vec bound(3);
  bound << 1.0, 1.0, INFINITY;
  lim.set(bound, 3);
  const Vec a = lim.applied(u);
  CHECK_BITS(a[0], -1.0);
  CHECK_BITS(a[1], 0.5);
  CHECK_BITS(a[2], 7.0);
  CHECK_THROWS(lim.set(bound, 2), std::invalid_argument);
}

int main() {
  test_link_friction();
  test_motor_friction();
  test_torque_limit();
  return fj_test::finish("test_friction");
}
