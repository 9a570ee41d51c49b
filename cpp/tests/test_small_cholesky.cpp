// small_cholesky.hpp: the plant's KKT solves against Eigen's own pivoted LU solve, on
// symmetric positive definite matrices of the sizes an arm has (n <= 10, kappa <= 6).
#include <random>

#include "check.hpp"
#include "small_cholesky.hpp"

using fj::Mat;
using fj::Vec;

static Mat spd(int n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  Mat B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = g(rng);
  return B * B.transpose() + n * Mat::Identity(n, n);
}

static void test_solves_match_a_direct_solve() {
  std::mt19937 rng(21);
  std::normal_distribution<double> g;
  for (int n : {1, 2, 3, 6, 10}) {
    const Mat A = spd(n, rng);
    Mat upper = A.triangularView<Eigen::Upper>();  // crba fills only the upper triangle
    fj::SmallCholesky chol(n);
    chol.compute(upper);
    Vec b(n);
    for (int i = 0; i < n; ++i) b[i] = g(rng);
    Vec x = b;
    chol.solve_in_place(x);
    const Vec direct = A.fullPivLu().solve(b);
    for (int i = 0; i < n; ++i) CHECK_NEAR(x[i], direct[i], 1e-12 * (1.0 + std::abs(direct[i])));
    CHECK((A * x - b).cwiseAbs().maxCoeff() < 1e-11);
    // a column of a matrix solves in place too (the plant's D^-1 J^T)
    Mat cols(n, 2);
    cols.col(0) = b;
    cols.col(1) = 2.0 * b;
    chol.solve_in_place(cols.col(1));
    for (int i = 0; i < n; ++i) CHECK_NEAR(cols(i, 1), 2.0 * x[i], 1e-12 * (1.0 + std::abs(x[i])));
  }
}

static void test_not_positive_definite_gives_nan() {
  Mat A(2, 2);
  A << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  fj::SmallCholesky chol(2);
  chol.compute(A);
  Vec x(2);
  x << 1.0, 1.0;
  chol.solve_in_place(x);
  CHECK(std::isnan(x[0]) || std::isnan(x[1]));
}

int main() {
  test_solves_match_a_direct_solve();
  test_not_positive_definite_gives_nan();
  return fj_test::finish("test_small_cholesky");
}
