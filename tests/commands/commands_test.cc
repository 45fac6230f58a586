// The commands as library calls: option tables, sampled runs, stopping, per-vehicle fields.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "platoon/commands/frequency.h"
#include "platoon/commands/optimize.h"
#include "platoon/commands/simulate.h"
#include "platoon/commands/stability.h"
#include "platoon/commands/sweep.h"
#include "platoon/commands/transient.h"
#include "platoon/commands/waves.h"
#include "platoon/io/scenario_file.h"
#include "platoon/model/vehicle_params.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

TEST(OptionTableTest, UnknownKeyNamesItAndTheKnownOnes) {
  commands::TransientRequest r;
  try {
    commands::TransientOptionsTable().Set(r, "fricton", "2");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown option \"fricton\""));
    EXPECT_THAT(e.what(), HasSubstr("error_rtol"));
  }
}

TEST(OptionTableTest, SettersParseTheCommandLineText) {
  const auto& table = commands::TransientOptionsTable();
  commands::TransientRequest r;
  table.Set(r, "amplitudes", "4");
  table.Set(r, "error-rtol", "1e-7");
  table.Set(r, "rho_v", "0.37");
  table.Set(r, "integrator", "dopri5");
  EXPECT_EQ(r.options.amplitudes, 4);
  EXPECT_EQ(r.options.error_rtol, 1e-7);
  EXPECT_EQ(r.spec.model.rho_v, 0.37);
  EXPECT_EQ(r.spec.solver.integrator, Integrator::kDopri5);
  EXPECT_THROW(table.Set(r, "amplitudes", "3.5"), std::invalid_argument);
  EXPECT_THROW(table.Set(r, "horizon", "x"), std::invalid_argument);

  commands::StabilityRequest s;
  commands::StabilityOptions().Set(s, "flock", "true");
  commands::StabilityOptions().Set(s, "flock_n", "10,20,40");
  EXPECT_TRUE(s.flock);
  EXPECT_EQ(s.flock_n, (std::vector<std::int64_t>{10, 20, 40}));
  EXPECT_THROW(commands::StabilityOptions().Set(s, "flock", "1"), std::invalid_argument);
}

TEST(OptionTableTest, DefaultsAreTheRequestsInClassDefaults) {
  std::map<std::string, std::string> shown;
  for (const auto& e : commands::OptimizeOptions().entries()) {
    shown[e.info.name] = e.info.default_text;
  }
  EXPECT_EQ(shown["friction"], "2");
  EXPECT_EQ(shown["epsilon"], "0.1");
  EXPECT_EQ(shown["objective"], "proxy");
  EXPECT_EQ(shown["max_evaluations"], "60");
  for (const auto& e : commands::SimulateOptions().entries())
    shown[e.info.name] = e.info.default_text;
  EXPECT_EQ(shown["n"], "250");
  EXPECT_EQ(shown["rtol"], "1e-08");
  EXPECT_EQ(shown["profile"], "none");
}

TEST(VehicleFieldsTest, CommaListFillsPerVehicleAndOneValueClearsIt) {
  SimulationSpec spec;
  SetField(spec, "n", "3");
  SetField(spec, "gx", "6, 6.2,6.4");
  EXPECT_EQ(spec.model.per_vehicle.gx, (std::vector<double>{6.0, 6.2, 6.4}));
  EXPECT_EQ(spec.model.gx, 6.2);  // the scalar is left (ring vehicle 0)
  EXPECT_EQ(GetField(spec, "gx"), "6,6.2,6.4");
  spec.Validate();
  SetField(spec, "gx", "7");
  EXPECT_TRUE(spec.model.per_vehicle.gx.empty());
  EXPECT_EQ(spec.model.gx, 7.0);
  SetField(spec, "rho_v", "0.4,0.5");
  try {
    spec.Validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("rho_v = [2 values] is invalid: must hold one value per "
                                    "follower, n = 3"));
  }
  EXPECT_THROW(SetField(spec, "gv", "1,x,3"), std::invalid_argument);
}

TEST(VehicleFieldsTest, TomlArraysArePerVehicle) {
  testing::TempDir dir;
  const std::string toml = dir.file("s.toml");
  std::ofstream(toml) << "n = 2\nfriction = [1.5, 2.5]\n";
  SimulationSpec spec;
  LoadSpecFile(spec, toml);
  EXPECT_EQ(spec.model.per_vehicle.friction, (std::vector<double>{1.5, 2.5}));
}

