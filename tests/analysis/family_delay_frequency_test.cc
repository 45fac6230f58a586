// The family's frequency domain with delays (issue 24, item 1): T_i against the dense delay
// equation C (sI - A_0 - sum_k A_k e^{-s theta_k})^{-1} B that the test builds from issue 24's
// equations (tests/delay_reference.h), the delayed closed forms of Gamma, every delay at 0
// bitwise the delay-free run, and the grid.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "delay_reference.h"
#include "platoon/analysis/family_frequency.h"
#include "platoon/model/presets.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

struct DelayCase {
  std::string name;
  PlatoonParams params;
};

// paper (h > 0, look-ahead 2, rear coupling), lag (look-ahead 2 with weights, rear coupling,
// leader coupling) and ploeg-cacc (look-ahead 2, rear coupling), N = 5..6, with each delay kind
// alone, all together, and per vehicle.
std::vector<DelayCase> DelayCases() {
  std::vector<DelayCase> bases;
  {
    PlatoonParams p;
    p.n = 6;
    p.headway = 0.3;
    p.look_ahead = 2;
    bases.push_back({"paper", p});
  }
  {
    PlatoonParams p;
    ApplyPreset(Preset::kAcc, p);
    p.n = 5;
    p.look_ahead = 2;
    p.look_ahead_weights = {1.0, 0.5};
    p.rho_x = 0.2;
    p.rho_v = 0.3;
    p.leader_coupling = 0.3;
    bases.push_back({"lag", p});
  }
  {
    PlatoonParams p;
    ApplyPreset(Preset::kPloegCacc, p);
    p.n = 6;
    p.look_ahead = 2;
    p.rho_x = 0.3;
    p.rho_v = 0.2;
    bases.push_back({"ploeg-cacc", p});
  }
  std::vector<DelayCase> out;
  for (const DelayCase& b : bases) {
    const bool ff = b.params.feedforward;
    auto add = [&](const std::string& what, auto&& set) {
      DelayCase c{b.name + " " + what, b.params};
      set(c.params);
      c.params.Validate();
      out.push_back(c);
    };
    add("sensing", [](PlatoonParams& p) { p.sensing_delay = 0.15; });
    add("actuation", [](PlatoonParams& p) { p.actuation_delay = 0.07; });
    if (ff) add("comm", [](PlatoonParams& p) { p.comm_delay = 0.2; });
    add("all", [ff](PlatoonParams& p) {
      p.sensing_delay = 0.15;
      p.actuation_delay = 0.07;
      if (ff) p.comm_delay = 0.2;
    });
    add("per vehicle", [ff](PlatoonParams& p) {
      for (std::int64_t i = 1; i <= p.n; ++i) {
        p.per_vehicle.sensing_delay.push_back(0.05 + 0.03 * static_cast<double>(i));
        p.per_vehicle.actuation_delay.push_back(0.11 - 0.015 * static_cast<double>(i));
        if (ff) p.per_vehicle.comm_delay.push_back(0.02 * static_cast<double>(i * i));
      }
    });
  }
  return out;
}

// T_i(s) against the dense delay equation to 1e-10 relative, on the axis and off it.
TEST(FamilyDelayFrequencyTest, TransferFunctionsMatchTheDenseDelayEquation) {
  for (const DelayCase& c : DelayCases()) {
    const FamilyTransfer tf(c.params);
    const testing::DelayedFamilyReference ref(c.params);
    ASSERT_GT(ref.a().size(), 1u) << c.name;  // some A_k with theta_k > 0
    for (const Complex s : {Complex(0, 0.05), Complex(0, 0.3), Complex(0, 1.0), Complex(0, 4.0),
                            Complex(0, 25.0), Complex(0.2, 0.7), Complex(-0.1, 2.5)}) {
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

// The reference itself: with every delay 0 it is the delay-free family reference (test_util.h),
// whose own test checks it against the equations.
TEST(FamilyDelayFrequencyTest, ReferenceWithoutDelaysIsTheDelayFreeReference) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    const testing::DelayedFamilyReference delayed(c.params);
    const testing::FamilyReference plain(c.params);
    for (const Complex s : {Complex(0, 0.3), Complex(0.1, 2.0)}) {
      const std::vector<Complex> a = delayed.Transfer(s), b = plain.Transfer(s);
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_LE(std::abs(a[i] - b[i]), 1e-10 * std::abs(b[i])) << c.name << " " << i + 1;
      }
    }
  }
}

PlatoonParams DelayedFollowing(Preset preset, std::int64_t n) {
  PlatoonParams p;
  ApplyPreset(preset, p);
  p.n = n;
  return p;
}

