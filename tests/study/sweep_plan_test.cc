#include "platoon/study/sweep_plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "platoon/study/sweep.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

SweepAxis Axis(std::string param, std::size_t count) {
  SweepAxis a;
  a.param = std::move(param);
  for (std::size_t i = 0; i < count; ++i) a.values.push_back(0.5 + static_cast<double>(i));
  return a;
}

TEST(SweepPlanTest, ParsesRangesAndLists) {
  EXPECT_EQ(ParseSweepAxis("friction", "1.4:2.8:8").values,
            (std::vector<double>{1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 2.8}));
  EXPECT_EQ(ParseSweepAxis("rho-v", "0.34,0.36").values, (std::vector<double>{0.34, 0.36}));
  EXPECT_EQ(ParseSweepAxis("n", "10:1000:1").values, (std::vector<double>{10}));
  const auto error = [](const char* p, const char* v) {
    return ErrorOf([&] { ParseSweepAxis(p, v); });
  };
  EXPECT_THAT(error("speed", "1,2"), HasSubstr("param = \"speed\" is invalid"));
  EXPECT_THAT(error("gx", ""), HasSubstr("must not be empty"));
  EXPECT_THAT(error("gx", "1,x"), HasSubstr("must be a number"));
  EXPECT_THAT(error("gx", "1:2:0"), HasSubstr("count must be an integer from 1 to 10000000"));
  // Found by the fuzzer as a slow input (7.8e6 values); one more digit is refused at once.
  EXPECT_THAT(error("friction", "6:8:77777777"),
              HasSubstr("count must be an integer from 1 to 10000000"));
  EXPECT_THAT(error("gx", "1:2"), HasSubstr("start:stop:count"));
  EXPECT_THAT(error("rho_v", "0.2,1.5"), HasSubstr("must be in [0, 1]"));
  EXPECT_THAT(error("n", "10,2.5"), HasSubstr("integer"));
  EXPECT_THAT(error("gv", "1,nan"), HasSubstr("finite"));
}

// Index -> axis positions -> index is the identity, and the points come in the order of nested
// loops with the last axis innermost, written out here independently of the plan.
TEST(SweepPlanTest, IndexRoundTripsWithTheLastAxisFastest) {
  PlatoonParams base;
  base.n = 7;
  const SweepPlan plan(base, {ParseSweepAxis("friction", "1,2,3"), ParseSweepAxis("n", "10,20"),
                              ParseSweepAxis("rho_v", "0.1,0.2,0.3,0.4")});
  ASSERT_EQ(plan.size(), 24);
  std::int64_t index = 0;
  for (double a : {1.0, 2.0, 3.0}) {
    for (std::int64_t n : {10, 20}) {
      for (double rho_v : {0.1, 0.2, 0.3, 0.4}) {
        EXPECT_EQ(plan.Coordinates(index), (std::vector<double>{a, static_cast<double>(n), rho_v}));
        const SweepPoint point = plan.Point(index);
        EXPECT_EQ(point.index, index);
        EXPECT_EQ(point.coordinates, plan.Coordinates(index));
        EXPECT_EQ(point.params.friction, a);
        EXPECT_EQ(point.params.n, n);
        EXPECT_EQ(point.params.rho_v, rho_v);
        EXPECT_EQ(point.params.gx, base.gx);  // not swept: the base's
        EXPECT_EQ(plan.Params(index).n, n);
        EXPECT_EQ(plan.Index(plan.Positions(index)), index);
        ++index;
      }
    }
  }
  EXPECT_EQ(plan.CoordinateKey(5), "1,20,0.2");
  EXPECT_EQ(plan.Describe(5), "friction = 1, n = 20, rho_v = 0.2");
  EXPECT_THROW(plan.Positions(24), std::out_of_range);
  EXPECT_THROW(plan.Positions(-1), std::out_of_range);
  EXPECT_THROW(plan.Index({0, 2, 0}), std::out_of_range);
}

