// The critical delay (analysis/critical_delay.h) against a closed form (one follower, actuation
// delay), and at the crossing of a bidirectional platoon: |T_N(j w_c)| unbounded, the count of
// unstable roots changing by 2, and det(s I - sum_k A_k e^{-s tau_k}) = 0 at s = j w_c with the
// A_k of the test (tests/delay_reference.h).

#include "platoon/analysis/critical_delay.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "platoon/analysis/family_transfer.h"
#include "platoon/model/presets.h"
#include "delay_reference.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

TEST(CriticalDelayTest, OneFollowerActuationDelayClosedForm) {
  // One follower of the paper's platoon: s^2 (s + a) + e^{-s phi} (gx + gv s) = 0. On the axis
  // |(j w)^2 (j w + a)| = |gx + j gv w|, i.e. w^4 (w^2 + a^2) = gx^2 + gv^2 w^2 (one positive
  // root, found by bisection), and phi_c = the smallest phi > 0 with
  // e^{-j w phi} = -(j w)^2 (j w + a) / (gx + j gv w). Tolerance 1e-7 relative.
  PlatoonParams p;
  p.n = 1;
  const double a = p.friction, gx = p.gx, gv = p.gv;
  const auto gap = [&](double w) { return w * w * w * w * (w * w + a * a) - gx * gx - gv * gv * w * w; };
  double lo = 1e-6, hi = 100.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (gap(mid) < 0 ? lo : hi) = mid;
  }
  const double w = 0.5 * (lo + hi);
  const Complex s(0.0, w);
  const Complex e = -s * s * (s + a) / (gx + gv * s);
  double phi = -std::arg(e) / w;
  if (phi <= 0) phi += 2.0 * std::numbers::pi / w;
  CriticalDelayOptions o;
  o.kind = DelayKind::kActuation;
  const CriticalDelay c = FindCriticalDelay(p, o);
  ASSERT_TRUE(c.delay.has_value()) << c.reason;
  EXPECT_TRUE(c.refined);
  EXPECT_NEAR(*c.delay, phi, 1e-7 * phi);
  EXPECT_NEAR(*c.frequency, w, 1e-7 * w);
  EXPECT_EQ(c.unstable_below, 0);
  EXPECT_EQ(c.unstable_above, 2);
}

TEST(CriticalDelayTest, SensingDelayOfOneFollowerNeverDestabilizes) {
  // With one follower the sensing delay only delays the leader's terms (an input): the roots do
  // not move, so the platoon stays stable up to the cap, said with the reason.
  PlatoonParams p;
  p.n = 1;
  CriticalDelayOptions o;
  o.cap = 2.0;
  const CriticalDelay c = FindCriticalDelay(p, o);
  EXPECT_FALSE(c.delay.has_value());
  EXPECT_NE(c.reason.find("does not move the characteristic roots"), std::string::npos)
      << c.reason;
}

// Predecessor following (ploeg-cacc): no vehicle reads one behind it, so the sensing and the
// communication delays leave det P alone and there is no critical delay of either kind. The
// test's own characteristic matrix has the same determinant at 0 and 0.7 s, to 1e-10, at points
// in the right half plane and on the axis; the actuation delay moves the diagonal and is
// searched.
TEST(CriticalDelayTest, PredecessorFollowingLeavesTheRootsAlone) {
  PlatoonParams p;
  ApplyPreset(Preset::kPloegCacc, p);
  p.n = 4;
  for (const DelayKind kind : {DelayKind::kSensing, DelayKind::kComm}) {
    CriticalDelayOptions o;
    o.kind = kind;
    const CriticalDelay c = FindCriticalDelay(p, o);
    EXPECT_FALSE(c.delay.has_value());
    EXPECT_NE(c.reason.find("does not move the characteristic roots"), std::string::npos)
        << c.reason;
    EXPECT_EQ(c.counts, 1);  // the count at delay 0 alone
    for (const Complex s : {Complex(0.0, 0.7), Complex(0.3, 2.0), Complex(0.05, 9.0)}) {
      const Complex d0 = testing::DelayedFamilyReference(WithDelay(p, kind, 0.0))
                             .Characteristic(s).determinant();
      const Complex d1 = testing::DelayedFamilyReference(WithDelay(p, kind, 0.7))
                             .Characteristic(s).determinant();
      EXPECT_LT(std::abs(d1 - d0), 1e-10 * std::abs(d0)) << s;
    }
  }
  CriticalDelayOptions actuation;
  actuation.kind = DelayKind::kActuation;
  const CriticalDelay a = FindCriticalDelay(p, actuation);
  EXPECT_GT(a.counts, 1) << a.reason;
}

PlatoonParams Bidirectional() {
  PlatoonParams p;
  p.n = 5;
  p.headway = 0.3;
  p.rho_x = 0.3;
  p.rho_v = 0.3;
  p.gx = 2.0;
  p.gv = 3.0;
  p.actuation_delay = 0.02;
  return p;
}

