// The minimum string-stable headway (analysis/minimum_headway.h) against an independent dense
// scan of the closed form of Gamma for identical predecessor-following CACC with communication
// delay (derived in the test from issue 24's equations), monotone in theta_c, and its refusals.

#include "platoon/analysis/minimum_headway.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "platoon/model/presets.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

PlatoonParams Cacc(double theta_c, std::int64_t n = 6) {
  PlatoonParams p;
  ApplyPreset(Preset::kPloegCacc, p);
  p.n = n;
  p.comm_delay = theta_c;
  return p;
}

// The test's stability verdict (the library's is undecided for delayed members today): for
// identical predecessor following without actuation delay the characteristic matrix is block
// lower triangular and its diagonal blocks hold no delay (theta_s and theta_c reach only the
// predecessor's entries), so the delayed platoon is stable exactly when every vehicle's
// (1 + h s)(tau s^3 + s^2 + kd s + kp) is Hurwitz (Routh: coefficients > 0, kd > tau kp).
FamilyStability CaccVehicleVerdict(const PlatoonParams& p) {
  FamilyStability v;
  v.method = StabilityBasis::kVehicleBlocks;
  v.stable = p.headway > 0 && p.tau > 0 && p.gx > 0 && p.gv > p.tau * p.gx;
  v.unstable_poles = *v.stable ? 0 : -1;
  return v;
}

// sup |Gamma(j w)| of CACC with communication delay theta on a dense log scan 1e-4 .. 1e3 rad/s
// (4e5 points): Gamma = (G K + e^{-s theta}) / ((1 + h s)(1 + G K)), G = 1 / (s^2 (tau s + 1)),
// K = kp + kd s (from (1 + h s) U_i = K (Z_{i-1} - (1 + h s) Z_i) + e^{-s theta} U_{i-1},
// Z = G U). Each scan maximum is polished by a local scan of 2000 points between its
// neighbours.
double DenseSupGamma(const PlatoonParams& p, double h) {
  const auto gamma = [&](double w) {
    const Complex s(0, w);
    const Complex k = p.gx + p.gv * s, g = 1.0 / (s * s * (p.tau * s + 1.0));
    return std::abs((g * k + std::exp(-s * p.comm_delay)) / ((1.0 + h * s) * (1.0 + g * k)));
  };
  constexpr int kPoints = 400000;
  const auto at = [](int k) { return std::pow(10.0, -4.0 + 7.0 * k / kPoints); };
  double sup = 0.0;
  double prev = gamma(at(0)), cur = gamma(at(1));
  for (int k = 1; k < kPoints; ++k) {
    const double next = gamma(at(k + 1));
    if (cur >= prev && cur >= next) {
      for (int m = 0; m <= 2000; ++m) {
        sup = std::max(sup, gamma(at(k - 1) + (at(k + 1) - at(k - 1)) * m / 2000.0));
      }
    }
    sup = std::max(sup, cur);
    prev = cur;
    cur = next;
  }
  return sup;
}

// The search's h: h (1 - 1e-4) is not string stable and h (1 + 1e-4) is, by the dense scan,
// with the tolerance of string_stable (1 + 1e-9).
TEST(MinimumHeadwayTest, MatchesTheDenseScanOfTheClosedForm) {
  for (const double theta : {0.1, 0.25}) {
    const PlatoonParams p = Cacc(theta);
    const MinimumHeadway m = FindMinimumHeadway(p, {}, CaccVehicleVerdict);
    ASSERT_TRUE(m.min_headway) << m.reason;
    EXPECT_TRUE(m.attained);
    const double h = *m.min_headway;
    EXPECT_GT(h, 0.0);
    EXPECT_LE(h - m.lower, 1e-6 * h);
    EXPECT_GT(DenseSupGamma(p, h * (1 - 1e-4)), 1.0 + 1e-9) << theta << " h = " << h;
    EXPECT_LE(DenseSupGamma(p, h * (1 + 1e-4)), 1.0 + 1e-9) << theta << " h = " << h;
    ASSERT_TRUE(m.at_minimum);
    EXPECT_EQ(m.at_minimum->string_stable, std::optional<bool>(true));
  }
}

