// End-to-end tests of `platoon frequency` with delays and --min-headway (issue 24, items 1, 4).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <set>

#include "platoon/analysis/family_frequency.h"
#include "platoon/model/presets.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using testing::RunCli;
using testing::TempDir;

// Bad delays exit 2 naming the field: negative, not finite, beyond 1e4 s; a communication delay
// without feedforward; an actuation delay on order 2; any delay on the ring.
TEST(FrequencyDelayCliTest, BadDelaysExitTwoNamingTheField) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--preset", "ploeg-cacc", "--sensing-delay", "-0.1"}, "sensing_delay"},
      {{"--preset", "ploeg-cacc", "--comm-delay", "nan"}, "comm_delay"},
      {{"--preset", "ploeg-cacc", "--actuation-delay", "inf"}, "actuation_delay"},
      {{"--preset", "ploeg-cacc", "--comm-delay", "2e4"}, "comm_delay"},
      {{"--preset", "acc", "--comm-delay", "0.1"}, "comm_delay"},
      {{"--order", "2", "--actuation-delay", "0.1"}, "actuation_delay"},
      {{"--topology", "circular", "--sensing-delay", "0.1"}, "sensing_delay"},
      {{"--preset", "ploeg-cacc", "--comm-delay", "0.1", "--min-headway", "--headway-cap", "-1"},
       "headway_cap"},
      {{"--preset", "ploeg-cacc", "--min-headway", "--n-list", "2,4"}, "n_list"},
      {{"--preset", "ploeg-cacc", "--n", "1", "--min-headway"}, "n = 1"},
  };
  for (const auto& [extra, field] : cases) {
    std::vector<std::string> args = {"frequency"};
    if (std::find(extra.begin(), extra.end(), "--n") == extra.end()) {
      args.insert(args.end(), {"--n", "4"});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << field << ": " << run.out;
    EXPECT_THAT(run.err, HasSubstr(field)) << field;
  }
}

// A delayed member's --json: the library's stability verdict is undecided for delayed members
// today, so the norms are absent with the reason; the Bode CSV's phase is continuous (no jump
// of 360 degrees between neighbours) and falls with the delay: about -i theta w at high w.
TEST(FrequencyDelayCliTest, DelayedJsonAndContinuousBodePhase) {
  TempDir dir;
  const std::string csv = dir.file("bode.csv");
  const auto run = RunCli({"frequency", "--preset", "ploeg-cacc", "--n", "6", "--comm-delay", "0.2",
                           "--vehicles", "1,6", "--out", csv, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  if (j["stable"].is_null()) {
    EXPECT_TRUE(j["hinf_norm"].is_null());
    EXPECT_THAT(j["reason"].get<std::string>(), HasSubstr("undecided"));
  }
  const testing::Csv bode = testing::ReadCsv(csv);
  ASSERT_EQ(bode.header, (std::vector<std::string>{"omega", "mag_1", "phase_1", "mag_6", "phase_6"}));
  // Continuous: each step turns by less than 180 degrees (T_6's true turn per step of the
  // automatic grid is at most 6 x 22.5 degrees of the delay plus the rational part's), and
  // the phase is arg T_i (the library's principal value) modulo 360 to 1e-6 degrees.
  PlatoonParams p;
  ApplyPreset(Preset::kPloegCacc, p);
  p.n = 6;
  p.comm_delay = 0.2;
  const FamilyTransfer tf(p);
  double largest_step = 0.0;
  for (std::size_t k = 0; k < bode.rows.size(); ++k) {
    if (k > 0) largest_step = std::max(largest_step, std::abs(bode.rows[k][4] - bode.rows[k - 1][4]));
    if (k % 97 != 0) continue;
    std::vector<std::complex<double>> t;
    ASSERT_TRUE(tf.EvaluateAll({0.0, bode.rows[k][0]}, t));
    for (const auto& [column, vehicle] : {std::pair{2, 0}, std::pair{4, 5}}) {
      const double principal = std::arg(t[static_cast<std::size_t>(vehicle)]) * 180 / M_PI;
      EXPECT_NEAR(std::remainder(bode.rows[k][static_cast<std::size_t>(column)] - principal, 360.0),
                  0.0, 1e-6) << k;
    }
  }
  EXPECT_LT(largest_step, 180.0);
  // At 1e3 rad/s each CACC vehicle adds e^{-j w theta_c} / (1 + j w h) (Gamma's high-frequency
  // limit): vehicle 6 is 5 theta_c w rad behind vehicle 1, and 5 x 90 degrees of the 1 + j w h.
  const std::vector<double>& last = bode.rows.back();
  EXPECT_EQ(last[0], 1e3);
  const double expected = -(5 * 0.2 * 1e3 * 180 / M_PI + 5 * std::atan(0.5 * 1e3) * 180 / M_PI);
  EXPECT_NEAR(last[4] - last[2], expected, 1.0);
}

// --min-headway --json: the documented keys. Delay-free ACC (the library decides its
// stability): between 3.1 and 3.3 s; delay-free CACC: the infimum 0, not attained; a delayed
// CACC with the library's undecided verdict: null with the reason.
TEST(FrequencyDelayCliTest, MinHeadwayJson) {
  const auto acc = RunCli({"frequency", "--preset", "acc", "--n", "5", "--min-headway", "--json"});
  ASSERT_EQ(acc.exit_code, 0) << acc.err;
  const nlohmann::json a = nlohmann::json::parse(acc.out);
  EXPECT_EQ(testing::JsonKeys(a),
            (std::set<std::string>{"n", "model", "min_headway", "min_headway_attained",
                                   "headway_lower", "headway_cap", "headway_tolerance",
                                   "string_stable_tolerance", "at_min_headway", "analyses"}));
  EXPECT_GT(a["min_headway"].get<double>(), 3.1);
  EXPECT_LT(a["min_headway"].get<double>(), 3.3);
  EXPECT_EQ(a["headway_cap"].get<double>(), 10.0);
  EXPECT_EQ(a["headway_tolerance"].get<double>(), 1e-6);
  const auto cacc = RunCli({"frequency", "--preset", "ploeg-cacc", "--n", "5", "--min-headway", "--json"});
  ASSERT_EQ(cacc.exit_code, 0) << cacc.err;
  const nlohmann::json c = nlohmann::json::parse(cacc.out);
  EXPECT_EQ(c["min_headway"].get<double>(), 0.0);
  EXPECT_FALSE(c["min_headway_attained"].get<bool>());
  const auto delayed = RunCli({"frequency", "--preset", "ploeg-cacc", "--n", "5", "--comm-delay",
                               "0.1", "--min-headway", "--json"});
  ASSERT_EQ(delayed.exit_code, 0) << delayed.err;
  const nlohmann::json d = nlohmann::json::parse(delayed.out);
  if (d["min_headway"].is_null()) { EXPECT_FALSE(d["reason"].get<std::string>().empty()); }
  const auto text = RunCli({"frequency", "--preset", "acc", "--n", "5", "--min-headway"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("min headway: "));
  const auto capped = RunCli({"frequency", "--preset", "acc", "--n", "5", "--min-headway",
                              "--headway-cap", "1", "--json"});
  ASSERT_EQ(capped.exit_code, 0) << capped.err;
  const nlohmann::json k = nlohmann::json::parse(capped.out);
  EXPECT_TRUE(k["min_headway"].is_null());
  EXPECT_THAT(k["reason"].get<std::string>(), HasSubstr("cap"));
}

}  // namespace
}  // namespace platoon
