// Inputs a hostile or careless user gives: each is refused with exit 2 and one line naming the
// field, the value and the rule, leaves no file behind and leaves what was there untouched; a
// lost write exits non-zero.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

struct RefusedCase {
  std::vector<std::string> args;
  std::string message;  // a part of the one-line error
};

void ExpectRefused(const RefusedCase& c, const TempDir& dir) {
  const auto run = RunCli(c.args);
  EXPECT_EQ(run.exit_code, 2) << c.message << ": " << run.err;
  EXPECT_THAT(run.err, HasSubstr(c.message));
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << c.message;
}

TEST(HostileInputTest, IntegersAreRangeCheckedBeforeAnyArithmetic) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  for (const RefusedCase& c : std::vector<RefusedCase>{
           // 4294967299 = 2^32 + 3 would narrow to order 3.
           {{"simulate", "--order", "4294967299", "--n", "5", "--out", out},
            "order = 4294967299 is invalid: is out of range"},
           {{"sweep", "--param", "n", "--values", "1e20", "--out", out},
            "n must be an integer in [1, 2^53]"},
           {{"simulate", "--n", "99999999999999999999", "--out", out}, "n = "},
       }) {
    ExpectRefused(c, dir);
  }
}

// Lenient readings refused: C's hexadecimal floats (strtod reads 0x10 as 16), and in a TOML
// scenario a number in quotes, a float for an integer and one field under both spellings.
TEST(HostileInputTest, LenientNumbersAreRefused) {
  TempDir dir;
  const TempDir files;
  const auto toml = [&](const std::string& name, const std::string& text) {
    const std::string path = files.file(name);
    std::ofstream(path) << text;
    return path;
  };
  const std::string out = dir.file("out.csv");
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"simulate", "--gx", "0x10", "--out", out},
            "gx = \"0x10\" is invalid: must be a decimal number"},
           {{"simulate", "--spread", "gx=0x1p-3", "--out", out}, "must be a decimal number"},
           {{"simulate", toml("a.toml", "n = \"3\"\n"), "--out", out},
            "n = \"3\" is invalid: a number is written without quotes in TOML"},
           {{"simulate", toml("b.toml", "n = 3.0\n"), "--out", out},
            "n = \"3.0\" is invalid: must be an integer"},
           {{"simulate", toml("c.toml", "gx = [\"6.2\", 7]\nn = 2\n"), "--out", out},
            "gx = \"6.2\" is invalid: a number is written without quotes in TOML"},
           {{"simulate", toml("d.toml", "rho-x = 0.3\nrho_x = 0.4\n"), "--out", out},
            "rho_x is given twice, as \"rho-x\" and \"rho_x\""},
       }) {
    ExpectRefused(c, dir);
  }
}

TEST(HostileInputTest, PlatoonsThatCannotFitInMemoryAreRefusedUpFront) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"simulate", "--n", "100000000000", "--t-end", "1", "--out", out},
            "n = 100000000000 is invalid: the state"},
           {{"waves", "--n", "9223372036854775807", "--out", out},
            "n = 9223372036854775807 is invalid: the state"},
           {{"stability", "--n", "1000000000000", "--no-path"}, "more than this machine's"},
           {{"transient", "--n-list", "10,100000000000"}, "n = 100000000000 is invalid"},
       }) {
    ExpectRefused(c, dir);
  }
}

TEST(HostileInputTest, PositionsBeyondTheRangeOfDoublesAreRefused) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"simulate", "--spacing", "1e308", "--quantities", "x", "--n", "5", "--out", out},
            "spacing = 1e+308 is invalid"},
           {{"simulate", "--scenario", "profile", "--profile", "0:1e308", "--n", "5", "--out", out},
            "profile = 1e+308 is invalid: the leader would travel"},
           {{"simulate", "--leader-velocity", "1e300", "--t-end", "10", "--n", "5", "--out", out},
            "leader_velocity = 1e+300 is invalid"},
           // Issue 28: a subnormal time (its segment's acceleration overflows).
           {{"simulate", "--scenario", "profile", "--profile", "0:1,5e-324:0", "--n", "5", "--out",
             out},
            "profile[1].t = 5e-324 is invalid: must be 0 or at least"},
           {{"simulate", "--scenario", "profile", "--profile", "3e-308:0,4e-308:2", "--n", "5",
             "--out", out},
            "profile[1].t = 4e-308 is invalid: the acceleration from the previous point"},
       }) {
    ExpectRefused(c, dir);
  }
}

