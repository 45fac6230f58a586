// End-to-end tests of `platoon stability` on delayed platoons: the delayed keys of --json, the
// critical delay, the text output and the refusals (exit 2 naming field, value and rule).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;

const std::vector<std::string> kSmall = {"--n", "5", "--headway", "0.3", "--rho-x", "0.3",
                                         "--rho-v", "0.3", "--gx", "2", "--gv", "3"};

std::vector<std::string> With(std::vector<std::string> head, const std::vector<std::string>& tail) {
  head.insert(head.end(), tail.begin(), tail.end());
  return head;
}

TEST(DelayStabilityCliTest, JsonReportsTheDelayedKeys) {
  const auto run = RunCli(With({"stability", "--json", "--sensing-delay", "0.1",
                                "--actuation-delay", "0.02"},
                               kSmall));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["unstable_roots_method"], "argument principle");
  ASSERT_TRUE(j["unstable_roots"].is_number_integer());
  EXPECT_EQ(j["delay_stable"], j["unstable_roots"].get<int>() == 0);
  EXPECT_EQ(j["stable"], j["delay_stable"]);
  ASSERT_TRUE(j["rightmost_roots"].is_array());
  ASSERT_EQ(j["rightmost_roots"].size(), 6u);
  EXPECT_EQ(j["rightmost_roots"][0].size(), 2u);
  EXPECT_THAT(j["rightmost_roots_method"].get<std::string>(), HasSubstr("Chebyshev collocation ("));
  // The collocation's count of roots with Re >= 0 among the rightmost agrees with the count.
  int right = 0;
  for (const auto& z : j["rightmost_roots"]) right += z[0].get<double>() >= 0;
  if (right < 6) {
    EXPECT_EQ(right, j["unstable_roots"].get<int>());
  }
  EXPECT_FALSE(j.contains("critical_delay"));
}

TEST(DelayStabilityCliTest, RightmostRootsAreNullAboveTheCap) {
  const auto run = RunCli({"stability", "--json", "--n", "300", "--headway", "0.5",
                           "--sensing-delay", "0.01", "--no-path"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_TRUE(j["rightmost_roots"].is_null());
  EXPECT_TRUE(j["rightmost_roots_method"].is_null());
  EXPECT_THAT(j["rightmost_roots_reason"].get<std::string>(), HasSubstr("exceeds its cap"));
}

TEST(DelayStabilityCliTest, CriticalDelayInJsonAndText) {
  const auto run = RunCli(With({"stability", "--json", "--actuation-delay", "0.02",
                                "--critical-delay", "sensing"},
                               kSmall));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  ASSERT_TRUE(j["critical_delay"].is_number()) << j.dump();
  EXPECT_GT(j["critical_delay"].get<double>(), 0.0);
  EXPECT_GT(j["crossing_frequency"].get<double>(), 0.0);
  EXPECT_EQ(j["critical_delay_kind"], "sensing");
  EXPECT_EQ(j["critical_delay_counts"]["above"].get<int>() -
                j["critical_delay_counts"]["below"].get<int>(),
            2);
  EXPECT_TRUE(j["critical_delay_refined"].get<bool>());
  const auto bracket = j["critical_delay_bracket"].get<std::vector<double>>();
  ASSERT_EQ(bracket.size(), 2u);
  EXPECT_LE(bracket[0], j["critical_delay"].get<double>());
  EXPECT_GE(bracket[1], j["critical_delay"].get<double>());
  const auto text = RunCli(With({"stability", "--actuation-delay", "0.02", "--critical-delay",
                                 "sensing"},
                                kSmall));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("critical sensing_delay: "));
  EXPECT_THAT(text.out, HasSubstr("crossing frequency"));
  EXPECT_THAT(text.out, HasSubstr("characteristic roots with Re >= 0"));
}

TEST(DelayStabilityCliTest, NoCriticalDelayIsNullWithTheReason) {
  const auto run = RunCli({"stability", "--json", "--n", "1", "--critical-delay", "sensing",
                           "--delay-cap", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_TRUE(j["critical_delay"].is_null());
  EXPECT_TRUE(j["crossing_frequency"].is_null());
  // One follower: its own terms are not delayed, and the leader is the input.
  EXPECT_THAT(j["critical_delay_reason"].get<std::string>(),
              HasSubstr("does not move the characteristic roots"));
}

TEST(DelayStabilityCliTest, RefusesBadInput) {
  const auto kind = RunCli({"stability", "--critical-delay", "radar"});
  EXPECT_EQ(kind.exit_code, 2);
  EXPECT_THAT(kind.err, HasSubstr("critical_delay = radar is invalid: must be one of sensing, "
                                  "comm, actuation"));
  const auto cap = RunCli({"stability", "--critical-delay", "sensing", "--delay-cap", "-1"});
  EXPECT_EQ(cap.exit_code, 2);
  EXPECT_THAT(cap.err, HasSubstr("delay_cap = -1 is invalid"));
  const auto comm = RunCli({"stability", "--n", "5", "--critical-delay", "comm"});
  EXPECT_EQ(comm.exit_code, 2);
  EXPECT_THAT(comm.err, HasSubstr("comm_delay"));
}

}  // namespace
}  // namespace platoon
