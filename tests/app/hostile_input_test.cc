// Inputs a hostile or careless user gives: each is refused with exit 2 and one line naming the
// field, the value and the rule, leaves no file behind and leaves what was there untouched; a
// lost write exits non-zero.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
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
        std::string("waves --n 5 --json")}) {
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
      {"stability", "--n", "3000", "--path-cap", "3000"},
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

}  // namespace
}  // namespace platoon
