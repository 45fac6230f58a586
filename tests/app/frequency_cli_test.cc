// End-to-end tests of `platoon frequency`.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "platoon/analysis/frequency.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::JsonKeys;
using testing::RunCli;
using testing::TempDir;

TEST(FrequencyCliTest, JsonHasTheDocumentedKeysAndTheLibrarysNumbers) {
  const auto run = RunCli({"frequency", "--n", "40", "--vehicles", "10,40", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(JsonKeys(j),
            (std::set<std::string>{"n", "input", "output", "stable", "stability_method",
                                   "unstable_poles", "hinf_norm", "peak_frequency", "per_vehicle",
                                   "omega_min", "omega_max", "points", "out", "plot"}));
  EXPECT_TRUE(j["stable"].get<bool>());
  ASSERT_EQ(j["per_vehicle"].size(), 2u);
  EXPECT_EQ(JsonKeys(j["per_vehicle"][0]),
            (std::set<std::string>{"vehicle", "hinf_norm", "log_hinf_norm", "peak_frequency"}));
  EXPECT_EQ(j["per_vehicle"][1]["vehicle"].get<int>(), 40);
  PlatoonParams p;
  p.n = 40;
  const HinfResult r = ComputeHinf(p, {}, FrequencyOutput::kPosition, {10, 40});
  EXPECT_EQ(j["hinf_norm"].get<double>(), *r.per_vehicle[1].hinf_norm);
  EXPECT_EQ(j["peak_frequency"].get<double>(), r.per_vehicle[1].peak_frequency);
  EXPECT_EQ(j["per_vehicle"][0]["hinf_norm"].get<double>(), *r.per_vehicle[0].hinf_norm);
}

TEST(FrequencyCliTest, GapOutputReportsLocalStringStability) {
  const auto run = RunCli({"frequency", "--n", "20", "--output", "gap", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  ASSERT_TRUE(j.contains("local_string_stable"));
  EXPECT_EQ(JsonKeys(j["local_string_stable"]),
            (std::set<std::string>{"stable", "worst_vehicle", "worst_value", "worst_frequency"}));
  EXPECT_TRUE(j["local_string_stable"]["stable"].is_boolean());
  const auto text = RunCli({"frequency", "--n", "20", "--output", "gap"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("local string stability:"));
}

TEST(FrequencyCliTest, UnstablePlatoonHasNullNormWithReason) {
  const auto run = RunCli({"frequency", "--n", "30", "--friction", "0.6", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_FALSE(j["stable"].get<bool>());
  EXPECT_TRUE(j["hinf_norm"].is_null());
  EXPECT_THAT(j["reason"].get<std::string>(), HasSubstr("right half plane"));
}

TEST(FrequencyCliTest, NListGivesPointsAndGrowth) {
  const auto run =
      RunCli({"frequency", "--rho-x", "0.5", "--rho-v", "0.5", "--n-list", "50,100,200", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(JsonKeys(j), (std::set<std::string>{"points", "growth"}));
  ASSERT_EQ(j["points"].size(), 3u);
  EXPECT_EQ(j["points"][2]["n"].get<int>(), 200);
  EXPECT_TRUE(j["points"][2]["hinf_norm"].is_number());
  EXPECT_EQ(JsonKeys(j["growth"]), (std::set<std::string>{"class", "exponent", "rate"}));
  EXPECT_EQ(j["growth"]["class"].get<std::string>(), "polynomial");
  EXPECT_NEAR(j["growth"]["exponent"].get<double>(), 1.0, 0.1);
  const auto range = RunCli({"frequency", "--n-list", "20:60:3", "--json"});
  ASSERT_EQ(range.exit_code, 0) << range.err;
  EXPECT_EQ(nlohmann::json::parse(range.out)["points"].size(), 3u);
}

TEST(FrequencyCliTest, CsvHasMagnitudeAndPhasePerVehicle) {
  const TempDir dir;
  const std::string out = dir.file("bode.csv");
  const auto run = RunCli(
      {"frequency", "--n", "10", "--vehicles", "1,10", "--omega", "0.01:10:50", "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const testing::Csv csv = testing::ReadCsv(out);
  EXPECT_EQ(csv.header,
            (std::vector<std::string>{"omega", "mag_1", "phase_1", "mag_10", "phase_10"}));
  ASSERT_EQ(csv.rows.size(), 50u);
  EXPECT_DOUBLE_EQ(csv.rows.front()[0], 0.01);
  EXPECT_DOUBLE_EQ(csv.rows.back()[0], 10.0);
  PlatoonParams p;
  p.n = 10;
  const TransferFunction tf(p, {}, FrequencyOutput::kPosition);
  for (const auto& row : csv.rows) {
    const std::complex<double> g = tf.Evaluate({0.0, row[0]}, 10);
    EXPECT_NEAR(row[3], std::abs(g), 1e-12 * std::abs(g));
    EXPECT_NEAR(row[4], std::arg(g) * 180.0 / std::numbers::pi, 1e-9);
    EXPECT_LE(std::abs(row[4]), 180.0);
  }
}

TEST(FrequencyCliTest, BodePlotIsWritten) {
  const TempDir dir;
  for (const char* name : {"bode.png", "bode.svg"}) {
    const std::string plot = dir.file(name);
    const auto run = RunCli({"frequency", "--n", "10", "--vehicles", "all", "--plot", plot});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_TRUE(std::filesystem::exists(plot));
    EXPECT_GT(std::filesystem::file_size(plot), 1000u);
  }
  // Nothing but the two images is left behind.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            2);
}

TEST(FrequencyCliTest, RingGapAndError) {
  const auto run = RunCli({"frequency", "--topology", "circular", "--n", "30", "--input",
                           "disturbance:0", "--output", "error", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["stability_method"].get<std::string>(), "circular modes");
  EXPECT_TRUE(j["hinf_norm"].is_number());
  const auto position = RunCli(
      {"frequency", "--topology", "circular", "--n", "30", "--input", "disturbance:0", "--json"});
  ASSERT_EQ(position.exit_code, 0) << position.err;
  EXPECT_THAT(nlohmann::json::parse(position.out)["reason"].get<std::string>(),
              HasSubstr("mean motion"));
}

TEST(FrequencyCliTest, BadInputExitsTwoNamingFieldValueAndRuleWithoutOutput) {
  const TempDir dir;
  const std::string out = dir.file("bode.csv");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--input", "follower"}, "input = \"follower\" is invalid"},
      {{"--output", "speed"}, "output = \"speed\" is invalid"},
      {{"--input", "disturbance:0"}, "input = \"disturbance:0\" is invalid"},
      {{"--input", "disturbance:11"}, "input = \"disturbance:11\" is invalid"},
      {{"--omega", "0:10:100"}, "omega = \"0:10:100\" is invalid"},
      {{"--omega", "-1:10:100"}, "omega = \"-1:10:100\" is invalid"},
      {{"--omega", "10:1:100"}, "LO must be < HI"},
      {{"--omega", "1:1:100"}, "LO must be < HI"},
      {{"--omega", "0.1:10:1"}, "COUNT"},
      {{"--omega", "0.1:10:20000000"}, "COUNT"},
      {{"--omega", "0.1:10"}, "LO:HI:COUNT"},
      {{"--plot", dir.file("bode.pdf")}, "plot"},
      {{"--vehicles", "0"}, "vehicles"},
      {{"--vehicles", "11"}, "vehicles"},
      {{"--stability", "exact"}, "stability"},
      {{"--n-list", "10,0"}, "n_list"},
      {{"--topology", "circular"}, "input = \"leader\" is invalid"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"frequency", "--n", "10", "--out", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << c.args[0] << " " << c.args[1] << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr(c.message)) << c.args[0] << " " << c.args[1];
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args[0] << " " << c.args[1];
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace platoon
