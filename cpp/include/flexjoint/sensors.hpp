// flexjoint native kernels: the sensor pipeline (flexjoint/sensors/pipeline.py is the reference).
//
// One tick maps the truth z (L lanes: q, q', tau_s, tau_s', lambda, lambda', q_m, q_m') to the
// readings y the controller gets: first-order filter, bias, counter-based Gaussian noise,
// quantisation, a delay of whole ticks; differenced rates. Every floating-point operation is
// the one of the Python reference, in the same order, so both give the same bits (the build
// uses -ffp-contract=off: no fused multiply-add). No Pinocchio, no Eigen.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fj_sensors {

constexpr std::uint64_t kGamma = 0x9E3779B97F4A7C15ULL;
constexpr std::uint64_t kM1 = 0xBF58476D1CE4E5B9ULL;
constexpr std::uint64_t kM2 = 0x94D049BB133111EBULL;
constexpr double kTwoPi = 6.283185307179586;  // 2 * math.pi in binary64
constexpr double kScale = 2.220446049250313e-16;  // 2^-52

// One splitmix64 step (flexjoint.sensors.noise.splitmix).
inline std::uint64_t splitmix(std::uint64_t x) {
  std::uint64_t z = x + kGamma;
  z = (z ^ (z >> 30)) * kM1;
  z = (z ^ (z >> 27)) * kM2;
  return z ^ (z >> 31);
}

// The standard normal sample of (seed, tick, lane) (flexjoint.sensors.noise.normals).
inline double normal(std::uint64_t seed, std::uint64_t tick, std::uint64_t lane) {
  const std::uint64_t base = splitmix(splitmix(seed) ^ tick);
  const std::uint64_t h0 = splitmix(base ^ (2 * lane));
  const std::uint64_t h1 = splitmix(base ^ (2 * lane + 1));
  const double u0 = (static_cast<double>(h0 >> 12) + 0.5) * kScale;
  const double u1 = (static_cast<double>(h1 >> 12) + 0.5) * kScale;
  return std::sqrt(-2.0 * std::log(u0)) * std::cos(kTwoPi * u1);
}

constexpr std::int64_t kMeasured = -1;

// The truth z (6 n + 2 kappa) a pipeline reads: (x[:2 n], tau_s, tau_s', lambda, lambda',
// x[2 n:]) of the state x (4 n) and the A1 signals (flexjoint.sensors.stage.SensorStage.apply).
inline void assemble_truth(std::size_t n, std::size_t k, const double* x, const double* tau_s,
                           const double* dtau_s, const double* lam, const double* dlam,
                           double* z) {
  std::copy(x, x + 2 * n, z);
  std::copy(tau_s, tau_s + n, z + 2 * n);
  std::copy(dtau_s, dtau_s + n, z + 3 * n);
  std::copy(lam, lam + k, z + 4 * n);
  std::copy(dlam, dlam + k, z + 4 * n + k);
  std::copy(x + 2 * n, x + 4 * n, z + 4 * n + 2 * k);
}

class Pipeline {
 public:
  Pipeline(std::uint64_t seed, double period, std::vector<double> noise, std::vector<double> bias,
           std::vector<double> step, std::vector<double> pole, std::vector<std::int64_t> delay,
           std::vector<std::int64_t> source, std::vector<double> rate_pole)
      : seed_(seed), period_(period), noise_(std::move(noise)), bias_(std::move(bias)),
        step_(std::move(step)), pole_(std::move(pole)), delay_(std::move(delay)),
        source_(std::move(source)), rate_pole_(std::move(rate_pole)) {
    L_ = noise_.size();
    if (bias_.size() != L_ || step_.size() != L_ || pole_.size() != L_ || delay_.size() != L_ ||
        source_.size() != L_ || rate_pole_.size() != L_)
      throw std::invalid_argument("sensor pipeline: every lane array must have the same length");
    std::int64_t deepest = 0;
    for (std::size_t j = 0; j < L_; ++j) {
      if (delay_[j] < 0) throw std::invalid_argument("sensor pipeline: delay must be >= 0");
      if (delay_[j] > deepest) deepest = delay_[j];
      if (source_[j] != kMeasured &&
          (source_[j] < 0 || static_cast<std::size_t>(source_[j]) >= L_ ||
           source_[source_[j]] != kMeasured))
        throw std::invalid_argument("sensor pipeline: a rate's source must be a measured lane");
    }
    depth_ = deepest + 1;
    scratch_.assign(L_, 0.0);
    reset();
  }

