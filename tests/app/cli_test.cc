// End-to-end tests of the `platoon` executable: exit codes, messages, files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

TEST(CliTest, HelpDocumentsOptionsWithUnits) {
  const auto top = RunCli({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_THAT(top.out, HasSubstr("simulate"));
  const auto help = RunCli({"simulate", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* text :
       {"--n",       "--friction", "--gx",         "--gv",       "--rho-x",
        "--rho-v",   "--topology", "--order",      "--scenario", "--leader-velocity",
        "--vehicle", "--delta",    "--profile",    "--t-end",    "--dt",
        "--rtol",    "--atol",     "--integrator", "--vehicles", "--quantities",
        "--out",     "--json",     "[s]",          "[m/s]",      "[1/s]"}) {
    EXPECT_THAT(help.out, HasSubstr(text));
  }
}

struct BadInput {
  std::vector<std::string> args;
  std::string message;
};

TEST(CliTest, BadInputExitsWithCode2AndWritesNoFile) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  const std::vector<BadInput> cases = {
      {{"--n", "0"}, "n = 0 is invalid: must be >= 1"},
      {{"--gx", "nan"}, "gx = nan is invalid: must be a finite number"},
      {{"--rho-x", "1.2"}, "rho_x = 1.2 is invalid: must be in [0, 1]"},
      {{"--t-end", "0"}, "t_end = 0 is invalid: must be > 0"},
      {{"--dt", "-1"}, "dt = -1 is invalid: must be > 0"},
      {{"--rtol", "0"}, "rtol = 0 is invalid: must be > 0"},
      {{"--vehicles", "7,300"}, "vehicles = 300 is invalid"},
      {{"--scenario", "initial", "--vehicle", "251"}, "vehicle = 251 is invalid"},
      {{dir.file("missing.toml")}, "cannot be read"},
      {{"--bogus", "1"}, "--bogus"},
      {{"--integrator", "rk4"}, "integrator = \"rk4\" is invalid: must be \"auto\""},
      {{"--integrator", "rational", "--friction", "-1"},
       "integrator = \"rational\" is invalid: needs friction, gx, gv >= 0"},
  };
  for (const BadInput& c : cases) {
    std::vector<std::string> args = {"simulate", "--out", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << c.message;
    EXPECT_THAT(run.err, HasSubstr(c.message));
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.message;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(CliTest, UnknownTomlKeyIsRejected) {
  TempDir dir;
  const std::string toml = dir.file("s.toml");
  std::ofstream(toml) << "n = 10\nfricton = 2\n";
  const auto run = RunCli({"simulate", toml, "--out", dir.file("o.csv")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("unknown key \"fricton\""));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.csv")));
}

// CSV and JSON written by the CLI parse back to exactly the library's numbers.
TEST(CliTest, CsvAndJsonParseBackToTheSameNumbers) {
  TempDir dir;
  const std::string toml = dir.file("s.toml");
  std::ofstream(toml) << "n = 15\nrho_v = 0.3\nt_end = 80\ndt = 0.5\nvehicles = [0, 7, 15]\n";
  const std::string out = dir.file("run.csv");
  const auto run = RunCli(
      {"simulate", toml, "--rho-v", "0.35", "--quantities", "e,x,v", "--out", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["parameters"]["n"], 15);
  EXPECT_EQ(j["parameters"]["rho_v"], 0.35);  // the command line overrides the file
  EXPECT_EQ(j["parameters"]["t_end"], 80.0);
  EXPECT_EQ(j["samples"], 161);
  EXPECT_GT(j["solver"]["steps"].get<int>(), 0);

  const testing::Csv csv = testing::ReadCsv(out);
  const std::vector<std::string> header = {"t",   "e_0", "x_0",  "v_0",  "e_7",
                                           "x_7", "v_7", "e_15", "x_15", "v_15"};
  EXPECT_EQ(csv.header, header);
  ASSERT_EQ(csv.rows.size(), 161u);

  PlatoonParams p;
  p.n = 15;
  p.rho_v = 0.35;
  Scenario s;
  std::vector<std::vector<double>> expected;
  Sampler sampler(p, s, SampleTimes(80, 0.5), [&](const StateView& st) {
    std::vector<double> row = {st.t()};
    for (std::int64_t i : {0, 7, 15}) {
      row.insert(row.end(), {st.e(i), st.x(i), st.v(i)});
    }
    expected.push_back(row);
  });
  const SimulationResult r = Simulate(p, s, 80, SolverOptions{}, sampler);
  EXPECT_EQ(csv.rows, expected);
  EXPECT_EQ(j["solver"]["steps"], r.stats.steps);
  EXPECT_EQ(j["max_abs_spacing_error"].get<double>(), r.max_abs_spacing_error);
}

TEST(CliTest, CsvGoesToStdoutWithoutOut) {
  const auto run = RunCli({"simulate", "--n", "3", "--t-end", "2", "--vehicles", "3"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const testing::Csv csv = testing::ParseCsv(run.out);
  EXPECT_EQ(csv.header, (std::vector<std::string>{"t", "e_3"}));
  EXPECT_EQ(csv.rows.size(), 3u);
  EXPECT_THAT(run.err, HasSubstr("completed"));
}

TEST(CliTest, DivergedRunExitsWithCode3) {
  TempDir dir;
  const auto run =
      RunCli({"simulate", "--topology", "circular", "--n",     "30",    "--friction",
              "3",        "--gx",       "2",        "--gv",    "3",     "--rho-x",
              "0.33",     "--rho-v",    "0.33",     "--t-end", "1e6",   "--dt",
              "100",      "--vehicles", "30",       "--json",  "--out", dir.file("d.csv")});
  EXPECT_EQ(run.exit_code, 3) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["status"], "diverged");
  EXPECT_LT(j["t_final"].get<double>(), 1e6);
  EXPECT_TRUE(std::filesystem::exists(dir.file("d.csv")));
}

}  // namespace
}  // namespace platoon

namespace platoon {
namespace {

// --quantities g,a: the gap error is x_{i-1} - x_i - d - h v_i of the same run's x and v (to
// 1e-9 m), the leader's cell is empty, and the acceleration is the rate of the velocity (a
// central difference over 2 ms, whose truncation error (1 ms)^2 / 6 times the jerk's rate is
// about 2e-5 here, where the lag's jerk changes fast: to 1e-4 m/s^2).
TEST(CliTest, GapAndAccelerationColumns) {
  testing::TempDir dir;
  const std::string out = (dir.path() / "g.csv").string();
  const testing::CliRun run =
      testing::RunCli({"simulate", "--preset", "acc", "--n", "4", "--spacing", "5", "--t-end", "3",
                       "--dt", "0.001", "--rtol", "1e-11", "--atol", "1e-11", "--quantities",
                       "x,v,g,a", "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const testing::Csv csv = testing::ReadCsv(out);
  ASSERT_EQ(csv.header[3], "g_0");
  const auto col = [&](std::size_t k, std::int64_t i, int q) { return csv.rows[k][1 + 4 * i + q]; };
  for (std::size_t k = 1; k + 1 < csv.rows.size(); k += 250) {
    EXPECT_TRUE(std::isnan(col(k, 0, 2)));
    for (std::int64_t i = 1; i <= 4; ++i) {
      EXPECT_NEAR(col(k, i, 2), col(k, i - 1, 0) - col(k, i, 0) - 5.0 - 1.5 * col(k, i, 1), 1e-9);
      EXPECT_NEAR(col(k, i, 3), (col(k + 1, i, 1) - col(k - 1, i, 1)) / 0.002, 1e-4) << k << " " << i;
    }
  }
  const testing::CliRun second =
      testing::RunCli({"simulate", "--order", "2", "--quantities", "a", "--n", "3"});
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_NE(second.err.find("quantities = \"a\" is invalid"), std::string::npos);
}

// `transient` measures every member of the family without a headway (the paper's predictions
// null with the reason) and refuses a headway with exit 2, the field and the rule.
TEST(CliTest, TransientOfFamilyMembers) {
  const testing::CliRun lag =
      testing::RunCli({"transient", "--plant", "lag", "--n", "10", "--look-ahead", "2", "--json"});
  ASSERT_EQ(lag.exit_code, 0) << lag.err;
  const nlohmann::json j = nlohmann::json::parse(lag.out);
  EXPECT_TRUE(j["predicted"].is_null());
  EXPECT_NE(j["prediction_reason"].get<std::string>().find("plant = \"lag\""), std::string::npos);
  EXPECT_TRUE(j["measured"]["converged"].get<bool>());
  EXPECT_GT(j["measured"]["total_abs_error"].get<double>(), 0.0);
  const testing::CliRun acc = testing::RunCli({"transient", "--preset", "acc", "--n", "10"});
  EXPECT_EQ(acc.exit_code, 2);
  EXPECT_NE(acc.err.find("headway = 1.5 is invalid"), std::string::npos) << acc.err;
  EXPECT_EQ(acc.out, "");
}

// `optimize` designs the paper's member: the family's options are accepted and any other member
// is refused with exit 2 and the rule.
TEST(CliTest, OptimizeRefusesOtherMembersWithTheRule) {
  const testing::CliRun acc = testing::RunCli({"optimize", "--preset", "acc"});
  EXPECT_EQ(acc.exit_code, 2);
  EXPECT_NE(acc.err.find("plant = \"lag\" is invalid: `platoon optimize` covers the paper's member"),
            std::string::npos)
      << acc.err;
  const testing::CliRun paper = testing::RunCli({"optimize", "--preset", "paper", "--json"});
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_TRUE(nlohmann::json::parse(paper.out)["feasible"].get<bool>());
}

// Issue 28: the model options are shared, so optimize takes --order and --topology where the
// design is defined (order 3, the path) and refuses the others with the rule.
TEST(CliTest, OptimizeTakesTheOrderAndTopologyItDefines) {
  const testing::CliRun defined =
      testing::RunCli({"optimize", "--order", "3", "--topology", "path", "--json"});
  ASSERT_EQ(defined.exit_code, 0) << defined.err;
  EXPECT_TRUE(nlohmann::json::parse(defined.out)["feasible"].get<bool>());
  const testing::CliRun order = testing::RunCli({"optimize", "--order", "2"});
  EXPECT_EQ(order.exit_code, 2);
  EXPECT_NE(order.err.find("order = 2 is invalid: `platoon optimize` designs third-order "
                           "vehicles"),
            std::string::npos)
      << order.err;
  const testing::CliRun ring = testing::RunCli({"optimize", "--topology", "circular"});
  EXPECT_EQ(ring.exit_code, 2);
  EXPECT_NE(ring.err.find("topology = \"circular\" is invalid: `platoon optimize` designs the "
                          "path platoon"),
            std::string::npos)
      << ring.err;
}

}  // namespace
}  // namespace platoon
