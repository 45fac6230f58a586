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
  // The phase is unwrapped: arg G up to whole turns, the first row principal (on this coarse
  // grid G turns by more than 180 degrees between some rows: the bisection counts those turns).
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const auto& row = csv.rows[k];
    const std::complex<double> g = tf.Evaluate({0.0, row[0]}, 10);
    EXPECT_NEAR(row[3], std::abs(g), 1e-12 * std::abs(g));
    EXPECT_NEAR(std::remainder(row[4] - std::arg(g) * 180.0 / std::numbers::pi, 360.0), 0.0, 1e-9);
    if (k == 0) {
      EXPECT_LE(std::abs(row[4]), 180.0);
    }
  }
  EXPECT_LT(csv.rows.back()[4], -180.0);  // vehicle 10's phase has passed -180 deg by 10 rad/s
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

// Issue 28: with n_list the vehicles are resolved for each size: --spread draws vehicles 1..N of
// every N (the same seed's streams), and a message names what was given ("gx = [3 values]", n
// from the list), never the 250 values of the unused default n. Each size's norm is the one of
// that platoon on its own, to the bit (the same search).
TEST(FrequencyCliTest, NListResolvesTheVehiclesForEachSize) {
  for (const std::vector<std::string>& model :
       {std::vector<std::string>{"--spread", "gx=0.1", "--seed", "7"},
        std::vector<std::string>{"--preset", "ploeg-cacc", "--headway", "0.2", "--spread",
                                 "friction=0.3", "--seed", "7"}}) {
    std::vector<std::string> args = {"frequency", "--n-list", "4,8,16", "--json"};
    args.insert(args.end(), model.begin(), model.end());
    const auto growth = RunCli(args);
    ASSERT_EQ(growth.exit_code, 0) << model[1] << ": " << growth.err;
    const nlohmann::json points = nlohmann::json::parse(growth.out)["points"];
    ASSERT_EQ(points.size(), 3u);
    for (const nlohmann::json& point : points) {
      std::vector<std::string> one = {"frequency", "--n", std::to_string(point["n"].get<int>()),
                                      "--json"};
      one.insert(one.end(), model.begin(), model.end());
      const auto single = RunCli(one);
      ASSERT_EQ(single.exit_code, 0) << single.err;
      EXPECT_EQ(point["hinf_norm"].get<double>(),
                nlohmann::json::parse(single.out)["hinf_norm"].get<double>())
          << model[1] << " N = " << point["n"];
    }
  }
  for (const std::vector<std::string>& model :
       {std::vector<std::string>{"--gx", "1,2,3"},
        std::vector<std::string>{"--gx", "1,2,3", "--spread", "gv=0.1"},
        std::vector<std::string>{"--preset", "ploeg-cacc", "--gx", "1,2,3"}}) {
    std::vector<std::string> args = {"frequency", "--n-list", "4,8"};
    args.insert(args.end(), model.begin(), model.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_THAT(run.err,
                HasSubstr("gx = [3 values] is invalid: must hold one value per follower, n = 4"));
    EXPECT_THAT(run.err, ::testing::Not(HasSubstr("250")));
  }
}

// Issue 28: a coarse --omega grid stepped over the peak (1e-3:1e3:7 gave 2.386 for N = 250,
// whose norm is 2.645): the norm's search cuts every given interval to the automatic grid's
// width, so the norm agrees with that of a grid of 3e4 points to 1e-9 relative (Brent's method
// fixes each peak to 1e-10), for the closed form (identical vehicles, the last one), the
// per-vehicle sweeps (--spread) and the banded screen of many vehicles (--vehicles all). The
// Bode table keeps the given grid.
TEST(FrequencyCliTest, CoarseGridFindsThePeakOfAFineOne) {
  const TempDir dir;
  for (const std::vector<std::string>& model :
       {std::vector<std::string>{"--n", "250"},
        std::vector<std::string>{"--n", "60", "--spread", "gx=0.2", "--seed", "3"},
        std::vector<std::string>{"--n", "30", "--vehicles", "all", "--output", "gap"}}) {
    const auto norms = [&](const std::string& omega, const std::string& out) {
      std::vector<std::string> args = {"frequency", "--omega", omega, "--json", "--out", out};
      args.insert(args.end(), model.begin(), model.end());
      const auto run = RunCli(args);
      EXPECT_EQ(run.exit_code, 0) << run.err;
      std::vector<double> values;
      for (const nlohmann::json& v : nlohmann::json::parse(run.out)["per_vehicle"]) {
        values.push_back(v["hinf_norm"].get<double>());
      }
      return values;
    };
    const std::vector<double> coarse = norms("1e-3:1e3:7", dir.file("coarse.csv"));
    const std::vector<double> fine = norms("1e-3:1e3:30000", dir.file("fine.csv"));
    ASSERT_EQ(coarse.size(), fine.size());
    for (std::size_t k = 0; k < fine.size(); ++k) {
      EXPECT_NEAR(coarse[k], fine[k], 1e-9 * fine[k]) << model[1] << " column " << k;
    }
    EXPECT_EQ(testing::ReadCsv(dir.file("coarse.csv")).rows.size(), 7u);
  }
  // The model family's route, its norm and its worst sup |Gamma_i| (the 7 given points alone
  // gave 1 for 1.0044 and 1.184 for 1.2517).
  for (const std::vector<std::string>& model :
       {std::vector<std::string>{"--preset", "ploeg-cacc", "--n", "100", "--headway", "0.05"},
        std::vector<std::string>{"--preset", "acc", "--n", "50", "--rho-x", "0.3", "--rho-v", "0.3",
                                 "--headway", "0.5"}}) {
    const auto family = [&](const std::string& omega) {
      std::vector<std::string> args = {"frequency", "--omega", omega, "--json"};
      args.insert(args.end(), model.begin(), model.end());
      const auto run = RunCli(args);
      EXPECT_EQ(run.exit_code, 0) << run.err;
      const nlohmann::json j = nlohmann::json::parse(run.out);
      return std::pair{j["hinf_norm"].get<double>(),
                       j["string_stability"]["worst_value"].get<double>()};
    };
    const auto [coarse_norm, coarse_gamma] = family("1e-3:1e3:7");
    const auto [fine_norm, fine_gamma] = family("1e-3:1e3:30000");
    EXPECT_NEAR(coarse_norm, fine_norm, 1e-9 * fine_norm) << model[1];
    EXPECT_NEAR(coarse_gamma, fine_gamma, 1e-9 * fine_gamma) << model[1];
  }
  const auto text = RunCli({"frequency", "--omega", "1e-3:1e3:7"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("||G||_inf = 2.6448518"));
  EXPECT_THAT(text.out, HasSubstr("search grid: 1501 points in [0.001, 1000] rad/s (the given "
                                  "grid, every interval cut to 250 per decade)"));
}

// Issue 28: a vehicle index written as a float (disturbance:3.0, --vehicles 3.0) was taken as
// the integer; it is refused like every float where an integer is meant.
TEST(FrequencyCliTest, VehicleIndicesMustBeIntegers) {
  for (const auto& [args, message] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--input", "disturbance:3.0"},
            "input = \"disturbance:3.0\" is invalid: the disturbance vehicle J in disturbance:J "
            "must be an integer >= 0"},
           {{"--input", "disturbance:3e0"}, "input = \"disturbance:3e0\" is invalid"},
           {{"--input", "disturbance:-1"}, "input = \"disturbance:-1\" is invalid"},
           {{"--input", "disturbance:"}, "input = \"disturbance:\" is invalid"},
           {{"--vehicles", "3.0"},
            "vehicles = \"3.0\" is invalid: every vehicle must be an integer"},
           {{"--vehicles", "1,2e0"}, "vehicles = \"1,2e0\" is invalid"},
       }) {
    std::vector<std::string> full = {"frequency", "--n", "10"};
    full.insert(full.end(), args.begin(), args.end());
    const auto run = RunCli(full);
    EXPECT_EQ(run.exit_code, 2) << args[1] << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr(message)) << args[1];
  }
  const auto spaced =
      RunCli({"frequency", "--n", "10", "--input", "disturbance: 3", "--vehicles", "1, 10"});
  EXPECT_EQ(spaced.exit_code, 0) << spaced.err;
  EXPECT_THAT(spaced.out, HasSubstr("input disturbance:3,"));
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
      EXPECT_NEAR(std::remainder(row[column + 1] - std::arg(g) * 180.0 / std::numbers::pi, 360.0),
                  0.0, 1e-8);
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
      EXPECT_NEAR(std::remainder(row[c + 1] - std::arg(want) * 180.0 / std::numbers::pi, 360.0),
                  0.0, 1e-8)
          << csv.header[c];
    }
  }
  const auto growth = RunCli(
      {"frequency", "--preset", "ploeg-cacc", "--n-list", "10,20,40,80", "--out", out, "--json"});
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
    std::vector<std::string> args = {"frequency", "--preset", "ploeg-cacc", "--n",
                                     "8",         "--out",    out};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << extra[0];
    EXPECT_THAT(run.err, HasSubstr(message)) << extra[0];
    EXPECT_FALSE(std::filesystem::exists(out)) << extra[0];
  }
}

}  // namespace
}  // namespace platoon
