// `platoon reproduce --quick`: every figure, CSV and report entry exists, parses, and agrees
// with the library; the checks that run pass and the others say why they did not; the Markdown
// report reads (with cmark-gfm, the GitHub Flavored Markdown library) into the same tables as
// the HTML one; a bad --out is refused before anything runs.

#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/frequency.h"
#include "platoon/analysis/stability.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/reproduction/document.h"
#include "platoon/study/sweep.h"
#include "test_util.h"

namespace platoon {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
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
  for (int k = 1; k <= 14; ++k) EXPECT_THAT(run_->err, HasSubstr(fmt::format("[{}/14]", k)));
  for (const char* name :
       {"pathCircResp_a", "pathCircResp_b", "sigVel", "responseOpt", "relative_erros_comp",
        "strategies_comp", "scaling", "sensitivityToFric", "sensToRho", "hinfScaling", "bodeOpt",
        "spreadMC", "presetsBraking", "presetsHinf", "delayCritical", "delayHeadway"}) {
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

// The figures beyond the paper hold what `platoon frequency` computes (quick: N = 30).
TEST_F(ReproduceTest, BeyondFiguresAreTheFrequencyCommandsData) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const std::string bode = dir_->file("bode.csv");
  const auto run =
      testing::RunCli({"frequency", "--n", "30", "--vehicles", "1,15,30", "--out", bode});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(testing::Slurp(Out("bodeOpt.csv").string()), testing::Slurp(bode));
  const testing::Csv diff = testing::ReadCsv(Out("hinfScaling_different.csv").string());
  PlatoonParams p;
  p.n = static_cast<std::int64_t>(diff.rows.back()[0]);
  const HinfResult r = ComputeHinf(p, {}, FrequencyOutput::kPosition);
  EXPECT_EQ(diff.rows.back()[1], *r.per_vehicle[0].hinf_norm);
}

// bodeOpt draws the unwrapped phase (bodeOpt_phase.csv): no jump between neighbouring grid
// points, the same as bodeOpt.csv's (the `frequency` CSV, whose phase is unwrapped too), and
// arg G (principal) to rounding, modulo 360 degrees.
TEST_F(ReproduceTest, BodePhaseIsUnwrapped) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const testing::Csv bode = testing::ReadCsv(Out("bodeOpt.csv").string());
  const testing::Csv phase = testing::ReadCsv(Out("bodeOpt_phase.csv").string());
  ASSERT_EQ(phase.header, (std::vector<std::string>{"omega", "phase_1", "phase_15", "phase_30"}));
  ASSERT_EQ(phase.rows.size(), bode.rows.size());
  PlatoonParams p;
  p.n = 30;
  const TransferFunction tf(p, {}, FrequencyOutput::kPosition);
  for (std::size_t k = 1; k <= 3; ++k) {
    const std::int64_t vehicle = std::stoll(phase.header[k].substr(6));
    double unwrapped_step = 0;
    for (std::size_t j = 0; j < phase.rows.size(); ++j) {
      ASSERT_EQ(phase.rows[j][0], bode.rows[j][0]);
      const double unwrapped = phase.rows[j][k];
      EXPECT_EQ(unwrapped, bode.rows[j][2 * k]) << j;
      const double principal = tf.Log(phase.rows[j][0], vehicle).imag() * 180.0 / std::numbers::pi;
      EXPECT_NEAR(std::remainder(unwrapped - principal, 360.0), 0.0, 1e-9) << j;
      if (j == 0) continue;
      unwrapped_step = std::max(unwrapped_step, std::abs(unwrapped - phase.rows[j - 1][k]));
    }
    EXPECT_LT(unwrapped_step, 90.0) << phase.header[k];
  }
  EXPECT_LT(phase.rows.back()[3], -3 * 360.0);  // vehicle N turns many times
}