  void reset() {
    f_.assign(L_, 0.0);
    ring_.assign(static_cast<std::size_t>(depth_) * L_, 0.0);
    previous_.assign(L_, 0.0);
    rate_.assign(L_, 0.0);
  }

  std::size_t size() const { return L_; }

  // The run state (filters, delay ring, previous readings, rates) as one array, and back: what
  // a run handed from one pipeline to another carries (the whole-run loop's to Python's).
  std::vector<double> state() const {
    std::vector<double> s(f_);
    s.insert(s.end(), ring_.begin(), ring_.end());
    s.insert(s.end(), previous_.begin(), previous_.end());
    s.insert(s.end(), rate_.begin(), rate_.end());
    return s;
  }

  void set_state(const std::vector<double>& s) {
    const std::size_t ring = ring_.size();
    if (s.size() != 3 * L_ + ring)
      throw std::invalid_argument("sensor pipeline: a state of " + std::to_string(s.size()) +
                                  " values does not fit (" + std::to_string(3 * L_ + ring) +
                                  " expected)");
    auto at = s.begin();
    std::copy(at, at + L_, f_.begin());
    std::copy(at + L_, at + L_ + ring, ring_.begin());
    std::copy(at + L_ + ring, at + 2 * L_ + ring, previous_.begin());
    std::copy(at + 2 * L_ + ring, s.end(), rate_.begin());
  }

  // A buffer of L doubles for the caller to assemble z in (no allocation per tick).
  std::vector<double>& scratch() { return scratch_; }

  // Readings y (L) at `tick` from the truth z (L).
  void step(std::int64_t tick, const double* z, double* y) {
    const std::int64_t slot = tick % depth_;
    for (std::size_t j = 0; j < L_; ++j) {
      if (source_[j] != kMeasured) continue;
      double s;
      if (pole_[j] > 0) {
        if (tick == 0) {
          f_[j] = z[j];
        } else {
          const double a = pole_[j];
          f_[j] = a * f_[j] + (1.0 - a) * z[j];
        }
        s = f_[j];
      } else {
        s = z[j];
      }
      s = s + bias_[j];
      if (noise_[j] > 0)
        s = s + noise_[j] * normal(seed_, static_cast<std::uint64_t>(tick), j);
      if (step_[j] > 0) {
        const double d = step_[j];
        s = d * std::nearbyint(s / d);
      }
      if (tick == 0) {
        for (std::int64_t r = 0; r < depth_; ++r) ring_[r * L_ + j] = s;
      } else {
        ring_[slot * L_ + j] = s;
      }
      std::int64_t read = (tick - delay_[j]) % depth_;
      if (read < 0) read += depth_;
      y[j] = ring_[read * L_ + j];
    }
    bool any_rate = false;
    for (std::size_t j = 0; j < L_; ++j) {
      if (source_[j] == kMeasured) continue;
      any_rate = true;
      const std::size_t p = static_cast<std::size_t>(source_[j]);
      const double r = tick == 0 ? 0.0 : (y[p] - previous_[p]) / period_;
      const double b = rate_pole_[j];
      rate_[j] = b * rate_[j] + (1.0 - b) * r;
      y[j] = rate_[j];
    }
    if (any_rate)
      for (std::size_t j = 0; j < L_; ++j) previous_[j] = y[j];
  }

 private:
  std::uint64_t seed_;
  double period_;
  std::vector<double> noise_, bias_, step_, pole_;
  std::vector<std::int64_t> delay_, source_;
  std::vector<double> rate_pole_;
  std::size_t L_ = 0;
  std::int64_t depth_ = 1;
  std::vector<double> f_, ring_, previous_, rate_, scratch_;
};

}  // namespace fj_sensors
