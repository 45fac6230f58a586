#include "platoon/analysis/rightmost_root.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

#include "test_util.h"

namespace platoon {
namespace {

// The eigenvalues of the follower block of ReferenceSystemMatrix (the test's own dense matrix of
// eq. overallSystemPath): the leader's entries (index 0 of every block of N + 1) left out.
std::vector<std::complex<double>> FollowerEigenvalues(const PlatoonParams& params) {
  const Eigen::MatrixXd m = testing::ReferenceSystemMatrix(params);
  const Eigen::Index block = params.n + 1;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (i % block != 0) keep.push_back(i);
  }
  Eigen::MatrixXd f(keep.size(), keep.size());
  for (std::size_t r = 0; r < keep.size(); ++r) {
    for (std::size_t c = 0; c < keep.size(); ++c) f(r, c) = m(keep[r], keep[c]);
  }
  return testing::Eigenvalues(f);
}

// Checks the estimate against the dense eigenvalues: the bracket holds the largest real part
// (to the dense spectrum's rounding, 1e-9 here for these mildly non-normal sizes), and the
// root found is an eigenvalue of largest real part to rtol 1e-6 relative.
void ExpectRightmost(const PlatoonParams& params) {
  const std::vector<std::complex<double>> eig = FollowerEigenvalues(params);
  ASSERT_EQ(eig.size(), static_cast<std::size_t>(params.order * params.n));
  const auto rightmost = *std::max_element(
      eig.begin(), eig.end(), [](auto a, auto b) { return a.real() < b.real(); });
  const RightmostRoot r = EstimateRightmostRoot(params);
  ASSERT_TRUE(r.real_part) << r.reason;
  const double alpha = rightmost.real();
  const double tol = 1e-9 + 1e-6 * std::abs(alpha);
  EXPECT_LE(*r.lower, alpha + tol);
  EXPECT_GE(*r.upper, alpha - tol);
  EXPECT_NEAR(*r.real_part, alpha, tol);
  ASSERT_TRUE(r.root) << "Newton's method found no zero in the bracket";
  double nearest = INFINITY;
  for (const auto& e : eig) nearest = std::min(nearest, std::abs(e - *r.root));
  EXPECT_LE(nearest, 1e-6 * std::abs(*r.root) + 1e-9);
  EXPECT_NEAR(r.root->real(), alpha, tol);
  EXPECT_GE(r.root->imag(), 0.0);
}

TEST(RightmostRootTest, MatchesTheDenseSpectrumOfThePaperPlatoon) {
  for (const std::int64_t n : {5, 20, 40}) {
    PlatoonParams p;
    p.n = n;
    SCOPED_TRACE(n);
    ExpectRightmost(p);
  }
}

TEST(RightmostRootTest, MatchesTheDenseSpectrumForOtherAsymmetriesAndOrders) {
  PlatoonParams symmetric;
  symmetric.n = 30;
  symmetric.rho_x = symmetric.rho_v = 0.45;
  ExpectRightmost(symmetric);
  PlatoonParams order2;
  order2.order = 2;
  order2.n = 25;
  order2.gx = 1.0;
  order2.gv = 2.0;
  ExpectRightmost(order2);
  PlatoonParams coupled;
  coupled.n = 20;
  coupled.leader_coupling = 0.5;
  ExpectRightmost(coupled);
}

TEST(RightmostRootTest, FindsTheUnstableRootsToTheRightOfTheAxis) {
  PlatoonParams p;
  p.n = 30;
  p.friction = 0.5;  // far below the critical friction 1.514: unstable
  const std::vector<std::complex<double>> eig = FollowerEigenvalues(p);
  double alpha = -INFINITY;
  for (const auto& e : eig) alpha = std::max(alpha, e.real());
  ASSERT_GT(alpha, 1e-3) << "the case is meant to be unstable";
  ExpectRightmost(p);
}

TEST(RightmostRootTest, MatchesTheDenseSpectrumOfDrawnVehicles) {
  for (unsigned seed = 0; seed < 3; ++seed) {
    PlatoonParams p;
    p.n = 15;
    p = testing::Heterogeneous(p, seed + testing::SeedOffset(), 0.2);
    SCOPED_TRACE(seed + testing::SeedOffset());
    ExpectRightmost(p);
  }
}

// rho_x = rho_v = rho: Lx = Lv = L is similar to a symmetric tridiagonal matrix, so the poles
// are the roots of s^3 + a s^2 + gv mu s + gx mu for the real eigenvalues mu of L, exact where
// the dense nonsymmetric spectrum is ruined by the non-normality.
double ExactEqualRhoAbscissa(const PlatoonParams& p) {
  const int n = static_cast<int>(p.n);
  Eigen::MatrixXd sym = Eigen::MatrixXd::Identity(n, n);
  for (int i = 1; i < n; ++i) {
    const double left = i == n - 1 ? 1.0 : 1.0 - p.rho_x;  // row i+1's weight on vehicle i
    sym(i, i - 1) = sym(i - 1, i) = -std::sqrt(left * p.rho_x);
  }
  const Eigen::VectorXd mu = testing::SymmetricEigenvalues(sym);
  double alpha = -INFINITY;
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d companion;
    companion << -p.friction, -p.gv * mu(i), -p.gx * mu(i), 1, 0, 0, 0, 1, 0;
    for (const auto& root : testing::Eigenvalues(Eigen::MatrixXd(companion))) {
      alpha = std::max(alpha, root.real());
    }
  }
  return alpha;
}