// The figures' labels are gnuplot's enhanced text in the PNG as in the SVG (T_{0,N} and
// 10^{5} set as sub- and superscripts, not shown literally); the caption under each plot,
// which names files, is plain text.
TEST_F(ReproduceTest, FiguresDrawEnhancedText) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  int scripts = 0;
  for (const auto& entry : fs::directory_iterator(Out(""))) {
    if (entry.path().extension() != ".gp") continue;
    ++scripts;
    std::istringstream lines(testing::Slurp(entry.path().string()));
    int terminals = 0;
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("set terminal ", 0) == 0) {
        ++terminals;
        EXPECT_THAT(line, HasSubstr(" enhanced")) << entry.path();
        EXPECT_THAT(line, Not(HasSubstr("noenhanced"))) << entry.path();
      }
      if (line.rfind("set label 99 ", 0) == 0) {
        EXPECT_THAT(line, ::testing::EndsWith(" noenhanced")) << entry.path();
      }
    }
    EXPECT_EQ(terminals, 2) << entry.path();
  }
  EXPECT_EQ(scripts, 16);
  EXPECT_THAT(testing::Slurp(Out("hinfScaling.svg").string()), Not(HasSubstr("T_{0,N}")));
}

// No curve of a figure over a parameter runs along or past its frame: after each plot the
// data's range (gnuplot's GPVAL_DATA_*) lies inside the axes' (GPVAL_*), at least 1% of the
// span (of its logarithm on a log axis) from every edge.
TEST_F(ReproduceTest, CurvesStayInsideTheirAxes) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const fs::path copy = dir_->file("axes");
  fs::copy(Out(""), copy, fs::copy_options::recursive);
  for (const char* name : {"spreadMC", "sensToRho", "sensitivityToFric", "hinfScaling",
                           "presetsHinf", "scaling", "relative_erros_comp"}) {
    const std::string script = testing::Slurp((copy / (std::string(name) + ".gp")).string());
    const fs::path probe = copy / (std::string(name) + ".probe.gp");
    std::ofstream(probe) << script << "\nset print '" << name << ".range'\n"
                         << "print GPVAL_X_MIN, GPVAL_DATA_X_MIN, GPVAL_DATA_X_MAX, GPVAL_X_MAX\n"
                         << "print GPVAL_Y_MIN, GPVAL_DATA_Y_MIN, GPVAL_DATA_Y_MAX, GPVAL_Y_MAX\n";
    ASSERT_EQ(std::system(fmt::format("cd '{}' && gnuplot '{}' 2>/dev/null", copy.string(),
                                      probe.filename().string())
                              .c_str()),
              0)
        << name;
    std::istringstream range(testing::Slurp((copy / (std::string(name) + ".range")).string()));
    for (const char axis : {'x', 'y'}) {
      double lo = 0, data_lo = 0, data_hi = 0, hi = 0;
      ASSERT_TRUE(range >> lo >> data_lo >> data_hi >> hi) << name << ' ' << axis;
      const bool log = script.find(fmt::format("set logscale {}", axis)) != std::string::npos ||
                       script.find("set logscale xy") != std::string::npos;
      const auto at = [log](double v) { return log ? std::log10(v) : v; };
      const double margin = 0.01 * (at(hi) - at(lo));
      EXPECT_GT(at(data_lo) - at(lo), margin)
          << name << ' ' << axis << ": " << lo << " " << data_lo;
      EXPECT_GT(at(hi) - at(data_hi), margin)
          << name << ' ' << axis << ": " << data_hi << " " << hi;
    }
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
    if (tol.rfind("+-", 0) != 0 || c["status"] == "not checked") continue;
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
  EXPECT_EQ(std::count(again.err.begin(), again.err.end(), '\n'), 14) << again.err;
  EXPECT_THAT(again.err, HasSubstr("sigVel ... reused"));
  const auto report = nlohmann::json::parse(testing::Slurp(Out("report.json").string()));
  for (const auto& [name, info] : report["figures"].items())
    EXPECT_TRUE(info["reused"].get<bool>()) << name;
  const auto forced =
      testing::RunCli({"reproduce", "--quick", "--force", "--out", dir_->file("r")});
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_THAT(forced.err, HasSubstr("sigVel ... done"));
}

