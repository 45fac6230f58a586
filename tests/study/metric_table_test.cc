#include "platoon/study/metric_table.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/critical_delay.h"
#include "platoon/analysis/family_stability.h"
#include "platoon/analysis/minimum_headway.h"
#include "platoon/analysis/stability.h"
#include "platoon/analysis/transient.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/model/presets.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> AllNames() {
  std::vector<std::string> names;
  for (const Metric& m : MetricTable()) names.emplace_back(m.name);
  return names;
}

TEST(MetricTableTest, EveryMetricHasHelpUnitNeedAndExtraction) {
  std::set<std::string_view> names;
  for (const Metric& m : MetricTable()) {
    SCOPED_TRACE(std::string(m.name));
    EXPECT_FALSE(m.name.empty());
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate name";
    EXPECT_FALSE(m.help.empty());
    EXPECT_FALSE(m.unit.empty());
    EXPECT_NE(m.extract, nullptr);
    EXPECT_FALSE(NeedsText(m.needs).empty()) << "needs nothing";
    EXPECT_EQ(FindMetric(m.name), &m);
    // Flags and words have no unit; numbers have one ("1" when dimensionless).
    EXPECT_EQ(m.unit == "-", m.kind != MetricKind::kNumber);
  }
  EXPECT_EQ(FindMetric("speed"), nullptr);
  try {
    SelectMetrics({"stable", "speed"});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("metrics = \"speed\" is invalid"));
    for (const std::string& name : AllNames()) EXPECT_THAT(e.what(), HasSubstr(name));
  }
}

// The sweep's help is built from the table: every metric with its unit.
TEST(MetricTableTest, CliHelpListsEveryMetric) {
  const auto run = testing::RunCli({"sweep", "--help"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const Metric& m : MetricTable()) {
    EXPECT_THAT(run.out, HasSubstr(fmt::format("{} [{}; {}]: {}", m.name, m.unit,
                                               MetricScopeName(m.scope), m.help)));
  }
}

// All metrics at one point agree with the analyses called directly, and each value has the
// type its kind says.
TEST(MetricTableTest, EvaluatesEveryMetricAsTheAnalysesDo) {
  PlatoonParams p;
  p.n = 10;
  // The searches have a test of their own; the communication delay needs feedforward.
  std::vector<std::string> names;
  for (const std::string& name : AllNames()) {
    const MetricNeeds& n = FindMetric(name)->needs;
    if (!n.minimum_headway && !n.critical_delay[0] && !n.critical_delay[1] && !n.critical_delay[2])
      names.push_back(name);
  }
  const std::vector<const Metric*> all = SelectMetrics(names);
  const std::vector<MetricCell> cells = EvaluatePoint(p, all, TransientOptions{});
  ASSERT_EQ(cells.size(), all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    SCOPED_TRACE(std::string(all[k]->name));
    ASSERT_TRUE(cells[k].has_value());
    switch (all[k]->kind) {
      case MetricKind::kNumber:
        EXPECT_TRUE(std::holds_alternative<double>(*cells[k]));
        break;
      case MetricKind::kFlag:
        EXPECT_TRUE(std::holds_alternative<bool>(*cells[k]));
        break;
      case MetricKind::kText:
        EXPECT_TRUE(std::holds_alternative<std::string>(*cells[k]));
        break;
    }
  }
  const auto value = [&](std::string_view name) {
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (all[k]->name == name) return *cells[k];
    }
    return MetricValue{};
  };
  const TransientReport r = AnalyzeTransient(p, TransientOptions{});
  EXPECT_EQ(std::get<double>(value("total_abs_error")), r.measured.total_abs_error);
  EXPECT_EQ(std::get<double>(value("half_period")), r.measured.half_period);
  EXPECT_EQ(std::get<double>(value("amplitude_ratio_3_2")), r.measured.amplitude_ratios[1]);
  EXPECT_EQ(std::get<std::string>(value("status")), "completed");
  EXPECT_EQ(std::get<double>(value("theta_half_period")), r.relative_errors->half_period);
  EXPECT_EQ(std::get<double>(value("c_minus")), SignalVelocities(p).c_minus);
  EXPECT_EQ(std::get<double>(value("jhat")), Jhat(p));
  const StabilityConditions s = CheckStability(p);
  EXPECT_EQ(std::get<bool>(value("stable")), s.stable);
  EXPECT_EQ(std::get<double>(value("margin")), s.margin);
  EXPECT_EQ(std::get<double>(value("critical_friction")), *s.critical_friction);
  EXPECT_EQ(std::get<double>(value("circular_max_real")), CircularMaxReal(p));
}

