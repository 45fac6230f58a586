#include "platoon/simulation/simulation_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <vector>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

std::string SetAndValidate(const std::string& key, const std::string& value) {
  return ErrorOf([&] {
    SimulationSpec spec;
    SetField(spec, key, value);
    spec.Validate();
  });
}

TEST(SimulationSpecTest, DefaultsAreThePapersOptimizedPlatoon) {
  const SimulationSpec spec;
  EXPECT_EQ(spec.model.n, 250);
  EXPECT_EQ(spec.model.friction, 2.0);
  EXPECT_EQ(spec.model.gx, 6.2);
  EXPECT_EQ(spec.model.gv, 10.0);
  EXPECT_EQ(spec.model.rho_x, 0.5);
  EXPECT_EQ(spec.model.rho_v, 0.4);
  EXPECT_EQ(spec.model.topology, Topology::kPath);
  EXPECT_EQ(spec.model.order, 3);
  EXPECT_EQ(spec.solver.rtol, 1e-8);
  EXPECT_EQ(spec.solver.atol, 1e-8);
  EXPECT_NO_THROW(spec.Validate());
}

TEST(SimulationSpecTest, BadInputNamesFieldValueAndRule) {
  EXPECT_EQ(SetAndValidate("n", "0"), "n = 0 is invalid: must be >= 1");
  EXPECT_EQ(SetAndValidate("n", "-3"), "n = -3 is invalid: must be >= 1");
  EXPECT_EQ(SetAndValidate("n", "2.5"), "n = \"2.5\" is invalid: must be an integer");
  EXPECT_EQ(SetAndValidate("gx", "nan"), "gx = nan is invalid: must be a finite number");
  EXPECT_EQ(SetAndValidate("friction", "inf"),
            "friction = inf is invalid: must be a finite number");
  EXPECT_EQ(SetAndValidate("rho_x", "1.5"), "rho_x = 1.5 is invalid: must be in [0, 1]");
  EXPECT_EQ(SetAndValidate("rho-v", "-0.1"), "rho_v = -0.1 is invalid: must be in [0, 1]");
  EXPECT_EQ(SetAndValidate("t_end", "0"), "t_end = 0 is invalid: must be > 0");
  EXPECT_EQ(SetAndValidate("t_end", "-5"), "t_end = -5 is invalid: must be > 0");
  EXPECT_EQ(SetAndValidate("dt", "0"), "dt = 0 is invalid: must be > 0");
  EXPECT_EQ(SetAndValidate("rtol", "0"), "rtol = 0 is invalid: must be > 0");
  EXPECT_EQ(SetAndValidate("atol", "-1e-9"), "atol = -1e-09 is invalid: must be > 0");
  EXPECT_EQ(SetAndValidate("order", "4"), "order = 4 is invalid: must be 2 or 3");
  EXPECT_EQ(SetAndValidate("topology", "star"),
            "topology = \"star\" is invalid: must be \"path\" or \"circular\"");
  EXPECT_EQ(SetAndValidate("vehicles", "1,251"),
            "vehicles = 251 is invalid: must be vehicle indices in [0, n] = [0, 250]");
  EXPECT_EQ(SetAndValidate("quantities", "e,q"),
            "quantities = \"q\" is invalid: must be a comma-separated list of e, x, v, g, a");
  EXPECT_EQ(SetAndValidate("gv", "ten"), "gv = \"ten\" is invalid: must be a number");
  EXPECT_THAT(SetAndValidate("colour", "red"), HasSubstr("unknown key \"colour\""));
}