// More communication delay needs more headway; without it every h > 0 is string stable
// (Gamma = 1 / (1 + h s)): the infimum 0, not attained.
TEST(MinimumHeadwayTest, GrowsWithTheCommunicationDelay) {
  const MinimumHeadway none = FindMinimumHeadway(Cacc(0.0), {}, CaccVehicleVerdict);
  ASSERT_TRUE(none.min_headway);
  EXPECT_EQ(*none.min_headway, 0.0);
  EXPECT_FALSE(none.attained);
  double last = 0.0;
  for (const double theta : {0.02, 0.05, 0.1, 0.2, 0.3}) {
    const MinimumHeadway m = FindMinimumHeadway(Cacc(theta), {}, CaccVehicleVerdict);
    ASSERT_TRUE(m.min_headway) << theta << ": " << m.reason;
    EXPECT_GT(*m.min_headway, last) << theta;
    last = *m.min_headway;
  }
}

// Identical predecessor following is searched at N = 2 (every Gamma_i, i >= 2, is the same
// Gamma): the answer does not depend on N.
TEST(MinimumHeadwayTest, PlatoonSizeDoesNotMatterForIdenticalFollowing) {
  const MinimumHeadway a = FindMinimumHeadway(Cacc(0.1, 3), {}, CaccVehicleVerdict);
  const MinimumHeadway b = FindMinimumHeadway(Cacc(0.1, 40), {}, CaccVehicleVerdict);
  ASSERT_TRUE(a.min_headway && b.min_headway);
  EXPECT_EQ(*a.min_headway, *b.min_headway);
}

// Delay-free ACC (no feedforward): h = 0 is a member and not string stable; the preset's gains
// become string stable between 3.1 s and 3.3 s (family_frequency_test's PresetVerdicts), with
// the library's own verdict.
TEST(MinimumHeadwayTest, AccWithoutDelaysUsesTheLibrarysVerdict) {
  PlatoonParams p;
  ApplyPreset(Preset::kAcc, p);
  p.n = 5;
  const MinimumHeadway m = FindMinimumHeadway(p);
  ASSERT_TRUE(m.min_headway) << m.reason;
  EXPECT_GT(*m.min_headway, 3.1);
  EXPECT_LT(*m.min_headway, 3.3);
}

// Not string stable up to the cap: null with the reason; the library's undecided verdict on a
// delayed member ends the search with that reason; the refusals name their field.
TEST(MinimumHeadwayTest, ReportsWhyNotAndRefusesWhatDoesNotApply) {
  PlatoonParams acc;
  ApplyPreset(Preset::kAcc, acc);
  acc.n = 5;
  MinimumHeadwayOptions low;
  low.cap = 1.0;
  const MinimumHeadway capped = FindMinimumHeadway(acc, low);
  EXPECT_FALSE(capped.min_headway);
  EXPECT_THAT(capped.reason, ::testing::HasSubstr("cap"));
  const MinimumHeadway undecided = FindMinimumHeadway(Cacc(0.1));
  if (!undecided.min_headway) { EXPECT_THAT(undecided.reason, ::testing::HasSubstr("undecided")); }
  using testing::ErrorOf;
  using ::testing::HasSubstr;
  PlatoonParams one = Cacc(0.1, 1);
  EXPECT_THAT(ErrorOf([&] { FindMinimumHeadway(one); }), HasSubstr("n = 1"));
  PlatoonParams order2;
  order2.order = 2;
  order2.headway = 0.0;
  EXPECT_THAT(ErrorOf([&] { FindMinimumHeadway(order2); }), HasSubstr("order"));
  PlatoonParams ring;
  ring.topology = Topology::kCircular;
  EXPECT_THAT(ErrorOf([&] { FindMinimumHeadway(ring); }), HasSubstr("topology"));
  MinimumHeadwayOptions bad;
  bad.cap = -1;
  EXPECT_THAT(ErrorOf([&] { FindMinimumHeadway(Cacc(0.1), bad); }), HasSubstr("headway_cap"));
  bad.cap = std::nan("");
  EXPECT_THAT(ErrorOf([&] { FindMinimumHeadway(Cacc(0.1), bad); }), HasSubstr("headway_cap"));
}

}  // namespace
}  // namespace platoon
