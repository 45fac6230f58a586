// The per-vehicle options end to end: --vehicle-params, --spread/--seed, --leader-coupling, the
// parameters as used in --json, and the Monte Carlo sweep's statistics.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

TEST(VehiclesCliTest, BadVehicleFilesExitTwoNamingTheFieldAndWriteNothing) {
  TempDir dir;
  const struct {
    std::string name, text, expected;
  } cases[] = {
      {"zero.csv", "vehicle,gx\n0,6\n", "column vehicle) = \"0\" is invalid"},
      {"beyond.csv", "vehicle,gx\n11,6\n",
       "line 2) = 11 is invalid: must be a follower 1..N = 1..10"},
      {"column.csv", "vehicle,mass\n1,6\n", "= \"mass\" is invalid: unknown column"},
      {"twice.csv", "vehicle,gv\n2,6\n2,7\n", "vehicle 2 is listed twice"},
      {"word.csv", "vehicle,friction\n1,fast\n",
       "column friction) = \"fast\" is invalid: must be a number"},
      {"rho.csv", "vehicle,rho_v\n1,-0.2\n", "column rho_v) = -0.2 is invalid: must be in [0, 1]"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir.file(c.name)) << c.text;
    for (const char* command : {"simulate", "transient"}) {
      const auto run = RunCli({command, "--n", "10", "--vehicle-params", dir.file(c.name), "--out",
                               dir.file("out.csv")});
      EXPECT_EQ(run.exit_code, 2) << command << " " << c.name << ": " << run.err;
      EXPECT_THAT(run.err, HasSubstr("vehicle_params (" + dir.file(c.name))) << c.name;
      EXPECT_THAT(run.err, HasSubstr(c.expected)) << c.name;
      EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
      EXPECT_FALSE(std::filesystem::exists(dir.file("out.csv"))) << c.name;
    }
  }
  for (const std::string& path : {dir.file("missing.csv"), dir.path().string()}) {
    const auto run = RunCli({"simulate", "--vehicle-params", path, "--out", dir.file("out.csv")});
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_THAT(run.err, HasSubstr("vehicle_params = \"" + path + "\" is invalid"));
    EXPECT_FALSE(std::filesystem::exists(dir.file("out.csv")));
  }
  const auto spread = RunCli({"simulate", "--spread", "gx=1.5", "--out", dir.file("out.csv")});
  EXPECT_EQ(spread.exit_code, 2);
  EXPECT_THAT(spread.err,
              HasSubstr("spread = gx=1.5 is invalid: the relative spread s must be in [0, 1)"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.csv")));
}

TEST(VehiclesCliTest, JsonHoldsTheVehiclesAsUsed) {
  TempDir dir;
  std::ofstream(dir.file("cars.csv")) << "vehicle,gx\n2,7\n";
  const auto run = RunCli({"simulate", "--vehicle-params", dir.file("cars.csv"), "--n", "4",
                           "--spread", "gv=0.1", "--seed", "3", "--leader-coupling", "0.2",
                           "--t-end", "10", "--json", "--out", dir.file("s.csv")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto p = nlohmann::json::parse(run.out)["parameters"];
  EXPECT_EQ(p["vehicle_params"], dir.file("cars.csv"));
  EXPECT_EQ(p["spread"], nlohmann::json({{"gv", 0.1}}));
  EXPECT_EQ(p["seed"], 3);
  EXPECT_EQ(p["leader_coupling"], 0.2);
  EXPECT_EQ(p["per_vehicle"]["gx"], nlohmann::json({6.2, 7.0, 6.2, 6.2}));
  ASSERT_EQ(p["per_vehicle"]["gv"].size(), 4u);
  for (const auto& gv : p["per_vehicle"]["gv"]) {
    EXPECT_GE(gv.get<double>(), 9.0);
    EXPECT_LE(gv.get<double>(), 11.0);
  }
  // The same options give the same draw.
  const auto again = RunCli({"simulate", "--vehicle-params", dir.file("cars.csv"), "--n", "4",
                             "--spread", "gv=0.1", "--seed", "3", "--leader-coupling", "0.2",
                             "--t-end", "10", "--json", "--out", dir.file("s2.csv")});
  EXPECT_EQ(nlohmann::json::parse(again.out)["parameters"]["per_vehicle"], p["per_vehicle"]);
  EXPECT_EQ(testing::Slurp(dir.file("s.csv")), testing::Slurp(dir.file("s2.csv")));
}

TEST(VehiclesCliTest, ExampleScenarioReadsTheFileBesideIt) {
  TempDir dir;
  const auto run =
      RunCli({"simulate", std::string(PLATOON_SOURCE_DIR) + "/examples/mixed_platoon.toml",
              "--json", "--out", dir.file("m.csv")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto p = nlohmann::json::parse(run.out)["parameters"];
  EXPECT_EQ(p["per_vehicle"]["friction"], nlohmann::json({2.0, 2.0, 1.2, 2.0, 2.0, 1.2, 2.0, 2.0}));
  EXPECT_EQ(p["per_vehicle"]["gx"], nlohmann::json({6.2, 6.2, 5.0, 6.2, 6.2, 5.0, 6.2, 6.2}));
  EXPECT_EQ(p["per_vehicle"]["rho_v"].size(), 8u);
  EXPECT_EQ(p["spread"], nlohmann::json({{"rho_v", 0.05}}));
}

// More than 1000 followers: the values go to <out>.vehicles.csv, which is a --vehicle-params
// file that repeats the run.
TEST(VehiclesCliTest, LargePlatoonsWriteTheirVehiclesBesideTheOutput) {
  TempDir dir;
  const auto first = RunCli({"simulate", "--n", "1001", "--spread", "gx=0.05,rho_v=0.05", "--seed",
                             "8", "--t-end", "2", "--json", "--out", dir.file("a.csv")});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto p = nlohmann::json::parse(first.out)["parameters"];
  EXPECT_FALSE(p.contains("per_vehicle"));
  ASSERT_EQ(p["per_vehicle_csv"], dir.file("a.csv.vehicles.csv"));
  const testing::Csv vehicles = testing::ReadCsv(dir.file("a.csv.vehicles.csv"));
  EXPECT_EQ(vehicles.header, (std::vector<std::string>{"vehicle", "gx", "rho_v"}));
  EXPECT_EQ(vehicles.rows.size(), 1001u);
  const auto repeat =
      RunCli({"simulate", "--n", "1001", "--vehicle-params", dir.file("a.csv.vehicles.csv"),
              "--t-end", "2", "--json", "--out", dir.file("b.csv")});
  ASSERT_EQ(repeat.exit_code, 0) << repeat.err;
  EXPECT_EQ(testing::Slurp(dir.file("a.csv")), testing::Slurp(dir.file("b.csv")));
  EXPECT_EQ(testing::Slurp(dir.file("a.csv.vehicles.csv")),
            testing::Slurp(dir.file("b.csv.vehicles.csv")));
}

TEST(VehiclesCliTest, TransientOfDifferentVehiclesMeasuresAndSaysWhyNoPrediction) {
  const auto run =
      RunCli({"transient", "--n", "20", "--spread", "gx=0.1,gv=0.1", "--seed", "2", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_TRUE(j["predicted"].is_null());
  EXPECT_TRUE(j["relative_errors"].is_null());
  EXPECT_THAT(j["prediction_reason"].get<std::string>(), HasSubstr("identical vehicles"));
  EXPECT_GT(j["measured"]["total_abs_error"].get<double>(), 0.0);
  EXPECT_TRUE(j["measured"]["half_period"].is_number());
  EXPECT_EQ(j["parameters"]["per_vehicle"]["gx"].size(), 20u);
  const auto text = RunCli({"transient", "--n", "20", "--spread", "gx=0.1", "--seed", "2"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("predictions not applicable"));

  const auto uniform = RunCli({"transient", "--n", "20", "--json"});
  const auto coupled = RunCli({"transient", "--n", "20", "--leader-coupling", "0.3", "--json"});
  ASSERT_EQ(coupled.exit_code, 0) << coupled.err;
  const auto c = nlohmann::json::parse(coupled.out);
  EXPECT_EQ(c["parameters"]["leader_coupling"], 0.3);
  EXPECT_TRUE(c["predicted"].is_null());
  EXPECT_THAT(c["prediction_reason"].get<std::string>(), HasSubstr("leader_coupling"));
  EXPECT_NE(c["measured"]["total_abs_error"],
            nlohmann::json::parse(uniform.out)["measured"]["total_abs_error"]);
  const auto ring = RunCli({"simulate", "--topology", "circular", "--leader-coupling", "0.3"});
  EXPECT_EQ(ring.exit_code, 2);
  EXPECT_THAT(ring.err, HasSubstr("leader_coupling = 0.3 is invalid: needs topology \"path\""));
}

// The p-quantile of the sorted values by linear interpolation between order statistics.
double Quantile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1) * p;
  const auto k = static_cast<std::size_t>(std::floor(h));
  return k + 1 < sorted.size() ? sorted[k] + (h - k) * (sorted[k + 1] - sorted[k]) : sorted[k];
}

TEST(VehiclesCliTest, MonteCarloSweepReportsTheDistributionOfEveryMetric) {
  TempDir dir;
  const auto run =
      RunCli({"sweep", "--param", "seed", "--values", "1:12:12", "--spread", "gx=0.1,gv=0.1", "--n",
              "15", "--metrics", "total_abs_error,half_period,first_amplitude,stable", "--threads",
              "2", "--out", dir.file("mc.csv"), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  const testing::Csv csv = testing::ReadCsv(dir.file("mc.csv"));
  ASSERT_EQ(csv.header[0], "seed");
  ASSERT_EQ(csv.rows.size(), 12u);
  EXPECT_EQ(csv.rows[11][0], 12.0);
  for (std::size_t c = 1; c < 4; ++c) {
    std::vector<double> x;
    for (const auto& row : csv.rows) x.push_back(row[c]);
    std::sort(x.begin(), x.end());
    const auto& s = j["statistics"][csv.header[c]];
    EXPECT_EQ(s["count"], 12) << csv.header[c];
    EXPECT_EQ(s["min"].get<double>(), x.front()) << csv.header[c];
    EXPECT_EQ(s["max"].get<double>(), x.back()) << csv.header[c];
    EXPECT_DOUBLE_EQ(s["median"].get<double>(), 0.5 * (x[5] + x[6])) << csv.header[c];
    EXPECT_DOUBLE_EQ(s["p95"].get<double>(), Quantile(x, 0.95)) << csv.header[c];
    EXPECT_LT(x.front(), x.back()) << csv.header[c];  // the draws differ
  }
  EXPECT_FALSE(j["statistics"].contains("stable"));  // a flag, not a number
  EXPECT_THAT(j["not_applicable"]["stable"].get<std::string>(), HasSubstr("identical vehicles"));

  const auto no_spread =
      RunCli({"sweep", "--param", "seed", "--values", "1:3:3", "--out", dir.file("none.csv")});
  EXPECT_EQ(no_spread.exit_code, 2);
  EXPECT_THAT(no_spread.err, HasSubstr("a swept seed needs a spread"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.csv")));
}

TEST(VehiclesCliTest, SetVehicleOverridesFollowersOverTheFile) {
  TempDir dir;
  std::ofstream(dir.file("cars.csv")) << "vehicle,gx\n2,7\n";
  const auto run = RunCli({"simulate", "--n", "4", "--set-vehicle", "2:gx=8,rho_v=0.3",
                           "--set-vehicle", "4:tau=0.2", "--vehicle-params", dir.file("cars.csv"),
                           "--t-end", "10", "--json", "--out", dir.file("s.csv")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto p = nlohmann::json::parse(run.out)["parameters"];
  EXPECT_EQ(p["vehicle_params"], dir.file("cars.csv"));
  EXPECT_EQ(p["per_vehicle"]["gx"], nlohmann::json({6.2, 8.0, 6.2, 6.2}));
  EXPECT_EQ(p["per_vehicle"]["rho_v"], nlohmann::json({0.4, 0.3, 0.4, 0.4}));
  EXPECT_EQ(p["per_vehicle"]["tau"][3], 0.2);
  const auto bad =
      RunCli({"simulate", "--n", "4", "--set-vehicle", "5:gx=8", "--out", dir.file("bad.csv")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("set_vehicle = \"5:gx=8\" is invalid: the vehicle must be a "
                                 "follower 1..N = 1..4"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.csv")));
}

}  // namespace
}  // namespace platoon