TEST(HostileInputTest, OutputBeyondTheRowLimitIsRefused) {
  TempDir dir;
  ExpectRefused(
      {{"simulate", "--n", "5", "--t-end", "1000", "--dt", "1e-6", "--out", dir.file("big.csv")},
       "more than max_output_rows = 10000000"},
      dir);
  // Raised on request.
  const auto run = RunCli({"simulate", "--n", "2", "--t-end", "1", "--dt", "0.1",
                           "--max-output-rows", "5", "--out", dir.file("small.csv")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("gives 11 output rows"));
}

TEST(HostileInputTest, NonRegularScenarioFilesAreRefusedWithoutBlocking) {
  TempDir dir;
  TempDir inputs;
  const std::string fifo = inputs.file("scenario.toml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, inputs.path().string(), std::string("/dev/zero")}) {
    ExpectRefused(
        {{"simulate", path, "--n", "5", "--out", dir.file("out.csv")}, "must be a regular file"},
        dir);
  }
}

TEST(HostileInputTest, OutputNamingADeviceOrADirectoryIsRefusedAndLeftAlone) {
  TempDir dir;
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"simulate", "--n", "5", "--out", "/dev/full"}, "(it is a device)"},
           {{"simulate", "--n", "5", "--out", dir.path().string()}, "(it is a directory)"},
       }) {
    const auto run = RunCli(c.args);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_THAT(run.err, HasSubstr(c.message));
  }
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/full was replaced";
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(HostileInputTest, LostStandardOutputExitsNonZero) {
  for (const std::string& args :
       {std::string("simulate --n 5 --t-end 10"), std::string("stability --n 5 --json"),
        std::string("waves --n 5 --json"), std::string("--help"), std::string("simulate --help")}) {
    const std::string command =
        fmt::format("'{}' {} > /dev/full 2>/dev/null", PLATOON_CLI_PATH, args);
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << args;
    EXPECT_EQ(WEXITSTATUS(status), 1) << args;
  }
}

TEST(HostileInputTest, DivergedTransientExitsThreeWithNoNonFiniteNumber) {
  const auto run = RunCli({"transient", "--friction", "-1", "--n", "10", "--json"});
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_THAT(run.err, HasSubstr("ended diverged"));
  for (const char* bad : {"nan", "NaN", "inf", "Infinity"}) {
    EXPECT_THAT(run.out, ::testing::Not(HasSubstr(bad))) << bad;
  }
}

// SIGINT at any moment of a run, from its first millisecond (before a command polls for it)
// to the middle of the integration, ends it with 130 and leaves no file, not even an empty
// temporary one; a command that does not poll (stability) is ended at once the same way.
TEST(HostileInputTest, InterruptAtAnyMomentLeavesNoFile) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  const std::vector<std::vector<std::string>> runs = {
      {"simulate", "--n", "20000", "--t-end", "100000", "--dt", "100", "--out", out},
      {"stability", "--n", "3000", "--path-cap", "3000", "--dense-spectrum"},
      {"transient", "--n", "4000", "--out", out}};
  for (const auto& args : runs) {
    for (const int delay : {0, 2, 10, 40, 150}) {
      const int code = testing::RunCliSignalled(args, delay, SIGINT);
      // Before main() runs the default action ends the process (128 + 2): nothing was written.
      EXPECT_TRUE(code == 130 || code == 128 + SIGINT)
          << args[0] << " after " << delay << " ms: " << code;
      EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << args[0] << " after " << delay << " ms";
    }
  }
}

