// system.hpp: the link model a SystemDescription rebuilds, and the constraint kinematics
// (5)-(11) of System, against closed forms of a pendulum and of a planar two-link arm whose
// tip is held on the line y = y0 (Pinocchio's algorithms, through the instances of
// flexjoint_core, give the model's terms).
#include <cmath>

#include "check.hpp"
#include "planar.hpp"
#include "system.hpp"

using fj::Mat;
using fj::RowMat;
using fj::Vec;
using fj::Vec3;

namespace {

using fj_test::kG;
using fj_test::planar;

void test_pendulum_dynamics() {
  // one joint: M = I_zz + m c^2 + armature, G = m g c cos q, no constraint rows
  const double m = 2.0, c = 0.3, izz = 0.02;
  const fj::SystemDescription d = planar({0.6}, {m}, {c}, {izz}, false, 0.0);
  fj::System s = fj::make_system(d);
  CHECK(s.n() == 1);
  CHECK(s.kappa() == 0);
  Vec q(1), v(1);
  q << 0.4;
  v << 0.0;
  const Mat& M = pinocchio::crba(s.model(), s.data(), q, pinocchio::Convention::WORLD);
  CHECK_NEAR(M(0, 0), izz + m * c * c + 0.05, 1e-14);
  const Vec& G = pinocchio::computeGeneralizedGravity(s.model(), s.data(), q);
  CHECK_NEAR(G[0], m * kG * c * std::cos(0.4), 1e-13);
  // holding torque G: no acceleration (aba, the plant's unconstrained forward dynamics)
  const Vec tau = G;
  const Vec& a = pinocchio::aba(s.model(), s.data(), q, v, tau, pinocchio::Convention::WORLD);
  CHECK_NEAR(a[0], 0.0, 1e-12);
}

void test_constraint_kinematics() {
  // two links (l1, l2), the tip held on y = y0: Psi = l1 sin q1 + l2 sin(q1 + q2) - y0
  const double l1 = 1.0, l2 = 0.7, y0 = 0.5;
  const fj::SystemDescription d = planar({l1, l2}, {1.0, 0.8}, {0.5, 0.35}, {0.05, 0.03}, true,
                                         y0);
  fj::System s = fj::make_system(d);
  CHECK(s.n() == 2);
  CHECK(s.kappa() == 1);
  Vec q(2), v(2);
  q << 0.3, -0.8;
  v << 0.7, -1.1;
  const double q12 = q[0] + q[1], v12 = v[0] + v[1];
  s.kinematics(q, &v);
  CHECK_NEAR(s.psi[0], l1 * std::sin(q[0]) + l2 * std::sin(q12) - y0, 1e-14);
  CHECK_NEAR(s.J(0, 0), l1 * std::cos(q[0]) + l2 * std::cos(q12), 1e-14);
  CHECK_NEAR(s.J(0, 1), l2 * std::cos(q12), 1e-14);
  CHECK_NEAR(s.Jdot(0, 0), -l1 * std::sin(q[0]) * v[0] - l2 * std::sin(q12) * v12, 1e-13);
  CHECK_NEAR(s.Jdot(0, 1), -l2 * std::sin(q12) * v12, 1e-13);
  // (11): L spans the null space of J_c, identity on the independent joint
  CHECK(s.reduced_kinematics(q, v) == fj::OK);
  CHECK_BITS(s.L(0, 0), 1.0);
  CHECK_NEAR((s.J * s.L).cwiseAbs().maxCoeff(), 0.0, 1e-14);
  // L' = d/dt L: against a central difference along (q, v)
  const double h = 1e-6;
  const Mat Ld = s.Ld;
  s.reduced_kinematics(q + h * v, v);
  const Mat Lp = s.L;
  s.reduced_kinematics(q - h * v, v);
  const Mat Lm = s.L;
  CHECK_NEAR(Ld(1, 0), (Lp(1, 0) - Lm(1, 0)) / (2 * h), 1e-7);
}

void test_sigma() {
  // (10): q2 = sigma(q1) puts the tip on the line; closed form sin(q1 + q2) = (y0 - l1 sin q1) / l2
  const double l1 = 1.0, l2 = 0.7, y0 = 0.5;
  fj::System s = fj::make_system(
      planar({l1, l2}, {1.0, 0.8}, {0.5, 0.35}, {0.05, 0.03}, true, y0));
  Vec q1(1), q2(1);
  q1 << 0.3;
  q2 << -0.5;
  double residual = 0.0;
  int nudges = 0;
  CHECK(s.sigma(q1, q2, 1e-12, 50, residual, nudges) == fj::OK);
  CHECK(residual < 1e-12);
  CHECK_NEAR(q2[0], std::asin((y0 - l1 * std::sin(q1[0])) / l2) - q1[0], 1e-10);
  // out of reach (y0 beyond l1 + l2): UNREACHABLE, not a wrong answer
  fj::System far = fj::make_system(
      planar({l1, l2}, {1.0, 0.8}, {0.5, 0.35}, {0.05, 0.03}, true, 2.5));
  q2 << -0.5;
  CHECK(far.sigma(q1, q2, 1e-12, 50, residual, nudges) == fj::UNREACHABLE);
}

void test_description_check() {
  fj::SystemDescription d = planar({1.0, 0.7}, {1.0, 0.8}, {0.5, 0.35}, {0.05, 0.03}, true, 0.5);
  d.check();
  d.constants = Vec::Zero(2);
  CHECK_THROWS(d.check(), std::invalid_argument);
  CHECK_THROWS(fj::make_system(d), std::invalid_argument);
}

}  // namespace

int main() {
  test_pendulum_dynamics();
  test_constraint_kinematics();
  test_sigma();
  test_description_check();
  return fj_test::finish("test_system");
}
