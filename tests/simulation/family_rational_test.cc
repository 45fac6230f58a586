// The rational method on the model family's members other than the paper's
// (src/simulation/family_rational_stepper.cc): what auto picks, the dense output's blocks, the
// full state against dopri5 on a long platoon, and the refusals.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "platoon/model/presets.h"
#include "platoon/simulation/rational_integrator.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

PlatoonParams Ploeg(std::int64_t n) {
  PlatoonParams p;
  ApplyPreset(Preset::kPloegCacc, p);
  p.n = n;
  return p;
}

// Records blocks() and the full state at the sample times.
class BlocksRecorder : public StepObserver {
 public:
  explicit BlocksRecorder(std::vector<double> times) : times_(std::move(times)) {}
  void OnStep(const DenseStep& step) override {
    blocks = step.blocks();
    while (next_ < times_.size() && times_[next_] <= step.t1()) {
      states.emplace_back();
      step.StateAt(times_[next_++], states.back());
    }
  }
  int blocks = 0;
  std::vector<std::vector<double>> states;

 private:
  std::vector<double> times_;
  std::size_t next_ = 0;
};

TEST(FamilyRationalTest, AutoPicksTheRationalMethodForFamilyMembers) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    SolverOptions o;
    EXPECT_TRUE(RationalIntegratorApplies(c.params, Scenario{})) << c.name;
    EXPECT_TRUE(RationalIntegratorAccurate(c.params, Scenario{}, o)) << c.name;
    NullObserver none;
    const SimulationResult r = Simulate(c.params, Scenario{}, 5.0, o, none);
    EXPECT_EQ(r.stats.integrator, Integrator::kRational) << c.name;
    EXPECT_GT(r.stats.linear_solves, 0) << c.name;
  }
}

// Every block of the state (z, z', z'', U with feedforward) against dopri5 at tight
// tolerances on N = 120 (to 1e-8 of the state's size), and the dense output's blocks are the
// model's.
TEST(FamilyRationalTest, FullStateAgreesWithDopri5OnALongPlatoon) {
  for (const Scenario& scenario :
       {Scenario{}, [] {
          Scenario s;
          s.kind = ScenarioKind::kProfile;
          s.profile = {{0.0, 20.0}, {10.0, 22.0}, {25.0, 18.0}, {40.0, 18.0}};
          return s;
        }()}) {
    const PlatoonParams p = Ploeg(120);
    const std::vector<double> times = {3.3, 17.0, 41.5, 60.0};
    std::vector<std::vector<double>> states[2];
    for (int k = 0; k < 2; ++k) {
      SolverOptions o;
      o.rtol = o.atol = 1e-11;
      o.integrator = k == 0 ? Integrator::kRational : Integrator::kDopri5;
      BlocksRecorder rec(times);
      const SimulationResult r = Simulate(p, scenario, 60.0, o, rec);
      ASSERT_EQ(r.status, SimulationStatus::kCompleted);
      EXPECT_EQ(r.stats.integrator, o.integrator);
      EXPECT_EQ(rec.blocks, p.blocks());
      ASSERT_EQ(rec.states.size(), times.size());
      states[k] = rec.states;
    }
    for (std::size_t t = 0; t < times.size(); ++t) {
      ASSERT_EQ(states[0][t].size(), static_cast<std::size_t>(p.state_size()));
      ASSERT_EQ(states[1][t].size(), states[0][t].size());
      double worst = 0.0, scale = 1.0;
      // The followers' entries of every block (the leader's U entry is not a state).
      for (int b = 0; b < p.blocks(); ++b) {
        for (std::int64_t i = 1; i <= p.n; ++i) {
          const auto k = static_cast<std::size_t>(b * p.vehicles() + i);
          worst = std::max(worst, std::abs(states[0][t][k] - states[1][t][k]));
          scale = std::max(scale, std::abs(states[1][t][k]));
        }
      }
      EXPECT_LT(worst / scale, 1e-8) << ScenarioName(scenario.kind) << " t = " << times[t];
    }
  }
}

// The window of a one-way path at rest (ploeg-cacc, leader step and an initial displacement)
// against the full run: the window's rows never read beyond it, and what the cut drops is kept
// below 1e-3 of atol.
TEST(FamilyRationalTest, WindowAgreesWithTheFullRun) {
  Scenario displaced;
  displaced.kind = ScenarioKind::kInitial;
  displaced.vehicle = 40;
  displaced.delta = 2.0;
  for (const Scenario& scenario : {Scenario{}, displaced}) {
    const PlatoonParams p = Ploeg(400);
    const std::vector<double> times = {10.0, 55.5, 150.0};
    std::vector<std::vector<double>> states[2];
    for (int k = 0; k < 2; ++k) {
      SolverOptions o;
      o.integrator = Integrator::kRational;
      o.active_window = k == 0;
      BlocksRecorder rec(times);
      const SimulationResult r = Simulate(p, scenario, 150.0, o, rec);
      ASSERT_EQ(r.status, SimulationStatus::kCompleted);
      ASSERT_EQ(rec.states.size(), times.size());
      states[k] = rec.states;
    }
    for (std::size_t t = 0; t < times.size(); ++t) {
      double worst = 0.0;
      for (std::size_t k = 0; k < states[0][t].size(); ++k) {
        worst = std::max(worst, std::abs(states[0][t][k] - states[1][t][k]));
      }
      EXPECT_LT(worst, 1e-9) << ScenarioName(scenario.kind) << " t = " << times[t];
    }
  }
}

// Rows that read one way only mixed with rows that read both ways: no symmetrizer, so the
// rational method refuses with its reason and auto takes dopri5.
TEST(FamilyRationalTest, RefusesMixedOneAndTwoWayRows) {
  PlatoonParams p = Ploeg(20);
  p.rho_v = 0.3;  // rho_x stays 0
  EXPECT_TRUE(std::isinf(RationalFamilyNonNormality(p)));
  SolverOptions o;
  EXPECT_FALSE(RationalIntegratorAccurate(p, Scenario{}, o));
  NullObserver none;
  EXPECT_EQ(Simulate(p, Scenario{}, 5.0, o, none).stats.integrator, Integrator::kDopri5);
  o.integrator = Integrator::kRational;
  EXPECT_NE(testing::ErrorOf([&] {
              Simulate(p, Scenario{}, 5.0, o, none);
            }).find("is not accurate on this path"),
            std::string::npos);
  // A one-way path has no backward amplification and keeps the method.
  EXPECT_EQ(RationalFamilyNonNormality(Ploeg(20)), 0.0);
}

// A strongly non-normal two-way member (rho_x = rho_v = 0.2 on N = 60: the symmetrizer's
// condition is 2^60 ~ 1e18) is refused alike.
TEST(FamilyRationalTest, RefusesStronglyNonNormalPaths) {
  PlatoonParams p = Ploeg(60);
  p.rho_x = p.rho_v = 0.2;
  EXPECT_GT(RationalFamilyNonNormality(p), kNonNormalDecades);
  SolverOptions o;
  NullObserver none;
  EXPECT_EQ(Simulate(p, Scenario{}, 5.0, o, none).stats.integrator, Integrator::kDopri5);
  o.integrator = Integrator::kRational;
  EXPECT_NE(
      testing::ErrorOf([&] { Simulate(p, Scenario{}, 5.0, o, none); }).find("strongly non-normal"),
      std::string::npos);
}

}  // namespace
}  // namespace platoon
