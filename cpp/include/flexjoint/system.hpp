// flexjoint native kernels: the link model and the constraint kinematics shared by
// the plant (plant.hpp) and the controllers (control.hpp).
//
// The Pinocchio model is rebuilt from a SystemDescription (the named arrays of
// flexjoint/native/description.py, `system_description`), so these kernels use
// Pinocchio's headers only and do not link to the `pin` wheel's libraries. Every
// function here names the paper's equation it computes and mirrors a Python
// function of flexjoint (named in its comment); tests pin the two together.
// The codes (JointKind, Status) and SystemDescription are in description.hpp, defined
// once; Python reads the codes from the module (flexjoint/native/codes.py).
#pragma once

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/contact-dynamics.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "description.hpp"

namespace fj {

namespace pin = pinocchio;

// The joint types the kernels rebuild (JointKind), plus the mimic joint that Pinocchio's
// model code expects in any collection. A short variant keeps the compile time and the
// binary small (Pinocchio's default collection has 25 types).
template<typename _Scalar, int _Options> struct JointCollectionFJTpl;
template<typename _Scalar, int _Options>
struct JointCollectionFJTpl {
  typedef _Scalar Scalar;
  static constexpr int Options = _Options;
  typedef pinocchio::JointModelRevoluteTpl<Scalar, Options, 0> JointModelRX;
  typedef pinocchio::JointModelRevoluteTpl<Scalar, Options, 1> JointModelRY;
  typedef pinocchio::JointModelRevoluteTpl<Scalar, Options, 2> JointModelRZ;
  typedef pinocchio::JointModelRevoluteUnalignedTpl<Scalar, Options> JointModelRevoluteUnaligned;
  typedef pinocchio::JointModelPrismaticTpl<Scalar, Options, 0> JointModelPX;
  typedef pinocchio::JointModelPrismaticTpl<Scalar, Options, 1> JointModelPY;
  typedef pinocchio::JointModelPrismaticTpl<Scalar, Options, 2> JointModelPZ;
  typedef pinocchio::JointModelPrismaticUnalignedTpl<Scalar, Options> JointModelPrismaticUnaligned;
  typedef pinocchio::JointModelMimicTpl<Scalar, Options, ::fj::JointCollectionFJTpl> JointModelMimic;
  typedef boost::variant<JointModelRX, JointModelRY, JointModelRZ, JointModelRevoluteUnaligned,
                         JointModelPX, JointModelPY, JointModelPZ, JointModelPrismaticUnaligned,
                         boost::recursive_wrapper<JointModelMimic>>
      JointModelVariant;
  typedef pinocchio::JointDataRevoluteTpl<Scalar, Options, 0> JointDataRX;
  typedef pinocchio::JointDataRevoluteTpl<Scalar, Options, 1> JointDataRY;
  typedef pinocchio::JointDataRevoluteTpl<Scalar, Options, 2> JointDataRZ;
  typedef pinocchio::JointDataRevoluteUnalignedTpl<Scalar, Options> JointDataRevoluteUnaligned;
  typedef pinocchio::JointDataPrismaticTpl<Scalar, Options, 0> JointDataPX;
  typedef pinocchio::JointDataPrismaticTpl<Scalar, Options, 1> JointDataPY;
  typedef pinocchio::JointDataPrismaticTpl<Scalar, Options, 2> JointDataPZ;
  typedef pinocchio::JointDataPrismaticUnalignedTpl<Scalar, Options> JointDataPrismaticUnaligned;
  typedef pinocchio::JointDataMimicTpl<Scalar, Options, ::fj::JointCollectionFJTpl> JointDataMimic;
  typedef boost::variant<JointDataRX, JointDataRY, JointDataRZ, JointDataRevoluteUnaligned,
                         JointDataPX, JointDataPY, JointDataPZ, JointDataPrismaticUnaligned,
                         boost::recursive_wrapper<JointDataMimic>>
      JointDataVariant;
};

using Model = pin::ModelTpl<double, 0, JointCollectionFJTpl>;
using Data = pin::DataTpl<double, 0, JointCollectionFJTpl>;

using Mat = Eigen::MatrixXd;
using Mat6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat3 = Eigen::Matrix3d;
constexpr auto LWA = pin::LOCAL_WORLD_ALIGNED;

// The link model of (1) (D, C, G from Pinocchio) from a description: one row per joint.
inline Model build_model(const SystemDescription& d) {
  const auto& codes = d.joint_kinds;
  const auto& parents = d.parents;
  const RowMat& placements = d.placements;
  const RowMat& axes = d.axes;
  const RowMat& params = d.inertial_parameters;
  Model model;
  const int nj = static_cast<int>(codes.size());
  for (int i = 0; i < nj; ++i) {
    Mat3 R = placements.block<3, 3>(4 * i, 0);
    Vec3 p = placements.block<3, 1>(4 * i, 3);
    pin::SE3 M(R, p);
    Vec3 axis = axes.row(i).transpose();
    const auto parent = static_cast<pin::JointIndex>(parents[i]);
    const std::string name = "j" + std::to_string(i + 1);
    pin::JointIndex id;
    switch (codes[i]) {
      case RX: id = model.addJoint(parent, pin::JointModelRX(), M, name); break;
      case RY: id = model.addJoint(parent, pin::JointModelRY(), M, name); break;
      case RZ: id = model.addJoint(parent, pin::JointModelRZ(), M, name); break;
      case RU: id = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), M, name); break;
      case PX: id = model.addJoint(parent, pin::JointModelPX(), M, name); break;
      case PY: id = model.addJoint(parent, pin::JointModelPY(), M, name); break;
      case PZ: id = model.addJoint(parent, pin::JointModelPZ(), M, name); break;
      case PU: id = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), M, name); break;
      default: throw std::invalid_argument("unsupported joint code " + std::to_string(codes[i]));
    }
    Eigen::Matrix<double, 10, 1> pi = params.row(i).transpose();
    model.appendBodyToJoint(id, pin::Inertia::FromDynamicParameters(pi), pin::SE3::Identity());
  }
  model.armature = d.armature;
  model.gravity.linear(d.gravity);
  return model;
}

