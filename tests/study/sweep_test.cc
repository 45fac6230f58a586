#include "platoon/study/sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/common/csv_table.h"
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
  // The CSV appears only when the sweep is complete; the rows so far are in the journal.
  EXPECT_FALSE(std::filesystem::exists(dir.file("part.csv")));
  std::ofstream(JournalPath(dir.file("part.csv")), std::ios::app) << "2.4,0.38,12";  // torn row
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

// Every parameter a row depends on is recorded beside the journal; a resume with any of them
// changed is refused before the file is touched, and a journal without the record is computed
// again rather than trusted.
TEST(SweepTest, ResumeRefusesChangedParametersAndRecomputesUnverifiableRows) {
  testing::TempDir dir;
  const std::string csv = dir.file("s.csv");
  RunSweep(SmallSweep(), csv, false);
  const std::string original = testing::Slurp(csv);
  ASSERT_TRUE(std::filesystem::exists(StampPath(csv)));
  const auto refused = [&](const std::function<void(SweepSpec&)>& change,
                           const std::string& field) {
    SweepSpec s = SmallSweep();
    change(s);
    try {
      RunSweep(s, csv, true);
      ADD_FAILURE() << field << " changed, yet the resume was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(field));
    }
    EXPECT_EQ(testing::Slurp(csv), original) << field;
  };
  refused([](SweepSpec& s) { s.base.gx = 7.0; }, "model.gx = 6.2 (this sweep: 7.0)");
  refused([](SweepSpec& s) { s.base.n = 13; }, "model.n = 12 (this sweep: 13)");
  refused([](SweepSpec& s) { s.base.order = 2; }, "model.order");
  refused([](SweepSpec& s) { s.transient.error_rtol = 1e-5; }, "transient.error_rtol");
  refused([](SweepSpec& s) { s.transient.solver.integrator = Integrator::kDopri5; },
          "solver.integrator");
  refused([](SweepSpec& s) { s.variation.spread[VehicleParam::kGx] = 0.1; }, "variation.spread");
  // The same sweep reuses every row; one more value on an axis keeps the rows it had.
  EXPECT_EQ(RunSweep(SmallSweep(), csv, true).reused, 6);
  SweepSpec grown = SmallSweep();
  grown.axes[1] = ParseSweepAxis("rho_v", "0.38,0.42,0.44");
  const SweepOutcome more = RunSweep(grown, csv, true);
  EXPECT_EQ(more.reused, 6);
  EXPECT_EQ(more.computed, 3);
  // Without the record the rows cannot be verified: all are computed again.
  std::filesystem::remove(StampPath(csv));
  const SweepOutcome again = RunSweep(grown, csv, true);
  EXPECT_EQ(again.reused, 0);
  EXPECT_EQ(again.computed, 9);
}

// Each row carries its own checksum: an altered value, or a row cut at a field boundary with
// its newline kept, is computed again instead of reused; the rest are kept.
TEST(SweepTest, ResumeRecomputesRowsWhoseChecksumDoesNotMatch) {
  testing::TempDir dir;
  const std::string csv = dir.file("s.csv");
  RunSweep(SmallSweep(), csv, false);
  const std::string original = testing::Slurp(csv);
  ASSERT_EQ(testing::Slurp(SumsPath(csv)).size(), 6u * 17u);  // one 16-digit sum per row

  std::vector<std::string> lines;
  for (std::size_t at = 0; at < original.size();) {
    const std::size_t end = original.find('\n', at);
    lines.push_back(original.substr(at, end - at));
    at = end + 1;
  }
  ASSERT_EQ(lines.size(), 7u);  // the header and 6 rows
  // Row 2: one digit of its last number changed. Row 4: cut after its last comma, so that it
  // still has every cell, the last one empty.
  std::string& altered = lines[2];
  const std::size_t digit = altered.find_last_of("0123456789");
  altered[digit] = altered[digit] == '1' ? '2' : '1';
  std::string& cut = lines[4];
  cut.resize(cut.rfind(',') + 1);
  std::string tampered;
  for (const std::string& line : lines) tampered += line + '\n';
  std::ofstream(csv, std::ios::binary | std::ios::trunc) << tampered;

  const SweepOutcome resumed = RunSweep(SmallSweep(), csv, true);
  EXPECT_EQ(resumed.reused, 4);
  EXPECT_EQ(resumed.computed, 2);
  EXPECT_EQ(testing::Slurp(csv), original);
  // Without the checksums no row can be verified.
  std::filesystem::remove(SumsPath(csv));
  const SweepOutcome again = RunSweep(SmallSweep(), csv, true);
  EXPECT_EQ(again.reused, 0);
  EXPECT_EQ(again.computed, 6);
  EXPECT_EQ(testing::Slurp(csv), original);
}

