// flexjoint native kernels: the codes of the link model and partition (JointKind, Status)
// and SystemDescription, the named arrays a constrained robot crosses the seam as
// (flexjoint/native/description.py has the same fields). Included by system.hpp.
#pragma once

#include <Eigen/Dense>

#include <stdexcept>
#include <string>
#include <vector>

namespace fj {

using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vec3 = Eigen::Vector3d;

// The joint kinds the kernels rebuild; Python maps Pinocchio's shortnames onto these
// names ("JointModelRX" -> RX, "JointModelRevoluteUnaligned" -> RU, ...).
enum JointKind { RX = 0, RY = 1, RZ = 2, RU = 3, PX = 4, PY = 5, PZ = 6, PU = 7 };

// Results of the partition and sigma kernels.
enum Status { OK = 0, SINGULAR = 1, UNREACHABLE = 2 };

// A constrained robot as named arrays (flexjoint.native.SystemDescription, same fields):
// the link model of (1), the constraint forms of (4) and the partition of (9).
// nj joints (Pinocchio order, universe excluded), n = nv, m constraint frames, kappa rows.
struct SystemDescription {
  std::vector<int> joint_kinds;  // (nj,) JointKind values
  std::vector<int> parents;      // (nj,) parent joint of each joint
  RowMat placements;             // (4 nj, 4) stacked homogeneous jointPlacements
  RowMat axes;                   // (nj, 3) axes of the unaligned joints (else unused)
  RowMat inertial_parameters;    // (nj, 10) dynamic parameters (m, m c, I at the origin)
  Vec armature;                  // (n,)
  Vec3 gravity;                  // (3,) [m/s^2]
  std::vector<int> frame_parents;  // (m,) parent joint of each constraint frame
  RowMat frame_placements;         // (4 m, 4)
  std::vector<int> dims;           // (m,) rows of each constraint
  RowMat anchors;                  // (m, 3) the d = X - anchor of each form
  RowMat hessians;                 // (3 kappa, 3) row k's H_k in rows 3k..3k+2
  RowMat gradients;                // (kappa, 3) g_k
  Vec constants;                   // (kappa,) c_k
  std::vector<int> independent;    // (n - kappa,) joints of q^1
  std::vector<int> dependent;      // (kappa,) joints of q^2
  double singular_tol = 1e-8;      // of the dPsi/dq^2 test

  // Throws std::invalid_argument naming the first field whose shape does not fit.
  void check() const {
    const auto nj = static_cast<Eigen::Index>(joint_kinds.size());
    const auto m = static_cast<Eigen::Index>(frame_parents.size());
    Eigen::Index kappa = 0;
    for (int d : dims) kappa += d;
    auto need = [](bool ok, const char* what) {
      if (!ok) throw std::invalid_argument(std::string("SystemDescription.") + what);
    };
    need(static_cast<Eigen::Index>(parents.size()) == nj, "parents must have one entry per joint");
    need(placements.rows() == 4 * nj && placements.cols() == 4, "placements must be (4 nj, 4)");
    need(axes.rows() == nj && axes.cols() == 3, "axes must be (nj, 3)");
    need(inertial_parameters.rows() == nj && inertial_parameters.cols() == 10,
         "inertial_parameters must be (nj, 10)");
    need(frame_placements.rows() == 4 * m && frame_placements.cols() == 4,
         "frame_placements must be (4 m, 4)");
    need(static_cast<Eigen::Index>(dims.size()) == m, "dims must have one entry per frame");
    need(anchors.rows() == m && anchors.cols() == 3, "anchors must be (m, 3)");
    need(hessians.rows() == 3 * kappa && hessians.cols() == 3, "hessians must be (3 kappa, 3)");
    need(gradients.rows() == kappa && gradients.cols() == 3, "gradients must be (kappa, 3)");
    need(constants.size() == kappa, "constants must be (kappa,)");
    need(static_cast<Eigen::Index>(dependent.size()) == kappa, "dependent must be (kappa,)");
    need(static_cast<Eigen::Index>(independent.size() + dependent.size()) == armature.size(),
         "independent and dependent must partition the n joints (armature (n,))");
  }
};

}  // namespace fj
