// The planar test arms of the C++ unit tests: a chain of RZ joints along x in a vertical
// plane (gravity -y), optionally with its tip held on the line y = y0, as the
// SystemDescription that Python's native_system would give (test_system.cpp, test_kalman.cpp).
#pragma once

#include <vector>

#include "description.hpp"
#include "system.hpp"

namespace fj_test {

using fj::RowMat;
using fj::Vec;
using fj::Vec3;


inline constexpr double kG = 9.81;

// Dynamic parameters (m, m c, I at the body origin) of a mass m at (c, 0, 0) with a
// diagonal inertia at the centre of mass.
inline Eigen::Matrix<double, 10, 1> parameters(double m, double c, double izz) {
  const Eigen::Matrix3d I = Eigen::Vector3d(0.01, 0.01, izz).asDiagonal();
  return pinocchio::Inertia(m, Vec3(c, 0, 0), I).toDynamicParameters();
}

inline RowMat translation(double x) {
  RowMat T = RowMat::Identity(4, 4);
  T(0, 3) = x;
  return T;
}

// A planar chain of RZ joints along x with links of the given lengths (the first joint at
// the origin), gravity -y; with `tip`, a constraint frame at the last link's end whose form
// is Phi = y - y0 (a Line/Plane form: H = 0, g = (0, 1, 0), anchor (0, y0, 0)).
inline fj::SystemDescription planar(const std::vector<double>& lengths,
                                    const std::vector<double>& m,
                                    const std::vector<double>& c,
                                    const std::vector<double>& izz, bool tip, double y0) {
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

}  // namespace fj_test