// Constraints (4) Phi_k(X) = 1/2 d^T H_k d + g_k . d + c_k with d = X - anchor: the forms of
// Sphere, Plane and Line (Constraint._quadratic_form). Rows stack to kappa.
struct Constraints {
  std::vector<pin::FrameIndex> frames;  // one per constraint, in the native model
  std::vector<int> first_row;           // first row of each constraint
  std::vector<int> dims;
  std::vector<Vec3> anchors;
  std::vector<Mat3> H;  // one per row
  RowMat g;             // (kappa, 3)
  Vec c;                // (kappa,)
  int kappa = 0;
};

// Add one frame per constraint (the end-effector points X = H(q) of (5)) and return the
// constraint set of the description's quadratic forms.
inline Constraints build_constraints(Model& model, const SystemDescription& d) {
  const auto& frame_parents = d.frame_parents;
  const RowMat& frame_placements = d.frame_placements;
  const auto& dims = d.dims;
  const RowMat& anchors = d.anchors;
  const RowMat& hessians = d.hessians;
  Constraints cs;
  int row = 0;
  for (std::size_t i = 0; i < frame_parents.size(); ++i) {
    const int j = static_cast<int>(i);
    Mat3 R = frame_placements.block<3, 3>(4 * j, 0);
    Vec3 p = frame_placements.block<3, 1>(4 * j, 3);
    const auto parent = static_cast<pin::JointIndex>(frame_parents[i]);
    const auto fid = model.addFrame(pin::Frame("constraint" + std::to_string(i), parent,
                                               pin::SE3(R, p), pin::OP_FRAME));
    cs.frames.push_back(fid);
    cs.first_row.push_back(row);
    cs.dims.push_back(dims[i]);
    cs.anchors.push_back(anchors.row(j).transpose());
    row += dims[i];
  }
  cs.kappa = row;
  for (int k = 0; k < row; ++k) cs.H.push_back(hessians.block<3, 3>(3 * k, 0));
  cs.g = d.gradients;
  cs.c = d.constants;
  return cs;
}

// ConstrainedRobot's kinematics and partition on a private Data.
class System {
 public:
  System(Model model, Constraints cs, std::vector<int> independent,
         std::vector<int> dependent, double singular_tol)
      : model_(std::move(model)),
        data_(model_),
        cs_(std::move(cs)),
        indep_(std::move(independent)),
        dep_(std::move(dependent)),
        tol_(singular_tol),
        n_(model_.nv),
        kappa_(cs_.kappa),
        psi(cs_.kappa),
        J(cs_.kappa, model_.nv),
        Jdot(cs_.kappa, model_.nv),
        L(model_.nv, model_.nv - cs_.kappa),
        Ld(model_.nv, model_.nv - cs_.kappa),
        inv(cs_.kappa, cs_.kappa),
        Jf_(6, model_.nv),
        dJf_(6, model_.nv) {
    L.setZero();
    for (int i = 0; i < n_free(); ++i) L(indep_[i], i) = 1.0;
    Ld.setZero();
  }