// A figure whose data no longer check out is computed again, never reused: a CSV emptied
// (`: > spreadMC_identical.csv`), one cut short (responseOpt.csv) and a sweep row edited
// (spreadMC.csv, whose .sweep.sums then vouch for every row but that one). The recomputed
// files are the first run's, byte for byte, and every other figure is reused.
TEST_F(ReproduceTest, FiguresWhoseDataChangedAreComputedAgain) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const fs::path copy = dir_->file("tampered");
  fs::copy(Out(""), copy, fs::copy_options::recursive);
  const auto in_copy = [&](const char* f) { return testing::Slurp((copy / f).string()); };
  std::ofstream(copy / "spreadMC_identical.csv", std::ios::trunc).close();
  const std::string response = in_copy("responseOpt.csv");
  std::ofstream(copy / "responseOpt.csv", std::ios::trunc)
      << response.substr(0, response.size() / 2);
  std::string mc = in_copy("spreadMC.csv");
  const std::size_t row = mc.find('\n', mc.find('\n') + 1) + 1;  // the second row
  const std::size_t digit = mc.find_first_of("123456789", mc.find(',', row) + 1);
  mc[digit] = mc[digit] == '9' ? '8' : static_cast<char>(mc[digit] + 1);
  std::ofstream(copy / "spreadMC.csv", std::ios::trunc) << mc;

  const auto again = testing::RunCli({"reproduce", "--quick", "--out", copy.string()});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err,
              HasSubstr("responseOpt ... done, computed again: responseOpt.csv changed since it "
                        "was written"));
  EXPECT_THAT(again.err,
              HasSubstr("spreadMC ... done, computed again: spreadMC.csv changed since it was "
                        "written"));
  EXPECT_EQ(std::count(again.err.begin(), again.err.end(), '\n'), 14) << again.err;
  int done = 0;
  for (std::size_t p = again.err.find("... done"); p != std::string::npos;
       p = again.err.find("... done", p + 1)) {
    ++done;
  }
  EXPECT_EQ(done, 2) << again.err;
  for (const char* f :
       {"spreadMC.csv", "spreadMC_identical.csv", "spreadMC_distribution.csv", "responseOpt.csv"}) {
    EXPECT_EQ(in_copy(f), testing::Slurp(Out(f).string())) << f;
  }
  EXPECT_THAT(again.out, HasSubstr("27 of 27 checks pass"));
  const auto report = nlohmann::json::parse(in_copy("report.json"));
  for (const auto& [name, info] : report["figures"].items()) {
    EXPECT_EQ(info["reused"].get<bool>(), name != "responseOpt" && name != "spreadMC") << name;
  }
}

