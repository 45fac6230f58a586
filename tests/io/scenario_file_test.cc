// TOML scenario files (io/scenario_file.h): the registry's fields, the [vehicles] table of
// per-vehicle arrays, [[disturbance]] tables and the messages of bad files.

#include "platoon/io/scenario_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "platoon/simulation/simulation_spec.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(SimulationSpecTest, LoadsTomlScenarioFile) {
  testing::TempDir dir;
  const std::string path = dir.file("s.toml");
  std::ofstream(path) << "n = 40\nrho-v = 0.37\ntopology = \"path\"\nscenario = \"profile\"\n"
                         "profile = [[0, 1], [10, 0.5]]\nvehicles = [1, 40]\n"
                         "quantities = [\"e\", \"v\"]\nt_end = 50.5\n";
  SimulationSpec spec;
  LoadSpecFile(spec, path);
  EXPECT_EQ(spec.model.n, 40);
  EXPECT_EQ(spec.model.rho_v, 0.37);
  EXPECT_EQ(spec.scenario.kind, ScenarioKind::kProfile);
  ASSERT_EQ(spec.scenario.profile.size(), 2u);
  EXPECT_EQ(spec.scenario.profile[1].v, 0.5);
  EXPECT_EQ(spec.vehicles, (std::vector<std::int64_t>{1, 40}));
  EXPECT_EQ(spec.t_end, 50.5);
  EXPECT_NO_THROW(spec.Validate());
}

TEST(SimulationSpecTest, TomlErrorsAreClear) {
  testing::TempDir dir;
  const std::string unknown = dir.file("u.toml");
  std::ofstream(unknown) << "n = 40\nspeed = 3\n";
  EXPECT_THAT(ErrorOf([&] {
                SimulationSpec s;
                LoadSpecFile(s, unknown);
              }),
              HasSubstr("unknown key \"speed\""));
  const std::string bad_value = dir.file("b.toml");
  std::ofstream(bad_value) << "rho_x = 2.0\n";
  EXPECT_EQ(ErrorOf([&] {
              SimulationSpec s;
              LoadSpecFile(s, bad_value);
              s.Validate();
            }),
            "rho_x = 2 is invalid: must be in [0, 1]");
  const std::string syntax = dir.file("x.toml");
  std::ofstream(syntax) << "n = = 3\n";
  EXPECT_THAT(ErrorOf([&] {
                SimulationSpec s;
                LoadSpecFile(s, syntax);
              }),
              HasSubstr("at line 1"));
  EXPECT_THAT(ErrorOf([&] {
                SimulationSpec s;
                LoadSpecFile(s, dir.file("missing.toml"));
              }),
              HasSubstr("cannot be read"));
}

// Issue 28: a scenario written on Windows (a UTF-8 BOM, CRLF line ends) is read as any other;
// a control character in an unknown key is shown escaped, not printed.
TEST(SimulationSpecTest, TomlWithABomAndCrlfIsReadAndKeysAreShownEscaped) {
  SimulationSpec s;
  LoadSpecText(s, "\xef\xbb\xbfn = 4\r\ngx = 7\r\n", "w.toml");
  EXPECT_EQ(s.model.n, 4);
  EXPECT_EQ(s.model.gx, 7.0);
  EXPECT_THAT(ErrorOf([] {
                SimulationSpec t;
                LoadSpecText(t, "\"sp\\u001beed\" = 3\n", "k.toml");
              }),
              HasSubstr("unknown key \"sp\\x1beed\""));
}

TEST(VehicleSpecTest, TomlTakesAVehiclesTableAndAFileBesideIt) {
  testing::TempDir dir;
  std::ofstream(dir.file("cars.csv")) << "vehicle,friction\n1,1.5\n";
  std::ofstream(dir.file("run.toml")) << "n = 3\nvehicle_params = \"cars.csv\"\nseed = 4\n"
                                         "spread = \"rho_v=0.1\"\nvehicles = [1, 3]\n";
  SimulationSpec spec;
  LoadSpecFile(spec, dir.file("run.toml"));
  EXPECT_EQ(spec.variation.table.source, dir.file("cars.csv"));  // beside the TOML file
  EXPECT_EQ(spec.vehicles, (std::vector<std::int64_t>{1, 3}));
  EXPECT_EQ(spec.ResolvedModel().per_vehicle.friction, (std::vector<double>{1.5, 2.0, 2.0}));
  EXPECT_EQ(spec.ResolvedModel().per_vehicle.rho_v.size(), 3u);

  std::ofstream(dir.file("table.toml")) << "n = 2\n[vehicles]\ngx = [6.0, 6.5]\nrho-v = [0.3, 1]\n";
  SimulationSpec t;
  LoadSpecFile(t, dir.file("table.toml"));
  EXPECT_EQ(t.model.per_vehicle.gx, (std::vector<double>{6.0, 6.5}));
  EXPECT_EQ(t.model.per_vehicle.rho_v, (std::vector<double>{0.3, 1.0}));
  t.Validate();
  std::ofstream(dir.file("one.toml")) << "n = 1\n[vehicles]\ngv = [9.0]\n";
  SimulationSpec one;
  LoadSpecFile(one, dir.file("one.toml"));
  EXPECT_EQ(one.model.per_vehicle.gv, (std::vector<double>{9.0}));  // an array even for N = 1
  EXPECT_EQ(one.model.gv, 10.0);

  std::ofstream(dir.file("bad.toml")) << "n = 2\n[vehicles]\nmass = [1, 2]\n";
  SimulationSpec bad;
  EXPECT_NE(ErrorOf([&] {
              LoadSpecFile(bad, dir.file("bad.toml"));
            }).find("unknown key \"vehicles.mass\""),
            std::string::npos);
  std::ofstream(dir.file("short.toml")) << "n = 3\n[vehicles]\ngx = [6.0, 6.5]\n";
  SimulationSpec short_spec;
  LoadSpecFile(short_spec, dir.file("short.toml"));
  EXPECT_EQ(ErrorOf([&] { short_spec.Validate(); }),
            "gx = [2 values] is invalid: must hold one value per follower, n = 3");
}

TEST(DisturbanceTest, TomlArrayOfTables) {
  testing::TempDir dir;
  const std::string path = dir.file("d.toml");
  {
    std::ofstream f(path);
    f << "n = 30\n[[disturbance]]\nkind = \"step\"\nvehicle = 10\namplitude = 0.5\nt0 = 20\n"
         "[[disturbance]]\nkind = \"sine\"\nvehicle = 2\namplitude = 1\nt0 = 0\nomega = 0.25\n";
  }
  SimulationSpec spec;
  LoadSpecFile(spec, path);
  EXPECT_EQ(GetField(spec, "disturbance"), "step:10:0.5:20;sine:2:1:0:0.25");
  {
    std::ofstream f(path);
    f << "[[disturbance]]\nkind = \"pulse\"\nvehicle = 1\namplitude = 1\nt0 = 0\n";
  }
  EXPECT_THROW(LoadSpecFile(spec, path), std::invalid_argument);  // no duration
  {
    std::ofstream f(path);
    f << "[[disturbance]]\nkind = \"step\"\nvehicle = 1\namplitude = 1\nt0 = 0\nspeed = 2\n";
  }
  try {
    LoadSpecFile(spec, path);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disturbance[0] = \"speed\" is invalid: unknown key"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace platoon