  int n() const { return n_; }
  int kappa() const { return kappa_; }
  int n_free() const { return n_ - kappa_; }
  Model& model() { return model_; }
  Data& data() { return data_; }
  const Constraints& constraints() const { return cs_; }
  const std::vector<int>& independent() const { return indep_; }
  const std::vector<int>& dependent() const { return dep_; }

  // eqs. (5)-(7): Psi(q), J_c = dPhi/dX dH/dq and J_c' = (H X')^T J + dPhi/dX J' into the
  // members psi, J (and Jdot if v) (ConstrainedRobot._kinematics_tuple).
  void kinematics(const Vec& q, const Vec* v) {
    if (v == nullptr)
      pin::computeJointJacobians(model_, data_, q);
    else
      pin::computeJointJacobiansTimeVariation(model_, data_, q, *v);
    for (std::size_t i = 0; i < cs_.frames.size(); ++i) {
      const auto fid = cs_.frames[i];
      const Vec3 X = pin::updateFramePlacement(model_, data_, fid).translation();
      Jf_.setZero();
      pin::getFrameJacobian(model_, data_, fid, LWA, Jf_);
      const Vec3 d = X - cs_.anchors[i];
      Vec3 Xd;
      if (v != nullptr) {
        dJf_.setZero();
        pin::getFrameJacobianTimeVariation(model_, data_, fid, LWA, dJf_);
        Xd = Jf_.topRows<3>() * (*v);
      }
      for (int r = cs_.first_row[i]; r < cs_.first_row[i] + cs_.dims[i]; ++r) {
        const Vec3 grad = cs_.H[r] * d + cs_.g.row(r).transpose();
        psi[r] = 0.5 * d.dot(cs_.H[r] * d) + cs_.g.row(r).dot(d) + cs_.c[r];
        J.row(r) = grad.transpose() * Jf_.topRows<3>();
        if (v != nullptr)
          Jdot.row(r) = (cs_.H[r] * Xd).transpose() * Jf_.topRows<3>() +
                        grad.transpose() * dJf_.topRows<3>();
      }
    }
  }

  // eq. (9): (dPsi/dq^2)^-1 into `inv`; SINGULAR where the Python one raises
  // (ConstrainedRobot._dependent_inverse).
  int dependent_inverse() {
    if (kappa_ == 0) return OK;
    Mat A2(kappa_, kappa_);
    for (int j = 0; j < kappa_; ++j) A2.col(j) = J.col(dep_[j]);
    if (kappa_ == 1) {
      const double a = A2(0, 0);
      if (std::abs(a) < tol_ * std::max(1.0, J.row(0).norm())) return exact_test(A2);
      inv(0, 0) = 1.0 / a;
      return OK;
    }
    Eigen::FullPivLU<Mat> lu(A2);
    if (!lu.isInvertible()) return SINGULAR;
    inv = lu.inverse();
    if (1.0 / inv.norm() < tol_ * std::max(1.0, J.norm())) return exact_test(A2);
    return OK;
  }

  // eq. (11): L = [I; -(dPsi/dq^2)^-1 dPsi/dq^1] and L' = [0; -(dPsi/dq^2)^-1 J_c' L] from
  // the members J, Jdot (ConstrainedRobot._L_and_Ldot).
  int L_and_Ldot() {
    const int status = dependent_inverse();
    if (status != OK) return status;
    if (kappa_ == 0) return OK;
    Mat Jind(kappa_, n_free());
    for (int i = 0; i < n_free(); ++i) Jind.col(i) = J.col(indep_[i]);
    const Mat Ldep = -inv * Jind;
    const Mat Lddep = -inv * (Jdot * fill_L(Ldep));
    for (int j = 0; j < kappa_; ++j) Ld.row(dep_[j]) = Lddep.row(j);
    return OK;
  }

  // eqs. (7), (11): J, Jdot, L, Ld at (q, v) (ConstrainedRobot.reduced_kinematics).
  int reduced_kinematics(const Vec& q, const Vec& v) {
    kinematics(q, &v);
    return L_and_Ldot();
  }

  // q = (q^1, q^2) assembled in joint order, the partition of (9) (ConstrainedRobot.full).
  Vec full(const Vec& q1, const Vec& q2) const {
    Vec q(n_);
    for (int i = 0; i < n_free(); ++i) q[indep_[i]] = q1[i];
    for (int j = 0; j < kappa_; ++j) q[dep_[j]] = q2[j];
    return q;
  }