TEST(MetricTableTest, NotApplicableMetricsGiveEmptyCellsAndTheirReason) {
  PlatoonParams p;
  p.n = 10;
  p.order = 2;
  p.gx = 1;
  p.gv = 2;
  const Metric& stable = *FindMetric("stable");
  const Applicability a = MetricApplies(stable, p);
  EXPECT_FALSE(a);
  EXPECT_EQ(a.reason(), "order = 2: it is for the third-order vehicle (order 3)");
  const auto cells = EvaluatePoint(p, SelectMetrics({"stable", "c_plus", "half_period"}), {});
  EXPECT_FALSE(cells[0].has_value());
  EXPECT_FALSE(cells[1].has_value());
  EXPECT_TRUE(cells[2].has_value());  // the transient runs for order 2
  // theta needs the transient and the prediction: the prediction's reason.
  EXPECT_THAT(MetricApplies(*FindMetric("theta_half_period"), p).reason(), HasSubstr("eq. velc"));
  // On the ring the transient's reason comes first.
  p.topology = Topology::kCircular;
  EXPECT_THAT(MetricApplies(*FindMetric("theta_half_period"), p).reason(),
              HasSubstr("topology = \"circular\""));
  EXPECT_TRUE(MetricApplies(*FindMetric("circular_max_real"), p));
}

TEST(MetricTableTest, CellsRoundTripThroughText) {
  const std::vector<std::pair<MetricKind, MetricCell>> cells = {
      {MetricKind::kNumber, 0.1},
      {MetricKind::kNumber, -1.5144271909999159},
      {MetricKind::kNumber, 1e-300},
      {MetricKind::kNumber, std::numeric_limits<double>::infinity()},
      {MetricKind::kNumber, std::nullopt},
      {MetricKind::kFlag, true},
      {MetricKind::kFlag, false},
      {MetricKind::kFlag, std::nullopt},
      {MetricKind::kText, std::string("diverged")},
      {MetricKind::kText, std::nullopt},
  };
  for (const auto& [kind, cell] : cells) {
    const std::string text = FormatCell(cell);
    SCOPED_TRACE(text);
    EXPECT_EQ(ParseCell(kind, text), cell);
  }
  EXPECT_EQ(FormatCell(std::numeric_limits<double>::quiet_NaN()), "");
  EXPECT_EQ(FormatCell(true), "true");
  EXPECT_EQ(FormatCell(0.30000000000000004), "0.30000000000000004");
  EXPECT_THROW(ParseCell(MetricKind::kFlag, "yes"), std::invalid_argument);
  EXPECT_THROW(ParseCell(MetricKind::kNumber, "1x"), std::invalid_argument);
}

// The family's metrics at the acc preset below and above its minimum headway (about 3.2 s),
// against the family analysis itself; the paper's metrics are empty there (they are the paper
// member's alone, and the transient's need headway 0).
TEST(MetricTableTest, FamilyMetricsAndPaperOnlyMetricsOnAFamilyMember) {
  PlatoonParams p;
  ApplyPreset(Preset::kAcc, p);
  p.n = 6;
  const std::vector<const Metric*> m =
      SelectMetrics({"string_stable", "gamma_max", "poles_stable", "hinf_norm", "total_abs_error",
                     "stable", "c_plus", "circular_max_real"});
  for (const double h : {1.5, 3.3}) {
    p.headway = h;
    const std::vector<MetricCell> cells = EvaluatePoint(p, m, TransientOptions{});
    const FamilyFrequency f = ComputeFamilyFrequency(p);
    ASSERT_TRUE(cells[0].has_value());
    EXPECT_EQ(std::get<bool>(*cells[0]), h > 3.2);
    EXPECT_EQ(std::get<double>(*cells[1]), f.worst.value);
    EXPECT_TRUE(std::get<bool>(*cells[2]));
    EXPECT_EQ(std::get<double>(*cells[3]), *f.hinf_norm);
    for (std::size_t k = 4; k < cells.size(); ++k) EXPECT_FALSE(cells[k].has_value()) << k;
  }
  // The transient is measured for every member without a headway (TransientApplies).
  const Applicability a = MetricApplies(*FindMetric("total_abs_error"), p);
  EXPECT_FALSE(a);
  EXPECT_EQ(a.field, "headway");
  p.headway = 0.0;
  EXPECT_TRUE(MetricApplies(*FindMetric("total_abs_error"), p));
  EXPECT_EQ(MetricApplies(*FindMetric("c_plus"), p).field, "plant");
}

