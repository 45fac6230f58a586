// SimulateTrajectory: the one-call form of a run returns the observer's samples exactly.

#include "platoon/simulation/trajectory.h"

#include <gtest/gtest.h>

#include "platoon/model/presets.h"
#include "test_util.h"

namespace platoon {
namespace {

TEST(TrajectoryTest, SamplesAreTheStreamingRunsBitwise) {
  for (const bool family : {false, true}) {
    PlatoonParams p;
    p.n = 30;
    if (family) ApplyPreset(Preset::kPloegCacc, p);
    Scenario s;
    s.spacing = 4.0;
    const SampleGrid grid = SampleTimes(40.0, 2.5);
    const Trajectory got = SimulateTrajectory(p, s, grid);
    const testing::Samples want = testing::Sample(p, s, grid, SolverOptions{});
    ASSERT_EQ(got.result.status, SimulationStatus::kCompleted);
    ASSERT_EQ(got.t.size(), want.t.size());
    for (std::size_t k = 0; k < want.t.size(); ++k) {
      EXPECT_EQ(got.t[k], want.t[k]);
      for (std::int64_t i = 0; i <= p.n; ++i) {
        EXPECT_EQ(got.position(k, i), want.z[k][i] - static_cast<double>(i) * s.spacing);
        EXPECT_EQ(got.velocity(k, i), want.v[k][i]);
        EXPECT_EQ(got.error(k, i), want.z[k][0] - want.z[k][i]);
      }
    }
  }
}

}  // namespace
}  // namespace platoon