TEST(SimulationSpecTest, ScenarioRulesAreChecked) {
  EXPECT_EQ(ErrorOf([] {
              SimulationSpec s;
              SetField(s, "scenario", "initial");
              SetField(s, "vehicle", "300");
              s.Validate();
            }),
            "vehicle = 300 is invalid: must be a vehicle index in [0, n] = [0, 250]");
  EXPECT_EQ(ErrorOf([] {
              SimulationSpec s;
              SetField(s, "scenario", "profile");
              s.Validate();
            }),
            "profile = [] is invalid: must hold at least one (t, v) point");
  EXPECT_EQ(ErrorOf([] {
              SimulationSpec s;
              SetField(s, "scenario", "profile");
              SetField(s, "profile", "0:1,5:2,5:0");
              s.Validate();
            }),
            "profile[2].t = 5 is invalid: times must increase strictly (previous 5)");
  EXPECT_EQ(ErrorOf([] {
              SimulationSpec s;
              SetField(s, "profile", "0:1,5");
            }),
            "profile = \"5\" is invalid: each point must be t:v");
  EXPECT_EQ(ErrorOf([] {
              SimulationSpec s;
              SetField(s, "scenario", "profile");
              SetField(s, "profile", "0:1");
              SetField(s, "topology", "circular");
              s.Validate();
            }),
            "scenario = \"profile\" is invalid: needs topology \"path\" (a circular platoon has "
            "no driven leader)");
}

TEST(SimulationSpecTest, FieldsRoundTripThroughText) {
  SimulationSpec spec;
  SetField(spec, "profile", "0:1, 10:0.5,20:0");
  SetField(spec, "vehicles", "1,5,250");
  SetField(spec, "quantities", "v,e");
  SetField(spec, "rho_v", "0.37");
  EXPECT_EQ(GetField(spec, "profile"), "0:1,10:0.5,20:0");
  EXPECT_EQ(GetField(spec, "vehicles"), "1,5,250");
  EXPECT_EQ(GetField(spec, "quantities"), "v,e");
  EXPECT_EQ(GetField(spec, "rho_v"), "0.37");
  EXPECT_EQ(spec.model.rho_v, 0.37);
  for (const FieldInfo& f : SimulationFields()) {
    SimulationSpec copy = spec;
    const std::string text = GetField(spec, f.name);
    if (f.name == "out" || f.name == "profile") continue;
    SetField(copy, f.name, text);
    EXPECT_EQ(GetField(copy, f.name), text) << f.name;
  }
}

TEST(SimulationSpecTest, SetVehicleOverridesOneFollowerAndLaterItemsWin) {
  SimulationSpec spec;
  SetField(spec, "n", "5");
  AddField(spec, "set_vehicle", "3:gx=8,tau=0.2");
  AddField(spec, "set_vehicle", "3:gx=9;5:rho_v=0.3");
  spec.Validate();
  const PlatoonParams p = spec.ResolvedModel();
  EXPECT_EQ(p.per_vehicle.gx, (std::vector<double>{6.2, 6.2, 9.0, 6.2, 6.2}));
  ASSERT_EQ(p.per_vehicle.tau.size(), 5u);
  EXPECT_EQ(p.per_vehicle.tau[2], 0.2);
  EXPECT_EQ(p.per_vehicle.tau[0], spec.model.tau);
  EXPECT_EQ(p.per_vehicle.rho_v, (std::vector<double>{0.4, 0.4, 0.4, 0.4, 0.3}));
  EXPECT_TRUE(p.per_vehicle.friction.empty());
  EXPECT_EQ(GetField(spec, "set_vehicle"), "3:gx=8,tau=0.2;3:gx=9;5:rho_v=0.3");
  // A TOML array arrives as a comma list: the same items.
  SimulationSpec toml;
  SetField(toml, "n", "5");
  SetField(toml, "set_vehicle", "3:gx=8,tau=0.2,3:gx=9,5:rho_v=0.3");
  EXPECT_EQ(GetField(toml, "set_vehicle"), GetField(spec, "set_vehicle"));
  // Set replaces the items; "" clears them.
  SetField(toml, "set_vehicle", "");
  EXPECT_TRUE(toml.variation.table.empty());
}