TEST(RightmostRootTest, IsRightWhereTheDenseSpectrumIsNot) {
  // Eigen's dense spectrum of this platoon reports max Re = +0.024; exact: -0.0356.
  PlatoonParams p;
  p.n = 300;
  p.rho_x = p.rho_v = 0.4;
  const double alpha = ExactEqualRhoAbscissa(p);
  const RightmostRoot r = EstimateRightmostRoot(p);
  ASSERT_TRUE(r.root) << r.reason;
  EXPECT_NEAR(r.root->real(), alpha, 1e-8);
  EXPECT_NEAR(alpha, -0.0356, 1e-4);
  EXPECT_LE(*r.lower, alpha);
  EXPECT_GE(*r.upper, alpha);
}

TEST(RightmostRootTest, LongPlatoonsCostLittleAndStayBelowTheAxis) {
  // No dense reference at this size; the bracket's ends are counts by the argument principle,
  // the root is a zero of det P (Newton converged) inside the bracket.
  PlatoonParams p;
  p.n = 100000;
  const RightmostRoot r = EstimateRightmostRoot(p);
  ASSERT_TRUE(r.root) << r.reason;
  EXPECT_LT(*r.upper, 0.0);
  EXPECT_LE(*r.lower, r.root->real());
  EXPECT_LE(r.root->real(), *r.upper + (*r.upper - *r.lower));
  EXPECT_LT(r.counts, 60);
}

TEST(RightmostRootTest, RefusesTheRingAndTheFamilyMembers) {
  PlatoonParams ring;
  ring.topology = Topology::kCircular;
  EXPECT_THROW(EstimateRightmostRoot(ring), std::invalid_argument);
  PlatoonParams headway;
  headway.headway = 1.0;
  EXPECT_THROW(EstimateRightmostRoot(headway), std::invalid_argument);
  RightmostRootOptions bad;
  bad.rtol = 0.0;
  EXPECT_THROW(EstimateRightmostRoot(PlatoonParams{}, bad), std::invalid_argument);
}

TEST(RightmostRootTest, LongPlatoonsOfDrawnVehiclesSayWhyNot) {
  PlatoonParams p;
  p.n = 400;
  p = testing::Heterogeneous(p, 7 + testing::SeedOffset(), 0.1);
  const RightmostRoot r = EstimateRightmostRoot(p);
  EXPECT_FALSE(r.real_part);
  EXPECT_NE(r.reason.find("per-vehicle parameters with order N^2 = 4.8e+05 > 1.2e+05"),
            std::string::npos)
      << r.reason;
}

}  // namespace
}  // namespace platoon
