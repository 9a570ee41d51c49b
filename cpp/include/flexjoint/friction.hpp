// flexjoint native kernels: joint friction and motor torque limits (flexjoint/model/friction.py,
// flexjoint/model/saturation.py; docs/friction.md). Each struct is inactive by default, so a
// plant or controller without friction or limits runs exactly the frictionless equations.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

#include "description.hpp"

namespace fj {

// Link-side friction of the URDF's <dynamics>: tau_fl = d q' + f_c tanh(q' / w)
// (flexjoint.model.friction.link_friction_torque).
struct LinkFriction {
  bool active = false;
  Vec d, fc;
  double width = 0.1;

  void set(const Vec& damping, const Vec& coulomb, double w, int n) {
    if (damping.size() != n || coulomb.size() != n || !(w > 0))
      throw std::invalid_argument("link friction arrays must have n entries and width > 0");
    d = damping;
    fc = coulomb;
    width = w;
    active = true;
  }

  // out = tau - tau_fl(v)
  void subtract_from(const Vec& v, const Vec& tau, Vec& out) const {
    out = tau - d.cwiseProduct(v) - fc.cwiseProduct((v / width).array().tanh().matrix());
  }

  // out = tau + tau_fl(v) (the motion stage's compensation)
  void add_to(const Vec& v, Vec& tau) const {
    tau += d.cwiseProduct(v) + fc.cwiseProduct((v / width).array().tanh().matrix());
  }
};

// Motor-side Coulomb + Stribeck friction (F_c + (F_s - F_c) exp(-(v/v_s)^2)) tanh(v/w)
// (flexjoint.model.friction.stribeck_torque).
struct MotorFriction {
  bool active = false;
  Vec Fc, Fs, vs, w;

  void set(const Vec& coulomb, const Vec& stat, const Vec& stribeck, const Vec& width, int n) {
    if (coulomb.size() != n || stat.size() != n || stribeck.size() != n || width.size() != n)
      throw std::invalid_argument("motor friction arrays must have n entries");
    Fc = coulomb;
    Fs = stat;
    vs = stribeck;
    w = width;
    active = true;
  }

  // u -= tau_fm(v)
  void subtract_from(const Eigen::Ref<const Vec>& v, Vec& u) const {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double s = v[i] / vs[i];
      u[i] -= (Fc[i] + (Fs[i] - Fc[i]) * std::exp(-s * s)) * std::tanh(v[i] / w[i]);
    }
  }
};

// Motor torque limits: the applied torque clip(u, -limit, limit)
// (flexjoint.model.saturation.applied_torque).
struct TorqueLimit {
  bool active = false;
  Vec limit;

  void set(const Vec& lim, int n) {
    if (lim.size() != n) throw std::invalid_argument("torque limits must have n entries");
    limit = lim;
    active = true;
  }

  Vec applied(const Eigen::Ref<const Vec>& u) const {
    if (!active) return Vec(u);
    return u.cwiseMax(-limit).cwiseMin(limit);
  }
};

}  // namespace fj
