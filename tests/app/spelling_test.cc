// The spellings of long options (app/spelling.h): the Python spelling taken as an alias, the
// nearest option suggested for a misspelled one, and the version from its one place.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>

#include "platoon/common/version.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunCli;

TEST(SpellingTest, UnderscoreSpellingIsTheHyphenatedOption) {
  const auto hyphen = RunCli({"simulate", "--n", "3", "--t-end", "2", "--rho-v", "0.45"});
  const auto underscore = RunCli({"simulate", "--n", "3", "--t_end", "2", "--rho_v=0.45"});
  ASSERT_EQ(hyphen.exit_code, 0) << hyphen.err;
  ASSERT_EQ(underscore.exit_code, 0) << underscore.err;
  EXPECT_EQ(underscore.out, hyphen.out);
  // Values are left alone, and so is everything after a bare "--".
  const auto value = RunCli({"simulate", "--n", "3", "--t-end", "1", "--profile", "0:1,a_b"});
  EXPECT_EQ(value.exit_code, 2);
  EXPECT_THAT(value.err, HasSubstr("a_b"));
}

TEST(SpellingTest, MisspelledOptionsGetTheNearest) {
  const struct {
    std::vector<std::string> args;
    std::string suggestion;
  } cases[] = {
      {{"simulate", "--rhov", "0.4"}, "did you mean --rho-v?"},
      {{"simulate", "--frction", "2"}, "did you mean --friction?"},
      {{"frequency", "--vehicle", "3"}, "did you mean --vehicles?"},
      {{"stability", "--critical-dealy", "sensing"}, "did you mean --critical-delay?"},
      {{"simulate", "--tend", "5"}, "did you mean --t-end?"},
  };
  for (const auto& c : cases) {
    const auto run = RunCli(c.args);
    EXPECT_EQ(run.exit_code, 2) << c.args[1];
    EXPECT_THAT(run.err, HasSubstr(c.suggestion)) << run.err;
  }
  const auto far = RunCli({"simulate", "--zzzz", "1"});
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_THAT(far.err, Not(HasSubstr("did you mean")));
}

TEST(SpellingTest, VersionIsTheProjectVersion) {
  const auto run = RunCli({"--version"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, std::string(Version()) + "\n");
  EXPECT_TRUE(std::regex_match(std::string(Version()), std::regex(R"(\d+\.\d+\.\d+)")));
}

}  // namespace
}  // namespace platoon