// FNV-1a 64 of the empty string and of "a" (the published test vectors).
TEST(SweepTest, RowChecksumIsFnv1a64) {
  EXPECT_EQ(RowChecksum(""), "cbf29ce484222325");
  EXPECT_EQ(RowChecksum("a"), "af63dc4c8601ec8c");
  // Continued after a stamp: the hash of the stamp, a newline and the row.
  EXPECT_EQ(RowChecksum("1,2", StampSeed("{\"gx\":6}")), RowChecksum("{\"gx\":6}\n1,2"));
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
  EXPECT_THAT(run.err, HasSubstr("3 of 3 points"));
  // stderr is not a terminal here: progress lines come at most every 5 s, so a sweep of well
  // under 5 s writes none (a log of a large sweep gets one line per 5 s, not one per point).
  EXPECT_THAT(run.err, ::testing::Not(HasSubstr("points/s"))) << run.err;
  EXPECT_EQ(testing::ReadCsv(dir.file("s.csv")).rows.size(), 3u);
  const auto bad = testing::RunCli(
      {"sweep", "--param", "rho_v", "--values", "0.3:0.4:0", "--out", dir.file("bad.csv")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("count must be an integer from 1 to 10000000"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.csv")));
}

// Order 2 is outside Theorem stability-3rd-order: its columns are empty and the outcome says
// why, while the transient is measured.
TEST(SweepTest, InapplicableMetricsLeaveEmptyCellsAndGiveTheReason) {
  testing::TempDir dir;
  SweepSpec s;
  s.base.order = 2;
  s.axes = {ParseSweepAxis("n", "10,20")};
  s.metrics = {"stable", "margin", "total_abs_error"};
  const SweepOutcome o = RunSweep(s, dir.file("o2.csv"), false);
  const CsvTable csv = ReadCsvTable(dir.file("o2.csv"));
  ASSERT_EQ(csv.rows.size(), 2u);
  for (const auto& row : csv.rows) {
    EXPECT_EQ(row[1], "");
    EXPECT_EQ(row[2], "");
    EXPECT_GT(std::strtod(row[3].c_str(), nullptr), 0.0);
  }
  const std::string reason = "order = 2: it is for the third-order vehicle (order 3)";
  EXPECT_EQ(o.not_applicable,
            (std::map<std::string, std::string>{{"margin", reason}, {"stable", reason}}));
  // A metric of the transient and the predictions: the run applies, the predictions do not.
  s.metrics = {"theta_half_period", "half_period"};
  const SweepOutcome theta = RunSweep(s, dir.file("theta.csv"), false);
  EXPECT_THAT(theta.not_applicable.at("theta_half_period"),
              HasSubstr("order = 2: eq. velc is derived for the third-order vehicle"));
  EXPECT_EQ(theta.not_applicable.count("half_period"), 0u);
  // One reason per field and rule, with the values that hit it.
  s = SweepSpec{};
  s.base.n = 10;
  s.axes = {ParseSweepAxis("friction", "-2,-1,0,1,2,3,-3,-4")};
  s.metrics = {"c_plus", "stable"};
  EXPECT_EQ(RunSweep(s, dir.file("a.csv"), false).not_applicable.at("c_plus"),
            "friction = -2, -1, 0, -3, ...: eq. velc divides by the friction a, which must be > 0");
}

// The ring's spectrum is a metric of the ring; the transient's metrics are not.
TEST(SweepTest, RingComputesItsSpectrumAndRejectsTransientMetricsUpFront) {
  testing::TempDir dir;
  SweepSpec s;
  s.base.topology = Topology::kCircular;
  s.axes = {ParseSweepAxis("n", "5,10")};
  s.metrics = {"circular_max_real", "stable"};
  const SweepOutcome o = RunSweep(s, dir.file("ring.csv"), false);
  EXPECT_TRUE(o.not_applicable.empty());
  const CsvTable csv = ReadCsvTable(dir.file("ring.csv"));
  ASSERT_EQ(csv.rows.size(), 2u);
  PlatoonParams p = s.base;
  for (const auto& row : csv.rows) {
    p.n = std::stoll(row[0]);
    EXPECT_EQ(std::strtod(row[1].c_str(), nullptr), CircularMaxReal(p));
    EXPECT_EQ(row[2], "true");
  }
  s.metrics = {"stable", "total_abs_error"};
  std::ofstream(dir.file("keep.csv")) << "old\n";
  try {
    RunSweep(s, dir.file("keep.csv"), false);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("topology = \"circular\" is invalid: metric total_abs_error"));
    EXPECT_THAT(e.what(), HasSubstr("driven leader"));
  }
  EXPECT_EQ(testing::Slurp(dir.file("keep.csv")), "old\n");
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

// A diverging run is a result (status "diverged", no E); the sweep goes on.
TEST(SweepTest, DivergingPointIsRecordedAndTheSweepGoesOn) {
  testing::TempDir dir;
  SweepSpec s;
  s.base.n = 10;
  s.axes = {ParseSweepAxis("friction", "0.5,2")};
  // Issue 28: T and A_1 of a diverged run were filled from the run before its stop.
  s.metrics = {"status", "total_abs_error", "converged", "half_period", "first_amplitude",
               "theta_half_period"};
  const SweepOutcome o = RunSweep(s, dir.file("d.csv"), false);
  EXPECT_TRUE(o.complete());
  EXPECT_TRUE(o.failed.empty());
  const CsvTable csv = ReadCsvTable(dir.file("d.csv"));
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.rows[0], (std::vector<std::string>{"0.5", "diverged", "", "false", "", "", ""}));
  EXPECT_EQ(csv.rows[1][1], "completed");
  EXPECT_GT(std::strtod(csv.rows[1][2].c_str(), nullptr), 0.0);
}

// Runs the sweep's task through another evaluator, failing at one point.
class FailingAt final : public SweepEvaluator {
 public:
  explicit FailingAt(std::int64_t index) : index_(index) {}
  void Evaluate(const std::vector<std::int64_t>& pending, const PointTask& task,
                const RowHandler& deliver, const StopRequest& stop) override {
    inner_.Evaluate(
        pending,
        [&](std::int64_t i) {
          if (i == index_) throw std::runtime_error("out of memory");
          return task(i);
        },
        deliver, stop);
  }
  int workers() const override { return inner_.workers(); }

 private:
  std::int64_t index_;
  ThreadPoolEvaluator inner_{2};
};

// A point whose evaluation throws is reported and left for a resume; the others are kept.
TEST(SweepTest, FailingPointIsRecordedAndTheSweepGoesOn) {
  testing::TempDir dir;
  const SweepSpec s = SmallSweep();
  RunSweep(s, dir.file("full.csv"), false);
  FailingAt failing(4);
  CsvJournalSink sink(dir.file("f.csv"), false);
  const SweepOutcome o = RunSweep(s, failing, sink);
  EXPECT_FALSE(o.complete());
  EXPECT_FALSE(o.interrupted);
  EXPECT_EQ(o.computed, 5);
  ASSERT_EQ(o.failed.size(), 1u);
  EXPECT_EQ(o.failed[0].index, 4);
  EXPECT_EQ(o.failed[0].point, "friction = 2.4, rho_v = 0.38");
  EXPECT_EQ(o.failed[0].message, "out of memory");
  const SweepOutcome retried = RunSweep(s, dir.file("f.csv"), true);
  EXPECT_EQ(retried.computed, 1);
  EXPECT_EQ(testing::Slurp(dir.file("f.csv")), testing::Slurp(dir.file("full.csv")));
}

TEST(SweepTest, CliListsInapplicableMetricsInJson) {
  testing::TempDir dir;
  const auto run =
      testing::RunCli({"sweep", "--order", "2", "--param", "n", "--values", "10,20", "--metrics",
                       "stable,margin,total_abs_error", "--out", dir.file("x.csv"), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j.at("not_applicable").at("stable"),
            "order = 2: it is for the third-order vehicle (order 3)");
  EXPECT_EQ(j.at("not_applicable").at("margin"), j.at("not_applicable").at("stable"));
  EXPECT_FALSE(j.at("not_applicable").contains("total_abs_error"));
  EXPECT_EQ(j.at("failed").size(), 0u);
  const CsvTable csv = ReadCsvTable(dir.file("x.csv"));
  EXPECT_EQ(csv.rows.at(0).at(1), "");
  EXPECT_EQ(csv.rows.at(0).at(2), "");
  EXPECT_THAT(run.err, HasSubstr("stable left empty where it does not apply"));
}

TEST(SweepTest, CliRejectsTransientMetricsOnARingBeforeWriting) {
  testing::TempDir dir;
  const auto run =
      testing::RunCli({"sweep", "--topology", "circular", "--param", "n", "--values", "10,20",
                       "--metrics", "total_abs_error", "--out", dir.file("ring.csv")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("topology = \"circular\" is invalid"));
  EXPECT_THAT(run.err, HasSubstr("driven leader"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace platoon
