// flexjoint native kernels: the Cholesky factor of a small symmetric positive definite matrix
// in plain loops, for the KKT solve of the plant's accelerations (plant.hpp).
// Eigen's dynamic-size LLT and its solves go through blocked triangular kernels (with the
// packing of its matrix products) whose set-up costs more than the arithmetic for the
// n <= ~10 joints of an arm and the kappa <= 6 constraint rows; these loops do the same
// arithmetic (n^3 / 6 multiply-adds) without it (benchmarks/README.md, native loop).
#pragma once

#include <cmath>
#include <limits>

#include "system.hpp"

namespace fj {

class SmallCholesky {
 public:
  explicit SmallCholesky(int n = 0) : n_(n), L_(Mat::Zero(n, n)) {}

  // A = L L^T from the upper triangle of A (n, n) (crba fills only that one). A matrix that is
  // not positive definite gives NaN factors, so that the solves give NaN (a state the
  // simulator's finiteness checks stop at) rather than a silent wrong answer.
  void compute(const Mat& A) {
    for (int j = 0; j < n_; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      d = d > 0.0 ? std::sqrt(d) : std::numeric_limits<double>::quiet_NaN();
      L_(j, j) = d;
      for (int i = j + 1; i < n_; ++i) {
        double s = A(j, i);  // the upper triangle: A(i, j) = A(j, i)
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s / d;
      }
    }
  }

  // x := A^-1 x (n,) in place: L y = x, then L^T x = y.
  template <class V>
  void solve_in_place(V&& x) const {
    for (int i = 0; i < n_; ++i) {
      double s = x[i];
      for (int k = 0; k < i; ++k) s -= L_(i, k) * x[k];
      x[i] = s / L_(i, i);
    }
    for (int i = n_ - 1; i >= 0; --i) {
      double s = x[i];
      for (int k = i + 1; k < n_; ++k) s -= L_(k, i) * x[k];
      x[i] = s / L_(i, i);
    }
  }

 private:
  int n_;
  Mat L_;  // lower triangle used
};

}  // namespace fj
