// `platoon reproduce --quick`: every figure, CSV and report entry exists, parses, and agrees
// with the library.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/study/sweep.h"
#include "platoon/analysis/wave_speeds.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class ReproduceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    run_ = new testing::CliRun(testing::RunCli({"reproduce", "--quick", "--out", dir_->file("r")}));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete dir_;
  }
  static fs::path Out(const std::string& f) { return fs::path(dir_->file("r")) / f; }
  static testing::TempDir* dir_;
  static testing::CliRun* run_;
};
testing::TempDir* ReproduceTest::dir_ = nullptr;
testing::CliRun* ReproduceTest::run_ = nullptr;

TEST_F(ReproduceTest, WritesEveryFigureAsValidPngAndSvg) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  for (int k = 1; k <= 8; ++k) EXPECT_THAT(run_->err, HasSubstr(fmt::format("[{}/8]", k)));
  for (const char* name :
       {"pathCircResp_a", "pathCircResp_b", "sigVel", "responseOpt", "relative_erros_comp",
        "strategies_comp", "scaling", "sensitivityToFric", "sensToRho"}) {
    const std::string png = testing::Slurp(Out(fmt::format("{}.png", name)).string());
    ASSERT_GT(png.size(), 1000u) << name;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
    const std::string svg = testing::Slurp(Out(fmt::format("{}.svg", name)).string());
    EXPECT_THAT(svg, HasSubstr("<svg")) << name;
    EXPECT_THAT(svg, HasSubstr("</svg>")) << name;
  }
}

TEST_F(ReproduceTest, EveryCsvParsesWithConsistentRows) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  int csvs = 0;
  for (const auto& entry : fs::directory_iterator(Out(""))) {
    if (entry.path().extension() != ".csv") continue;
    ++csvs;
    const testing::Csv csv = testing::ReadCsv(entry.path().string());
    ASSERT_FALSE(csv.header.empty()) << entry.path();
    ASSERT_FALSE(csv.rows.empty()) << entry.path();
    for (const auto& row : csv.rows) EXPECT_EQ(row.size(), csv.header.size()) << entry.path();
  }
  EXPECT_GE(csvs, 14);
}

TEST_F(ReproduceTest, CsvDataAgreeWithTheLibrary) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const testing::Csv signal = testing::ReadCsv(Out("sigVel_signal.csv").string());
  PlatoonParams p;
  EXPECT_EQ(signal.rows[0][1], SignalVelocities(p).c_plus);
  EXPECT_EQ(signal.rows[1][1], SignalVelocities(p).c_minus);
  // sensitivityToFric (quick: N = 40): the second point, a = 1.6, against a direct evaluation.
  const testing::Csv fric = testing::ReadCsv(Out("sensitivityToFric.csv").string());
  ASSERT_EQ(fric.header[1], "total_abs_error");
  p.n = 40;
  p.friction = fric.rows[1][0];
  EXPECT_EQ(p.friction, 1.6);
  const auto cells = EvaluateMetrics(p, {"total_abs_error"}, TransientOptions{});
  EXPECT_EQ(fric.rows[1][1], std::strtod(cells[0].c_str(), nullptr));
  // sigVel (quick: N = 60): the branches are the spectrum's roots at every mode.
  const testing::Csv sig = testing::ReadCsv(Out("sigVel.csv").string());
  p = PlatoonParams{};
  p.n = 60;
  const auto modes = CircularSpectrum(p);
  const auto& mode = modes[5];
  ASSERT_NEAR(sig.rows[4][0], mode.phi, 1e-15);
  for (int b = 0; b < 3; ++b) {
    const double damping = sig.rows[4][2 + 2 * b];
    EXPECT_TRUE(std::any_of(mode.nu.begin(), mode.nu.end(),
                            [&](auto nu) { return std::abs(nu.real() - damping) < 1e-15; }));
  }
}

// The pass/fail marks follow from the computed values and tolerances (not constants).
TEST_F(ReproduceTest, ReportMarksAreComputed) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const auto report = nlohmann::json::parse(testing::Slurp(Out("report.json").string()));
  ASSERT_GE(report["checks"].size(), 15u);
  int numeric = 0;
  for (const auto& c : report["checks"]) {
    const std::string tol = c["tolerance"];
    if (tol.rfind("+-", 0) != 0) continue;
    const double t = std::stod(tol.substr(2));
    const double paper = std::stod(c["paper"].get<std::string>());
    const double computed = std::stod(c["computed"].get<std::string>());
    EXPECT_EQ(c["pass"].get<bool>(), std::abs(computed - paper) <= t) << c["what"];
    ++numeric;
  }
  EXPECT_GE(numeric, 8);
  const std::string md = testing::Slurp(Out("report.md").string());
  EXPECT_THAT(md, HasSubstr("| critical friction"));
  EXPECT_THAT(md, HasSubstr("Predicted vs measured"));
  const std::string html = testing::Slurp(Out("report.html").string());
  EXPECT_THAT(html, HasSubstr("data:image/png;base64,iVBORw0KGgo"));
}

TEST_F(ReproduceTest, SecondRunReusesFiguresUnlessForced) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const auto again = testing::RunCli({"reproduce", "--quick", "--out", dir_->file("r")});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(std::count(again.err.begin(), again.err.end(), '\n'), 8) << again.err;
  EXPECT_THAT(again.err, HasSubstr("sigVel ... reused"));
  const auto report = nlohmann::json::parse(testing::Slurp(Out("report.json").string()));
  for (const auto& [name, info] : report["figures"].items())
    EXPECT_TRUE(info["reused"].get<bool>()) << name;
  const auto forced =
      testing::RunCli({"reproduce", "--quick", "--force", "--out", dir_->file("r")});
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_THAT(forced.err, HasSubstr("sigVel ... done"));
}

}  // namespace
}  // namespace platoon