TEST(SimulateCommandTest, SampledRunHoldsTheSamplersDoubles) {
  SimulationSpec spec;
  spec.model.n = 12;
  spec.t_end = 50;
  spec.dt = 0.5;
  spec.vehicles = {12, 0, 5};
  spec.quantities = {Quantity::kVelocity, Quantity::kSpacingError, Quantity::kPosition};
  spec.scenario.spacing = 2.0;
  const commands::SampledRun run = commands::SimulateSampled(spec);
  ASSERT_FALSE(run.stopped);
  const commands::SampledTrajectories& s = run.samples;
  ASSERT_EQ(s.t.size(), 101u);
  std::size_t row = 0;
  Sampler sampler(spec.model, spec.scenario, SampleTimes(spec.t_end, spec.dt),
                  [&](const StateView& st) {
                    ASSERT_EQ(s.t[row], st.t());
                    for (std::size_t c = 0; c < 3; ++c) {
                      const std::int64_t i = spec.vehicles[c];
                      EXPECT_EQ(s.values[0][row * 3 + c], st.v(i));
                      EXPECT_EQ(s.values[1][row * 3 + c], st.e(i));
                      EXPECT_EQ(s.values[2][row * 3 + c], st.x(i));
                    }
                    ++row;
                  });
  const SimulationResult r = Simulate(spec.model, spec.scenario, spec.t_end, spec.solver, sampler);
  EXPECT_EQ(row, s.t.size());
  EXPECT_EQ(run.result.stats.steps, r.stats.steps);
  EXPECT_EQ(run.result.max_abs_spacing_error, r.max_abs_spacing_error);
}

