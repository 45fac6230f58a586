// Reproduce() on a small hand-made figure: tables reach the checks in memory, a cached figure
// reads them back from its CSV only while its manifest vouches for every output, a failed
// check shows in the summary and the report, and an interrupted figure leaves no stamp.

#include "platoon/reproduction/reproduction.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "platoon/common/output_file.h"
#include "platoon/reproduction/report.h"
#include "test_util.h"

namespace platoon::reproduction {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class ReproductionRunnerTest : public ::testing::Test {
 protected:
  ReproductionRunnerTest() {
    options_.out = dir_.file("out");
    figure_.name = "demo";
    figure_.number = "1";
    figure_.title = "a demonstration";
    figure_.caption = "A caption.";
    figure_.params = {{"N", 3}};
    figure_.data_files = {"demo.csv"};
    figure_.check_tables = {"demo.csv"};
    figure_.plots = {{"demo", "label", "plot x"}};
    figure_.compute = [this](const FigureContext& ctx) {
      ++computed_;
      OutputFile f((ctx.dir / "demo.csv").string());
      f.stream() << "n,e\n3,2.5\n";
      f.Commit();
      // In memory, not read back: the value differs from the file's on purpose.
      return FigureTables{{"demo.csv", CsvTable{{"n", "e"}, {{"3", "7.5"}}}}};
    };
    figure_.checks = [](const FigureTables& tables) {
      const double e = tables.at("demo.csv").Column("e")[0];
      Check c;
      c.figure = "demo";
      c.what = "e equals 2.5";
      c.paper = "2.5";
      c.computed = e;
      c.tolerance = "+-0.1";
      c.tolerance_scale = 0.1;
      c.status = std::abs(e - 2.5) <= 0.1 ? CheckStatus::kPass : CheckStatus::kFail;
      return std::vector<Check>{c};
    };
    hooks_.draw = [this](const fs::path& dir, const Plot& plot) {
      ++drawn_;
      // Smallest file that is a PNG by its signature; enough for the report to embed.
      std::ofstream(dir / (plot.stem + ".png"), std::ios::binary)
          << std::string("\x89PNG\r\n\x1a\n", 8);
      std::ofstream(dir / (plot.stem + ".svg")) << "<svg></svg>";
    };
  }

