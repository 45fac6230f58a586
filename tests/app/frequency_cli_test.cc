// End-to-end tests of `platoon frequency`.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "platoon/analysis/frequency.h"
#include "platoon/model/presets.h"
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

// Above the dense spectrum's cap the request is refused (exit 2), not answered "undecided".
TEST(FrequencyCliTest, DenseStabilityAboveItsCapIsRefused) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"frequency", "--n", "401", "--stability", "dense"},
        std::vector<std::string>{"frequency", "--n-list", "10,401", "--stability", "dense"}}) {
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_THAT(run.err, HasSubstr("stability = \"dense\" is invalid: the dense spectrum is "
                                   "computed for N <= 400 (here N = 401)"));
  }
  const auto small = RunCli({"frequency", "--n", "20", "--stability", "dense", "--json"});
  EXPECT_EQ(small.exit_code, 0) << small.err;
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

// The model family's route: the Bode CSV of T_i (output position) against the dense state space
// of the reference built from the family's equations, and of Gamma_i (output gamma) against the
// ACC closed form K / ((1 + h s) K + s^2 (tau s + 1)), both to 1e-10 relative in magnitude and
// 1e-8 degrees in phase; the text and JSON verdicts; the growth with N.
TEST(FrequencyCliTest, ModelFamilyBodeGrowthAndVerdicts) {
  const TempDir dir;
  const std::string out = dir.file("family.csv");
  const auto position = RunCli({"frequency", "--preset", "acc", "--n", "8", "--vehicles", "1,4,8",
                                "--omega", "0.01:10:40", "--out", out});
  ASSERT_EQ(position.exit_code, 0) << position.err;
  EXPECT_THAT(position.out, HasSubstr("string stable: no"));
  PlatoonParams p;
  ApplyPreset(Preset::kAcc, p);
  p.n = 8;
  const testing::FamilyReference ref(p);
  testing::Csv csv = testing::ReadCsv(out);
  ASSERT_EQ(csv.header, (std::vector<std::string>{"omega", "mag_1", "phase_1", "mag_4", "phase_4",
                                                  "mag_8", "phase_8"}));
  ASSERT_EQ(csv.rows.size(), 40u);
  for (const auto& row : csv.rows) {
    const std::vector<std::complex<double>> t = ref.Transfer({0.0, row[0]});
    for (const auto& [column, vehicle] : {std::pair{1, 1}, std::pair{3, 4}, std::pair{5, 8}}) {
      const std::complex<double> g = t[static_cast<std::size_t>(vehicle - 1)];
      EXPECT_NEAR(row[column], std::abs(g), 1e-10 * std::abs(g)) << row[0] << " " << vehicle;
      EXPECT_NEAR(row[column + 1], std::arg(g) * 180.0 / std::numbers::pi, 1e-8);
    }
  }
  const auto gamma = RunCli({"frequency", "--preset", "acc", "--n", "8", "--output", "gamma",
                             "--vehicles", "all", "--omega", "0.01:10:40", "--out", out, "--json"});
  ASSERT_EQ(gamma.exit_code, 0) << gamma.err;
  const nlohmann::json j = nlohmann::json::parse(gamma.out);
  EXPECT_EQ(j["output"], "gamma");
  EXPECT_EQ(j["string_stable"], false);
  EXPECT_EQ(j["string_stability"]["identical_predecessor_following"], true);
  csv = testing::ReadCsv(out);
  ASSERT_EQ(csv.header.size(), 1u + 2u * 8u);
  for (const auto& row : csv.rows) {
    const std::complex<double> s(0.0, row[0]), k = p.gx + p.gv * s;
    const std::complex<double> want = k / ((1.0 + p.headway * s) * k + s * s * (p.tau * s + 1.0));
    for (std::size_t c = 1; c < csv.header.size(); c += 2) {
      EXPECT_NEAR(row[c], std::abs(want), 1e-10 * std::abs(want)) << csv.header[c];
      EXPECT_NEAR(row[c + 1], std::arg(want) * 180.0 / std::numbers::pi, 1e-8) << csv.header[c];
    }
  }
  const auto growth = RunCli({"frequency", "--preset", "ploeg-cacc", "--n-list", "10,20,40,80",
                              "--out", out, "--json"});
  ASSERT_EQ(growth.exit_code, 0) << growth.err;
  const nlohmann::json g = nlohmann::json::parse(growth.out);
  EXPECT_EQ(g["growth"]["class"], "bounded");
  ASSERT_EQ(g["points"].size(), 4u);
  EXPECT_NEAR(g["points"][3]["hinf_norm"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(testing::ReadCsv(out).rows.size(), 4u);
}

// What the family's route does not define is refused with exit 2, the field and the rule.
TEST(FrequencyCliTest, ModelFamilyRefusesWhatItDoesNotDefine) {
  const TempDir dir;
  const std::string out = dir.file("family.csv");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--input", "disturbance:2"}, "input = \"disturbance:2\" is invalid"},
      {{"--output", "error"}, "output = \"error\" is invalid"},
      {{"--stability", "dense"}, "stability = \"dense\" is invalid"},
      {{"--n-list", "5,10", "--output", "gamma"}, "output = \"gamma\" is invalid"},
      {{"--n-list", "5,10", "--vehicles", "2"}, "vehicles = \"2\" is invalid"},
      {{"--vehicles", "9"}, "vehicles = \"9\" is invalid"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = {"frequency", "--preset", "ploeg-cacc", "--n", "8", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << extra[0];
    EXPECT_THAT(run.err, HasSubstr(message)) << extra[0];
    EXPECT_FALSE(std::filesystem::exists(out)) << extra[0];
  }
}

}  // namespace
}  // namespace platoon
