// flexjoint core: the Pinocchio template instances that the kernels share, compiled once.
//
// Every kernel calls Pinocchio's algorithms on the same model type (fj::Model of system.hpp)
// with plain Eigen vectors and matrices, so each algorithm is one template instance. Without
// this header every translation unit that calls one (the plant, the controller step, the
// whole-run loop) would compile and optimise it again; with it, they are declared here as
// explicit instantiations (`extern template`) and defined once, in
// cpp/src/pinocchio_instances.cpp (the library flexjoint_core). A call whose argument types
// differ from the ones listed is still compiled where it is made: correct, only slower.
// Included at the end of system.hpp; knows nothing of Python.
#pragma once

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/contact-dynamics.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>

// FJ_PINOCCHIO_INSTANCES(EXTERN): the list, as declarations (EXTERN = extern) or, with an
// empty EXTERN, as the definitions of pinocchio_instances.cpp. The algorithms only: ModelTpl
// and DataTpl as whole classes cannot be instantiated (ModelTpl::check() does not compile
// for a joint collection of one's own), and their members used are cheap.
#define FJ_PINOCCHIO_INSTANCES(EXTERN)                                                       \
  namespace pinocchio {                                                                      \
  EXTERN template const ::fj::Data::Matrix6x&                                                \
  computeJointJacobians<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec>(                   \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&);                 \
  EXTERN template const ::fj::Data::Matrix6x&                                                \
  computeJointJacobiansTimeVariation<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec,       \
                                     ::fj::Vec>(const ::fj::Model&, ::fj::Data&,             \
                                                const Eigen::MatrixBase<::fj::Vec>&,         \
                                                const Eigen::MatrixBase<::fj::Vec>&);        \
  EXTERN template const SE3Tpl<double, 0>&                                                   \
  updateFramePlacement<double, 0, ::fj::JointCollectionFJTpl>(const ::fj::Model&,            \
                                                             ::fj::Data&, const FrameIndex); \
  EXTERN template void getFrameJacobian<double, 0, ::fj::JointCollectionFJTpl, ::fj::Mat6x>( \
      const ::fj::Model&, ::fj::Data&, const FrameIndex, const ReferenceFrame,               \
      const Eigen::MatrixBase<::fj::Mat6x>&);                                                \
  EXTERN template void                                                                       \
  getFrameJacobianTimeVariation<double, 0, ::fj::JointCollectionFJTpl, ::fj::Mat6x>(         \
      const ::fj::Model&, ::fj::Data&, const FrameIndex, const ReferenceFrame,               \
      const Eigen::MatrixBase<::fj::Mat6x>&);                                                \
  EXTERN template MotionTpl<double, 0>                                                       \
  getFrameClassicalAcceleration<double, 0, ::fj::JointCollectionFJTpl>(                      \
      const ::fj::Model&, const ::fj::Data&, const FrameIndex, const ReferenceFrame);        \
  EXTERN template const ::fj::Data::MatrixXs&                                                \
  crba<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec>(                                    \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&, const Convention); \
  EXTERN template const ::fj::Data::TangentVectorType&                                       \
  nonLinearEffects<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec, ::fj::Vec>(             \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&,                  \
      const Eigen::MatrixBase<::fj::Vec>&);                                                  \
  EXTERN template const ::fj::Data::TangentVectorType&                                       \
  aba<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec, ::fj::Vec, ::fj::Vec>(               \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&,                  \
      const Eigen::MatrixBase<::fj::Vec>&, const Eigen::MatrixBase<::fj::Vec>&,              \
      const Convention);                                                                     \
  EXTERN template const ::fj::Data::MatrixXs&                                                \
  computeCoriolisMatrix<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec, ::fj::Vec>(        \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&,                  \
      const Eigen::MatrixBase<::fj::Vec>&);                                                  \
  EXTERN template const ::fj::Data::TangentVectorType&                                       \
  computeGeneralizedGravity<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec>(               \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&);                 \
  EXTERN template ::fj::Data::MatrixXs&                                                      \
  computeJointTorqueRegressor<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec, ::fj::Vec,   \
                              ::fj::Vec>(const ::fj::Model&, ::fj::Data&,                    \
                                         const Eigen::MatrixBase<::fj::Vec>&,                \
                                         const Eigen::MatrixBase<::fj::Vec>&,                \
                                         const Eigen::MatrixBase<::fj::Vec>&);               \
  EXTERN template const ::fj::Data::TangentVectorType&                                       \
  forwardDynamics<double, 0, ::fj::JointCollectionFJTpl, ::fj::Vec, ::fj::Mat, ::fj::Vec>(   \
      const ::fj::Model&, ::fj::Data&, const Eigen::MatrixBase<::fj::Vec>&,                  \
      const Eigen::MatrixBase<::fj::Mat>&, const Eigen::MatrixBase<::fj::Vec>&,              \
      const double);                                                                         \
  }

#ifndef FJ_PINOCCHIO_INSTANCES_HERE
FJ_PINOCCHIO_INSTANCES(extern)
#endif