TEST(SweepPlanTest, GridSizeIsCheckedForTheLimitAndForOverflow) {
  EXPECT_EQ(GridSize({}), 1);
  EXPECT_EQ(GridSize({Axis("gx", 1000), Axis("gv", 1000), Axis("friction", 1000)}),
            kMaxSweepPoints);
  const std::string too_big = ErrorOf([] { GridSize({Axis("gx", 100000), Axis("gv", 100000)}); });
  EXPECT_THAT(too_big, HasSubstr("grid size = 10000000000 is invalid"));
  EXPECT_THAT(too_big, HasSubstr("at most 1000000000 points"));
  EXPECT_THAT(too_big, HasSubstr("gx 100000 x gv 100000"));
  // 10^25 points: the product leaves std::int64_t.
  const std::string overflow = ErrorOf([] {
    GridSize({Axis("gx", 100000), Axis("gv", 100000), Axis("friction", 100000),
              Axis("rho_x", 100000), Axis("rho_v", 100000)});
  });
  EXPECT_THAT(overflow, HasSubstr("grid size = more than 9223372036854775807 is invalid"));
  EXPECT_THAT(overflow, HasSubstr("at most 1000000000 points"));
  // The plan and the spec check it too.
  EXPECT_THROW(SweepPlan(PlatoonParams{}, {Axis("gx", 100000), Axis("gv", 100000)}),
               std::invalid_argument);
  SweepSpec spec;
  spec.axes = {Axis("gx", 100000), Axis("gv", 100000)};
  EXPECT_THAT(ErrorOf([&] { spec.size(); }), HasSubstr("grid size"));
}

TEST(SweepPlanTest, RejectsBadSpecs) {
  SweepSpec s;
  s.base.n = 12;
  s.axes = {ParseSweepAxis("friction", "1.6:2.4:3")};
  const SweepSpec good = s;
  s.metrics = {"speed"};
  EXPECT_THAT(ErrorOf([&] { s.Validate(); }), HasSubstr("metrics = \"speed\" is invalid"));
  s = good;
  s.axes.push_back(s.axes[0]);
  EXPECT_THAT(ErrorOf([&] { s.Validate(); }), HasSubstr("is swept twice"));
  s = good;
  s.axes.clear();
  EXPECT_THAT(ErrorOf([&] { s.Validate(); }), HasSubstr("param = (none)"));
  s = good;
  s.threads = -1;
  EXPECT_THAT(ErrorOf([&] { s.Validate(); }), HasSubstr("threads = -1"));
  s = good;
  s.metrics.clear();
  EXPECT_THAT(ErrorOf([&] { s.Validate(); }), HasSubstr("at least one metric"));
  // Every point is checked, not a sample: only the last of 200 values is bad here.
  s = good;
  s.axes = {ParseSweepAxis("rho_x", "0:0.5:199")};
  s.axes[0].values.push_back(1.5);
  EXPECT_THAT(ErrorOf([&] { s.Validate(); }), HasSubstr("at the grid point rho_x = 1.5"));
}

// Issue 28: from 2^53 on a double does not hold every integer: a seed 2^53 + 1 silently became
// 2^53. 2^53 itself, in digits, is taken.
TEST(SweepPlanTest, IntegersFromTwoToThe53AreRefusedUnlessExact) {
  EXPECT_EQ(ErrorOf([] { ParseSweepAxis("seed", "1,9007199254740993"); }),
            "values (seed) = \"9007199254740993\" is invalid: seed must be an integer in [0, "
            "2^53] (2^53 = 9007199254740992: beyond it a double does not hold every integer)");
  EXPECT_THAT(ErrorOf([] { ParseSweepAxis("seed", "0:9007199254740993:2"); }),
              HasSubstr("\"9007199254740993\" is invalid"));
  EXPECT_THAT(ErrorOf([] { ParseSweepAxis("n", "9.007199254740993e15"); }),
              HasSubstr("n must be an integer in [1, 2^53]"));
  EXPECT_EQ(ParseSweepAxis("seed", "9007199254740992").values,
            (std::vector<double>{9007199254740992.0}));
  EXPECT_EQ(ParseSweepAxis("seed", " +09007199254740992").values,
            (std::vector<double>{9007199254740992.0}));
  // A real parameter is not an integer: 2^53 + 1 is just a large number there.
  EXPECT_EQ(ErrorOf([] { ParseSweepAxis("gx", "9007199254740993"); }), "(no error)");
}

// Issue 28: a value listed twice gave two points with one coordinate key, the second computed
// again on every resume. It is refused (0 and -0 are one value).
TEST(SweepPlanTest, ValueListedTwiceOnAnAxisIsRefused) {
  const auto plan = [](const std::string& values) {
    return ErrorOf([&] { SweepPlan(PlatoonParams{}, {ParseSweepAxis("gx", values)}); });
  };
  EXPECT_EQ(plan("1,2,1"),
            "values (gx) = 1 is invalid: is listed twice; give each value of an "
            "axis once");
  EXPECT_THAT(plan("0,-0"), HasSubstr("is listed twice"));
  EXPECT_THAT(plan("1:1:3"), HasSubstr("is listed twice"));
  EXPECT_EQ(plan("1,2,3"), "(no error)");
}

}  // namespace
}  // namespace platoon
