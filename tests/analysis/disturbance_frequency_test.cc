// The simulator's disturbance (model/disturbance.h) and the frequency command's input
// "disturbance:J" are the same force d_J of eq. vehmod: the steady response of the simulated
// platoon to d_J = A sin(W t) is A Im(G_i(jW) e^{jWt}).

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "platoon/analysis/frequency.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

// Path, N = 4, platoon at rest, dopri5 at rtol = atol = 1e-11; after 600 s the free response
// has decayed below 1e-9, so positions agree with the harmonic response to 1e-7.
TEST(DisturbanceFrequencyTest, SineSteadyStateIsTheTransferFunction) {
  for (int order : {3, 2}) {
    SCOPED_TRACE(order);
    PlatoonParams p;
    p.n = 4;
    p.order = order;
    const double amplitude = 0.8, omega = 0.7;
    Scenario s;
    s.leader_velocity = 0.0;
    s.disturbances = {{DisturbanceKind::kSine, 2, amplitude, 0.0, omega}};
    SolverOptions opt;
    opt.rtol = opt.atol = 1e-11;
    opt.integrator = Integrator::kDopri5;
    const std::vector<double> times = {0.0, 600.0, 601.3, 602.9};
    const auto samples = testing::Sample(p, s, times, opt);
    ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
    FrequencyInput input;
    input.kind = FrequencyInput::Kind::kDisturbance;
    input.vehicle = 2;
    const TransferFunction tf(p, input, FrequencyOutput::kPosition);
    for (std::size_t k = 1; k < times.size(); ++k) {
      for (std::int64_t i = 1; i <= p.n; ++i) {
        const std::complex<double> g = tf.Evaluate({0.0, omega}, i);
        const double expected =
            amplitude * (g * std::exp(std::complex<double>(0.0, omega * times[k]))).imag();
        EXPECT_NEAR(samples.z[k][i], expected, 1e-7) << "z_" << i << " at t = " << times[k];
      }
    }
  }
}

}  // namespace
}  // namespace platoon
