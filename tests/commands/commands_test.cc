// The commands as library calls: option tables, sampled runs, stopping, per-vehicle fields.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "platoon/commands/optimize.h"
#include "platoon/commands/simulate.h"
#include "platoon/commands/stability.h"
#include "platoon/commands/sweep.h"
#include "platoon/commands/transient.h"
#include "platoon/commands/waves.h"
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

}  // namespace
}  // namespace platoon
