// The active window (active_window.h) against the full-state run: bitwise for dopri5, within
// the stated truncation bound for the rational method, in every scenario; and what a user
// sees of it: every requested sample, and exact zeros beyond the front.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "platoon/analysis/transient.h"
#include "platoon/simulation/active_window.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

TEST(ActiveWindowTest, CoverGrowsOnThePathAndTheRing) {
  ActiveWindow path(11, false);
  EXPECT_TRUE(path.empty());
  path.Cover(5, 1);
  EXPECT_EQ(path.span().first, 4);
  EXPECT_EQ(path.span().last, 6);
  path.Cover(1, 2);  // clipped at vehicle 0
  EXPECT_EQ(path.span().first, 0);
  EXPECT_EQ(path.span().last, 6);
  EXPECT_TRUE(path.Contains(0) && path.Contains(6) && !path.Contains(7));
  ASSERT_EQ(path.outside().count, 1);
  EXPECT_EQ(path.outside().range[0].first, 7);
  EXPECT_EQ(path.outside().range[0].last, 10);

  ActiveWindow ring(11, true);
  ring.Cover(0, 2);  // wraps: 9, 10, 0, 1, 2
  EXPECT_EQ(ring.size(), 5);
  EXPECT_TRUE(ring.Contains(9) && ring.Contains(2) && !ring.Contains(3) && !ring.Contains(8));
  ASSERT_EQ(ring.ranges().count, 2);
  ASSERT_EQ(ring.outside().count, 1);
  EXPECT_EQ(ring.outside().range[0].first, 3);
  EXPECT_EQ(ring.outside().range[0].last, 8);
  ring.Cover(7, 0);  // the shorter way round: 7, 8 join
  EXPECT_EQ(ring.size(), 7);
  EXPECT_TRUE(ring.Contains(7) && !ring.Contains(6));
  const VehicleRange extent = ring.Extent([](std::int64_t i) { return i == 8 || i == 1; });
  EXPECT_EQ(extent.first, 8);
  EXPECT_EQ(extent.last, 1);
  ring.Cover(4, 5);
  EXPECT_TRUE(ring.full());
  EXPECT_EQ(ring.outside().count, 0);
}

struct WindowCase {
  std::string name;
  PlatoonParams params;
  Scenario scenario;
  double t_end;
};

// Every scenario kind, both topologies, a heterogeneous platoon and disturbances, each large
// enough that the motion has not reached the far end by t_end.
// `with_leader_coupling` adds a case of leader coupling (dopri5's test).
std::vector<WindowCase> WindowCases(bool with_leader_coupling) {
  std::vector<WindowCase> cases;
  PlatoonParams p;
  p.n = 1500;
  Scenario step;
  cases.push_back({"leader step", p, step, 60.0});
  Scenario middle;
  middle.kind = ScenarioKind::kInitial;
  middle.vehicle = 750;
  cases.push_back({"initial displacement in the middle", p, middle, 40.0});
  Scenario braking;
  braking.kind = ScenarioKind::kProfile;
  braking.profile = {{0.0, 25.0}, {5.0, 25.0}, {15.0, 15.0}, {40.0, 15.0}, {45.0, 20.0}};
  PlatoonParams shorter = p;  // the steady errors under braking stay within the method's rule
  shorter.n = 1200;
  cases.push_back({"braking profile", shorter, braking, 60.0});
  PlatoonParams ring = p;
  ring.topology = Topology::kCircular;
  cases.push_back({"ring, leader step", ring, step, 40.0});
  cases.push_back({"ring, initial displacement", ring, middle, 40.0});
  cases.push_back({"heterogeneous", testing::Heterogeneous(p, 11, 0.2), step, 60.0});
  PlatoonParams order2 = p;
  order2.order = 2;
  order2.rho_v = 0.3;
  order2.gx = 1.0;
  order2.gv = 2.0;
  cases.push_back({"order 2, initial displacement", order2, middle, 40.0});
  Scenario pulse = middle;
  pulse.delta = 0.0;
  pulse.disturbances.push_back(
      {DisturbanceKind::kPulse, 1100, 0.5, 5.0, 3.0});  // kind, vehicle, amplitude, t0, p
  cases.push_back({"pulse disturbance at rest", p, pulse, 40.0});
  Scenario force = pulse;  // order 2: a constant force from t0 on
  force.disturbances = {{DisturbanceKind::kStep, 1100, 0.5, 5.0}};
  // The force's displacement grows like t^2 and the method's support with it: a short run.
  cases.push_back({"order 2, step disturbance at rest", order2, force, 12.0});
  Scenario sine = step;
  sine.disturbances.push_back({DisturbanceKind::kSine, 700, 0.5, 10.0, 0.3});
  cases.push_back({"sine disturbance", p, sine, 40.0});
  if (with_leader_coupling) {
    PlatoonParams coupled = p;
    coupled.leader_coupling = 0.2;
    cases.push_back({"leader coupling, initial displacement", coupled, middle, 40.0});
  }
  return cases;
}

std::vector<double> Times(double t_end) {
  std::vector<double> times;
  for (int k = 1; k <= 16; ++k) times.push_back(t_end * k / 16.0 - 0.37 * (k % 3));
  return times;
}

struct WindowRun {
  std::vector<std::vector<double>> states;
  SimulationResult result;
};

WindowRun RunWindow(const WindowCase& c, Integrator integrator, bool window) {
  SolverOptions opt;
  opt.integrator = integrator;
  opt.active_window = window;
  testing::FullStateRecorder rec(Times(c.t_end));
  WindowRun run;
  run.result = Simulate(c.params, c.scenario, c.t_end, opt, rec);
  run.states = rec.states;
  return run;
}