TEST(SimulationSpecTest, SetVehicleComesAfterTheVehicleParamsFileInAnyOrder) {
  testing::TempDir dir;
  std::ofstream(dir.file("cars.csv")) << "vehicle,gx,gv\n2,7,11\n3,7.5,\n";
  for (const bool file_first : {true, false}) {
    SimulationSpec spec;
    SetField(spec, "n", "4");
    if (file_first) SetField(spec, "vehicle_params", dir.file("cars.csv"));
    AddField(spec, "set_vehicle", "2:gx=8");
    if (!file_first) SetField(spec, "vehicle_params", dir.file("cars.csv"));
    const PlatoonParams p = spec.ResolvedModel();
    EXPECT_EQ(p.per_vehicle.gx, (std::vector<double>{6.2, 8.0, 7.5, 6.2})) << file_first;
    EXPECT_EQ(p.per_vehicle.gv, (std::vector<double>{10.0, 11.0, 10.0, 10.0})) << file_first;
    EXPECT_EQ(GetField(spec, "vehicle_params"), dir.file("cars.csv"));
    EXPECT_EQ(GetField(spec, "set_vehicle"), "2:gx=8");
  }
}

TEST(SimulationSpecTest, SetVehicleIsDrawnAroundBySpread) {
  SimulationSpec spec;
  SetField(spec, "n", "3");
  AddField(spec, "set_vehicle", "2:gx=100");
  SetField(spec, "spread", "gx=0.1");
  const PlatoonParams p = spec.ResolvedModel();
  ASSERT_EQ(p.per_vehicle.gx.size(), 3u);
  EXPECT_GE(p.per_vehicle.gx[1], 90.0);
  EXPECT_LE(p.per_vehicle.gx[1], 110.0);
  EXPECT_LE(p.per_vehicle.gx[0], 6.2 * 1.1);
}

TEST(SimulationSpecTest, SetVehicleRejectsBadItemsNamingTheItem) {
  const auto error = [](const std::string& item) {
    return ErrorOf([&] {
      SimulationSpec spec;
      SetField(spec, "n", "5");
      AddField(spec, "set_vehicle", item);
      spec.Validate();
    });
  };
  EXPECT_EQ(error("gx=8"),
            "set_vehicle = \"gx=8\" is invalid: must be I:name=value[,name=value...]");
  EXPECT_EQ(error("3:"), "set_vehicle = \"3:\" is invalid: must be I:name=value[,name=value...]");
  EXPECT_EQ(error("0:gx=8"),
            "set_vehicle = \"0:gx=8\" is invalid: the vehicle I must be an integer >= 1");
  EXPECT_EQ(error("x:gx=8"),
            "set_vehicle = \"x:gx=8\" is invalid: the vehicle I must be an integer >= 1");
  EXPECT_EQ(error("3:mass=8"),
            "set_vehicle = \"3:mass=8\" is invalid: unknown parameter \"mass\": the names are "
            "friction, gx, gv, rho_x, rho_v, tau");
  EXPECT_EQ(error("3:gx=fast"),
            "set_vehicle = \"3:gx=fast\" is invalid: the value of gx must be a finite number");
  EXPECT_EQ(error("3:gx=inf"),
            "set_vehicle = \"3:gx=inf\" is invalid: the value of gx must be a finite number");
  EXPECT_EQ(error("3:rho_v=1.5"),
            "set_vehicle = \"3:rho_v=1.5\" is invalid: rho_v must be in [0, 1]");
  EXPECT_EQ(error("3:tau=0"), "set_vehicle = \"3:tau=0\" is invalid: tau must be > 0");
  EXPECT_EQ(error("3:gx=1,gx=2"), "set_vehicle = \"3:gx=1,gx=2\" is invalid: names gx twice");
  EXPECT_EQ(error("6:gx=8"),
            "set_vehicle = \"6:gx=8\" is invalid: the vehicle must be a follower 1..N = 1..5");
}

}  // namespace
}  // namespace platoon