// Under --quick the checks that need the paper's sizes are labelled, never passed or failed.
TEST_F(ReproduceTest, ChecksThatRunUnderQuickPassAndTheOthersAreLabelled) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const auto report = nlohmann::json::parse(testing::Slurp(Out("report.json").string()));
  ASSERT_EQ(report["checks"].size(), 33u);
  EXPECT_TRUE(report["quick"].get<bool>());
  std::set<std::string> not_checked;
  int passed = 0;
  for (const auto& c : report["checks"]) {
    const std::string status = c["status"];
    ASSERT_TRUE(status == "pass" || status == "not checked") << c["what"] << ": " << status;
    EXPECT_EQ(c["pass"].get<bool>(), status == "pass") << c["what"];
    EXPECT_FALSE(c["figure"].get<std::string>().empty()) << c["what"];
    if (status == "pass") {
      ++passed;
      EXPECT_FALSE(c.contains("reason")) << c["what"];
    } else {
      not_checked.insert(c["what"]);
      EXPECT_THAT(c["reason"].get<std::string>(), HasSubstr("paper's")) << c["what"];
    }
  }
  EXPECT_EQ(passed, 27);
  EXPECT_EQ(not_checked,
            (std::set<std::string>{
                "friction of min E(a): E turns up at low friction (a < 1.514 flock unstable)",
                "E(a = 1.4) / min E(a): growth below the critical friction",
                "argmin of E(rho_v) (gx = 8.3): near rho_v* = 0.37",
                "E(rho_v = 0.34) / min E: sharp growth below 0.36",
                "log-log slope of E(N) for rho = (0.4, 0.4): exponential (far above cubic)",
                "||T_0N||_inf for rho = (0.5, 0.4) at the largest N: levels off (measured 2.683 "
                "at N = 10^5)"}));
  EXPECT_EQ(report["summary"],
            (nlohmann::json{{"total", 33}, {"passed", 27}, {"failed", 0}, {"not_checked", 6}}));
  EXPECT_THAT(run_->out, HasSubstr("27 of 27 checks pass, 6 not checked"));
  const std::string md = testing::Slurp(Out("report.md").string());
  EXPECT_THAT(md, HasSubstr("**✔ 27 of 27 checks pass**; 6 more not checked"));
  // Each not-checked row says so, with its reason, in the overview and in its figure.
  std::size_t rows = 0;
  for (std::size_t p = md.find("– not checked: "); p != std::string::npos;
       p = md.find("– not checked: ", p + 1)) {
    ++rows;
  }
  EXPECT_EQ(rows, 12u);
  const std::string html = testing::Slurp(Out("report.html").string());
  EXPECT_THAT(html, HasSubstr("<p id=\"summary\" class=\"summary pass\"><strong>✔ 27 of 27 "
                              "checks pass</strong>"));
}

