#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "platoon/study/statistics.h"
#include "platoon/study/sweep.h"
#include "platoon/study/sweep_plan.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(StatisticsTest, QuantilesInterpolateBetweenOrderStatistics) {
  // numpy.quantile([1, 2, 4, 8, 16], [0.5, 0.95]) = 4, 14.4 (linear, type 7).
  const std::vector<double> x = {16, 1, std::nan(""), 8, 2, 4};
  const Distribution d = Summarize(x);
  EXPECT_EQ(d.count, 5);
  EXPECT_EQ(d.min, 1);
  EXPECT_EQ(d.max, 16);
  EXPECT_EQ(d.median, 4);
  EXPECT_NEAR(d.p95, 14.4, 1e-12);
  EXPECT_EQ(Summarize({3.0, 5.0}).median, 4.0);
  EXPECT_EQ(Summarize({7.0}).p95, 7.0);
  EXPECT_EQ(Summarize({std::nan("")}).count, 0);
  EXPECT_EQ(Quantile({1, 2, 3}, 1.0), 3);
  EXPECT_EQ(Quantile({1, 2, 3}, 0.0), 1);
}

TEST(MonteCarloPlanTest, SeedAxisDrawsEachPointsVehicles) {
  PlatoonParams base;
  base.n = 8;
  VehicleVariation v;
  v.spread[VehicleParam::kGx] = 0.1;
  const SweepPlan plan(base, {ParseSweepAxis("seed", "1:4:4")}, v);
  ASSERT_EQ(plan.size(), 4);
  EXPECT_EQ(plan.CoordinateKey(2), "3");
  for (std::int64_t i = 0; i < 4; ++i) {
    const PlatoonParams p = plan.Params(i);
    EXPECT_EQ(p.per_vehicle.gx,
              SpreadVehicles(base, v.spread, static_cast<std::uint64_t>(i + 1)).gx);
    EXPECT_TRUE(p.per_vehicle.gv.empty());
  }
  // One copy reused over the points gives the same as fresh copies.
  PlatoonParams reused = base;
  for (std::int64_t i : {3, 0, 2}) {
    plan.Apply(i, reused);
    EXPECT_EQ(reused.per_vehicle.gx, plan.Params(i).per_vehicle.gx);
  }
  EXPECT_NO_THROW(plan.ValidatePoints());
}

TEST(MonteCarloPlanTest, SpreadAxesAndNWithAFixedSeed) {
  PlatoonParams base;
  base.n = 5;
  VehicleVariation v;
  v.seed = 11;
  const SweepPlan plan(base, {ParseSweepAxis("n", "5,9"), ParseSweepAxis("spread_gv", "0,0.2")}, v);
  EXPECT_TRUE(plan.Params(0).per_vehicle.empty());  // no spread: the scalar platoon
  const PlatoonParams small = plan.Params(1), big = plan.Params(3);
  ASSERT_EQ(small.per_vehicle.gv.size(), 5u);
  ASSERT_EQ(big.per_vehicle.gv.size(), 9u);
  EXPECT_EQ(std::vector<double>(big.per_vehicle.gv.begin(), big.per_vehicle.gv.begin() + 5),
            small.per_vehicle.gv);
  EXPECT_NO_THROW(plan.ValidatePoints());
}

TEST(MonteCarloPlanTest, BadSeedAndSpreadAxesAreRejected) {
  EXPECT_THAT(ErrorOf([] { ParseSweepAxis("seed", "1,2.5"); }), HasSubstr("integer in [0, 2^53]"));
  EXPECT_THAT(ErrorOf([] { ParseSweepAxis("seed", "-1"); }), HasSubstr("integer in [0, 2^53]"));
  EXPECT_THAT(
      ErrorOf([] { ParseSweepAxis("spread_gx", "0.5,1"); }),
      HasSubstr("values (spread_gx) = 1 is invalid: the relative spread s must be in [0, 1)"));
  EXPECT_EQ(ErrorOf([] { SweepPlan(PlatoonParams{}, {ParseSweepAxis("seed", "1,2")}); }),
            "param = seed is invalid: a swept seed needs a spread to draw (--spread or a swept "
            "spread_*)");
  EXPECT_EQ(ErrorOf([] {
              SweepPlan(PlatoonParams{},
                        {ParseSweepAxis("seed", "1,2"), ParseSweepAxis("spread_rho_v", "0.1")});
            }),
            "(no error)");
  // A table row beyond a swept N is reported at that grid point.
  VehicleVariation v;
  v.table = ParseVehicleTable("t.csv", "vehicle,gx\n7,6\n");
  PlatoonParams base;
  base.n = 10;
  EXPECT_THAT(ErrorOf([&] { SweepPlan(base, {ParseSweepAxis("n", "10,5")}, v).ValidatePoints(); }),
              HasSubstr("vehicle_params (t.csv, line 2) = 7 is invalid: must be a follower 1..N = "
                        "1..5 (at the grid point n = 5)"));
}

}  // namespace
}  // namespace platoon
