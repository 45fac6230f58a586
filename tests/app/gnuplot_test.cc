// The gnuplot driver (app/gnuplot.cc) runs gnuplot without a shell and never writes a file
// name into a gnuplot command: names that would inject a shell command (an apostrophe) or a
// gnuplot command (a newline) are plain names. Each injection runs `touch $PLATOON_PWNED`; the
// test fails if that file appears. (The `reproduce --out` directory and Python's plot= and
// out= are tested in python/tests/test_reproduce.py and test_frequency.py.)

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "test_util.h"

namespace platoon {
namespace {

using testing::RunCli;
using testing::TempDir;

TEST(GnuplotTest, PlotNamesAreDataNotCommands) {
  TempDir dir;
  const std::string pwned = dir.file("pwned");
  ::setenv("PLATOON_PWNED", pwned.c_str(), 1);
  for (const std::string name : {
           "f';touch $PLATOON_PWNED;'.png",                // the shell, around the script name
           "b\nsystem(\"touch $PLATOON_PWNED\")\n.png",    // gnuplot, by a newline in `set output`
           "c'\nsystem('touch $PLATOON_PWNED')\n'.svg",    // both
           "it's fine.svg",
       }) {
    const std::string plot = (dir.path() / name).string();
    const auto run = RunCli({"frequency", "--n", "10", "--plot", plot});
    EXPECT_EQ(run.exit_code, 0) << name << ": " << run.err;
    EXPECT_TRUE(std::filesystem::is_regular_file(plot)) << name;
    EXPECT_GT(std::filesystem::file_size(plot), 1000u) << name;
    EXPECT_FALSE(std::filesystem::exists(pwned)) << name << " ran the injected command";
    std::filesystem::remove(plot);
  }
  ::unsetenv("PLATOON_PWNED");
  // Nothing else was left behind (scripts, logs, temporary images).
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace platoon
