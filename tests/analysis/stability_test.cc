#include "platoon/analysis/stability.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/model/system_matrix.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;
using ::testing::HasSubstr;
using testing::MatchedDistances;

std::string InvalidMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument>";
}

// Section 8: with gx = 6.2, gv = 10, rho_v = 0.4 the circular system loses stability for
// a <= 1.514. By hand: (6.2 + 0.2 sqrt(2000)) / 10 = 1.51443.
TEST(StabilityTest, PaperCriticalFriction) {
  PlatoonParams p;
  const StabilityConditions c = CheckStability(p);
  ASSERT_TRUE(c.critical_friction.has_value());
  EXPECT_NEAR(*c.critical_friction, 1.5144, 1e-4);
  EXPECT_TRUE(c.stable);
  // Circular stability flips across it. 0.01 in a moves the margin by 2.2e-4, so the unstable
  // band below it is phi < ~0.1: N = 5000 has ~80 modes there.
  p.n = 5000;
  p.friction = *c.critical_friction + 0.01;
  EXPECT_TRUE(CheckStability(p).stable);
  EXPECT_LT(CircularMaxReal(p), 0.0);
  p.friction = *c.critical_friction - 0.01;
  EXPECT_FALSE(CheckStability(p).stable);
  EXPECT_GT(CircularMaxReal(p), 0.0);
}

TEST(StabilityTest, MarginAndRhoVRangeOfThePaperPlatoon) {
  const StabilityConditions c = CheckStability(PlatoonParams{});
  const double margin = 13.8 / std::sqrt(2000.0);  // (a gv - gx) / sqrt(2 gv^3) by hand
  EXPECT_NEAR(c.margin, margin, 1e-15);
  EXPECT_NEAR(c.beta_v, 0.2, 1e-15);
  ASSERT_TRUE(c.rho_v_range.has_value());
  EXPECT_NEAR(c.rho_v_range->first, 0.5 - margin / 2, 1e-15);
  EXPECT_NEAR(c.rho_v_range->second, 0.5 + margin / 2, 1e-15);
  EXPECT_TRUE(c.condition_i && c.condition_ii && c.condition_iii);
  EXPECT_THAT(c.verdict, HasSubstr("stable"));
}

struct ConditionCase {
  double friction, gx, gv, rho_x, rho_v;
  bool i, ii, iii;
  std::vector<std::string> verdict_parts;
};

TEST(StabilityTest, EachConditionFailsAndTheVerdictSaysWhy) {
  const std::vector<ConditionCase> cases = {
      // III: |1 - 0.66| = 0.34 >= (17 - 6.2)/sqrt(2000) = 0.2415; a > (6.2 + 0.34 * 44.72)/10.
      {1.7,
       6.2,
       10,
       0.5,
       0.33,
       true,
       true,
       false,
       {"condition III fails", "0.34 >= margin 0.2415", "short by 0.0985", "a > 2.141",
        "rho_v in (0.3793, 0.6207)"}},
      // I: a = 0.5 <= gx/gv = 0.62.
      {0.5,
       6.2,
       10,
       0.5,
       0.4,
       false,
       true,
       false,
       {"condition I fails", "a = 0.5 <= gx/gv = 0.62", "a > 1.514"}},
      // II.
      {2, 6.2, 10, 0.4, 0.4, true, false, true, {"condition II fails", "rho_x = 0.4 != 1/2"}},
      // gv <= 0: margin undefined.
      {2, 6.2, -1, 0.5, 0.4, false, true, false, {"gv = -1 <= 0", "condition III cannot hold"}},
      {-1, 6.2, 10, 0.5, 0.5, false, true, false, {"a = -1 <= 0"}},
  };
  for (const ConditionCase& k : cases) {
    PlatoonParams p;
    p.friction = k.friction;
    p.gx = k.gx;
    p.gv = k.gv;
    p.rho_x = k.rho_x;
    p.rho_v = k.rho_v;
    const StabilityConditions c = CheckStability(p);
    EXPECT_EQ(c.condition_i, k.i) << c.verdict;
    EXPECT_EQ(c.condition_ii, k.ii) << c.verdict;
    EXPECT_EQ(c.condition_iii, k.iii) << c.verdict;
    EXPECT_FALSE(c.stable);
    for (const std::string& part : k.verdict_parts) EXPECT_THAT(c.verdict, HasSubstr(part));
  }
}

