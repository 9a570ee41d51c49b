// controller.hpp: one tick of the known-model motion stage (17) without Python, on the
// planar two-link arm with its tip held on the line y = y0, against closed forms: at rest on
// a constant reference, tau_sd = G(q) - J_c^T (lambda_d - k_I z), and the force integral
// advances by T (lambda - lambda_d); bad arrays are refused.
#include <cmath>
#include <map>
#include <string>

#include "check.hpp"
#include "controller.hpp"
#include "planar.hpp"

using fj::RowMat;
using fj::Slice;
using fj::Vec;

namespace {

using fj_test::kG;
using fj_test::planar;

constexpr double kL1 = 1.0, kL2 = 0.7, kY0 = 0.5;
constexpr double kM1 = 1.0, kM2 = 0.8, kC1 = 0.5, kC2 = 0.35;

fj::SystemDescription arm() {
  return planar({kL1, kL2}, {kM1, kM2}, {kC1, kC2}, {0.05, 0.03}, true, kY0);
}

fj::MotionArrays gains() {
  fj::MotionArrays a;
  a.K_lD = Vec::Constant(2, 20.0);
  a.Lambda_l = Vec::Constant(1, 5.0);
  a.k_I = Vec::Constant(1, 0.5);
  return a;
}

// The layouts flexjoint.native.schema gives a rigid-baseline step (no torque stage).
void set_layouts(fj::Controller& c) {
  const fj::Layout out("OUTPUT", {{"tau_sd", Slice{0, 2}}});
  const fj::Layout extras("EXTRAS", {{"z", Slice{0, 1}}});
  const fj::Layout memory("MEMORY", {{"z", Slice{0, 1}},
                                     {"P_hat", Slice{1, 0}},
                                     {"tau_sd_prev", Slice{1, 2}},
                                     {"tau_sd_dot_prev", Slice{3, 2}}});
  c.set_layouts(out, extras, memory);
}

void test_at_rest_on_the_reference_the_torque_holds_gravity_and_the_force() {
  const fj::SystemDescription d = arm();
  fj::Controller c(d, fj::KNOWN, false, 1e-3, gains());
  set_layouts(c);
  CHECK(c.n() == 2 && c.kappa() == 1 && !c.two_stage());
  // a configuration on the line: q2 = sigma(q1)
  fj::System s = fj::make_system(d);
  Vec q1(1), q2(1);
  q1 << 0.3;
  q2 << -0.5;
  double residual = 0.0;
  int nudges = 0;
  CHECK(s.sigma(q1, q2, 1e-13, 50, residual, nudges) == fj::OK);
  const Vec q = s.full(q1, q2);
  // the reference held at q1 (start = goal), so q_d^1' = q_d^1'' = 0
  c.set_polynomial(RowMat::Zero(3, 6), q1, q1, 1.0);
  CHECK(c.evaluates_reference());
  const Vec dq = Vec::Zero(2), tau = Vec::Zero(2);
  Vec lam(1), lam_d(1);
  lam << 2.0;
  lam_d << 3.0;
  const double z0 = 0.4;
  double memory[5] = {z0, 0.0, 0.0, 0.0, 0.0};
  double output[2], extras[1], next[5];
  const fj::TickInput in{0.5, &q, &dq, &lam, &lam_d, &tau, &tau, false};
  CHECK(c.tick(in, memory, false, {output, extras, next}) == fj::OK);
  const double q12 = q[0] + q[1];
  const double G1 = (kM1 * kC1 + kM2 * kL1) * kG * std::cos(q[0]) + kM2 * kC2 * kG * std::cos(q12);
  const double G2 = kM2 * kC2 * kG * std::cos(q12);
  const double J1 = kL1 * std::cos(q[0]) + kL2 * std::cos(q12), J2 = kL2 * std::cos(q12);
  const double F = lam_d[0] - 0.5 * z0;  // lambda_d - k_I z
  CHECK_NEAR(output[0], G1 - J1 * F, 1e-10);
  CHECK_NEAR(output[1], G2 - J2 * F, 1e-10);
  CHECK_NEAR(extras[0], z0, 0.0);                          // z logged before the tick
  CHECK_NEAR(next[0], z0 + 1e-3 * (lam[0] - lam_d[0]), 1e-15);  // z + T (lambda - lambda_d)
}

void test_arrays_that_do_not_fit_are_refused() {
  const fj::SystemDescription d = arm();
  fj::MotionArrays a = gains();
  a.Lambda_l = Vec::Constant(2, 5.0);  // n - kappa = 1 entries
  CHECK_THROWS(fj::Controller(d, fj::KNOWN, false, 1e-3, a), std::invalid_argument);
  a = gains();
  CHECK_THROWS(fj::Controller(d, fj::RIGID, false, 1e-3, a), std::invalid_argument);  // no I_m
  fj::Controller c(d, fj::KNOWN, false, 1e-3, gains());
  fj::TorqueArrays t;
  t.flexible = {0, 0};  // repeated
  t.B_m_rigid = Vec::Zero(2);
  CHECK_THROWS(c.set_torque(fj::PLAIN, t), std::invalid_argument);
}

}  // namespace

int main() {
  test_at_rest_on_the_reference_the_torque_holds_gravity_and_the_force();
  test_arrays_that_do_not_fit_are_refused();
  return fj_test::finish("test_controller");
}