  // eq. (10): q^2 = sigma(q^1) by the same damped Newton steps and nudges as the
  // Python SigmaSolver.sigma.
  // Returns OK with q2 updated, or UNREACHABLE with `residual` and `nudges` set.
  int sigma(const Vec& q1, Vec& q2, double tol, int max_iter, double& residual, int& nudges) {
    residual = INFINITY;
    nudges = 0;
    if (kappa_ == 0) return OK;
    for (int it = 0; it < max_iter; ++it) {
      const Vec q = full(q1, q2);
      kinematics(q, nullptr);
      residual = psi.cwiseAbs().maxCoeff();
      if (residual < tol) return OK;
      if (dependent_inverse() != OK) {
        nudges += 1;
        if (nudges > 5) break;
        q2.array() += 1e-2;
        continue;
      }
      const Vec step = inv * psi;
      const double size = step.cwiseAbs().maxCoeff();
      if (size < 0.5)
        q2 -= step;
      else
        q2 -= step * (0.5 / size);
      if (!q2.allFinite()) break;
    }
    return UNREACHABLE;
  }

  // eq. (7) with Baumgarte stabilization (the plant's constraint rows J_c q'' = -gamma):
  // ConstrainedRobot._stabilized_terms: J and gamma = J' q' + 2 w Psi' + w^2 Psi into
  // `J`, `gamma` (and Psi into `psi`); `data_` (or `data`) must hold computeAllTerms(q, v).
  void stabilized_terms(Data& data, const Vec& v, double rate, Vec& gamma) {
    for (std::size_t i = 0; i < cs_.frames.size(); ++i) {
      const auto fid = cs_.frames[i];
      const Vec3 X = pin::updateFramePlacement(model_, data, fid).translation();
      Jf_.setZero();
      pin::getFrameJacobian(model_, data, fid, LWA, Jf_);
      const Vec3 acc = pin::getFrameClassicalAcceleration(model_, data, fid, LWA).linear();
      const Vec3 Xd = Jf_.topRows<3>() * v;
      const Vec3 d = X - cs_.anchors[i];
      for (int r = cs_.first_row[i]; r < cs_.first_row[i] + cs_.dims[i]; ++r) {
        const Vec3 grad = cs_.H[r] * d + cs_.g.row(r).transpose();
        const double phi = 0.5 * d.dot(cs_.H[r] * d) + cs_.g.row(r).dot(d) + cs_.c[r];
        J.row(r) = grad.transpose() * Jf_.topRows<3>();
        psi[r] = phi;
        gamma[r] = Xd.dot(cs_.H[r] * Xd) + grad.dot(acc) + (2.0 * rate) * grad.dot(Xd) +
                   (rate * rate) * phi;
      }
    }
  }

 private:
  // L of (11) with its dependent rows replaced by Ldep (kappa, n_free).
  const Mat& fill_L(const Mat& Ldep) {
    for (int j = 0; j < kappa_; ++j) L.row(dep_[j]) = Ldep.row(j);
    return L;
  }

  // eq. (9): the exact (SVD) singularity test of dPsi/dq^2 after an inconclusive bound
  // (ConstrainedRobot._dependent_block).
  int exact_test(const Mat& A2) {
    const Vec s = Eigen::JacobiSVD<Mat>(A2).singularValues();
    const double scale = std::max(1.0, Eigen::JacobiSVD<Mat>(J).singularValues()[0]);
    if (s[s.size() - 1] < tol_ * scale) return SINGULAR;
    // not singular after all: the inverse (kappa 1 did not form it yet)
    inv = A2.inverse();
    return OK;
  }

  Model model_;
  Data data_;
  Constraints cs_;
  std::vector<int> indep_, dep_;
  double tol_;
  int n_, kappa_;

 public:
  // Outputs of kinematics / L_and_Ldot / dependent_inverse (declared after the model
  // members: C++ initializes members in declaration order).
  Vec psi;
  Mat J, Jdot, L, Ld, inv;

 private:
  Mat6x Jf_, dJf_;
};

// The System of a description: the model of (1), the constraints (4), the partition (9)
// (flexjoint.native.native_system).
inline System make_system(const SystemDescription& d) {
  d.check();
  Model model = build_model(d);
  Constraints cs = build_constraints(model, d);
  return System(std::move(model), std::move(cs), d.independent, d.dependent, d.singular_tol);
}

}  // namespace fj

// The Pinocchio instances above, declared extern: compiled once, in flexjoint_core.
#include "pinocchio_instances.hpp"
