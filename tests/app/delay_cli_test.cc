// The delayed platoon from the command line: simulate, transient and sweep take the three
// delays, the method of steps reports its history, and bad input exits 2 naming the field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

TEST(DelayCliTest, ZeroDelaysWriteTheDelayFreeCsvBitwise) {
  const std::vector<std::string> base = {"simulate", "--preset", "ploeg-cacc", "--n", "8",
                                         "--t-end", "20", "--dt", "0.5", "--quantities", "x,v"};
  const auto plain = RunCli(base);
  std::vector<std::string> zero = base;
  for (const char* o : {"--sensing-delay", "--comm-delay", "--actuation-delay"}) {
    zero.push_back(o);
    zero.push_back("0");
  }
  const auto zeros = RunCli(zero);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(zeros.exit_code, 0) << zeros.err;
  EXPECT_EQ(plain.out, zeros.out);
}

TEST(DelayCliTest, SimulateReportsTheMethodOfStepsAndItsHistory) {
  TempDir dir;
  const auto run = RunCli({"simulate", "--preset", "ploeg-cacc", "--n", "8", "--t-end", "20",
                           "--sensing-delay", "0.1", "--comm-delay", "0.2", "--actuation-delay",
                           "0.05", "--leader-sine", "0.5:1", "--json", "--out", dir.file("d.csv")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["solver"]["integrator"], "dopri5");
  EXPECT_THAT(j["solver"]["method"].get<std::string>(), HasSubstr("method of steps"));
  // 4 blocks x 9 vehicles x 40 bytes per step kept.
  const std::int64_t steps = j["solver"]["history_steps"];
  EXPECT_EQ(j["solver"]["history_bytes"].get<std::int64_t>(), steps * 4 * 9 * 40);
}

TEST(DelayCliTest, BadDelaysExit2NamingTheField) {
  const auto run = [](std::vector<std::string> extra) {
    std::vector<std::string> args = {"simulate", "--n", "5", "--t-end", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCli(args);
  };
  for (const char* bad : {"-0.1", "nan", "2e4"}) {
    const auto r = run({"--sensing-delay", bad});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr("sensing_delay")) << bad;
  }
  const auto rational = run({"--sensing-delay", "0.1", "--integrator", "rational"});
  EXPECT_EQ(rational.exit_code, 2);
  EXPECT_THAT(rational.err, HasSubstr("integrator = \"rational\" is invalid: does not take delays"));
  // Delays 0.001 and 1000.001 s: 303 x (1e6 + 1) samples.
  const auto history = RunCli({"simulate", "--n", "100", "--t-end", "1", "--sensing-delay", "1000",
                               "--actuation-delay", "0.001"});
  EXPECT_EQ(history.exit_code, 2);
  EXPECT_THAT(history.err, HasSubstr("sensing_delay = 1000 is invalid: the history would keep"));
  for (const char* sine : {"0:1", "1:-2", "1", "inf:1"}) {
    const auto r = run({"--leader-sine", sine});
    EXPECT_EQ(r.exit_code, 2) << sine;
    EXPECT_THAT(r.err, HasSubstr("leader_sine")) << sine;
  }
}

TEST(DelayCliTest, TransientAndSweepTakeTheDelays) {
  const auto transient = RunCli({"transient", "--n", "10", "--actuation-delay", "0.05", "--json"});
  ASSERT_EQ(transient.exit_code, 0) << transient.err;
  const auto j = nlohmann::json::parse(transient.out);
  EXPECT_TRUE(j["measured"]["converged"].get<bool>());
  EXPECT_GT(j["measured"]["total_abs_error"].get<double>(), 0.0);
  const auto sensing = RunCli({"transient", "--n", "10", "--sensing-delay", "0.05"});
  EXPECT_EQ(sensing.exit_code, 2);
  EXPECT_THAT(sensing.err, HasSubstr("sensing_delay = 0.05 is invalid"));
  TempDir dir;
  const auto sweep = RunCli({"sweep", "--n", "10", "--param", "actuation_delay", "--values",
                             "0,0.05", "--metrics", "total_abs_error", "--out", dir.file("s.csv")});
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  const testing::Csv csv = testing::ReadCsv(dir.file("s.csv"));
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_NE(csv.rows[0][1], csv.rows[1][1]);
}

}  // namespace
}  // namespace platoon
