// The family stepper's forward sweep on one-way paths (src/simulation/family_one_way_sweep.h):
// against the pivoted banded solve it replaces, step by step on the same steps, and against
// exp(A t) of the reference model built from the equations (tests/test_util.h).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "../src/simulation/family_one_way_sweep.h"
#include "../src/simulation/family_rational_stepper.h"
#include "platoon/model/family.h"
#include "platoon/model/presets.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

// Every member of testing::FamilyCases() made one-way (rho_x = rho_v = 0: each row reads
// only the vehicles ahead, itself and the leader), at N = 7 and, so that the look-ahead's
// interior rows are many, N = 40; and ploeg-cacc.
std::vector<testing::FamilyCase> OneWayCases() {
  std::vector<testing::FamilyCase> cases;
  for (testing::FamilyCase c : testing::FamilyCases()) {
    c.params.rho_x = c.params.rho_v = 0.0;
    c.params.per_vehicle.rho_x.clear();
    c.params.per_vehicle.rho_v.clear();
    // Predecessor following with the paper's plant and gains and no headway is unstable.
    if (c.params.plant == Plant::kPaper && c.params.order == 3 && c.params.headway == 0.0) {
      c.params.headway = 0.7;
    }
    cases.push_back(c);
    if (c.params.per_vehicle.empty()) {
      c.params.n = 40;
      cases.push_back(c);
    }
  }
  PlatoonParams ploeg;
  ApplyPreset(Preset::kPloegCacc, ploeg);
  ploeg.n = 60;
  cases.push_back({"ploeg-cacc", ploeg});
  return cases;
}

Scenario Displaced(std::int64_t vehicle) {
  Scenario s;
  s.kind = ScenarioKind::kInitial;
  s.vehicle = vehicle;
  s.delta = 1.5;
  return s;
}

// The state after `steps` accepted steps of size h from t = 0 with the given solve.
std::vector<double> FixedSteps(const PlatoonParams& p, const Scenario& scenario,
                               rational_detail::FamilySolve solve, double h, int steps,
                               bool window) {
  SolverOptions o;
  o.integrator = Integrator::kRational;
  o.rtol = o.atol = 1.0;  // every step accepted: the two runs take the same steps
  o.active_window = window;
  const std::unique_ptr<Stepper> stepper =
      rational_detail::MakeFamilyRationalStepper(p, scenario, o, solve);
  stepper->BeginSegment(0.0);
  double t = 0.0;
  for (int k = 0; k < steps; ++k) {
    const Stepper::Trial trial = stepper->TryStep(t, h, t + h);
    EXPECT_TRUE(trial.accepted);
    if (!trial.accepted) return {};
    stepper->Advance();
    t += h;
  }
  return stepper->state();
}

// The sweep computes what the banded solve does, to rounding: the full state (every block)
// after 60 steps of 0.4 s, with and without the window, for a leader step and an initial
// displacement, to 1e-12 of the state's size.
TEST(OneWaySweepTest, AgreesWithTheBandedSolveStepByStep) {
  for (const testing::FamilyCase& c : OneWayCases()) {
    ASSERT_TRUE(rational_detail::OneWayRows(FamilyModel(c.params))) << c.name;
    for (const Scenario& scenario :
         {Scenario{}, Displaced(std::min<std::int64_t>(c.params.n, 3))}) {
      for (const bool window : {false, true}) {
        const std::vector<double> fast =
            FixedSteps(c.params, scenario, rational_detail::FamilySolve::kFastest, 0.4, 60, window);
        const std::vector<double> banded =
            FixedSteps(c.params, scenario, rational_detail::FamilySolve::kBanded, 0.4, 60, window);
        ASSERT_EQ(fast.size(), banded.size()) << c.name;
        double worst = 0.0, scale = 1.0;
        for (std::size_t k = 0; k < fast.size(); ++k) {
          worst = std::max(worst, std::abs(fast[k] - banded[k]));
          scale = std::max(scale, std::abs(banded[k]));
        }
        EXPECT_LT(worst / scale, 1e-12)
            << c.name << " " << ScenarioName(scenario.kind) << " window " << window;
      }
    }
  }
}

// The rational method with the sweep (auto takes it on these members) against exp(A t) of
// the reference model: positions at three times to 1e-8 of their size at rtol = atol = 1e-10,
// for a leader step and a velocity profile (no window) with a standstill gap.
TEST(OneWaySweepTest, AgreesWithTheMatrixExponential) {
  Scenario profile;
  profile.kind = ScenarioKind::kProfile;
  profile.profile = {{0.0, 1.0}, {6.0, 2.5}, {14.0, 0.5}};
  profile.spacing = 2.0;
  Scenario step;
  step.spacing = 1.0;
  for (const testing::FamilyCase& c : OneWayCases()) {
    for (const Scenario& scenario : {step, profile}) {
      SolverOptions o;
      o.rtol = o.atol = 1e-10;
      const std::vector<double> times = {4.0, 11.0, 20.0};
      testing::FullStateRecorder rec(times);
      const SimulationResult r = Simulate(c.params, scenario, times.back(), o, rec);
      if (r.status != SimulationStatus::kCompleted) { ADD_FAILURE() << c.name << " " << ScenarioName(scenario.kind) << " diverged"; continue; }
      EXPECT_EQ(r.stats.integrator, Integrator::kRational) << c.name;
      ASSERT_EQ(rec.states.size(), times.size());
      const testing::FamilyReference ref(c.params, scenario.spacing);
      double error = 0.0, scale = 1.0;
      for (std::size_t t = 0; t < times.size(); ++t) {
        const std::vector<double> z = ref.Positions(scenario, times[t]);
        for (std::int64_t i = 0; i <= c.params.n; ++i) {
          const auto k = static_cast<std::size_t>(i);
          scale = std::max(scale, std::abs(z[k]));
          error = std::max(error, std::abs(rec.states[t][k] - z[k]));
        }
      }
      EXPECT_LT(error / scale, 1e-8) << c.name << " " << ScenarioName(scenario.kind);
    }
  }
}

}  // namespace
}  // namespace platoon