TEST(StabilityTest, CriticalFrictionAndRangeAbsentWhereUndefined) {
  PlatoonParams p;
  p.rho_x = 0.45;  // II fails: no friction helps
  EXPECT_FALSE(CheckStability(p).critical_friction.has_value());
  p = PlatoonParams{};
  p.gv = 0.0;
  EXPECT_TRUE(std::isnan(CheckStability(p).margin));
  EXPECT_FALSE(CheckStability(p).rho_v_range.has_value());
  p = PlatoonParams{};
  p.friction = 0.3;  // a gv - gx < 0: margin < 0
  EXPECT_FALSE(CheckStability(p).rho_v_range.has_value());
  p.friction = 100.0;  // margin > 1: every rho_v in [0, 1]
  const auto range = CheckStability(p).rho_v_range;
  ASSERT_TRUE(range.has_value());
  EXPECT_EQ(range->first, 0.0);
  EXPECT_EQ(range->second, 1.0);
}

TEST(StabilityTest, RhoXToleranceIsOneInATrillion) {
  PlatoonParams p;
  p.rho_x = 0.5 + 1e-13;
  EXPECT_TRUE(CheckStability(p).condition_ii);
  p.rho_x = 0.5 + 1e-9;
  EXPECT_FALSE(CheckStability(p).condition_ii);
}

TEST(StabilityTest, RejectsOrder2AndInvalidParameters) {
  PlatoonParams p;
  p.order = 2;
  EXPECT_THAT(InvalidMessage([&] { CheckStability(p); }), HasSubstr("order = 2 is invalid"));
  p = PlatoonParams{};
  p.rho_v = 1.5;
  EXPECT_THAT(InvalidMessage([&] { CheckStability(p); }), HasSubstr("rho_v = 1.5 is invalid"));
}

// The follower block of the reference matrix (tests/test_util), leader rows/cols removed.
Eigen::MatrixXd ReferenceFollowerBlock(const PlatoonParams& p) {
  const Eigen::MatrixXd full = testing::ReferenceSystemMatrix(p);
  const Eigen::Index m = p.vehicles();
  std::vector<Eigen::Index> idx;
  for (int b = 0; b < p.order; ++b) {
    for (Eigen::Index i = 1; i < m; ++i) idx.push_back(b * m + i);
  }
  return full(idx, idx);
}

// Independent checks that do not trust the eigen-solver: the trace (sum of eigenvalues is
// -a N), and each eigenvalue's backward error sigma_min(M - lambda I) / ||M||, which a
// backward-stable solver keeps at ~1e-15 even for this non-normal matrix (1e-10 allowed).
TEST(PathSpectrumTest, StableSmallPlatoonHasNegativeMaxReal) {
  PlatoonParams p;
  p.n = 20;
  const PathSpectrum s = ComputePathSpectrum(p);
  ASSERT_EQ(s.eigenvalues.size(), 60u);
  EXPECT_LT(s.max_real, 0.0);
  Complex sum = 0.0;
  double max_real = -1e300;
  for (const Complex& e : s.eigenvalues) {
    sum += e;
    max_real = std::max(max_real, e.real());
  }
  EXPECT_EQ(s.max_real, max_real);
  EXPECT_NEAR(sum.real(), -p.friction * 20, 1e-9);
  EXPECT_NEAR(sum.imag(), 0.0, 1e-9);
  const Eigen::MatrixXcd m = ReferenceFollowerBlock(p).cast<Complex>();
  const double norm = m.norm();
  for (const Complex& e : s.eigenvalues) {
    const Eigen::MatrixXcd shifted = m - e * Eigen::MatrixXcd::Identity(m.rows(), m.cols());
    EXPECT_LT(testing::SmallestSingularValue(shifted) / norm, 1e-10) << e;
  }
}