// "stable" is the theorem, for every N; "stable_this_n" the poles of this platoon. On a platoon
// that the theorem calls unstable (condition III fails for every N large enough) and whose short
// platoon is stable, the two differ.
TEST(MetricTableTest, ScopesSayWhetherAMetricIsForThisNOrEveryN) {
  for (const char* name : {"stable", "stable_every_n", "margin", "critical_friction", "c_plus"})
    EXPECT_EQ(FindMetric(name)->scope, MetricScope::kEveryN) << name;
  for (const char* name :
       {"stable_this_n", "poles_stable", "hinf_norm", "peak_frequency", "string_stable",
        "min_headway", "critical_sensing_delay", "total_abs_error"})
    EXPECT_EQ(FindMetric(name)->scope, MetricScope::kThisN) << name;
  EXPECT_EQ(MetricScopeName(MetricScope::kEveryN), "every N");
  EXPECT_EQ(MetricScopeName(MetricScope::kThisN), "this N");

  const std::vector<const Metric*> m =
      SelectMetrics({"stable", "stable_every_n", "stable_this_n", "poles_stable"});
  PlatoonParams p;
  p.n = 3;
  for (const double rho_v : {0.1, 0.3, 0.5}) {
    p.rho_v = rho_v;
    SCOPED_TRACE(rho_v);
    const std::vector<MetricCell> cells = EvaluatePoint(p, m, TransientOptions{});
    EXPECT_EQ(cells[0], cells[1]);
    EXPECT_EQ(cells[2], cells[3]);
    EXPECT_EQ(std::get<bool>(*cells[0]), CheckStability(p).stable);
    EXPECT_EQ(std::get<bool>(*cells[2]), *DecideFamilyStability(p).stable);
  }
}

// The frequency and delay metrics equal the analyses called with their default options.
TEST(MetricTableTest, FrequencyAndDelayMetricsAsTheAnalysesDo) {
  PlatoonParams p;
  p.n = 5;
  p.headway = 0.3;
  p.rho_x = 0.3;
  p.rho_v = 0.3;
  p.gx = 2;
  p.gv = 3;
  p.actuation_delay = 0.02;
  const std::vector<const Metric*> m =
      SelectMetrics({"hinf_norm", "peak_frequency", "min_headway", "critical_sensing_delay",
                     "critical_comm_delay", "critical_actuation_delay"});
  const std::vector<MetricCell> cells = EvaluatePoint(p, m, TransientOptions{});
  const FamilyFrequency f = ComputeFamilyFrequency(p);
  ASSERT_TRUE(f.hinf_norm.has_value());
  EXPECT_EQ(std::get<double>(*cells[0]), *f.hinf_norm);
  EXPECT_EQ(std::get<double>(*cells[1]), f.peak_frequency);
  const MinimumHeadway h = FindMinimumHeadway(p);
  EXPECT_EQ(cells[2].has_value(), h.min_headway.has_value());
  if (h.min_headway) {
    EXPECT_EQ(std::get<double>(*cells[2]), *h.min_headway);
  }
  CriticalDelayOptions sensing;
  const CriticalDelay c = FindCriticalDelay(p, sensing);
  ASSERT_TRUE(c.delay.has_value()) << c.reason;
  EXPECT_EQ(std::get<double>(*cells[3]), *c.delay);
  // No feedforward: the communication delay is not defined, with the reason.
  EXPECT_FALSE(cells[4].has_value());
  EXPECT_EQ(MetricApplies(*m[4], p).field, "feedforward");
  CriticalDelayOptions actuation;
  actuation.kind = DelayKind::kActuation;
  // The actuation delay is set per point by the search itself (the given 0.02 s is replaced).
  const CriticalDelay a = FindCriticalDelay(p, actuation);
  EXPECT_EQ(cells[5].has_value(), a.delay.has_value());
  if (a.delay) {
    EXPECT_EQ(std::get<double>(*cells[5]), *a.delay);
  }
  // Order 2 has no headway to search and no actuation delay: empty, with the reasons.
  p.order = 2;
  p.actuation_delay = 0.0;
  p.headway = 0.0;
  EXPECT_EQ(MetricApplies(*m[2], p).field, "order");
  EXPECT_EQ(MetricApplies(*m[5], p).field, "order");
}

}  // namespace
}  // namespace platoon