// An output that is an input of the run, under its own name or another (a hard link, a
// symbolic link), is refused with exit 2 before anything is written, for every command.
TEST(HostileInputTest, OutputsThatAreInputsAreRefused) {
  TempDir dir;
  const std::string scenario = dir.file("in.toml");
  const std::string table = dir.file("v.csv");
  const std::string scenario_text = "n = 5\nt_end = 2\n";
  const std::string table_text = "vehicle,gx\n1,6.1\n2,6.3\n";
  std::ofstream(scenario) << scenario_text;
  std::ofstream(table) << table_text;
  std::filesystem::create_hard_link(table, dir.file("hard.csv"));
  std::filesystem::create_symlink(table, dir.file("soft.svg"));
  const std::vector<std::string> model = {"--n", "2", "--vehicle-params", table};
  const auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), model.begin(), model.end());
    return args;
  };
  for (const auto& [args, message] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"simulate", scenario, "--out", scenario}, "is the input scenario file"},
           {with({"simulate", "--out", table}), "is the input vehicle_params"},
           {with({"simulate", "--out", dir.file("hard.csv")}), "is the input vehicle_params"},
           {with({"transient", "--out", dir.file("hard.csv")}), "is the input vehicle_params"},
           {with({"frequency", "--out", table}), "is the input vehicle_params"},
           {with({"frequency", "--plot", dir.file("soft.svg")}), "is the input vehicle_params"},
           {with({"sweep", "--param", "gv", "--values", "5,6", "--metrics", "stable", "--out",
                  table}),
            "is the input vehicle_params"},
       }) {
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << args[0] << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr(message)) << args[0];
    EXPECT_EQ(testing::Slurp(scenario), scenario_text);
    EXPECT_EQ(testing::Slurp(table), table_text);
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            4);
}

// The per-vehicle CSV that simulate --json writes after the run beside --out is checked before
// it: a directory there refuses the run (exit 2) with no --out written.
TEST(HostileInputTest, EveryOutputIsCheckedBeforeTheRun) {
  TempDir dir;
  std::filesystem::create_directory(dir.file("o.csv.vehicles.csv"));
  const auto run = RunCli({"simulate", "--n", "1001", "--t-end", "1", "--spread", "gx=0.1",
                           "--json", "--out", dir.file("o.csv")});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_THAT(run.err, HasSubstr("o.csv.vehicles.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.csv")));
}

// SIGINT or SIGTERM during the H-infinity search of every vehicle of a large platoon (minutes
// of work) ends it within a fraction of a second, with 130 and no file left, not even a
// temporary one.
TEST(HostileInputTest, SignalsStopTheNormsOfEveryVehiclePromptly) {
  TempDir dir;
  const std::vector<std::string> args = {"frequency",     "--n",   "20000",
                                         "--vehicles",    "all",   "--omega",
                                         "0.01:1:100000", "--out", dir.file("f.csv")};
  for (const int signal : {SIGINT, SIGTERM}) {
    for (const int delay : {300, 1500}) {
      const auto start = std::chrono::steady_clock::now();
      const int code = testing::RunCliSignalled(args, delay, signal);
      const double after_signal =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() -
          delay / 1000.0;
      EXPECT_EQ(code, 130) << "signal " << signal << " after " << delay << " ms";
      // Milliseconds on a quiet machine (the stop flag is polled before every O(N) evaluation);
      // the bound only separates "stops" from "runs on for minutes" and leaves room for a
      // loaded 2-core machine running other tests beside it.
      EXPECT_LT(after_signal, 5.0) << "signal " << signal << " after " << delay << " ms";
      EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
    }
  }
}

// Issue 28: CLI11 listed an unknown option last first ("not expected: 1e-9 --rtol"); the
// message names the option, its value and the command. Other extra arguments come in the
// order given.
TEST(HostileInputTest, UnknownOptionsAreNamedWithTheirValue) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"sweep", "--param", "n", "--values", "4", "--rtol", "1e-9", "--out", out},
            "rtol = \"1e-9\" is invalid: `platoon sweep` has no option --rtol"},
           {{"sweep", "--param", "n", "--values", "4", "--rtol=1e-9", "--out", out},
            "rtol = \"1e-9\" is invalid: `platoon sweep` has no option --rtol"},
           {{"stability", "a", "b"},
            "arguments = \"a\" \"b\" is invalid: `platoon stability` "
            "does not take them"},
       }) {
    ExpectRefused(c, dir);
  }
}

