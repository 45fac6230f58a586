// `frequency` as a library call with delays: the Bode table's continuous phase on a grid too
// coarse to follow it from one point to the next, against the test's own unwrapping of
// arg T_i along a fine walk.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "platoon/commands/frequency.h"
#include "platoon/model/presets.h"

namespace platoon {
namespace {

// Seven points over 4 decades: between neighbours e^{-j w theta_c} alone turns T_6 by up to
// 6 x 0.2 x 850 rad. The command halves the intervals until every Gamma_j turns by at most
// pi / 4; the test follows arg T_i from 1e-4 rad/s (where T_i ~ 1) in steps of at most 0.1 %
// and 0.01 rad/s (each turning T_6 by at most 0.012 rad of delay), summing the principal
// differences, and matches to 1e-6 degrees.
TEST(FrequencyDelayCommandTest, CoarseGridPhaseIsTheContinuousPhase) {
  commands::FrequencyRequest request;
  ApplyPreset(Preset::kPloegCacc, request.spec.model);
  request.spec.model.n = 6;
  request.spec.model.comm_delay = 0.2;
  request.spec.model.sensing_delay = 0.03;
  request.vehicles = "1,3,6";
  request.omega = "0.1:1000:7";
  const commands::FrequencyRun run = commands::RunFrequency(request, /*bode=*/true, {});
  const commands::BodeTable& b = run.bode;
  ASSERT_EQ(b.omega.size(), 7u);
  const FamilyTransfer tf(request.spec.model);
  std::vector<std::complex<double>> t;
  ASSERT_TRUE(tf.EvaluateAll({0.0, 1e-4}, t));
  std::vector<double> phase(6), last(6);
  for (std::size_t i = 0; i < 6; ++i) phase[i] = last[i] = std::arg(t[i]);
  double w = 1e-4;
  for (std::size_t k = 0; k < b.omega.size(); ++k) {
    while (w < b.omega[k]) {
      w = std::min({w * 1.001, w + 0.01, b.omega[k]});
      ASSERT_TRUE(tf.EvaluateAll({0.0, w}, t));
      for (std::size_t i = 0; i < 6; ++i) {
        const double now = std::arg(t[i]);
        phase[i] += std::remainder(now - last[i], 2 * M_PI);
        last[i] = now;
      }
    }
    for (std::size_t c = 0; c < 3; ++c) {
      const auto i = static_cast<std::size_t>(b.vehicles[c] - 1);
      EXPECT_NEAR(b.phase[k * 3 + c], phase[i] * 180 / M_PI, 1e-6)
          << "omega " << b.omega[k] << " vehicle " << i + 1;
    }
  }
  // The phase keeps falling: T_6 at 1e3 rad/s is more than 6 theta_c w rad behind.
  EXPECT_LT(b.phase.back(), -6 * 0.2 * 1e3 * 180 / M_PI);
}

}  // namespace
}  // namespace platoon