TEST(CriticalDelayTest, TransferIsUnboundedAtTheCrossing) {
  const PlatoonParams p = Bidirectional();
  CriticalDelayOptions o;
  o.kind = DelayKind::kSensing;
  const CriticalDelay c = FindCriticalDelay(p, o);
  ASSERT_TRUE(c.delay.has_value()) << c.reason;
  ASSERT_TRUE(c.refined);
  const double tc = *c.delay, wc = *c.frequency;
  EXPECT_GT(tc, 0.0);
  EXPECT_EQ(c.unstable_above - c.unstable_below, 2);
  EXPECT_EQ(c.unstable_below, 0);
  // det(j w_c I - sum A_k e^{-j w_c tau_k}) = 0 with the test's own A_k: sigma_min / norm < 1e-8.
  const testing::DelayedFamilyReference ref(WithDelay(p, DelayKind::kSensing, tc));
  const Eigen::MatrixXcd m = ref.Characteristic({0.0, wc});
  EXPECT_LT(testing::SmallestSingularValue(m) / m.norm(), 1e-8);
  // |T_N(j w_c)| grows like 1 / |tau - tau_c| as the delay approaches tau_c from either side:
  // at least 30 times larger for each factor 100 closer.
  double previous = 0.0;
  for (const double eps : {1e-2, 1e-4, 1e-6}) {
    for (const double side : {-1.0, 1.0}) {
      std::vector<Complex> t;
      ASSERT_TRUE(FamilyTransfer(WithDelay(p, DelayKind::kSensing, tc * (1.0 + side * eps)))
                      .EvaluateAll({0.0, wc}, t));
      const double mag = std::abs(t.back());
      if (side < 0 && previous > 0) {
        EXPECT_GT(mag, 30.0 * previous) << eps;
      }
      if (side < 0) previous = mag;
    }
  }
  EXPECT_GT(previous, 1e4);
}

// A long platoon's pairs cross within 1e-5 of each other (N = 200: tau_c = 0.14501 s, the
// bracket [0.14496, 0.14503] held three pairs): the crossing found is the first one, with no
// unstable root just below it and one pair just above, and it is a root of the test's own
// characteristic matrix (sigma_min / norm < 1e-8).
TEST(CriticalDelayTest, FirstOfTheClusteredCrossingsOfALongPlatoon) {
  PlatoonParams p;  // the paper's optimized platoon
  p.n = 200;
  const CriticalDelay c = FindCriticalDelay(p, CriticalDelayOptions{});
  ASSERT_TRUE(c.delay.has_value()) << c.reason;
  EXPECT_TRUE(c.refined);
  EXPECT_EQ(c.unstable_below, 0);
  EXPECT_EQ(c.unstable_above, 2);
  EXPECT_GT(*c.delay, 0.1449);
  EXPECT_LT(*c.delay, 0.1451);
  const testing::DelayedFamilyReference ref(WithDelay(p, DelayKind::kSensing, *c.delay));
  const Eigen::MatrixXcd m = ref.Characteristic({0.0, *c.frequency});
  EXPECT_LT(testing::SmallestSingularValue(m) / m.norm(), 1e-8);
}

TEST(CriticalDelayTest, RefusesWhatItCannotDefine) {
  PlatoonParams p = Bidirectional();
  p.per_vehicle.sensing_delay = {0.1, 0.1, 0.1, 0.1, 0.1};
  CriticalDelayOptions o;
  const std::string per_vehicle = testing::ErrorOf([&] { FindCriticalDelay(p, o); });
  EXPECT_NE(per_vehicle.find("critical_delay = sensing is invalid"), std::string::npos) << per_vehicle;
  EXPECT_NE(per_vehicle.find("per-vehicle"), std::string::npos) << per_vehicle;
  // A communication delay needs feedforward: the model's own rule.
  o.kind = DelayKind::kComm;
  EXPECT_NE(testing::ErrorOf([&] { FindCriticalDelay(Bidirectional(), o); }), "(no error)");
  o.kind = DelayKind::kSensing;
  o.cap = -1.0;
  EXPECT_NE(testing::ErrorOf([&] { FindCriticalDelay(Bidirectional(), o); }).find("delay_cap"),
            std::string::npos);
}

// The answer a sweep's cell is left empty by says no exactly where the search refuses.
TEST(CriticalDelayTest, AppliesAgreesWithTheSearchRefusal) {
  PlatoonParams per_vehicle = Bidirectional();
  per_vehicle.per_vehicle.sensing_delay = {0.1, 0.1, 0.1, 0.1, 0.1};
  PlatoonParams order2 = Bidirectional();
  order2.order = 2;  // a valid double integrator: no headway, no actuation delay
  order2.headway = 0.0;
  order2.actuation_delay = 0.0;
  PlatoonParams cacc;
  ApplyPreset(Preset::kPloegCacc, cacc);
  cacc.n = 4;
  for (const PlatoonParams& p : {Bidirectional(), per_vehicle, order2, cacc}) {
    for (const DelayKind kind : {DelayKind::kSensing, DelayKind::kComm, DelayKind::kActuation}) {
      SCOPED_TRACE(fmt::format("order {}, feedforward {}, kind {}", p.order, p.feedforward,
                               DelayKindName(kind)));
      CriticalDelayOptions o;
      o.kind = kind;
      const bool refused =
          testing::ErrorOf([&] { FindCriticalDelayApplies(p, o); }) != "(no error)";
      const Applicability a = CriticalDelayApplies(p, kind);
      EXPECT_EQ(refused, !a) << a.reason();
      if (!a) {
        EXPECT_FALSE(a.rule.empty());
      }
    }
  }
  EXPECT_EQ(CriticalDelayApplies(per_vehicle, DelayKind::kSensing).field, "sensing_delay");
  EXPECT_EQ(CriticalDelayApplies(Bidirectional(), DelayKind::kComm).field, "feedforward");
  EXPECT_EQ(CriticalDelayApplies(order2, DelayKind::kActuation).field, "order");
}

TEST(CriticalDelayTest, UnstableAtZeroHasNoCriticalDelay) {
  PlatoonParams p = Bidirectional();
  p.gv = -1.0;
  const CriticalDelay c = FindCriticalDelay(p, CriticalDelayOptions{});
  EXPECT_FALSE(c.delay.has_value());
  EXPECT_NE(c.reason.find("unstable at sensing_delay = 0"), std::string::npos) << c.reason;
}

}  // namespace
}  // namespace platoon
