// The tridiagonal solvers against Eigen's dense LU of the same matrix.

#include "platoon/linalg/tridiagonal.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <complex>
#include <random>

namespace platoon::linalg {
namespace {

using Complex = std::complex<double>;

template <typename T>
T Draw(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  if constexpr (std::is_same_v<T, Complex>) {
    return Complex(u(rng), u(rng));
  } else {
    return u(rng);
  }
}

// A random matrix; `dominant` adds 3 (+ the off-diagonal sizes) to the diagonal.
template <typename T>
TridiagonalRows<T> RandomRows(std::int64_t n, unsigned seed, bool dominant) {
  std::mt19937_64 rng(seed);
  TridiagonalRows<T> rows;
  rows.Resize(n);
  for (std::int64_t i = 0; i < n; ++i) {
    rows.sub[i] = Draw<T>(rng, -1, 1);
    rows.sup[i] = Draw<T>(rng, -1, 1);
    rows.diag[i] = Draw<T>(rng, -1, 1);
    if (dominant) rows.diag[i] += T(3.0);
  }
  return rows;
}

template <typename T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> Dense(const TridiagonalRows<T>& rows,
                                                       bool cyclic) {
  const std::int64_t n = rows.size();
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> a =
      Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Zero(n, n);
  for (std::int64_t i = 0; i < n; ++i) {
    a(i, i) += rows.diag[i];
    if (i > 0) a(i, i - 1) += rows.sub[i];
    if (i + 1 < n) a(i, i + 1) += rows.sup[i];
  }
  if (cyclic) {
    a(0, n - 1) += rows.sub[0];
    a(n - 1, 0) += rows.sup[n - 1];
  }
  return a;
}

// Relative max-norm error of the solver's x against the dense solve of A x = b.
template <typename T, class Solver>
double SolveError(const TridiagonalRows<T>& rows, bool cyclic, unsigned seed) {
  Solver solver;
  EXPECT_TRUE(solver.Factor(rows.sub.data(), rows.diag.data(), rows.sup.data(), rows.size()));
  std::mt19937_64 rng(seed);
  Eigen::Matrix<T, Eigen::Dynamic, 1> b(rows.size());
  for (auto& x : b) x = Draw<T>(rng, -1, 1);
  const Eigen::Matrix<T, Eigen::Dynamic, 1> expected = Dense(rows, cyclic).fullPivLu().solve(b);
  Eigen::Matrix<T, Eigen::Dynamic, 1> x = b;
  solver.Solve(x.data());
  return (x - expected).cwiseAbs().maxCoeff() / expected.cwiseAbs().maxCoeff();
}

template <typename T>
class TridiagonalTest : public ::testing::Test {};
using Scalars = ::testing::Types<double, Complex>;
TYPED_TEST_SUITE(TridiagonalTest, Scalars);

// Tolerance 1e-12 relative: the matrices are well conditioned (diagonally dominant, or random
// with pivoting), so both solvers are backward stable to a few ulps times n.
TYPED_TEST(TridiagonalTest, ThomasSolvesDiagonallyDominantSystems) {
  for (std::int64_t n : {1, 2, 3, 17, 400}) {
    const auto rows = RandomRows<TypeParam>(n, 11 + static_cast<unsigned>(n), true);
    EXPECT_LT((SolveError<TypeParam, ThomasLu<TypeParam>>(rows, false, 5)), 1e-12) << n;
  }
}

TYPED_TEST(TridiagonalTest, PivotedSolvesSystemsThatNeedPivoting) {
  for (std::int64_t n : {1, 2, 3, 17, 400}) {
    auto rows = RandomRows<TypeParam>(n, 23 + static_cast<unsigned>(n), false);
    if (n > 1) rows.diag[0] = TypeParam(0.0);  // Thomas would divide by zero here
    EXPECT_LT((SolveError<TypeParam, PivotedTridiagonalLu<TypeParam>>(rows, false, 7)), 1e-10) << n;
  }
}

TYPED_TEST(TridiagonalTest, CyclicSolvesRingSystems) {
  for (std::int64_t n : {2, 3, 4, 17, 400}) {
    const auto rows = RandomRows<TypeParam>(n, 31 + static_cast<unsigned>(n), true);
    EXPECT_LT((SolveError<TypeParam, CyclicTridiagonalLu<TypeParam>>(rows, true, 9)), 1e-12) << n;
    EXPECT_LT((SolveError<TypeParam, CyclicTridiagonalLu<TypeParam, PivotedTridiagonalLu>>(
                  rows, true, 9)),
              1e-12)
        << n;
  }
}

TYPED_TEST(TridiagonalTest, ReportsSingularMatrices) {
  TridiagonalRows<TypeParam> rows;
  rows.Resize(3);  // all zero
  ThomasLu<TypeParam> thomas;
  PivotedTridiagonalLu<TypeParam> pivoted;
  EXPECT_FALSE(thomas.Factor(rows.sub.data(), rows.diag.data(), rows.sup.data(), 3));
  EXPECT_FALSE(pivoted.Factor(rows.sub.data(), rows.diag.data(), rows.sup.data(), 3));
}

}  // namespace
}  // namespace platoon::linalg