// Issue 28: values that made a run crawl through 10^8 tiny steps are refused with the rule
// (simulation/run_limits.h), in every command that steps in time.
TEST(HostileInputTest, AbsurdRatesAndTolerancesAreRefused) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  const std::string rate = "must be at most 1e6 in magnitude in a time-domain run";
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"simulate", "--n", "5", "--gv", "1e308", "--out", out},
            "gv = 1e+308 is invalid: " + rate},
           {{"simulate", "--n", "5", "--rtol", "1e-300", "--out", out},
            "rtol = 1e-300 is invalid: must be >= 1e-14"},
           {{"simulate", "--n", "5", "--disturbance", "sine:3:1:0:1e15", "--out", out},
            "the angular frequency W of a sine must be at most 1e6 rad/s"},
           {{"simulate", "--n", "3", "--friction", "1,2,-2e6", "--out", out},
            "friction[vehicle 3] = -2000000 is invalid: " + rate},
           {{"transient", "--n", "5", "--gx", "1e7", "--out", out}, "gx = 10000000 is invalid"},
           {{"transient", "--n", "5", "--rtol", "1e-15", "--out", out}, "rtol = 1e-15 is invalid"},
           {{"sweep", "--param", "leader_coupling", "--values", "0,1e9", "--metrics",
             "total_abs_error", "--out", out},
            "(at the grid point leader_coupling = 1000000000)"},
       }) {
    ExpectRefused(c, dir);
  }
  // At the limits the runs go (1e6 and 1e-14 are taken).
  const auto run = RunCli({"simulate", "--n", "3", "--t-end", "1", "--rtol", "1e-14"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// Issue 28: a dangling symbolic link as reproduce's --out (or above it) was reported as
// "cannot create the directory (File exists)".
TEST(HostileInputTest, DanglingLinkAsOutputDirectoryIsNamed) {
  TempDir dir;
  const TempDir links;
  const std::string link = links.file("figures");
  std::filesystem::create_symlink(dir.file("gone/deeper"), link);
  for (const std::string& out : {link, link + "/sub"}) {
    const auto run = RunCli({"reproduce", "--quick", "--out", out});
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_THAT(run.err, HasSubstr(fmt::format("\"{}\" is a symbolic link to \"{}\", which does "
                                               "not exist",
                                               link, dir.file("gone/deeper"))));
    EXPECT_THAT(run.err, ::testing::Not(HasSubstr("File exists")));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// Issue 28: a plain --out (or --plot) that is a symbolic link to nothing was silently replaced
// by a regular file. One rule for every output (OutputTarget): a link to nothing is refused
// with exit 2 naming the path and where it points, and nothing is written; a link to a file
// is written through, the link kept.
TEST(HostileInputTest, OutputThroughASymbolicLink) {
  TempDir dir;
  const std::string dangling = dir.file("dangling.csv");
  std::filesystem::create_symlink(dir.file("gone.csv"), dangling);
  const std::string dangling_plot = dir.file("dangling.png");
  std::filesystem::create_symlink(dir.file("gone.png"), dangling_plot);
  const auto names = [&] {
    std::vector<std::string> list;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
      list.push_back(e.path().filename().string());
    }
    std::sort(list.begin(), list.end());
    return list;
  };
  const std::vector<std::string> before = names();
  for (const auto& [args, field, link, target] :
       std::vector<std::tuple<std::vector<std::string>, std::string, std::string, std::string>>{
           {{"simulate", "--n", "3", "--t-end", "2", "--out", dangling},
            "out",
            dangling,
            "gone.csv"},
           {{"transient", "--n", "4", "--out", dangling}, "out", dangling, "gone.csv"},
           {{"frequency", "--n", "4", "--out", dangling}, "out", dangling, "gone.csv"},
           {{"frequency", "--n", "4", "--plot", dangling_plot}, "plot", dangling_plot, "gone.png"},
           {{"sweep", "--param", "gv", "--values", "5,6", "--metrics", "stable", "--out", dangling},
            "out",
            dangling,
            "gone.csv"},
           {{"waves", "--n", "4", "--out", dangling}, "out", dangling, "gone.csv"},
       }) {
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << args[0] << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr(fmt::format("{} = \"{}\" is invalid: it is a symbolic link to "
                                               "\"{}\", which leads to no file",
                                               field, link, dir.file(target))))
        << args[0];
    EXPECT_EQ(names(), before) << args[0];
    EXPECT_TRUE(std::filesystem::is_symlink(link)) << args[0];
  }
  std::ofstream(dir.file("real.csv")) << "old\n";
  const std::string live = dir.file("live.csv");
  std::filesystem::create_symlink(dir.file("real.csv"), live);
  const auto run = RunCli({"simulate", "--n", "3", "--t-end", "2", "--out", live});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(std::filesystem::is_symlink(live));
  EXPECT_EQ(testing::Slurp(dir.file("real.csv")).rfind("t,e_0,e_1,e_2,e_3\n", 0), 0u);
}

// Found re-checking issue 28: --profile with the default scenario leader-step (or initial) was
// ignored without a word, and the run followed a leader step instead.
TEST(HostileInputTest, ProfileNeedsScenarioProfile) {
  TempDir dir;
  const std::string out = dir.file("out.csv");
  ExpectRefused({{"simulate", "--profile", "0:1,5:0", "--n", "5", "--out", out},
                 "profile = \"0:1,5:0\" is invalid: is the leader of scenario \"profile\" only "
                 "(here scenario = \"leader-step\")"},
                dir);
  ExpectRefused(
      {{"simulate", "--scenario", "initial", "--profile", "0:1", "--n", "5", "--out", out},
       "(here scenario = \"initial\")"},
      dir);
  const TempDir scenarios;
  const std::string toml = scenarios.file("s.toml");
  std::ofstream(toml) << "n = 5\nprofile = [[0, 1], [5, 0.5]]\n";
  ExpectRefused({{"simulate", toml, "--out", out}, "profile = \"0:1,5:0.5\" is invalid"}, dir);
  const auto run = RunCli({"simulate", "--scenario", "profile", "--profile", "0:1,5:0", "--n", "5",
                           "--t-end", "10", "--out", out});
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// Issue 28: sweeping n, the base's unused n = 250 was named ("must hold one value per
// follower, n = 250"); it is the grid point's n.
TEST(HostileInputTest, SweepingNNamesThePointsN) {
  TempDir dir;
  ExpectRefused({{"sweep", "--param", "n", "--values", "4", "--friction", "1,2,3", "--metrics",
                  "stable", "--out", dir.file("x.csv")},
                 "friction = [3 values] is invalid: must hold one value per follower, n = 4"},
                dir);
  const auto run = RunCli({"sweep", "--param", "n", "--values", "3", "--friction", "1,2,3",
                           "--metrics", "stable", "--out", dir.file("y.csv")});
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// Found re-checking issue 28: transient --n-list named the unused default ("must hold one value
// per follower, n = 250"), as sweep did; it is the first size of the list that the value does
// not fit, and nothing is written.
TEST(HostileInputTest, TransientNListNamesTheListsN) {
  TempDir dir;
  ExpectRefused({{"transient", "--n-list", "3,4", "--gx", "1,2,3", "--out", dir.file("t.csv")},
                 "gx = [3 values] is invalid: must hold one value per follower, n = 4"},
                dir);
  const auto run = RunCli({"transient", "--n-list", "3", "--gx", "6,6.2,6.4"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
}

// Issue 28: a grid value listed twice was computed again on every resume, and a seed
// 2^53 + 1 silently became 2^53.
TEST(HostileInputTest, SweepGridsAreExact) {
  TempDir dir;
  const std::string out = dir.file("x.csv");
  for (const RefusedCase& c : std::vector<RefusedCase>{
           {{"sweep", "--param", "gx", "--values", "1,2,1", "--metrics", "stable", "--out", out},
            "values (gx) = 1 is invalid: is listed twice"},
           {{"sweep", "--param", "seed", "--values", "9007199254740993", "--spread", "gx=0.1",
             "--metrics", "stable", "--out", out},
            "values (seed) = \"9007199254740993\" is invalid: seed must be an integer in [0, "
            "2^53]"},
       }) {
    ExpectRefused(c, dir);
  }
}

}  // namespace
}  // namespace platoon