  testing::TempDir dir_;
  ReproductionOptions options_;
  FigureDefinition figure_;
  ReproductionHooks hooks_;
  int computed_ = 0;
  int drawn_ = 0;
};

TEST_F(ReproductionRunnerTest, ComputedTablesReachTheChecksInMemory) {
  const ReproductionResult r = Reproduce(options_, {figure_}, hooks_);
  ASSERT_FALSE(r.interrupted);
  ASSERT_EQ(r.figures.size(), 1u);
  EXPECT_FALSE(r.figures[0].reused);
  EXPECT_EQ(computed_, 1);
  EXPECT_EQ(drawn_, 1);
  ASSERT_EQ(r.checks.size(), 1u);
  EXPECT_EQ(r.checks[0].computed, 7.5);
  EXPECT_EQ(r.checks[0].status, CheckStatus::kFail);
  EXPECT_EQ(r.summary.failed, 1);
  EXPECT_TRUE(fs::exists(fs::path(options_.out) / "demo.params.json"));
  EXPECT_TRUE(fs::exists(fs::path(options_.out) / "demo.manifest.json"));
}

TEST_F(ReproductionRunnerTest, ReusedFigureReadsItsTableBackFromTheCsv) {
  Reproduce(options_, {figure_}, hooks_);
  const ReproductionResult again = Reproduce(options_, {figure_}, hooks_);
  EXPECT_TRUE(again.figures[0].reused);
  EXPECT_EQ(computed_, 1);
  EXPECT_EQ(drawn_, 1);
  ASSERT_EQ(again.checks.size(), 1u);
  EXPECT_EQ(again.checks[0].computed, 2.5);
  EXPECT_EQ(again.checks[0].status, CheckStatus::kPass);

  options_.force = true;
  EXPECT_FALSE(Reproduce(options_, {figure_}, hooks_).figures[0].reused);
  options_.force = false;
  figure_.params["N"] = 4;  // changed parameters invalidate the cache
  EXPECT_FALSE(Reproduce(options_, {figure_}, hooks_).figures[0].reused);
  fs::remove(fs::path(options_.out) / "demo.svg");  // so does a missing output
  EXPECT_FALSE(Reproduce(options_, {figure_}, hooks_).figures[0].reused);
  EXPECT_EQ(computed_, 4);
}

// The manifest vouches for every output: a file emptied, cut short or edited since it was
// written (even to the same size), or an image changed, makes the figure compute again
// instead of handing the altered table to its checks.
TEST_F(ReproductionRunnerTest, FigureWhoseOutputChangedIsComputedAgain) {
  Reproduce(options_, {figure_}, hooks_);
  const fs::path out(options_.out);
  const std::string csv = testing::Slurp((out / "demo.csv").string());
  const std::string png = testing::Slurp((out / "demo.png").string());
  const struct {
    std::string file, text;
  } tampered[] = {{"demo.csv", ""},
                  {"demo.csv", csv.substr(0, csv.size() - 3)},
                  {"demo.csv", "n,e\n3,9.5\n"},
                  {"demo.png", png + "x"}};
  int computed = computed_;
  for (const auto& t : tampered) {
    std::ofstream(out / t.file, std::ios::binary) << t.text;
    const ReproductionResult r = Reproduce(options_, {figure_}, hooks_);
    EXPECT_FALSE(r.figures[0].reused) << t.file << ": " << t.text;
    EXPECT_EQ(r.figures[0].stale, t.file + " changed since it was written");
    EXPECT_EQ(computed_, ++computed);
    EXPECT_EQ(testing::Slurp((out / "demo.csv").string()), csv);
    EXPECT_TRUE(Reproduce(options_, {figure_}, hooks_).figures[0].reused);
  }
  fs::remove(out / "demo.csv");
  EXPECT_EQ(Reproduce(options_, {figure_}, hooks_).figures[0].stale, "demo.csv is missing");
  // A directory with only the parameters (no manifest) cannot vouch for its files.
  fs::remove(out / "demo.manifest.json");
  EXPECT_TRUE(fs::exists(out / "demo.params.json"));
  EXPECT_EQ(Reproduce(options_, {figure_}, hooks_).figures[0].stale, kNoEarlierRun);
  std::ofstream(out / "demo.manifest.json") << "{";
  EXPECT_EQ(Reproduce(options_, {figure_}, hooks_).figures[0].stale, "its record is unreadable");
  figure_.params["N"] = 5;
  EXPECT_EQ(Reproduce(options_, {figure_}, hooks_).figures[0].stale, "its parameters changed");
  options_.force = true;
  EXPECT_EQ(Reproduce(options_, {figure_}, hooks_).figures[0].stale, "--force");
}

TEST_F(ReproductionRunnerTest, StopBeforeDrawingLeavesNoStamp) {
  hooks_.stop = [this] { return computed_ > 0; };
  const ReproductionResult r = Reproduce(options_, {figure_}, hooks_);
  EXPECT_TRUE(r.interrupted);
  EXPECT_TRUE(r.checks.empty());
  EXPECT_EQ(drawn_, 0);
  EXPECT_FALSE(fs::exists(fs::path(options_.out) / "demo.params.json"));
  EXPECT_FALSE(fs::exists(fs::path(options_.out) / "demo.manifest.json"));
}

TEST_F(ReproductionRunnerTest, FailedCheckIsRedInTheReportAndFalseInTheJson) {
  const ReproductionResult r = Reproduce(options_, {figure_}, hooks_);
  WriteReport(options_, {figure_}, r);
  const fs::path out(options_.out);
  const std::string html = testing::Slurp((out / "report.html").string());
  EXPECT_THAT(html, HasSubstr("<p id=\"summary\" class=\"summary fail\"><strong>✗ 1 of 1 checks "
                              "fail:</strong>"));
  EXPECT_THAT(html, HasSubstr("<span class=\"mark fail\">✗ FAIL</span>"));
  const std::string md = testing::Slurp((out / "report.md").string());
  EXPECT_THAT(md, HasSubstr("**✗ 1 of 1 checks fail:** [e equals 2.5](#checks)"));
  const auto json = nlohmann::json::parse(testing::Slurp((out / "report.json").string()));
  EXPECT_EQ(json["checks"][0]["status"], "fail");
  EXPECT_EQ(json["checks"][0]["pass"], false);
  EXPECT_EQ(json["checks"][0]["computed"], "7.5");
  EXPECT_EQ(json["summary"]["failed"], 1);
}

TEST_F(ReproductionRunnerTest, OptionsAreValidatedUpFront) {
  options_.threads = -1;
  EXPECT_THROW(Reproduce(options_, {figure_}, hooks_), std::invalid_argument);
  options_.threads = 0;
  options_.out = "";
  EXPECT_THROW(options_.Validate(), std::invalid_argument);
  std::ofstream(dir_.file("file")) << "x";
  options_.out = dir_.file("file");
  try {
    options_.Validate();
    FAIL() << "a regular file was accepted as the output directory";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("out = \"" + dir_.file("file") + "\" is invalid: "));
  }
  EXPECT_EQ(computed_, 0);
  EXPECT_THROW(PrepareOutputDirectory(dir_.file("file") + "/sub"), std::invalid_argument);
}

}  // namespace
}  // namespace platoon::reproduction