// Identical predecessor following with theta_s, theta_c, phi: every Gamma_i, i >= 2, is the
// delayed closed form derived in family_frequency.h (from Z_i = G e^{-s phi} U_i,
// fb_i = K (e^{-s theta_s} Z_{i-1} - (1 + h s) Z_i), (1 + h s) U_i = fb_i + e^{-s theta_c}
// U_{i-1}), to 1e-10 relative; without feedforward T_1 too.
TEST(FamilyDelayFrequencyTest, GammaIsTheDelayedClosedForm) {
  for (const Preset preset : {Preset::kAcc, Preset::kPloegCacc}) {
    PlatoonParams p = DelayedFollowing(preset, 8);
    p.sensing_delay = 0.12;
    p.actuation_delay = 0.04;
    if (p.feedforward) p.comm_delay = 0.2;
    const FamilyTransfer tf(p);
    for (const double w : {0.01, 0.1, 0.5, 1.0, 3.0, 20.0}) {
      const Complex s(0, w);
      const Complex k = p.gx + p.gv * s, g = 1.0 / (s * s * (p.tau * s + 1.0));
      const Complex sense = std::exp(-s * (p.actuation_delay + p.sensing_delay));
      const Complex act = std::exp(-s * p.actuation_delay), comm = std::exp(-s * p.comm_delay);
      const Complex hs = 1.0 + p.headway * s;
      const Complex want = p.feedforward ? (g * k * sense + comm) / (hs * (1.0 + g * k * act))
                                         : g * k * sense / (1.0 + hs * g * k * act);
      std::vector<Complex> t;
      ASSERT_TRUE(tf.EvaluateAll(s, t));
      if (!p.feedforward) {
        EXPECT_LE(std::abs(t[0] - want), 1e-10 * std::abs(want)) << w;
      }
      for (std::int64_t i = 2; i <= p.n; ++i) {
        EXPECT_LE(std::abs(t[i - 1] / t[i - 2] - want), 1e-10 * std::abs(want))
            << PresetName(preset) << " w = " << w << " vehicle " << i;
      }
    }
  }
}

// Every delay at 0, as scalars and as per-vehicle arrays of zeros, is the delay-free platoon
// bitwise: T_i, the grid, the norms and string stability.
TEST(FamilyDelayFrequencyTest, ZeroDelaysAreTheDelayFreeRunBitwise) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    PlatoonParams zero = c.params;
    zero.sensing_delay = zero.actuation_delay = zero.comm_delay = 0.0;
    zero.per_vehicle.sensing_delay.assign(static_cast<std::size_t>(zero.n), 0.0);
    if (zero.order == 3)
      zero.per_vehicle.actuation_delay.assign(static_cast<std::size_t>(zero.n), 0.0);
    if (zero.feedforward) zero.per_vehicle.comm_delay.assign(static_cast<std::size_t>(zero.n), 0.0);
    const FamilyTransfer a(c.params), b(zero);
    for (const Complex s : {Complex(0, 0.2), Complex(0, 3.0), Complex(0.1, 1.0)}) {
      std::vector<Complex> ta, tb;
      ASSERT_TRUE(a.EvaluateAll(s, ta));
      ASSERT_TRUE(b.EvaluateAll(s, tb));
      for (std::size_t i = 0; i < ta.size(); ++i) {
        EXPECT_EQ(ta[i].real(), tb[i].real()) << c.name;
        EXPECT_EQ(ta[i].imag(), tb[i].imag()) << c.name;
      }
    }
    EXPECT_EQ(FamilyFrequencyGrid({}, zero), FamilyFrequencyGrid({}));
    const FamilyFrequency fa = ComputeFamilyFrequency(c.params), fb = ComputeFamilyFrequency(zero);
    EXPECT_EQ(fa.hinf_norm, fb.hinf_norm) << c.name;
    EXPECT_EQ(fa.peak_frequency, fb.peak_frequency) << c.name;
    EXPECT_EQ(fa.string_stable, fb.string_stable) << c.name;
    EXPECT_EQ(fa.worst.value, fb.worst.value) << c.name;
    EXPECT_EQ(fa.worst.frequency, fb.worst.frequency) << c.name;
    EXPECT_EQ(fa.evaluations, fb.evaluations) << c.name;
  }
}

// A stability verdict given by the test: identical predecessor following without actuation
// delay has a block-triangular characteristic matrix whose diagonal blocks hold no delay
// (sensing and communication delays reach only the predecessor's entries), so the delayed
// platoon is stable exactly when the delay-free vehicle is: (1 + h s)(tau s^3 + s^2 + kd s + kp)
// Hurwitz (Routh: all coefficients > 0 and kd > tau kp).
FamilyStability DelayFreeVehicleVerdict(const PlatoonParams& p) {
  FamilyStability v;
  v.method = StabilityBasis::kVehicleBlocks;
  v.stable = p.tau > 0 && p.gx > 0 && p.gv > p.tau * p.gx;
  v.unstable_poles = *v.stable ? 0 : -1;
  return v;
}

