// The family's transfer functions and string stability (analysis/family_frequency.h) against a
// dense solve of the reference state space built from the equations (tests/test_util.cc) and
// against the closed forms of Gamma for ACC and CACC.

#include "platoon/analysis/family_frequency.h"

#include <gtest/gtest.h>

#include <cmath>

#include "platoon/model/presets.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

// T_i(s) against C (sI - A)^{-1} B of the reference to 1e-10 relative, on the axis and off it.
TEST(FamilyFrequencyTest, TransferFunctionsMatchTheDenseStateSpace) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    const FamilyTransfer tf(c.params);
    const testing::FamilyReference ref(c.params);
    for (const Complex s : {Complex(0, 0.05), Complex(0, 0.3), Complex(0, 1.0), Complex(0, 4.0),
                            Complex(0.2, 0.7), Complex(-0.1, 2.5)}) {
      std::vector<Complex> got;
      ASSERT_TRUE(tf.EvaluateAll(s, got)) << c.name;
      const std::vector<Complex> want = ref.Transfer(s);
      for (std::size_t i = 0; i < want.size(); ++i) {
        EXPECT_LE(std::abs(got[i] - want[i]), 1e-10 * std::abs(want[i]))
            << c.name << " s = " << s << " vehicle " << i + 1;
      }
    }
  }
}

PlatoonParams Following(Preset preset, std::int64_t n) {
  PlatoonParams p;
  ApplyPreset(preset, p);
  p.n = n;
  return p;
}

// Identical predecessor-following vehicles: Gamma_i = T_i / T_{i-1} is the closed form for
// every i >= 2, to 1e-10 relative (and T_1 for ACC; with feedforward vehicle 1 receives the
// leader's acceleration s^2 Z_0, not a lag vehicle's input, so T_1 differs from Gamma).
TEST(FamilyFrequencyTest, GammaIsTheClosedFormForAccAndCacc) {
  for (const Preset preset : {Preset::kAcc, Preset::kPloegCacc}) {
    const PlatoonParams p = Following(preset, 10);
    const FamilyTransfer tf(p);
    for (const double w : {0.01, 0.1, 0.5, 1.0, 3.0, 20.0}) {
      const Complex s(0, w);
      const Complex k = p.gx + p.gv * s;
      const Complex g = 1.0 / (s * s * (p.tau * s + 1.0));
      const Complex want = preset == Preset::kAcc
                               ? k / ((1.0 + p.headway * s) * k + s * s * (p.tau * s + 1.0))
                               : (g * k + 1.0) / ((1.0 + p.headway * s) * (1.0 + g * k));
      std::vector<Complex> t;
      ASSERT_TRUE(tf.EvaluateAll(s, t));
      if (preset == Preset::kAcc) {
        EXPECT_LE(std::abs(t[0] - want), 1e-10 * std::abs(want)) << w;
      }
      for (std::int64_t i = 2; i <= p.n; ++i) {
        const Complex gamma = t[i - 1] / t[i - 2];
        EXPECT_LE(std::abs(gamma - want), 1e-10 * std::abs(want))
            << PresetName(preset) << " w = " << w << " vehicle " << i;
      }
    }
  }
}

// The presets' documented verdicts: acc (h = 1.5 s) is string unstable, ploeg-cacc string
// stable; the acc gains become string stable between h = 3.1 s and 3.3 s (the minimum, about
// 3.2 s). The sup of |Gamma| of the acc preset is the closed form's, found by a fine scan.
TEST(FamilyFrequencyTest, PresetVerdicts) {
  const FamilyFrequency acc = ComputeFamilyFrequency(Following(Preset::kAcc, 20));
  ASSERT_EQ(acc.stability.stable, std::optional<bool>(true));
  EXPECT_EQ(acc.stability.method, StabilityBasis::kVehicleBlocks);
  EXPECT_EQ(acc.string_stable, std::optional<bool>(false));
  const PlatoonParams p = Following(Preset::kAcc, 20);
  double sup = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double w = std::pow(10.0, -4.0 + 7.0 * k / 200000.0);
    const Complex s(0, w), kk = p.gx + p.gv * s;
    sup = std::max(sup, std::abs(kk / ((1.0 + p.headway * s) * kk + s * s * (p.tau * s + 1.0))));
  }
  EXPECT_NEAR(acc.worst.value, sup, 1e-9 * sup);
  const FamilyFrequency cacc = ComputeFamilyFrequency(Following(Preset::kPloegCacc, 20));
  EXPECT_EQ(cacc.string_stable, std::optional<bool>(true));
  EXPECT_LE(cacc.worst.value, 1.0);
  for (const auto& [h, stable] : {std::pair{3.1, false}, std::pair{3.3, true}}) {
    PlatoonParams q = Following(Preset::kAcc, 5);
    q.headway = h;
    EXPECT_EQ(ComputeFamilyFrequency(q).string_stable, std::optional<bool>(stable)) << h;
  }
}