TEST(SimulateCommandTest, StopEndsTheRunAndWritesNoFile) {
  testing::TempDir dir;
  SimulationSpec spec;
  spec.model.n = 50;
  spec.t_end = 1e5;
  spec.out = dir.file("s.csv");
  int polls = 0;
  const commands::SampledRun run = commands::SimulateSampled(spec, [&] { return ++polls > 10; });
  EXPECT_TRUE(run.stopped);
  EXPECT_LT(run.result.t_final, 1e5);
  EXPECT_EQ(run.samples.values[0].size(), run.samples.t.size() * 51);
  EXPECT_FALSE(std::filesystem::exists(spec.out));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(TransientCommandTest, StopEndsTheAnalysisWithinAStep) {
  commands::TransientRequest request;
  request.spec.model.n = 400;
  int polls = 0;
  const commands::TransientRun run = commands::RunTransient(request, [&] { return ++polls > 5; });
  EXPECT_TRUE(run.stopped);
  EXPECT_TRUE(run.points.empty());
  EXPECT_LT(polls, 10);
}

TEST(TransientCommandTest, JsonIsOneObjectOrAList) {
  commands::TransientRequest request;
  request.spec.model.n = 10;
  const commands::TransientRun one = commands::RunTransient(request);
  const nlohmann::json j = commands::ToJson(request, one);
  EXPECT_TRUE(j.is_object());
  EXPECT_EQ(j["n"], 10);
  request.n_list = "10";
  EXPECT_TRUE(commands::ToJson(request, commands::RunTransient(request)).is_array());
}

TEST(StabilityCommandTest, CapIsAnErrorOrASkip) {
  commands::StabilityRequest request;
  request.spec.model.n = 30;
  request.path_cap = 10;
  EXPECT_THROW(commands::RunStability(request, /*cap_is_error=*/true), std::invalid_argument);
  const commands::StabilityReport report = commands::RunStability(request, false);
  EXPECT_FALSE(report.path);
  EXPECT_EQ(*report.path_skipped, "n = 30 exceeds --path-cap 10");
  EXPECT_TRUE(commands::ToJson(report)["path_max_real"].is_null());
}

// Unstable poles of the dense path spectrum (reliable at this small N, rho near 1/2), the
// independent count the argument principle is checked against.
std::int64_t DenseUnstablePoles(const PlatoonParams& p) {
  std::int64_t count = 0;
  for (const std::complex<double>& e : ComputePathSpectrum(p).eigenvalues) count += e.real() >= 0;
  return count;
}

TEST(StabilityCommandTest, HeterogeneousPlatoonIsJudgedByItsPoles) {
  commands::StabilityRequest request;
  PlatoonParams& p = request.spec.model;
  p.n = 12;
  p.per_vehicle.gx.assign(12, 6.2);
  p.per_vehicle.gx[5] = 5.0;  // one vehicle with a softer position gain
  const commands::StabilityReport report = commands::RunStability(request, true);
  EXPECT_FALSE(report.conditions);
  EXPECT_THAT(report.theorem_reason, HasSubstr("per_vehicle"));
  EXPECT_FALSE(report.circular_max_real);
  EXPECT_THAT(report.circular_reason, HasSubstr("circulant"));
  ASSERT_TRUE(report.path);
  ASSERT_TRUE(report.path_verdict.stable);
  EXPECT_EQ(report.path_verdict.unstable_poles, DenseUnstablePoles(p));
  EXPECT_EQ(*report.stable, report.path->max_real < 0);
  EXPECT_TRUE(*report.stable);
  const nlohmann::json j = commands::ToJson(report);
  EXPECT_TRUE(j["conditions"].is_null());
  EXPECT_TRUE(j["margin"].is_null());
  EXPECT_THAT(j["theorem_reason"].get<std::string>(), HasSubstr("identical vehicles"));
  EXPECT_TRUE(j["circular_max_real"].is_null());
  EXPECT_EQ(j["path_unstable_poles"], 0);
  EXPECT_THAT(j["stable_basis"].get<std::string>(), HasSubstr("argument principle"));
}

TEST(StabilityCommandTest, HeterogeneousUnstablePlatoonCountsItsPoles) {
  commands::StabilityRequest request;
  PlatoonParams& p = request.spec.model;
  p.n = 10;
  // Every follower's friction below gx / gv = 0.62 (condition I of the theorem fails for each):
  // the platoon has poles in the right half plane.
  p.per_vehicle.friction.assign(10, 0.3);
  p.per_vehicle.friction[0] = 0.35;
  const commands::StabilityReport report = commands::RunStability(request, true);
  ASSERT_TRUE(report.path);
  ASSERT_TRUE(report.path_verdict.stable);
  EXPECT_FALSE(*report.path_verdict.stable);
  EXPECT_GT(report.path->max_real, 0);
  EXPECT_EQ(report.path_verdict.unstable_poles, DenseUnstablePoles(p));
  EXPECT_FALSE(*report.stable);
}

TEST(StabilityCommandTest, OrderTwoReportsTheTheoremAsNotApplying) {
  commands::StabilityRequest request;
  request.spec.model.n = 15;
  request.spec.model.order = 2;
  request.spec.model.gx = 1.0;
  request.spec.model.gv = 2.0;
  const commands::StabilityReport report = commands::RunStability(request, true);
  EXPECT_FALSE(report.conditions);
  EXPECT_THAT(report.theorem_reason, HasSubstr("order = 2"));
  ASSERT_TRUE(report.circular_max_real);  // identical vehicles: the ring's modes apply
  ASSERT_TRUE(report.path_verdict.stable);
  EXPECT_EQ(report.path_verdict.unstable_poles, DenseUnstablePoles(request.spec.model));
  EXPECT_EQ(*report.stable, *report.path_verdict.stable);
}

TEST(StabilityCommandTest, FlockProbeOfFixedArraysSaysWhyNot) {
  commands::StabilityRequest request;
  PlatoonParams& p = request.spec.model;
  p.n = 20;
  p.per_vehicle.gv.assign(20, 10.0);
  p.per_vehicle.gv[3] = 9.0;
  request.flock_n = {10, 20};
  const commands::StabilityReport report = commands::RunStability(request, true);
  EXPECT_FALSE(report.flock);
  EXPECT_THAT(report.flock_reason, HasSubstr("several sizes"));
  EXPECT_TRUE(commands::ToJson(report)["flock"].is_null());
  // With a family (here: vehicle 4 softer at every size) the probe runs.
  const auto family = [p](std::int64_t n) {
    PlatoonParams q = p;
    q.n = n;
    q.per_vehicle.gv.assign(static_cast<std::size_t>(n), 10.0);
    q.per_vehicle.gv[3] = 9.0;
    return q;
  };
  const commands::StabilityReport probed = commands::RunStability(request, true, {}, family);
  ASSERT_TRUE(probed.flock);
  EXPECT_EQ(probed.flock->n, (std::vector<std::int64_t>{10, 20}));
  EXPECT_EQ(probed.flock->max_error.size(), 2u);
}

TEST(StabilityCommandTest, FlockProbeOfASpreadDrawsEverySize) {
  commands::StabilityRequest request;
  request.spec.model.n = 20;
  request.spec.variation.spread[VehicleParam::kGx] = 0.1;
  request.spec.variation.seed = 3;
  request.flock_n = {10, 20};
  const commands::StabilityReport report = commands::RunStability(request, true);
  ASSERT_TRUE(report.flock) << report.flock_reason;
  // The member of size 20 is the platoon of the request itself: its end gap is that run's.
  PlatoonParams member = request.spec.model;
  member.n = 10;
  const PlatoonParams small = ResolveVehicles(member, request.spec.variation);
  EXPECT_EQ(small.per_vehicle.gx.size(), 10u);
  const FlockProbe direct = ProbeFlockStability(
      report.params, {10, 20}, {},
      [&](std::int64_t n) { return n == 10 ? small : report.params; });
  EXPECT_EQ(direct.max_error, report.flock->max_error);
  EXPECT_FALSE(report.conditions);
}

TEST(OptimizeCommandTest, InfeasibleIsAResult) {
  commands::OptimizeRequest request;
  request.problem.gain_max = 0.01;
  const commands::OptimizeReport report = commands::RunOptimize(request);
  EXPECT_FALSE(report.feasible());
  const nlohmann::json j = commands::ToJson(request, report);
  EXPECT_EQ(j["feasible"], false);
  EXPECT_FALSE(j["message"].get<std::string>().empty());
}

TEST(SweepCommandTest, MemoryColumnsAreTheCsvCells) {
  testing::TempDir dir;
  commands::SweepRequest request;
  request.params = {"rho_v", "n"};
  request.values = {"0.38,0.4", "10,20"};
  request.metrics = "total_abs_error,stable,status";
  const commands::SweepRun memory = commands::RunSweepRequest(request);
  request.out = dir.file("s.csv");
  const commands::SweepRun file = commands::RunSweepRequest(request);
  ASSERT_EQ(memory.columns.size(), 5u);
  ASSERT_EQ(file.columns.size(), 5u);
  for (std::size_t c = 0; c < 5; ++c) {
    EXPECT_EQ(memory.columns[c].name, file.columns[c].name);
    EXPECT_EQ(memory.columns[c].numbers, file.columns[c].numbers) << memory.columns[c].name;
    EXPECT_EQ(memory.columns[c].texts, file.columns[c].texts) << memory.columns[c].name;
  }
  EXPECT_TRUE(memory.columns[1].integer);
  EXPECT_EQ(memory.columns[4].texts, (std::vector<std::string>(4, "completed")));
  EXPECT_TRUE(commands::SweepJson(request, file.outcome)["out"].is_string());
}

TEST(FrequencyCommandTest, BodeTableIsTheCsvAndTheNormsSearchGrid) {
  testing::TempDir dir;
  commands::FrequencyRequest request;
  request.spec.model.n = 20;
  request.vehicles = "1,10,20";
  request.out = dir.file("bode.csv");
  const commands::FrequencyRun run = commands::RunFrequency(request, /*bode=*/false, {});
  const commands::BodeTable& b = run.bode;
  ASSERT_EQ(b.vehicles, (std::vector<std::int64_t>{1, 10, 20}));
  EXPECT_EQ(static_cast<std::int64_t>(b.omega.size()), run.norms.points);
  ASSERT_EQ(b.mag.size(), b.omega.size() * 3);
  for (std::size_t k = 0; k < b.mag.size(); ++k) EXPECT_EQ(b.mag[k], std::exp(b.log_mag[k]));
  std::ostringstream csv;
  commands::WriteBodeCsv(csv, b);
  EXPECT_EQ(testing::Slurp(request.out), csv.str());
  EXPECT_EQ(commands::ToJson(request, run)["out"], request.out);
}

TEST(FrequencyCommandTest, StopEndsTheGrowthAndWritesNoFile) {
  testing::TempDir dir;
  commands::FrequencyRequest request;
  request.n_list = "100,200,400,800";
  request.out = dir.file("growth.csv");
  int polls = 0;
  const commands::FrequencyRun run =
      commands::RunFrequency(request, false, {}, [&] { return ++polls > 2; });
  EXPECT_TRUE(run.stopped);
  // The stop is polled before each size and inside each size's search.
  EXPECT_LT(run.growth.points.size(), 4u);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FrequencyCommandTest, BadPlotPathIsRefusedBeforeAnyWork) {
  commands::FrequencyRequest request;
  request.plot = "bode.pdf";
  EXPECT_THAT([&] { commands::RunFrequency(request, false, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("plot = \"bode.pdf\" is invalid: must end in .png or .svg")));
}

}  // namespace
}  // namespace platoon
