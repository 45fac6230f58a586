// `--disturbance` end to end: repeatable, echoed by --json, rejected input exits 2.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

TEST(DisturbanceCliTest, RepeatedOptionsAddAndJsonEchoesThem) {
  TempDir dir;
  const std::string out = dir.file("o.csv");
  const auto run =
      RunCli({"simulate", "--n", "20", "--leader-velocity", "0", "--t-end", "30", "--disturbance",
              "pulse:10:1:5:2", "--disturbance", "sine:3:0.5:0:0.8", "--out", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  const auto& d = j["parameters"]["disturbances"];
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0]["kind"], "pulse");
  EXPECT_EQ(d[0]["vehicle"], 10);
  EXPECT_EQ(d[0]["duration"], 2.0);
  EXPECT_EQ(d[1]["text"], "sine:3:0.5:0:0.8");
  EXPECT_EQ(d[1]["omega"], 0.8);
  // The rational method carries the sine as an oscillator: auto keeps it.
  EXPECT_EQ(j["solver"]["integrator"], "rational");
  // The platoon at rest moves only because of the disturbances.
  const auto csv = testing::ReadCsv(out);
  double moved = 0.0;
  for (const auto& row : csv.rows) {
    for (std::size_t c = 1; c < row.size(); ++c) moved = std::max(moved, std::abs(row[c]));
  }
  EXPECT_GT(moved, 1e-2);
}

TEST(DisturbanceCliTest, TransientMeasuresWithDisturbancesWithoutPredictions) {
  const auto run = RunCli({"transient", "--n", "10", "--disturbance", "step:5:0.5:3", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_TRUE(j["predicted"].is_null());
  EXPECT_THAT(j["prediction_reason"].get<std::string>(), HasSubstr("disturbances are given"));
  EXPECT_EQ(j["parameters"]["disturbances"][0]["text"], "step:5:0.5:3");
  EXPECT_GT(j["measured"]["total_abs_error"].get<double>(), 0.0);
}

TEST(DisturbanceCliTest, BadInputExitsWithCode2AndWritesNoFile) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--disturbance", "step:0:1:0"},
       "disturbance = \"step:0:1:0\" is invalid: the vehicle J must be a follower in 1..N"},
      {{"--n", "5", "--disturbance", "step:6:1:0"}, "1..N = 1..5"},
      {{"--topology", "circular", "--n", "5", "--disturbance", "step:6:1:0"}, "0..N = 0..5"},
      {{"--disturbance", "kick:1:1:0"}, "unknown kind"},
      {{"--disturbance", "pulse:1:1:0:0"}, "the pulse duration P must be a finite number > 0"},
      {{"--disturbance", "sine:1:1:0:-2"}, "the angular frequency W must be a finite number > 0"},
      {{"--disturbance", "step:1:1:-1"}, "the start T0 must be a finite number >= 0"},
      {{"--disturbance", "step:1:1:nan"}, "the start T0 must be a finite number >= 0"},
      {{"--disturbance", "step:1:one:0"}, "the amplitude A must be a number"},
      {{"--disturbance", "step:1:1"}, "a step has 4 parts"},
      {{"--disturbance", "sine:1:1:0:1:2"}, "a sine has 5 parts"},
      {{"--disturbance", "step:1:1:0", "--disturbance", "pulse:1:1:0"}, "a pulse has 5 parts"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = {"simulate", "--t-end", "5", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << message;
    EXPECT_THAT(run.err, HasSubstr(message));
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << message;
  }
  const auto transient = RunCli({"transient", "--n", "10", "--disturbance", "step:11:1:0"});
  EXPECT_EQ(transient.exit_code, 2);
  EXPECT_THAT(transient.err, HasSubstr("disturbance = \"step:11:1:0\" is invalid"));
}

TEST(DisturbanceCliTest, TomlArrayOfTablesAndOptionAdd) {
  TempDir dir;
  const std::string toml = dir.file("s.toml");
  std::ofstream(toml) << "n = 12\nleader_velocity = 0\nt_end = 10\n"
                         "[[disturbance]]\nkind = \"pulse\"\nvehicle = 4\namplitude = 0.5\n"
                         "t0 = 1\nduration = 2\n";
  const auto run = RunCli(
      {"simulate", toml, "--disturbance", "step:2:1:3", "--json", "--out", dir.file("o.csv")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  const auto& d = j["parameters"]["disturbances"];
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0]["text"], "pulse:4:0.5:1:2");
  EXPECT_EQ(d[1]["text"], "step:2:1:3");
  EXPECT_EQ(j["solver"]["integrator"], "rational");
}

// sweep --disturbance measures every point's leader step with the disturbance, as transient
// does; the predictions (of the undisturbed step) are left empty with the reason, and a
// disturbance beyond the smallest swept N is bad input.
TEST(DisturbanceCliTest, SweepMeasuresEveryPointWithTheDisturbance) {
  TempDir dir;
  const std::string out = dir.file("d.csv");
  const auto run =
      RunCli({"sweep", "--param", "n", "--values", "20,30", "--disturbance", "pulse:15:0.5:20:2",
              "--metrics", "total_abs_error,predicted_total_abs_error", "--out", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_THAT(
      j["not_applicable"]["predicted_total_abs_error"].get<std::string>(),
      HasSubstr("disturbance = pulse:15:0.5:20:2: the predictions are for the undisturbed"));
  const testing::Csv csv = testing::ReadCsv(out);
  ASSERT_EQ(csv.rows.size(), 2u);
  const auto plain = RunCli({"sweep", "--param", "n", "--values", "20,30", "--metrics",
                             "total_abs_error", "--out", dir.file("plain.csv")});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const testing::Csv undisturbed = testing::ReadCsv(dir.file("plain.csv"));
  for (std::size_t k = 0; k < 2; ++k) {
    const std::string n = k == 0 ? "20" : "30";
    const auto transient =
        RunCli({"transient", "--n", n, "--disturbance", "pulse:15:0.5:20:2", "--json"});
    ASSERT_EQ(transient.exit_code, 0) << transient.err;
    const double e = nlohmann::json::parse(transient.out)["measured"]["total_abs_error"];
    EXPECT_NEAR(csv.rows[k][1], e, 1e-9 * e) << n;
    EXPECT_GT(std::abs(csv.rows[k][1] - undisturbed.rows[k][1]), 1e-4 * e) << n;
  }
  const std::string bad = dir.file("bad.csv");
  const auto beyond = RunCli(
      {"sweep", "--param", "n", "--values", "10,20", "--disturbance", "step:15:1:0", "--out", bad});
  EXPECT_EQ(beyond.exit_code, 2);
  EXPECT_THAT(beyond.err, HasSubstr("disturbance = \"step:15:1:0\" is invalid"));
  EXPECT_THAT(beyond.err, HasSubstr("1..N = 1..10"));
  EXPECT_FALSE(std::filesystem::exists(bad));
}

}  // namespace
}  // namespace platoon