// The vehicle-block poles (predecessor following) are the dense spectrum's: the same count in
// the right half plane and max Re to 1e-6 (defective blocks of identical vehicles limit the
// dense solver, not the blocks); an unstable gain is refused as not stable with the reason.
TEST(FamilyFrequencyTest, VehicleBlockStabilityAgreesWithTheDenseSpectrum) {
  PlatoonParams p = Following(Preset::kPloegCacc, 6);
  p.per_vehicle.tau = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const FamilyStability blocks = DecideFamilyStability(p);
  ASSERT_EQ(blocks.method, StabilityBasis::kVehicleBlocks);
  const testing::FamilyReference ref(p);
  const Eigen::MatrixXd f = ref.a.block(ref.stride(), ref.stride(), ref.stride() * p.n, ref.stride() * p.n);
  double worst = -HUGE_VAL;
  for (const Complex& e : testing::Eigenvalues(f)) worst = std::max(worst, e.real());
  ASSERT_TRUE(blocks.max_real.has_value());
  EXPECT_NEAR(*blocks.max_real, worst, 1e-6);
  EXPECT_EQ(blocks.stable, std::optional<bool>(worst < 0));
  p.gv = -0.5;
  const FamilyFrequency bad = ComputeFamilyFrequency(p);
  EXPECT_EQ(bad.stability.stable, std::optional<bool>(false));
  EXPECT_FALSE(bad.hinf_norm.has_value());
  EXPECT_NE(bad.reason.find("not stable"), std::string::npos);
}

// ||T_{0,N}||_inf against a fine scan of the reference's dense solve (10001 log-spaced points in
// [1e-4, 1e3] rad/s and w = 0): never below the scan, above it by at most 1e-5 relative (the
// scan's own resolution at a peak, steps of 0.16%). ploeg-cacc's sup is its steady state |T_N(0)| = 1.
TEST(FamilyFrequencyTest, NormIsTheSupOverTheAxis) {
  int checked = 0;
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    const FamilyFrequency f = ComputeFamilyFrequency(c.params);
    if (!f.hinf_norm) continue;
    ++checked;
    const testing::FamilyReference ref(c.params);
    double scan = std::abs(ref.Transfer(0.0).back());
    for (int k = 0; k <= 10000; ++k) {
      const double w = std::pow(10.0, -4.0 + 7.0 * k / 10000.0);
      scan = std::max(scan, std::abs(ref.Transfer({0.0, w}).back()));
    }
    EXPECT_GE(*f.hinf_norm, scan * (1 - 1e-12)) << c.name;
    EXPECT_LE(*f.hinf_norm, scan * (1 + 1e-5)) << c.name;
  }
  EXPECT_GE(checked, 8);
  const FamilyFrequency cacc = ComputeFamilyFrequency(Following(Preset::kPloegCacc, 30));
  EXPECT_NEAR(*cacc.hinf_norm, 1.0, 1e-12);
  EXPECT_EQ(cacc.peak_frequency, 0.0);
}

// The growth of ||T_{0,N}||_inf: bounded for ploeg-cacc (|T_N| <= 1), exponential for acc at
// h = 1.5 s (sup |Gamma| = 1.057 > 1, so |T_N| grows like 1.057^N at the peak).
TEST(FamilyFrequencyTest, GrowthOfTheNorm) {
  const std::vector<std::int64_t> ns = {20, 40, 80, 160, 320};
  const HinfGrowth cacc = ComputeFamilyHinfGrowth(Following(Preset::kPloegCacc, 1), ns);
  ASSERT_TRUE(cacc.growth.has_value()) << cacc.reason;
  EXPECT_EQ(cacc.growth->growth_class, GrowthClass::kBounded);
  const HinfGrowth acc = ComputeFamilyHinfGrowth(Following(Preset::kAcc, 1), ns);
  ASSERT_TRUE(acc.growth.has_value()) << acc.reason;
  EXPECT_EQ(acc.growth->growth_class, GrowthClass::kExponential);
  ASSERT_EQ(acc.points.size(), ns.size());
  for (std::size_t k = 0; k < ns.size(); ++k) {
    EXPECT_EQ(*acc.points[k].hinf_norm,
              *ComputeFamilyFrequency(Following(Preset::kAcc, ns[k])).hinf_norm);
  }
  PlatoonParams unstable = Following(Preset::kAcc, 1);
  unstable.gv = -0.5;
  const HinfGrowth none = ComputeFamilyHinfGrowth(unstable, {5, 10, 20});
  EXPECT_FALSE(none.growth.has_value());
  EXPECT_NE(none.reason.find("N = 5: not stable"), std::string::npos) << none.reason;
}

}  // namespace
}  // namespace platoon