// report.json keeps the computed values to the last bit; the pages round them.
TEST_F(ReproduceTest, ReportJsonKeepsFullPrecision) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const auto report = nlohmann::json::parse(testing::Slurp(Out("report.json").string()));
  const double critical = CheckStability(PlatoonParams{}).critical_friction.value();
  bool found = false;
  for (const auto& c : report["checks"]) {
    if (c["what"].get<std::string>().rfind("critical friction", 0) != 0) continue;
    found = true;
    EXPECT_EQ(std::strtod(c["computed"].get<std::string>().c_str(), nullptr), critical);
    EXPECT_EQ(c["figure"], "sensitivityToFric");
  }
  EXPECT_TRUE(found);
  for (const char* key : {"checks", "figures", "total_seconds", "quick", "summary"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  const std::string md = testing::Slurp(Out("report.md").string());
  EXPECT_THAT(md, HasSubstr("| 1.514 | 1.514427 | +-0.0005 | ✔ pass |"));
  EXPECT_THAT(md, Not(HasSubstr("| nan")));
  EXPECT_THAT(md, Not(HasSubstr("| -0 |")));
}

// What cmark-gfm (GitHub's Markdown library) reads from a Markdown text.
struct GfmDocument {
  std::vector<std::pair<int, int>> tables;  // (rows with the header row, columns)
  int images = 0;
  std::string html;  // cmark-gfm's own HTML rendering
};

GfmDocument ParseGfm(const std::string& markdown) {
  cmark_gfm_core_extensions_ensure_registered();
  cmark_parser* parser = cmark_parser_new(CMARK_OPT_DEFAULT);
  for (const char* ext : {"table", "strikethrough", "autolink"}) {
    cmark_parser_attach_syntax_extension(parser, cmark_find_syntax_extension(ext));
  }
  cmark_parser_feed(parser, markdown.data(), markdown.size());
  cmark_node* root = cmark_parser_finish(parser);
  GfmDocument out;
  cmark_iter* it = cmark_iter_new(root);
  for (cmark_event_type ev; (ev = cmark_iter_next(it)) != CMARK_EVENT_DONE;) {
    if (ev != CMARK_EVENT_ENTER) continue;
    cmark_node* node = cmark_iter_get_node(it);
    const std::string type = cmark_node_get_type_string(node);
    if (type == "table") {
      int rows = 0;
      for (cmark_node* r = cmark_node_first_child(node); r != nullptr; r = cmark_node_next(r)) {
        ++rows;
      }
      out.tables.emplace_back(rows, cmark_gfm_extensions_get_table_columns(node));
    } else if (type == "image") {
      ++out.images;
    }
  }
  cmark_iter_free(it);
  char* html =
      cmark_render_html(root, CMARK_OPT_DEFAULT, cmark_parser_get_syntax_extensions(parser));
  out.html = html;
  std::free(html);
  cmark_node_free(root);
  cmark_parser_free(parser);
  return out;
}

// Rows (<tr>, the header's included) and header cells of each <table> of an HTML text.
std::vector<std::pair<int, int>> HtmlTables(const std::string& html) {
  std::vector<std::pair<int, int>> tables;
  for (std::size_t p = html.find("<table"); p != std::string::npos;
       p = html.find("<table", p + 1)) {
    const std::string t = html.substr(p, html.find("</table>", p) - p);
    int rows = 0, columns = 0;
    for (std::size_t q = t.find("<tr"); q != std::string::npos; q = t.find("<tr", q + 1)) ++rows;
    const std::string head = t.substr(0, t.find("</tr>"));
    for (const char* cell : {"<th>", "<th "}) {
      for (std::size_t q = head.find(cell); q != std::string::npos; q = head.find(cell, q + 1)) {
        ++columns;
      }
    }
    tables.emplace_back(rows, columns);
  }
  return tables;
}

// The text a reader sees: tags dropped, the usual references decoded.
std::string VisibleText(std::string html) {
  for (const char* tag : {"<style", "<script"}) {
    const std::string close = std::string("</") + (tag + 1) + ">";
    for (std::size_t p = html.find(tag); p != std::string::npos; p = html.find(tag)) {
      html.erase(p, html.find(close, p) + close.size() - p);
    }
  }
  std::string tagless;
  bool in_tag = false;
  for (const char c : html) {
    if (c == '<') in_tag = true;
    if (!in_tag) tagless += c;
    if (c == '>') in_tag = false;
  }
  const std::map<std::string, std::string> refs = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
  std::string text;
  for (std::size_t i = 0; i < tagless.size();) {
    bool decoded = false;
    for (const auto& [ref, ch] : refs) {
      if (tagless.compare(i, ref.size(), ref) == 0) {
        text += ch;
        i += ref.size();
        decoded = true;
        break;
      }
    }
    if (!decoded) text += tagless[i++];
  }
  return text;
}

TEST_F(ReproduceTest, MarkdownReportReadsIntoTheSameTablesAsTheHtml) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const GfmDocument md = ParseGfm(testing::Slurp(Out("report.md").string()));
  const std::string html = testing::Slurp(Out("report.html").string());
  const auto tables = HtmlTables(html);
  // Checks, predictions, a parameter table per figure (the paper's eight and the six beyond
  // it), checks of ten figures, run times.
  ASSERT_EQ(tables.size(), 1u + 1u + 14u + 10u + 1u);
  EXPECT_EQ(md.tables, tables);
  EXPECT_EQ(tables[0], std::make_pair(34, 7));  // header and the 33 checks
  const testing::Csv rel = testing::ReadCsv(Out("relative_erros_comp.csv").string());
  EXPECT_EQ(tables[1].first, static_cast<int>(rel.rows.size()) + 1);
  EXPECT_EQ(md.images, 16);
  int images = 0;
  for (std::size_t p = html.find("<img src=\"data:image/png;base64,iVBORw0KGgo");
       p != std::string::npos; p = html.find("<img src=\"data:image/png;base64,", p + 1)) {
    ++images;
  }
  EXPECT_EQ(images, 16);
  // Neither page shows Markdown syntax as text.
  for (const std::string& text : {VisibleText(md.html), VisibleText(html)}) {
    for (const char* raw : {"|---", "## ", "**", "![", "](", "\\_", "\\*"}) {
      EXPECT_THAT(text, Not(HasSubstr(raw))) << raw;
    }
  }
  EXPECT_THAT(VisibleText(md.html), HasSubstr("optimized rho_v* (epsilon = 0)"));
  EXPECT_THAT(VisibleText(html), HasSubstr("optimized rho_v* (epsilon = 0)"));
}

