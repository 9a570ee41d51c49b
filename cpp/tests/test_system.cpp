// system.hpp: the link model a SystemDescription rebuilds, and the constraint kinematics
// (5)-(11) of System, against closed forms of a pendulum and of a planar two-link arm whose
// tip is held on the line y = y0 (Pinocchio's algorithms, through the instances of
// flexjoint_core, give the model's terms).
#include <cmath>

#include "check.hpp"
#include "system.hpp"

using fj::Mat;
using fj::RowMat;
using fj::Vec;
using fj::Vec3;

namespace {

constexpr double kG = 9.81;

// Dynamic parameters (m, m c, I at the body origin) of a mass m at (c, 0, 0) with a
// diagonal inertia at the centre of mass.
Eigen::Matrix<double, 10, 1> parameters(double m, double c, double izz) {
  const Eigen::Matrix3d I = Eigen::Vector3d(0.01, 0.01, izz).asDiagonal();
  return pinocchio::Inertia(m, Vec3(c, 0, 0), I).toDynamicParameters();
}

RowMat translation(double x) {
  RowMat T = RowMat::Identity(4, 4);
  T(0, 3) = x;
  return T;
}

// A planar chain of RZ joints along x with links of the given lengths (the first joint at
// the origin), gravity -y; with `tip`, a constraint frame at the last link's end whose form
// is Phi = y - y0 (a Line/Plane form: H = 0, g = (0, 1, 0), anchor (0, y0, 0)).
fj::SystemDescription planar(const std::vector<double>& lengths, const std::vector<double>& m,
                             const std::vector<double>& c, const std::vector<double>& izz,
                             bool tip, double y0) {
  const int n = static_cast<int>(lengths.size());
  fj::SystemDescription d;
  d.placements = RowMat::Zero(4 * n, 4);
  d.axes = RowMat::Zero(n, 3);
  d.inertial_parameters = RowMat::Zero(n, 10);
  for (int i = 0; i < n; ++i) {
    d.joint_kinds.push_back(fj::RZ);
    d.parents.push_back(i);  // joint i + 1 hangs from joint i (0: the universe)
    d.placements.block<4, 4>(4 * i, 0) = translation(i == 0 ? 0.0 : lengths[i - 1]);
    d.inertial_parameters.row(i) = parameters(m[i], c[i], izz[i]).transpose();
  }
  d.armature = Vec::Constant(n, 0.05);
  d.gravity = Vec3(0, -kG, 0);
  const int m_frames = tip ? 1 : 0;
  d.frame_placements = RowMat::Zero(4 * m_frames, 4);
  d.anchors = RowMat::Zero(m_frames, 3);
  d.hessians = RowMat::Zero(3 * m_frames, 3);
  d.gradients = RowMat::Zero(m_frames, 3);
  d.constants = Vec::Zero(m_frames);
  if (tip) {
    d.frame_parents = {n};
    d.frame_placements = translation(lengths[n - 1]);
    d.dims = {1};
    d.anchors.row(0) << 0.0, y0, 0.0;
    d.gradients.row(0) << 0.0, 1.0, 0.0;
    for (int i = 0; i < n - 1; ++i) d.independent.push_back(i);
    d.dependent = {n - 1};
  } else {
    for (int i = 0; i < n; ++i) d.independent.push_back(i);
  }
  return d;
}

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
