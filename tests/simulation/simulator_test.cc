#include "platoon/simulation/simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <tuple>

#include "platoon/model/disturbance.h"
#include "platoon/model/system_matrix.h"
#include "test_util.h"

namespace platoon {
namespace {

using testing::ExpmSolution;
using testing::Sample;

struct ExpmCase {
  std::int64_t n;
  Topology topology;
  int order;
  ScenarioKind scenario;
  Integrator integrator;
  bool heterogeneous = false;  // per-vehicle parameters (testing::Heterogeneous, seed n)
  double leader_coupling = 0.0;
};

void PrintTo(const ExpmCase& c, std::ostream* os) {
  *os << TopologyName(c.topology) << " order " << c.order << " N " << c.n << " "
      << ScenarioName(c.scenario) << " " << IntegratorName(c.integrator)
      << (c.heterogeneous ? " heterogeneous" : "")
      << (c.leader_coupling != 0 ? " leader-coupled" : "");
}

class SimulatorExpmTest : public ::testing::TestWithParam<ExpmCase> {};

// Trajectories against exp(M t) y0 (Eigen's matrix exponential of the assembled matrix):
// at rtol = atol = 1e-10 every z_i and z_i' must agree to 1e-7 (relative to max(1, |y|)).
TEST_P(SimulatorExpmTest, MatchesMatrixExponential) {
  const ExpmCase c = GetParam();
  PlatoonParams p;
  p.n = c.n;
  p.topology = c.topology;
  p.order = c.order;
  // Per-vehicle rows of each kind: N = 1, 7 the gains, 2 the gains and friction, 30 all.
  if (c.heterogeneous) {
    p = testing::Heterogeneous(p, static_cast<unsigned>(c.n), 0.3,
                               static_cast<testing::Spread>(c.n % 3));
  }
  p.leader_coupling = c.leader_coupling;
  Scenario s;
  s.kind = c.scenario;
  s.vehicle = c.n / 2;
  SolverOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-10;
  opt.integrator = c.integrator;
  const std::vector<double> times = {0.0, 0.7, 3.0, 11.0, 25.0, 40.0};
  const auto samples = Sample(p, s, times, opt);
  ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
  EXPECT_EQ(samples.result.stats.integrator, c.integrator);
  ASSERT_EQ(samples.t.size(), times.size());
  const std::vector<double> y0 = s.InitialState(p);
  const Eigen::VectorXd y0v = Eigen::Map<const Eigen::VectorXd>(y0.data(), y0.size());
  const std::int64_t m = p.vehicles();
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Eigen::VectorXd ref = ExpmSolution(p, y0v, times[k]);
    const double scale = std::max(1.0, ref.head(2 * m).cwiseAbs().maxCoeff());
    for (std::int64_t i = 0; i < m; ++i) {
      EXPECT_NEAR(samples.z[k][i], ref[i], 1e-7 * scale) << "z_" << i << " at t = " << times[k];
      EXPECT_NEAR(samples.v[k][i], ref[m + i], 1e-7 * scale) << "v_" << i << " at t = " << times[k];
    }
  }
}

std::vector<ExpmCase> ExpmCases() {
  std::vector<ExpmCase> cases;
  for (std::int64_t n : {1, 2, 7, 30}) {
    for (Topology t : {Topology::kPath, Topology::kCircular}) {
      for (int order : {2, 3}) {
        for (ScenarioKind k : {ScenarioKind::kLeaderStep, ScenarioKind::kInitial}) {
          cases.push_back({n, t, order, k, Integrator::kDopri5});
          cases.push_back({n, t, order, k, Integrator::kRational});
          if (n >= 7) {
            cases.push_back({n, t, order, k, Integrator::kDopri5, true});
            cases.push_back({n, t, order, k, Integrator::kRational, true});
          }
          if (t == Topology::kPath && n != 2) {
            cases.push_back({n, t, order, k, Integrator::kDopri5, n >= 7, 0.35});
            cases.push_back({n, t, order, k, Integrator::kRational, n >= 7, 0.35});
          }
        }
      }
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllModels, SimulatorExpmTest, ::testing::ValuesIn(ExpmCases()),
                         [](const auto& info) {
                           const ExpmCase& c = info.param;
                           return std::string(TopologyName(c.topology)) + "_order" +
                                  std::to_string(c.order) + "_n" + std::to_string(c.n) + "_" +
                                  (c.scenario == ScenarioKind::kInitial ? "initial" : "step") +
                                  "_" + std::string(IntegratorName(c.integrator)) +
                                  (c.heterogeneous ? "_heterogeneous" : "") +
                                  (c.leader_coupling != 0 ? "_leader" : "");
                         });

TEST(SimulatorTest, LeaderIsExactlyAtVelocityTimesTime) {
  PlatoonParams p;
  p.n = 12;
  Scenario s;
  s.leader_velocity = 1.7;
  const auto times = SampleTimes(100.0, 0.37);
  const auto samples = Sample(p, s, times, SolverOptions{});
  ASSERT_EQ(samples.t.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(samples.z[k][0], 1.7 * times[k]);
    EXPECT_EQ(samples.v[k][0], 1.7);
  }
}

// The paper's optimized platoon (gx = 6.2, gv = 10, rho_v = 0.4, a = 2) is stable: after the
// transient every spacing error is below 1e-6 of its peak.
TEST(SimulatorTest, StableSpacingErrorsDecayToZero) {
  PlatoonParams p;
  p.n = 20;
  Scenario s;
  const auto samples = Sample(p, s, {0.0, 600.0}, SolverOptions{});
  ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
  const double peak = samples.result.max_abs_spacing_error;
  EXPECT_GT(peak, 5.0);  // A_1 ~ N / c+ ~ 10.9
  for (std::int64_t i = 1; i <= p.n; ++i) {
    EXPECT_LT(std::abs(samples.z.back()[0] - samples.z.back()[i]), 1e-6 * peak) << i;
    EXPECT_NEAR(samples.v.back()[i], 1.0, 1e-6);
  }
}

// Fig. pathCircResp's circular platoon (rho_x = rho_v = 0.33, a = 3, gx = 2, gv = 3) is
// unstable: the run must stop as diverged once max |e_i| exceeds the bound, with finite data.
TEST(SimulatorTest, UnstableCircularPlatoonIsReportedDiverged) {
  PlatoonParams p;
  p.n = 30;
  p.friction = 3;
  p.gx = 2;
  p.gv = 3;
  p.rho_x = p.rho_v = 0.33;
  p.topology = Topology::kCircular;
  Scenario s;
  SolverOptions opt;
  double last_e = 0;
  Sampler sampler(p, s, SampleTimes(1e6, 10.0), [&](const StateView& st) { last_e = st.e(p.n); });
  const SimulationResult r = Simulate(p, s, 1e6, opt, sampler);
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_LT(r.t_final, 1e6);
  EXPECT_GT(r.max_abs_spacing_error, opt.EffectiveBound(p));
  EXPECT_TRUE(std::isfinite(r.max_abs_spacing_error));
  EXPECT_TRUE(std::isfinite(last_e));
  // The stable path version of the same run completes.
  p.topology = Topology::kPath;
  p.rho_x = 0.5;
  p.rho_v = 0.4;
  p.gx = 6.2;
  p.gv = 10;
  p.friction = 2;
  NullObserver null;
  EXPECT_EQ(Simulate(p, s, 200.0, opt, null).status, SimulationStatus::kCompleted);
}

TEST(SimulatorTest, StepLimitIsReported) {
  PlatoonParams p;
  p.n = 10;
  SolverOptions opt;
  opt.max_steps = 5;
  NullObserver null;
  const SimulationResult r = Simulate(p, Scenario{}, 100.0, opt, null);
  EXPECT_EQ(r.status, SimulationStatus::kStepLimit);
  EXPECT_EQ(r.stats.steps, 5);
  EXPECT_LT(r.t_final, 100.0);
}

TEST(SimulatorTest, StepSizeUnderflowHasItsOwnStatus) {
  // Issue 28: a step size that no longer moves t was reported as step_limit after one step.
  PlatoonParams p;
  p.n = 5;
  p.friction = 1e308;
  const SimulationResult r = testing::SimulateWith(p, Scenario{}, 100.0, Integrator::kDopri5);
  EXPECT_EQ(r.status, SimulationStatus::kStepUnderflow);
  EXPECT_EQ(StatusName(r.status), "step_underflow");
  EXPECT_THAT(std::string(StatusMeaning(r.status)), ::testing::HasSubstr("resolution of t"));
  EXPECT_LT(r.t_final, 1.0);
  PlatoonParams q;
  q.n = 5;
  Scenario s;
  s.disturbances = {ParseDisturbance("disturbance", "sine:3:1:0:1e20")};
  EXPECT_EQ(testing::SimulateWith(q, s, 10.0, Integrator::kAuto).status,
            SimulationStatus::kStepUnderflow);
}

TEST(SimulatorTest, SolverStatisticsAreConsistent) {
  PlatoonParams p;
  p.n = 40;
  const SimulationResult r = testing::SimulateWith(p, Scenario{}, 300.0, Integrator::kDopri5);
  EXPECT_GT(r.stats.steps, 10);
  // Dormand-Prince is FSAL: 6 new evaluations per try plus one at the start.
  EXPECT_EQ(r.stats.rhs_evaluations, 1 + 6 * (r.stats.steps + r.stats.rejected_steps));
  EXPECT_EQ(r.stats.linear_solves, 0);
  EXPECT_GT(r.stats.wall_seconds, 0.0);
  EXPECT_EQ(r.t_final, 300.0);

  // The rational method: 7 solves per try, one application of M per accepted step and one
  // at the start.
  const SimulationResult q = testing::SimulateWith(p, Scenario{}, 300.0, Integrator::kRational);
  EXPECT_EQ(q.stats.integrator, Integrator::kRational);
  EXPECT_GT(q.stats.steps, 10);
  EXPECT_EQ(q.stats.linear_solves, 7 * (q.stats.steps + q.stats.rejected_steps));
  EXPECT_EQ(q.stats.rhs_evaluations, 1 + q.stats.steps);
  EXPECT_EQ(q.t_final, 300.0);
}

// A piecewise-linear leader velocity against an independent truth: on each segment the leader
// has constant acceleration, which the matrix exponential carries exactly when the leader's
// z'' row is replaced by z_0''' = 0 and z_0'' is set to the segment's acceleration.
void ExpectProfileMatchesExpm(Integrator integrator, int order, bool heterogeneous) {
  PlatoonParams p;
  p.n = 8;
  p.order = order;
  if (heterogeneous) p = testing::Heterogeneous(p, 3);
  Scenario s;
  s.kind = ScenarioKind::kProfile;
  s.profile = {{0.0, 1.0}, {5.0, 1.0}, {12.0, 0.0}, {20.0, 0.5}};
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-11;
  opt.integrator = integrator;
  const std::vector<double> breaks = {0.0, 5.0, 12.0, 20.0, 30.0};
  const auto samples = Sample(p, s, breaks, opt);
  ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
  EXPECT_EQ(samples.result.stats.integrator, integrator);
  const std::int64_t m = p.vehicles();
  for (std::size_t k = 1; k < breaks.size(); ++k) {
    const Eigen::VectorXd y = testing::ReferenceState(p, s, breaks[k]);
    EXPECT_NEAR(s.Leader(breaks[k]).z, y[0], 1e-9);
    for (std::int64_t i = 0; i < m; ++i) {
      EXPECT_NEAR(samples.z[k][i], y[i], 1e-7) << "z_" << i << " at t = " << breaks[k];
      EXPECT_NEAR(samples.v[k][i], y[m + i], 1e-7) << "v_" << i << " at t = " << breaks[k];
    }
  }
}

// Both integrators and both orders (the rational one integrates each segment about the
// steady errors of the leader's acceleration), identical and per-vehicle parameters.
TEST(SimulatorTest, ProfileMatchesSegmentwiseMatrixExponential) {
  for (Integrator integrator : {Integrator::kDopri5, Integrator::kRational}) {
    for (int order : {3, 2}) {
      for (bool heterogeneous : {false, true}) {
        SCOPED_TRACE(std::string(IntegratorName(integrator)) + " order " + std::to_string(order) +
                     (heterogeneous ? " heterogeneous" : ""));
        ExpectProfileMatchesExpm(integrator, order, heterogeneous);
      }
    }
  }
}

TEST(SimulatorTest, SameInputGivesBitwiseSameOutput) {
  PlatoonParams p;
  p.n = 50;
  const auto times = SampleTimes(200.0, 5.0);
  const auto a = Sample(p, Scenario{}, times, SolverOptions{});
  const auto b = Sample(p, Scenario{}, times, SolverOptions{});
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.v, b.v);
}

TEST(SimulatorTest, SampleTimesCoverTheIntervalOnAFixedGrid) {
  const auto t = SampleTimes(1.0, 0.3);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_EQ(t[3], 3 * 0.3);
  EXPECT_EQ(t[4], 1.0);
  EXPECT_EQ(SampleTimes(10.0, 1.0).size(), 11u);
  EXPECT_EQ(SampleTimes(0.1 * 3, 0.1).back(), 0.1 * 3);
}

// t_end = 1000 at dt = 1e-6 is 10^9 + 1 samples: generated on demand (the grid holds no list),
// each k dt exactly as a stored list would hold it.
TEST(SimulatorTest, SampleTimesAreGeneratedNotStored) {
  const SampleGrid grid = SampleTimes(1000.0, 1e-6);
  ASSERT_EQ(grid.size(), 1'000'000'001u);
  EXPECT_EQ(grid[0], 0.0);
  EXPECT_EQ(grid[123'456'789], 123'456'789.0 * 1e-6);
  EXPECT_EQ(grid.back(), 1000.0);
  EXPECT_LE(sizeof(grid), 64u);
  EXPECT_THAT(testing::ErrorOf([] { SampleTimes(1e300, 1e-300); }),
              ::testing::HasSubstr("gives more than 2^53 samples"));
  EXPECT_THAT(testing::ErrorOf([] {
                SampleGrid({0.0, 2.0, 1.0});
              }),
              ::testing::HasSubstr("must be finite, >= 0 and increasing"));
}

}  // namespace
}  // namespace platoon

namespace platoon {
namespace {

// Inputs whose error estimate is not finite from the first step: the step size shrinks to
// nothing. The driver ends the run (step underflow or diverged) instead of retrying forever,
// for both integrators.
TEST(SimulatorTest, NonFiniteErrorEstimatesEndTheRun) {
  PlatoonParams p;
  p.n = 5;
  std::vector<Scenario> cases(2);
  cases[0].leader_velocity = 1e308;
  cases[1].kind = ScenarioKind::kInitial;
  cases[1].vehicle = 2;
  cases[1].delta = 1e308;
  // A profile time of 5e-324 (an infinite acceleration) is refused up front instead.
  Scenario subnormal;
  subnormal.kind = ScenarioKind::kProfile;
  subnormal.profile = {{0.0, 1.0}, {5e-324, 0.0}};
  EXPECT_THAT(testing::ErrorOf([&] { subnormal.Validate(p); }),
              ::testing::HasSubstr("profile[1].t = 5e-324 is invalid"));
  for (Integrator integrator : {Integrator::kAuto, Integrator::kDopri5}) {
    for (const Scenario& s : cases) {
      SolverOptions opt;
      opt.integrator = integrator;
      NullObserver null;
      const SimulationResult r = Simulate(p, s, 10.0, opt, null);
      EXPECT_NE(r.status, SimulationStatus::kCompleted) << ScenarioName(s.kind);
      EXPECT_LT(r.stats.rejected_steps, 5000) << ScenarioName(s.kind);
    }
  }
}

}  // namespace
}  // namespace platoon