// Text with every character Markdown could take for markup comes back from cmark-gfm as it was.
TEST(MarkdownRenderTest, EscapedTextReadsBackLiterally) {
  const std::string nasty =
      "rho_v* = 0.37 <= a_1 * b_2 | c ~x~ $m$ [l](u) `c` &amp; \\ #h 1. x -y +z > q";
  reproduction::Document doc;
  doc.title = "T";
  reproduction::Block p;
  p.text = {reproduction::Text(nasty)};
  reproduction::Block t;
  t.kind = reproduction::Block::Kind::kTable;
  t.table.header = {"h|1", "h_2"};
  t.table.rows = {{{reproduction::Text(nasty)}, {reproduction::Code("a|b`c")}}};
  for (const char* start : {"# no heading", "- no list", "1. no list", "+ no", "= no"}) {
    reproduction::Block b;
    b.text = {reproduction::Text(start)};
    doc.preamble.push_back(b);
  }
  doc.preamble.push_back(p);
  doc.preamble.push_back(t);
  const GfmDocument md = ParseGfm(reproduction::RenderMarkdown(doc));
  const std::string text = VisibleText(md.html);
  EXPECT_THAT(text, HasSubstr(nasty + "\n"));
  for (const char* start : {"# no heading", "- no list", "1. no list", "+ no", "= no"}) {
    EXPECT_THAT(text, HasSubstr(std::string(start) + "\n"));
  }
  EXPECT_THAT(md.html, Not(HasSubstr("<h1>no")));
  EXPECT_THAT(md.html, Not(HasSubstr("<li>")));
  EXPECT_THAT(md.html, Not(HasSubstr("<em>")));
  EXPECT_THAT(md.html, HasSubstr("<code>a|b`c</code>"));
  ASSERT_EQ(md.tables.size(), 1u);
  EXPECT_EQ(md.tables[0], std::make_pair(2, 2));
  EXPECT_THAT(text, HasSubstr("h|1"));
  EXPECT_THAT(text, HasSubstr("h_2"));
}

TEST(ReproduceCliTest, OutThatIsAnExistingFileIsRejectedUpFront) {
  testing::TempDir dir;
  const std::string file = dir.file("existing");
  std::ofstream(file) << "keep me\n";
  const auto run = testing::RunCli({"reproduce", "--quick", "--out", file});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_THAT(run.err, HasSubstr("out = \"" + file + "\" is invalid: "));
  EXPECT_THAT(run.err, HasSubstr("must be a directory"));
  EXPECT_THAT(run.err, Not(HasSubstr("[1/10]")));
  EXPECT_EQ(testing::Slurp(file), "keep me\n");
  const auto below = testing::RunCli({"reproduce", "--quick", "--out", file + "/sub"});
  EXPECT_EQ(below.exit_code, 2) << below.err;
  EXPECT_THAT(below.err, HasSubstr("out = \"" + file + "/sub\" is invalid: cannot create"));
}

TEST(ReproduceCliTest, OutThatCannotBeWrittenIsRejectedUpFront) {
  // /proc takes no new files, not even from root; /proc/<new> cannot be created.
  const auto run = testing::RunCli({"reproduce", "--quick", "--out", "/proc"});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_THAT(run.err, HasSubstr("out = \"/proc\" is invalid: the directory cannot be written"));
  EXPECT_THAT(run.err, Not(HasSubstr("[1/10]")));
  const auto create = testing::RunCli({"reproduce", "--quick", "--out", "/proc/platoon-out"});
  EXPECT_EQ(create.exit_code, 2) << create.err;
  EXPECT_THAT(create.err, HasSubstr("out = \"/proc/platoon-out\" is invalid: cannot create"));
}

TEST(ReproduceCliTest, HelpDocumentsTheExitStatus) {
  const auto run = testing::RunCli({"reproduce", "--help"});
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.out, HasSubstr("4 a check failed"));
}

}  // namespace
}  // namespace platoon
