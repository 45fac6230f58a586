#include "platoon/model/leader_spline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <vector>

namespace platoon {
namespace {

TEST(LeaderSplineTest, ThreeSamplesMatchTheHandSolvedSpline) {
  // (0, 0), (1, 1), (2, 0): 4 M_1 = 6 (-1 - 1), M_1 = -3, so S = 1.5 s - 0.5 s^3 on [0, 1].
  const LeaderSpline s({{0.0, 0.0}, {1.0, 1.0}, {2.0, 0.0}});
  const SplineState mid = s.At(0.5);
  EXPECT_NEAR(mid.x, 0.6875, 1e-15);
  EXPECT_NEAR(mid.v, 1.5 - 1.5 * 0.25, 1e-15);
  EXPECT_NEAR(mid.a, -1.5, 1e-15);
  EXPECT_NEAR(s.At(1.0).a, -3.0, 1e-15);
  EXPECT_NEAR(s.At(1.5).x, 0.6875, 1e-15);  // symmetric about t = 1
}

TEST(LeaderSplineTest, MatchesDenseMomentsAndIsTwiceContinuous) {
  const std::vector<PositionSample> samples = {
      {0.0, 0.0}, {2.0, 1.0}, {5.0, 4.0}, {7.0, 4.5}, {12.0, 10.0}, {13.0, 9.0}};
  const LeaderSpline s(samples);
  const std::vector<double> m = testing::NaturalSplineMoments(samples);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const SplineState at = s.At(samples[k].t);
    EXPECT_NEAR(at.x, samples[k].x, 1e-13) << k;
    EXPECT_NEAR(at.a, m[k], 1e-13) << k;
    // Left limits equal the values: S, S', S'' continuous at every sample (the ends included,
    // where the linear extension has S'' = 0 = M_0 = M_K).
    const SplineState left = s.At(samples[k].t - 1e-9);
    EXPECT_NEAR(left.x, at.x, 1e-8) << k;
    EXPECT_NEAR(left.v, at.v, 1e-7) << k;
    EXPECT_NEAR(left.a, at.a, 1e-7) << k;
  }
  // Uniform motion beyond the ends.
  EXPECT_EQ(s.At(20.0).a, 0.0);
  EXPECT_NEAR(s.At(20.0).x, samples.back().x + s.At(13.0).v * 7.0, 1e-12);
  EXPECT_NEAR(s.At(-1.0).x, -s.At(0.0).v, 1e-12);
}

TEST(LeaderSplineTest, TwoSamplesAreAStraightLine) {
  const LeaderSpline s({{1.0, 2.0}, {3.0, 6.0}});
  for (double t : {0.0, 1.0, 2.5, 3.0, 9.0}) {
    EXPECT_NEAR(s.At(t).x, 2.0 * t, 1e-14);
    EXPECT_EQ(s.At(t).v, 2.0);
    EXPECT_EQ(s.At(t).a, 0.0);
  }
}

}  // namespace
}  // namespace platoon