// Norms and string stability of a delayed platoon come only with a stable verdict: the
// library's own (the root count) agrees with the test's here and gives the same norms; the
// sup of |Gamma| is the closed form's on a dense scan.
TEST(FamilyDelayFrequencyTest, StringStabilityOfADelayedPlatoonNeedsAStableVerdict) {
  PlatoonParams p = DelayedFollowing(Preset::kPloegCacc, 10);
  p.comm_delay = 0.2;
  const FamilyFrequency library = ComputeFamilyFrequency(p);
  const FamilyFrequency f = ComputeFamilyFrequency(p, {}, DelayFreeVehicleVerdict(p));
  ASSERT_EQ(library.stability.stable, std::optional<bool>(true)) << library.stability.reason;
  EXPECT_EQ(library.hinf_norm, f.hinf_norm);
  EXPECT_EQ(library.worst.value, f.worst.value);
  PlatoonParams unstable = p;
  unstable.gv = 0.01;  // kd < tau kp: every vehicle unstable, no norm
  const FamilyFrequency none =
      ComputeFamilyFrequency(unstable, {}, DelayFreeVehicleVerdict(unstable));
  EXPECT_FALSE(none.hinf_norm);
  EXPECT_FALSE(none.string_stable);
  EXPECT_FALSE(none.reason.empty());
  ASSERT_TRUE(f.string_stable);
  ASSERT_TRUE(f.hinf_norm);
  // The closed form's sup on a fine scan (1e-3 .. 1e2 rad/s, 2e5 points): the library's
  // refined sup agrees to 1e-6 relative and is no smaller than the scan (up to rounding).
  double sup = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const Complex s(0, std::pow(10.0, -3.0 + 5.0 * k / 200000.0));
    const Complex kk = p.gx + p.gv * s, g = 1.0 / (s * s * (p.tau * s + 1.0));
    sup = std::max(sup, std::abs((g * kk + std::exp(-s * p.comm_delay)) /
                                 ((1.0 + p.headway * s) * (1.0 + g * kk))));
  }
  EXPECT_NEAR(f.worst.value, sup, 1e-6 * sup);
  EXPECT_GE(f.worst.value, sup * (1 - 1e-12));
  EXPECT_EQ(*f.string_stable, sup <= 1.0 + 1e-9);
}

// The automatic grid of a delayed platoon: 1e-4 .. 1e3, increasing, steps at most the log
// step and pi / (8 tau); an absurd delay is refused naming its field.
TEST(FamilyDelayFrequencyTest, DelayedGridResolvesTheRipple) {
  PlatoonParams p = DelayedFollowing(Preset::kPloegCacc, 4);
  p.comm_delay = 0.2;
  p.sensing_delay = 0.05;
  EXPECT_DOUBLE_EQ(FamilyDelaySpan(p), 0.25);
  const std::vector<double> grid = FamilyFrequencyGrid({}, p);
  ASSERT_GT(grid.size(), 1751u);
  EXPECT_EQ(grid.front(), 1e-4);
  EXPECT_EQ(grid.back(), 1e3);
  const double log_step = std::exp(std::log(1e7) / 1750.0);
  for (std::size_t k = 1; k < grid.size(); ++k) {
    ASSERT_GT(grid[k], grid[k - 1]);
    EXPECT_LE(grid[k] - grid[k - 1], M_PI / (8 * 0.25) * (1 + 1e-12)) << k;
    EXPECT_LE(grid[k] / grid[k - 1], log_step * (1 + 1e-12)) << k;
  }
  FamilyFrequencyOptions given;
  given.omega_min = 0.1;
  given.omega_max = 10;
  given.points = 50;
  EXPECT_EQ(FamilyFrequencyGrid(given, p).size(), 50u);
  // The search cuts the given grid by the automatic rule (the factor, and delayed the steps of
  // pi / (8 tau)) and keeps its points.
  const std::vector<double> coarse = FamilyFrequencyGrid(given, p);
  for (const bool delayed : {true, false}) {
    PlatoonParams q = p;
    if (!delayed) q.comm_delay = q.sensing_delay = 0.0;
    const std::vector<double> search = FamilySearchGrid(given, q);
    ASSERT_GT(search.size(), coarse.size());
    EXPECT_EQ(search.front(), coarse.front());
    EXPECT_EQ(search.back(), coarse.back());
    for (std::size_t k = 1; k < search.size(); ++k) {
      ASSERT_GT(search[k], search[k - 1]);
      EXPECT_LE(search[k] / search[k - 1], log_step * (1 + 1e-12)) << k;
      const double limit = delayed ? M_PI / (8 * 0.25) : 10.0;
      EXPECT_LE(search[k] - search[k - 1], limit * (1 + 1e-12)) << k;
    }
    for (const double w : coarse) {
      EXPECT_TRUE(std::binary_search(search.begin(), search.end(), w)) << w;
    }
  }
  EXPECT_EQ(FamilySearchGrid({}, p), FamilyFrequencyGrid({}, p));
  p.comm_delay = 5000.0;
  EXPECT_THAT(testing::ErrorOf([&] { FamilyFrequencyGrid({}, p); }),
              ::testing::HasSubstr("comm_delay"));
}

}  // namespace
}  // namespace platoon