// dopri5: a stage spreads the support by one vehicle, and the window keeps seven to spare, so
// every value is the full run's, bit for bit; the steps are the same.
TEST(ActiveWindowTest, Dopri5IsBitwiseTheFullRun) {
  for (const WindowCase& c : WindowCases(true)) {
    SCOPED_TRACE(c.name);
    const WindowRun windowed = RunWindow(c, Integrator::kDopri5, true);
    const WindowRun full = RunWindow(c, Integrator::kDopri5, false);
    ASSERT_EQ(windowed.result.status, SimulationStatus::kCompleted);
    EXPECT_EQ(windowed.result.stats.steps, full.result.stats.steps);
    EXPECT_EQ(windowed.result.stats.rejected_steps, full.result.stats.rejected_steps);
    ASSERT_EQ(windowed.states.size(), Times(c.t_end).size());
    EXPECT_EQ(windowed.states, full.states);
    EXPECT_EQ(windowed.result.max_abs_spacing_error, full.result.max_abs_spacing_error);
    // The window was in use: it ends short of the platoon, which the full run never is.
    EXPECT_LT(windowed.result.stats.window_vehicles, c.params.vehicles());
    EXPECT_EQ(full.result.stats.window_vehicles, c.params.vehicles());
  }
}

// The rational method: each solve's cut changes the step's result by less than 1e-3 of the
// error control's scale (rational_stepper.cc). Measured against the full run, the spacing
// errors differ by less than 1e-3 (atol + rtol |e|) over the whole run. The ring keeps the
// full state.
TEST(ActiveWindowTest, RationalAgreesWithTheFullRunWithinItsBound) {
  for (const WindowCase& c : WindowCases(false)) {
    SCOPED_TRACE(c.name);
    const WindowRun windowed = RunWindow(c, Integrator::kRational, true);
    const WindowRun full = RunWindow(c, Integrator::kRational, false);
    ASSERT_EQ(windowed.result.status, SimulationStatus::kCompleted);
    ASSERT_EQ(windowed.states.size(), full.states.size());
    // The tolerances act on the spacing errors e_i = z_0 - z_i and their derivatives.
    const SolverOptions opt;
    const auto m = static_cast<std::size_t>(c.params.vehicles());
    double worst = 0.0;
    for (std::size_t k = 0; k < full.states.size(); ++k) {
      for (std::size_t b = 0; b < full.states[k].size() / m; ++b) {
        for (std::size_t i = 1; i < m; ++i) {
          const double e = full.states[k][b * m] - full.states[k][b * m + i];
          const double e_window = windowed.states[k][b * m] - windowed.states[k][b * m + i];
          worst = std::max(worst, std::abs(e_window - e) / (opt.atol + opt.rtol * std::abs(e)));
        }
      }
    }
    EXPECT_LT(worst, 1e-3);
    if (c.params.topology == Topology::kPath) {
      EXPECT_LT(windowed.result.stats.window_vehicles, c.params.vehicles());
    } else {
      EXPECT_EQ(windowed.result.stats.window_vehicles, c.params.vehicles());
    }
  }
}

// Beyond the front nothing has moved: a far vehicle reads exactly 0 (position, velocity) and
// its spacing error is exactly the leader's position, at every requested sample.
TEST(ActiveWindowTest, FarVehicleReadsExactlyZeroAtEverySample) {
  PlatoonParams p;
  p.n = 3000;
  const std::vector<double> times = {0.0, 0.5, 17.25, 99.0, 100.0};
  for (const Integrator integrator : {Integrator::kRational, Integrator::kDopri5}) {
    SCOPED_TRACE(std::string(IntegratorName(integrator)));
    SolverOptions opt;
    opt.integrator = integrator;
    const testing::Samples s = testing::Sample(p, Scenario{}, times, opt);
    ASSERT_EQ(s.t, times);  // no sample is clipped
    EXPECT_LT(s.result.stats.window_vehicles, 2000);
    for (std::size_t k = 0; k < times.size(); ++k) {
      for (const std::int64_t i : {2500, 3000}) {
        EXPECT_EQ(s.z[k][i], 0.0);
        EXPECT_EQ(s.v[k][i], 0.0);
      }
      EXPECT_EQ(s.z[k][0], times[k]);  // the leader, from the scenario
    }
    // Near the leader the platoon moves.
    EXPECT_GT(s.z.back()[1], 50.0);
  }
}

// transient integrates E over the window and the far field's share in closed form; its
// measurements agree with the full-state run.
TEST(ActiveWindowTest, TransientAgreesWithTheFullRun) {
  PlatoonParams p;
  p.n = 200;
  TransientOptions windowed, full;
  windowed.horizon = full.horizon = 1500.0;
  windowed.error_rtol = full.error_rtol = 1e-15;  // the same interval, without a tail stop
  full.solver.active_window = false;
  const TransientMeasurement a = AnalyzeTransient(p, windowed).measured;
  const TransientMeasurement b = AnalyzeTransient(p, full).measured;
  ASSERT_EQ(a.status, SimulationStatus::kCompleted);
  EXPECT_EQ(a.t_final, b.t_final);
  EXPECT_NEAR(a.total_abs_error / b.total_abs_error, 1.0, 1e-10);
  ASSERT_TRUE(a.half_period_found && b.half_period_found);
  EXPECT_NEAR(a.half_period / b.half_period, 1.0, 1e-10);
  ASSERT_EQ(a.amplitudes.size(), b.amplitudes.size());
  for (std::size_t k = 0; k < a.amplitudes.size(); ++k) {
    EXPECT_NEAR(a.amplitudes[k] / b.amplitudes[k], 1.0, 1e-9) << k;
  }
}

}  // namespace
}  // namespace platoon
