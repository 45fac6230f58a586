#include "platoon/study/sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

SweepSpec SmallSweep() {
  SweepSpec s;
  s.base.n = 12;
  s.axes = {ParseSweepAxis("friction", "1.6:2.4:3"), ParseSweepAxis("rho_v", "0.38,0.42")};
  s.metrics = {"total_abs_error", "half_period", "stable", "c_plus"};
  return s;
}

TEST(SweepTest, ParsesRangesAndLists) {
  EXPECT_EQ(ParseSweepAxis("friction", "1.4:2.8:8").values,
            (std::vector<double>{1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 2.8}));
  EXPECT_EQ(ParseSweepAxis("rho-v", "0.34,0.36").values, (std::vector<double>{0.34, 0.36}));
  EXPECT_EQ(ParseSweepAxis("n", "10:1000:1").values, (std::vector<double>{10}));
  const auto error = [](const char* p, const char* v) {
    try {
      ParseSweepAxis(p, v);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(error("speed", "1,2"), HasSubstr("param = \"speed\" is invalid"));
  EXPECT_THAT(error("gx", ""), HasSubstr("must not be empty"));
  EXPECT_THAT(error("gx", "1,x"), HasSubstr("must be a number"));
  EXPECT_THAT(error("gx", "1:2:0"), HasSubstr("count must be an integer >= 1"));
  EXPECT_THAT(error("gx", "1:2"), HasSubstr("start:stop:count"));
  EXPECT_THAT(error("rho_v", "0.2,1.5"), HasSubstr("must be in [0, 1]"));
  EXPECT_THAT(error("n", "10,2.5"), HasSubstr("integer"));
  EXPECT_THAT(error("gv", "1,nan"), HasSubstr("finite"));
}

// The grid point's metrics equal a direct evaluation (no mix-up of points between threads),
// and the CSV is byte-identical for 1 and 2 threads.
TEST(SweepTest, SameCsvWhateverTheThreadCount) {
  testing::TempDir dir;
  SweepSpec s = SmallSweep();
  s.threads = 1;
  RunSweep(s, dir.file("one.csv"), false);
  s.threads = 2;
  RunSweep(s, dir.file("two.csv"), false);
  const std::string one = testing::Slurp(dir.file("one.csv"));
  EXPECT_EQ(one, testing::Slurp(dir.file("two.csv")));
  const testing::Csv csv = testing::ParseCsv(one);
  EXPECT_EQ(csv.header, (std::vector<std::string>{"friction", "rho_v", "total_abs_error",
                                                  "half_period", "stable", "c_plus"}));
  ASSERT_EQ(csv.rows.size(), 6u);
  EXPECT_EQ(csv.rows[3][0], 2.0);
  EXPECT_EQ(csv.rows[3][1], 0.42);
  PlatoonParams p = s.base;
  p.friction = 2.0;
  p.rho_v = 0.42;
  const auto direct = EvaluateMetrics(p, {"total_abs_error"}, TransientOptions{});
  EXPECT_EQ(csv.rows[3][2], std::strtod(direct[0].c_str(), nullptr));
}

// An interrupted sweep (stopped after 2 points, with a torn half line appended as a kill
// mid-write would leave) resumed with `resume` gives exactly the uninterrupted CSV.
TEST(SweepTest, ResumeAfterInterruptionGivesTheSameCsv) {
  testing::TempDir dir;
  SweepSpec s = SmallSweep();
  s.threads = 1;
  RunSweep(s, dir.file("full.csv"), false);

  int started = 0;
  const SweepOutcome partial =
      RunSweep(s, dir.file("part.csv"), false, {}, [&] { return started++ >= 2; });
  EXPECT_TRUE(partial.interrupted);
  EXPECT_EQ(partial.computed, 2);
  std::ofstream(dir.file("part.csv"), std::ios::app) << "2.4,0.38,12";  // torn row
  s.threads = 2;
  const SweepOutcome resumed = RunSweep(s, dir.file("part.csv"), true);
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.reused, 2);
  EXPECT_EQ(resumed.computed, 4);
  EXPECT_EQ(testing::Slurp(dir.file("part.csv")), testing::Slurp(dir.file("full.csv")));
  // Resuming a finished sweep computes nothing.
  EXPECT_EQ(RunSweep(s, dir.file("part.csv"), true).computed, 0);
}

TEST(SweepTest, ResumeRejectsAnotherSweepsFile) {
  testing::TempDir dir;
  std::ofstream(dir.file("other.csv")) << "gx,stable\n1,true\n";
  EXPECT_THROW(RunSweep(SmallSweep(), dir.file("other.csv"), true), std::invalid_argument);
  EXPECT_EQ(testing::Slurp(dir.file("other.csv")), "gx,stable\n1,true\n");  // left untouched
}

TEST(SweepTest, RejectsBadSpecs) {
  SweepSpec s = SmallSweep();
  s.metrics = {"speed"};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = SmallSweep();
  s.axes.push_back(s.axes[0]);
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = SmallSweep();
  s.axes.clear();
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

TEST(SweepTest, CliWritesCsvAndRejectsBadInput) {
  testing::TempDir dir;
  const auto run =
      testing::RunCli({"sweep", "--param", "rho_v", "--values", "0.36:0.44:3", "--n", "10",
                       "--metrics", "total_abs_error,stable", "--out", dir.file("s.csv")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("3/3 points"));
  EXPECT_EQ(testing::ReadCsv(dir.file("s.csv")).rows.size(), 3u);
  const auto bad = testing::RunCli(
      {"sweep", "--param", "rho_v", "--values", "0.3:0.4:0", "--out", dir.file("bad.csv")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("count must be an integer >= 1"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.csv")));
}

}  // namespace
}  // namespace platoon
