// `platoon sweep --mpi` as far as a plain test process can see it (the runs under mpirun are
// tests/mpi/mpi_sweep_test.py): the flag in a build without MPI, and the --json keys of the
// distribution, which a threaded sweep reports too.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

TEST(SweepMpiCliTest, MpiFlagInABuildWithoutMpiExitsTwo) {
  if (PLATOON_WITH_MPI) GTEST_SKIP() << "this build has MPI (tests/mpi run --mpi)";
  const TempDir dir;
  const auto run =
      RunCli({"sweep", "--mpi", "--param", "n", "--values", "10,20", "--out", dir.file("s.csv")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("mpi = true is invalid: this platoon is built without MPI"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.csv")));
}

TEST(SweepMpiCliTest, JsonReportsRanksAndSecondsPerPoint) {
  const TempDir dir;
  const auto run = RunCli({"sweep", "--param", "n", "--values", "10,20", "--threads", "2", "--out",
                           dir.file("s.csv"), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j.at("ranks"), 1);
  EXPECT_GT(j.at("seconds_per_point").get<double>(), 0.0);
  const auto again = RunCli({"sweep", "--param", "n", "--values", "10,20", "--out",
                             dir.file("s.csv"), "--resume", "--json"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(nlohmann::json::parse(again.out).at("seconds_per_point").is_null());  // none run
}

}  // namespace
}  // namespace platoon
