// End-to-end tests of `platoon stability` and `platoon waves`.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/stability.h"
#include "platoon/analysis/wave_speeds.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::JsonKeys;
using testing::RunCli;
using testing::TempDir;

TEST(AnalysisCliTest, StabilityJsonHasExactlyTheDocumentedKeys) {
  const auto run = RunCli(
      {"stability", "--json", "--n", "30", "--rho-v", "0.33", "--flock", "--flock-n", "10,20,40"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(JsonKeys(j),
            (std::set<std::string>{"stable", "stable_basis", "conditions", "margin",
                                   "critical_friction", "rho_v_range", "circular_max_real",
                                   "path_stable", "path_unstable_poles", "path_stability_method",
                                   "path_max_real", "flock", "parameters", "stable_every_n",
                                   "stable_this_n", "path_rightmost_root",
                                   "path_spectral_abscissa", "path_spectral_abscissa_bracket",
                                   "path_rightmost_method"}));
  EXPECT_TRUE(j["stable"].is_boolean());
  EXPECT_FALSE(j["stable"].get<bool>());  // III fails for rho_v = 0.33 at a = 2
  // Not stable for every N (the Theorem), while this N = 30 is decided by its own poles.
  EXPECT_FALSE(j["stable_every_n"].get<bool>());
  EXPECT_EQ(j["stable_this_n"], j["path_stable"]);
  EXPECT_EQ(JsonKeys(j["conditions"]), (std::set<std::string>{"I", "II", "III"}));
  EXPECT_TRUE(j["conditions"]["I"].get<bool>());
  EXPECT_TRUE(j["conditions"]["II"].get<bool>());
  EXPECT_FALSE(j["conditions"]["III"].get<bool>());
  // The numbers are the library's (full precision through JSON).
  PlatoonParams p;
  p.n = 30;
  p.rho_v = 0.33;
  const StabilityConditions c = CheckStability(p);
  EXPECT_EQ(j["margin"].get<double>(), c.margin);
  EXPECT_EQ(j["critical_friction"].get<double>(), *c.critical_friction);
  ASSERT_TRUE(j["rho_v_range"].is_array());
  EXPECT_EQ(j["rho_v_range"][0].get<double>(), c.rho_v_range->first);
  EXPECT_EQ(j["rho_v_range"][1].get<double>(), c.rho_v_range->second);
  EXPECT_EQ(j["circular_max_real"].get<double>(), CircularMaxReal(p));
  EXPECT_TRUE(j["path_max_real"].is_number());
  // The O(N) rightmost pole against the dense spectrum of this small, mildly non-normal path.
  EXPECT_NEAR(j["path_spectral_abscissa"].get<double>(), j["path_max_real"].get<double>(),
              1e-9);
  EXPECT_EQ(j["path_rightmost_root"][0], j["path_spectral_abscissa"]);
  const nlohmann::json& f = j["flock"];
  EXPECT_EQ(JsonKeys(f), (std::set<std::string>{"n", "max_error", "growth", "exponential_rate",
                                                "power_exponent", "horizon", "wall_seconds"}));
  EXPECT_GT(f["wall_seconds"].get<double>(), 0.0);
  EXPECT_EQ(f["n"], nlohmann::json::array({10, 20, 40}));
  EXPECT_EQ(f["max_error"].size(), 3u);
  EXPECT_TRUE(f["growth"].is_string());
}

TEST(AnalysisCliTest, StabilityAboveThePathCap) {
  const auto json = RunCli({"stability", "--json", "--n", "30", "--path-cap", "10"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["path_max_real"].is_null());
  EXPECT_THAT(j["path_skipped"].get<std::string>(), HasSubstr("--path-cap 10"));
  const auto text = RunCli({"stability", "--n", "30", "--path-cap", "10"});
  EXPECT_EQ(text.exit_code, 2);
  EXPECT_THAT(text.err, HasSubstr("n = 30 is invalid: must be <= 10 for the dense path spectrum"));
  const auto skipped = RunCli({"stability", "--n", "30", "--path-cap", "10", "--no-path"});
  EXPECT_EQ(skipped.exit_code, 0) << skipped.err;
  EXPECT_THAT(skipped.out, HasSubstr("path spectrum: skipped"));
}

// Above N = 250 the dense path spectrum is opt-in: the verdict is the argument principle's, and
// the text mode exits 0 with the reason; --dense-spectrum computes it.
TEST(AnalysisCliTest, StabilityDenseSpectrumIsOptInAboveItsDefaultLimit) {
  const auto json = RunCli({"stability", "--json", "--n", "260"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["path_max_real"].is_null());
  EXPECT_THAT(j["path_skipped"].get<std::string>(), HasSubstr("--dense-spectrum"));
  EXPECT_TRUE(j["path_stable"].get<bool>());
  const auto text = RunCli({"stability", "--n", "260"});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("path spectrum: skipped"));
  const auto dense = RunCli({"stability", "--json", "--n", "260", "--dense-spectrum"});
  ASSERT_EQ(dense.exit_code, 0) << dense.err;
  const nlohmann::json d = nlohmann::json::parse(dense.out);
  ASSERT_TRUE(d["path_max_real"].is_number());
  EXPECT_LT(d["path_max_real"].get<double>(), 0.0);
}

TEST(AnalysisCliTest, StabilityTextVerdictExitsZeroEvenWhenUnstable) {
  const auto run = RunCli({"stability", "--friction", "1.7", "--rho-v", "0.33", "--n", "20"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("condition III fails"));
  EXPECT_THAT(run.out, HasSubstr("stable for friction a > 2.141"));
}

TEST(AnalysisCliTest, StabilityOfTheRingComesFromTheRing) {
  // Issue 28: this ring was called stable from the path's poles (max Re of its modes +0.209,
  // and it diverges). Every route to its vehicles: identical, --spread, lists,
  // --vehicle-params, --set-vehicle; each verdict against the dense spectrum of the ring's
  // matrix built in the test (testing::ReferenceSystemMatrix).
  TempDir dir;
  const std::string table = dir.file("vehicles.csv");
  {
    std::ofstream f(table);
    f << "vehicle,gx,rho_v\n3,1.2,0.35\n7,0.9,0.3\n";
  }
  PlatoonParams p;
  p.n = 10;
  p.topology = Topology::kCircular;
  p.order = 2;
  p.rho_x = 0.3;
  p.rho_v = 0.3;
  p.gx = 1.0;
  p.gv = 0.3;
  const std::vector<std::string> base = {"stability", "--json",   "--n",     "10",
                                         "--topology", "circular", "--order", "2",
                                         "--rho-x",   "0.3",      "--rho-v", "0.3",
                                         "--gv",      "0.3"};
  struct Route {
    std::vector<std::string> args;
    PlatoonParams model;  // the ring those options describe (the spread: the identical one)
    const char* method;
  };
  PlatoonParams list = p;
  list.gx = 6.2;  // a list gives followers 1..N; ring member 0 keeps the scalar (the default)
  list.per_vehicle.gx = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1.5};
  PlatoonParams from_table = p;
  from_table.per_vehicle.gx = {1, 1, 1.2, 1, 1, 1, 0.9, 1, 1, 1};
  from_table.per_vehicle.rho_v = {0.3, 0.3, 0.35, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
  PlatoonParams set = p;
  set.per_vehicle.gx = {1, 1, 1, 1, 0.7, 1, 1, 1, 1, 1};
  set.per_vehicle.gv = {0.3, 0.3, 0.3, 0.3, 0.5, 0.3, 0.3, 0.3, 0.3, 0.3};
  const std::vector<Route> routes = {
      {{"--gx", "1"}, p, "circular modes"},
      {{"--gx", "1", "--spread", "gx=1e-9"}, p, "argument principle"},
      {{"--gx", "1,1,1,1,1,1,1,1,1,1.5"}, list, "argument principle"},
      {{"--gx", "1", "--vehicle-params", table}, from_table, "argument principle"},
      {{"--gx", "1", "--set-vehicle", "5:gx=0.7,gv=0.5"}, set, "argument principle"}};
  for (const Route& route : routes) {
    std::vector<std::string> args = base;
    args.insert(args.end(), route.args.begin(), route.args.end());
    const auto run = RunCli(args);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const nlohmann::json j = nlohmann::json::parse(run.out);
    const std::int64_t dense = testing::DenseRingUnstableCount(route.model);
    ASSERT_GE(dense, 0);
    const std::string what = route.args.back();
    EXPECT_EQ(j["ring_stability_method"], route.method) << what;
    ASSERT_TRUE(j["stable"].is_boolean()) << what << ": " << run.out;
    EXPECT_EQ(j["stable"].get<bool>(), dense == 0) << what;
    EXPECT_EQ(j["ring_stable"], j["stable"]) << what;
    EXPECT_EQ(j["ring_unstable_poles"].get<std::int64_t>(), dense) << what;
    EXPECT_THAT(j["stable_basis"].get<std::string>(), HasSubstr("this ring")) << what;
  }
  // The identical ring is unstable; the path with the same options is not.
  EXPECT_GT(testing::DenseRingUnstableCount(p), 0);
  const auto text = RunCli({"stability", "--n", "10", "--topology", "circular", "--order", "2",
                            "--rho-x", "0.3", "--rho-v", "0.3", "--gx", "1", "--gv", "0.3"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("stable: no (by the poles of this ring (circular modes))"));
  EXPECT_THAT(text.out, HasSubstr("ring poles (circular modes): NOT all stable"));
}

TEST(AnalysisCliTest, WavesWritesOneRowPerMode) {
  TempDir dir;
  const std::string out = dir.file("waves.csv");
  const auto run = RunCli({"waves", "--n", "40", "--out", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  const WaveSpeeds w = SignalVelocities(PlatoonParams{});
  EXPECT_EQ(j["c_plus"].get<double>(), w.c_plus);
  EXPECT_EQ(j["c_minus"].get<double>(), w.c_minus);
  EXPECT_EQ(j["n"].get<int>(), 40);
  EXPECT_EQ(j["modes"].get<int>(), 41);
  EXPECT_EQ(j["out"].get<std::string>(), out);
  const testing::Csv csv = testing::ReadCsv(out);
  EXPECT_EQ(csv.header,
            (std::vector<std::string>{"m", "phi", "velocity_1", "damping_1", "velocity_2",
                                      "damping_2", "velocity_3", "damping_3"}));
  ASSERT_EQ(csv.rows.size(), 41u);
  EXPECT_TRUE(std::isnan(csv.rows[0][2]));  // phi = 0: no phase velocity (empty cell)
  // Row m against eq. wvgen applied to the roots computed here; "{}" round-trips exactly.
  PlatoonParams p;
  p.n = 40;
  const std::vector<CircularMode> modes = CircularSpectrum(p);
  for (std::size_t m = 1; m < csv.rows.size(); ++m) {
    ASSERT_EQ(csv.rows[m].size(), 8u);
    EXPECT_EQ(csv.rows[m][0], static_cast<double>(m));
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(csv.rows[m][2 + 2 * k], -modes[m].nu[k].imag() / modes[m].phi);
      EXPECT_EQ(csv.rows[m][3 + 2 * k], modes[m].nu[k].real());
    }
  }
  const auto text = RunCli({"waves", "--n", "40", "--out", out});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("c+ = 1.84164"));
  EXPECT_THAT(text.out, HasSubstr(out));
}

TEST(AnalysisCliTest, BadInputExitsWithCode2) {
  TempDir dir;
  const std::string out = dir.file("waves.csv");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"stability", "--rho-x", "1.5"}, "rho_x = 1.5 is invalid"},
      {{"stability", "--flock-n", "50,20"}, "flock_n = [50, 20] is invalid"},
      {{"stability", "--path-cap", "0"}, "path_cap = 0 is invalid"},
      {{"stability", "--n", "abc"}, "n"},
      {{"waves", "--n", "0", "--out", out}, "n = 0 is invalid"},
      {{"waves", "--gx", "inf", "--out", out}, "gx = inf is invalid"},
      {{"waves", "--out", dir.file("missing/dir/w.csv")}, "out"},
  };
  for (const auto& [args, message] : cases) {
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << message << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr(message));
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace platoon
