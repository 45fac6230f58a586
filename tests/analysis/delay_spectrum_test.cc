// Chebyshev collocation of the delay equation's generator (analysis/delay_spectrum.h) against
// closed forms of scalar delay equations and against the characteristic equation
// det(s I - sum_k A_k e^{-s tau_k}) = 0 of a delayed platoon whose A_k the test builds from the
// equations of issue 24 (tests/delay_reference.h).

#include "platoon/analysis/delay_spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "delay_reference.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

DelayEquation Scalar(double a0, double a1, double tau) {
  DelayEquation eq;
  eq.terms.push_back({0.0, Eigen::MatrixXd::Constant(1, 1, a0)});
  eq.terms.push_back({tau, Eigen::MatrixXd::Constant(1, 1, a1)});
  return eq;
}

TEST(DelaySpectrumTest, RightmostRootOfTheUnitDelay) {
  // x' = -x(t - 1): lambda = -e^{-lambda}, rightmost pair W_0(-1) = -0.31813150520 +-
  // 1.33723570143 j. Tolerance 1e-8 on the characteristic equation (collocation converged to
  // 1e-6 between two node counts, spectrally: far better in fact), 1e-8 on the digits.
  const CollocationRoots roots = CollocationSpectrum(Scalar(0.0, -1.0, 1.0));
  ASSERT_GE(roots.rightmost.size(), 2u) << roots.reason;
  EXPECT_GT(roots.nodes, 0);
  const Complex top = roots.rightmost[0];
  EXPECT_NEAR(top.real(), -0.31813150520, 1e-8);
  EXPECT_NEAR(std::abs(top.imag()), 1.33723570143, 1e-8);
  EXPECT_LT(std::abs(top + std::exp(-top)), 1e-8);
  EXPECT_NEAR(roots.rightmost[1].real(), top.real(), 1e-8);
  EXPECT_NEAR(roots.rightmost[1].imag(), -top.imag(), 1e-8);
  EXPECT_EQ(roots.unstable, 0);
  // Every reported root satisfies lambda + e^{-lambda} = 0 (relative 1e-6).
  for (const Complex& z : roots.rightmost) {
    EXPECT_LT(std::abs(z + std::exp(-z)) / std::max(1.0, std::abs(z)), 1e-6) << z;
  }
}

TEST(DelaySpectrumTest, CriticalDelayOfTheScalarEquation) {
  // x' = -a x(t - tau): the pair +-j a crosses the axis at tau = pi / (2 a) (j w = -a e^{-j w
  // tau} at w = a). Below it every root has Re < 0, above it one pair has Re > 0.
  for (const double a : {0.5, 1.0, 3.0}) {
    const double tc = std::numbers::pi / (2.0 * a);
    const CollocationRoots at = CollocationSpectrum(Scalar(0.0, -a, tc));
    ASSERT_FALSE(at.rightmost.empty()) << at.reason;
    EXPECT_NEAR(at.rightmost[0].real(), 0.0, 1e-8 * a);
    EXPECT_NEAR(std::abs(at.rightmost[0].imag()), a, 1e-8 * a);
    const CollocationRoots below = CollocationSpectrum(Scalar(0.0, -a, tc * 0.99));
    const CollocationRoots above = CollocationSpectrum(Scalar(0.0, -a, tc * 1.01));
    EXPECT_EQ(below.unstable, 0);
    EXPECT_EQ(above.unstable, 2);
  }
}

TEST(DelaySpectrumTest, AgreesWithTheDelayFreeSpectrum) {
  // Without delays the roots are A's eigenvalues: x' = -2 x has the one root -2.
  const CollocationRoots roots = CollocationSpectrum(Scalar(-1.0, -1.0, 0.0));
  ASSERT_EQ(roots.rightmost.size(), 1u);
  EXPECT_NEAR(roots.rightmost[0].real(), -2.0, 1e-14);
}

PlatoonParams SmallDelayed(Plant plant, bool feedforward, double ts, double tc, double phi) {
  PlatoonParams p;
  p.n = 4;
  p.plant = plant;
  p.headway = 0.6;
  p.rho_x = 0.3;
  p.rho_v = 0.2;
  p.gx = 1.0;
  p.gv = 2.0;
  p.friction = 1.0;
  p.tau = 0.2;
  p.feedforward = feedforward;
  p.sensing_delay = ts;
  p.comm_delay = tc;
  p.actuation_delay = phi;
  return p;
}

TEST(DelaySpectrumTest, PlatoonRootsSolveTheCharacteristicEquation) {
  // sigma_min(s I - sum_k A_k e^{-s tau_k}) / ||.||_2 below 1e-6 at every reported root, with
  // A_k built by the test from the equations; every kind of delay alone and together.
  struct Case {
    const char* name;
    PlatoonParams p;
  };
  std::vector<Case> cases = {
      {"sensing", SmallDelayed(Plant::kPaper, false, 0.2, 0.0, 0.0)},
      {"actuation", SmallDelayed(Plant::kPaper, false, 0.0, 0.0, 0.15)},
      {"lag_both", SmallDelayed(Plant::kLag, false, 0.1, 0.0, 0.05)},
      {"cacc_comm", SmallDelayed(Plant::kLag, true, 0.0, 0.2, 0.0)},
      {"cacc_all", SmallDelayed(Plant::kLag, true, 0.05, 0.1, 0.08)},
  };
  PlatoonParams hetero = SmallDelayed(Plant::kLag, true, 0.05, 0.1, 0.08);
  hetero.per_vehicle.actuation_delay = {0.02, 0.08, 0.05, 0.1};
  hetero.per_vehicle.sensing_delay = {0.1, 0.0, 0.05, 0.12};
  cases.push_back({"cacc_per_vehicle", hetero});
  PlatoonParams look = SmallDelayed(Plant::kPaper, false, 0.1, 0.0, 0.05);
  look.look_ahead = 2;
  look.leader_coupling = 0.2;
  cases.push_back({"lookahead_leader", look});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const CollocationRoots roots = FamilyRightmostRoots(c.p);
    ASSERT_EQ(roots.rightmost.size(), 6u) << roots.reason;
    const testing::DelayedFamilyReference ref(c.p);
    for (const Complex& z : roots.rightmost) {
      const Eigen::MatrixXcd m = ref.Characteristic(z);
      const double norm = m.norm();
      EXPECT_LT(testing::SmallestSingularValue(m) / norm, 1e-6) << z;
    }
  }
}

TEST(DelaySpectrumTest, RefusesAboveTheSizeCap) {
  PlatoonParams p = SmallDelayed(Plant::kPaper, false, 0.1, 0.0, 0.0);
  p.n = 200;
  const CollocationRoots roots = FamilyRightmostRoots(p);
  EXPECT_TRUE(roots.rightmost.empty());
  EXPECT_NE(roots.reason.find("exceeds its cap"), std::string::npos) << roots.reason;
}

}  // namespace
}  // namespace platoon