// With rho_x = rho_v the two Laplacians are equal, so the path spectrum is the union over the
// eigenvalues mu of the follower Laplacian of the roots of nu^3 + a nu^2 + gv mu nu + gx mu.
// mu are real and simple here; the match is to 1e-8 max(1, |nu|).
TEST(PathSpectrumTest, EqualAsymmetriesFactorThroughTheLaplacian) {
  for (double rho : {0.5, 0.45}) {
    PlatoonParams p;
    p.n = 30;
    p.rho_x = p.rho_v = rho;
    const Eigen::MatrixXd l = Laplacian(p.n, rho, Topology::kPath).bottomRightCorner(p.n, p.n);
    std::vector<Complex> expected;
    for (const Complex& mu : testing::Eigenvalues(l)) {
      for (const Complex& nu : CubicRoots(p.friction, p.gv * mu, p.gx * mu)) expected.push_back(nu);
    }
    const auto dist = MatchedDistances(expected, ComputePathSpectrum(p).eigenvalues);
    for (std::size_t i = 0; i < dist.size(); ++i) {
      EXPECT_LT(dist[i], 1e-8 * std::max(1.0, std::abs(expected[i])))
          << "rho = " << rho << ", nu = " << expected[i];
    }
  }
}

TEST(PathSpectrumTest, RefusesAboveTheCap) {
  PlatoonParams p;
  p.n = 2001;
  EXPECT_EQ(InvalidMessage([&] { ComputePathSpectrum(p); }),
            "n = 2001 is invalid: must be <= 2000 for the dense path spectrum (use --path-cap "
            "to raise it)");
  p.n = 11;
  EXPECT_THAT(InvalidMessage([&] { ComputePathSpectrum(p, 10); }), HasSubstr("must be <= 10"));
  EXPECT_THAT(InvalidMessage([&] { ComputePathSpectrum(p, 0); }),
              HasSubstr("path_cap = 0 is invalid"));
}

// Section 8 (Figs. strategies_comp, scaling): the transient grows exponentially in N for
// rho_x = rho_v = 0.4 (flock unstable) and not for rho_x = 0.5, rho_v = 0.4.
TEST(FlockProbeTest, PaperAsymmetricPlatoonIsExponential) {
  PlatoonParams p;
  p.rho_x = 0.4;
  const FlockProbe probe = ProbeFlockStability(p);
  EXPECT_EQ(probe.growth, FlockGrowth::kExponential);
  ASSERT_EQ(probe.n, DefaultFlockLadder());
  // The error at least multiplies by 10 from each rung to the next where both finished.
  for (std::size_t i = 0; i + 1 < probe.n.size() && !probe.diverged[i + 1]; ++i) {
    EXPECT_GT(probe.max_error[i + 1], 10.0 * probe.max_error[i]) << "N = " << probe.n[i + 1];
  }
}

// The sub-exponential case, and the measured maximum against eq. time, A_1 = N / |c+|: the
// first amplitude is the maximum (eq. amplDecay, |c-| < |c+|). The prediction is asymptotic;
// at N >= 100 it holds to 5% (2% measured at N = 400).
TEST(FlockProbeTest, SymmetricPositionCouplingIsSubExponential) {
  const PlatoonParams p;
  const FlockProbe probe = ProbeFlockStability(p);
  EXPECT_EQ(probe.growth, FlockGrowth::kSubExponential);
  EXPECT_NEAR(probe.power_exponent, 1.0, 0.1);
  EXPECT_LT(probe.excess_over_quadratic, 1.0);
  const double c_plus = SignalVelocities(p).c_plus;
  for (std::size_t i = 0; i < probe.n.size(); ++i) {
    EXPECT_FALSE(probe.diverged[i]);
    if (probe.n[i] < 100) continue;
    const double predicted = static_cast<double>(probe.n[i]) / std::abs(c_plus);
    EXPECT_NEAR(probe.max_error[i], predicted, 0.05 * predicted) << "N = " << probe.n[i];
  }
}

TEST(FlockProbeTest, RejectsBadLadders) {
  const PlatoonParams p;
  EXPECT_THAT(InvalidMessage([&] { ProbeFlockStability(p, {10}); }),
              HasSubstr("flock_n = [10] is invalid"));
  EXPECT_THAT(InvalidMessage([&] {
                ProbeFlockStability(p, {10, 10});
              }),
              HasSubstr("strictly increasing"));
  EXPECT_THAT(InvalidMessage([&] {
                ProbeFlockStability(p, {0, 10});
              }),
              HasSubstr("flock_n = [0, 10] is invalid"));
}

}  // namespace
}  // namespace platoon
