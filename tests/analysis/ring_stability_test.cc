// The ring's stability (DecideRingStability) against the dense eigenvalues of the ring's system
// matrix built in the test (testing::ReferenceSystemMatrix), per-vehicle parameters included.

#include "platoon/analysis/ring_stability.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <vector>

#include "platoon/analysis/circular_spectrum.h"
#include "test_util.h"

namespace platoon {
namespace {

using cd = std::complex<double>;
using ::testing::HasSubstr;

// Per-vehicle values drawn around `p` for every follower (vehicle 0 keeps the scalars):
// gains and frictions within +-`spread` relative, asymmetries anywhere in [0, 1] when
// `rho_anywhere`, else within +-spread.
PlatoonParams Drawn(PlatoonParams p, std::uint32_t seed, double spread, bool rho_anywhere) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> factor(1.0 - spread, 1.0 + spread), unit(0.0, 1.0);
  const auto rho = [&](double nominal) {
    return rho_anywhere ? unit(rng) : std::clamp(nominal * factor(rng), 0.0, 1.0);
  };
  const auto n = static_cast<std::size_t>(p.n);
  p.per_vehicle = {};
  for (std::size_t i = 0; i < n; ++i) {
    p.per_vehicle.friction.push_back(p.friction * factor(rng));
    p.per_vehicle.gx.push_back(p.gx * factor(rng));
    p.per_vehicle.gv.push_back(p.gv * factor(rng));
    p.per_vehicle.rho_x.push_back(rho(p.rho_x));
    p.per_vehicle.rho_v.push_back(rho(p.rho_v));
  }
  return p;
}

PlatoonParams Ring(std::int64_t n, int order, double rho_x, double rho_v) {
  PlatoonParams p;
  p.n = n;
  p.order = order;
  p.topology = Topology::kCircular;
  p.rho_x = rho_x;
  p.rho_v = rho_v;
  return p;
}

TEST(RingStabilityTest, PerVehicleRingsCountTheDensePoles) {
  // Random rings, stable and unstable, both orders: the argument principle's count equals the
  // dense count wherever the dense spectrum decides. Rounds of draws go on (at most 8) until
  // at least 16 cases are compared and 3 of them are unstable, whatever the seed offset.
  int compared = 0, unstable = 0;
  std::uint32_t seed = 1 + testing::SeedOffset();
  for (int round = 0; round < 8 && (round == 0 || compared < 16 || unstable < 3); ++round) {
    for (const int order : {2, 3}) {
      for (const std::int64_t n : {1, 2, 5, 12, 25}) {
        for (const bool anywhere : {false, true}) {
          PlatoonParams nominal = Ring(n, order, 0.5, 0.4);
          if (order == 2) nominal.gx = 1.0, nominal.gv = 0.5;
          const PlatoonParams p = Drawn(nominal, seed++, 0.4, anywhere);
          const StabilityVerdict v = DecideRingStability(p);
          EXPECT_EQ(v.method, StabilityBasis::kArgument);
          const std::int64_t dense = testing::DenseRingUnstableCount(p);
          if (dense < 0) continue;
          ASSERT_TRUE(v.stable.has_value()) << v.reason;
          EXPECT_EQ(v.unstable_poles, dense) << "order " << order << " N = " << n << " seed " << seed;
          EXPECT_EQ(*v.stable, dense == 0);
          ++compared;
          unstable += dense > 0 ? 1 : 0;
        }
      }
    }
  }
  EXPECT_GE(compared, 16);
  EXPECT_GE(unstable, 3);
}

TEST(RingStabilityTest, UnequalFrictionsKeepTheFrictionPole) {
  // Only gains differ: det P has the exact factor s^2 (s + a), three poles fewer to count.
  PlatoonParams p = Ring(8, 3, 0.3, 0.3);
  p.per_vehicle.gx = {6.0, 6.5, 5.9, 6.3, 6.1, 6.2, 6.4, 6.0};
  const StabilityVerdict equal = DecideRingStability(p);
  ASSERT_TRUE(equal.stable.has_value()) << equal.reason;
  EXPECT_EQ(equal.unstable_poles, testing::DenseRingUnstableCount(p));
  EXPECT_THAT(equal.reason, HasSubstr("0, 0, -a"));
  p.per_vehicle.friction.assign(8, 2.0);
  p.per_vehicle.friction[3] = 2.5;
  const StabilityVerdict unequal = DecideRingStability(p);
  ASSERT_TRUE(unequal.stable.has_value()) << unequal.reason;
  EXPECT_EQ(unequal.unstable_poles, testing::DenseRingUnstableCount(p));
  EXPECT_THAT(unequal.reason, HasSubstr("double pole at 0"));
}

TEST(RingStabilityTest, NearlyIdenticalRingsAgreeWithTheCircularSymbol) {
  // gx spread by 1e-9: the per-vehicle route (argument principle) against the identical
  // vehicles' exact symbol, over rho_x, rho_v and both orders, at N = 40.
  for (const int order : {2, 3}) {
    for (const double rho_x : {0.0, 0.3, 0.5, 0.8}) {
      for (const double rho_v : {0.2, 0.4, 0.5, 1.0}) {
        PlatoonParams p = Ring(40, order, rho_x, rho_v);
        if (order == 2) p.gx = 1.0, p.gv = 0.3;
        const StabilityVerdict exact = DecideRingStability(p);
        ASSERT_EQ(exact.method, StabilityBasis::kCircularModes);
        ASSERT_TRUE(exact.stable.has_value());
        // A root within 1e-9 of the axis may move across it with the spread.
        if (std::abs(*exact.max_real) < 1e-6) continue;
        p.per_vehicle.gx.assign(40, p.gx);
        p.per_vehicle.gx[7] *= 1.0 + 1e-9;
        const StabilityVerdict drawn = DecideRingStability(p);
        ASSERT_TRUE(drawn.stable.has_value()) << drawn.reason;
        EXPECT_EQ(drawn.unstable_poles, exact.unstable_poles)
            << "order " << order << " rho " << rho_x << ", " << rho_v;
      }
    }
  }
}

TEST(RingStabilityTest, TheRingIsNotThePath) {
  // Issue 28: the path with these options is stable, the ring is not (max Re = +0.209).
  PlatoonParams p = Ring(10, 2, 0.3, 0.3);
  p.gx = 1.0;
  p.gv = 0.3;
  EXPECT_GT(CircularMaxReal(p), 0.2);
  const StabilityVerdict v = DecideRingStability(p);
  ASSERT_TRUE(v.stable.has_value());
  EXPECT_FALSE(*v.stable);
  EXPECT_EQ(v.unstable_poles, testing::DenseRingUnstableCount(p));
  p.per_vehicle.gx.assign(10, 1.0);
  p.per_vehicle.gx[0] = 1.0 + 1e-9;
  const StabilityVerdict w = DecideRingStability(p);
  ASSERT_TRUE(w.stable.has_value()) << w.reason;
  EXPECT_FALSE(*w.stable);
  EXPECT_EQ(w.unstable_poles, v.unstable_poles);
}

TEST(RingStabilityTest, RefusesTheFamilyAndBadParameters) {
  PlatoonParams p = Ring(5, 3, 0.5, 0.4);
  p.headway = 0.5;
  EXPECT_THAT(testing::ErrorOf([&] { DecideRingStability(p); }), HasSubstr("headway"));
  p = Ring(5, 3, 0.5, 0.4);
  p.per_vehicle.gx = {1.0, 2.0};
  EXPECT_THAT(testing::ErrorOf([&] { DecideRingStability(p); }), HasSubstr("gx"));
}

}  // namespace
}  // namespace platoon
