#include "platoon/simulation/simulation_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
            "quantities = \"q\" is invalid: must be a comma-separated list of e, x, v");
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

}  // namespace
}  // namespace platoon
