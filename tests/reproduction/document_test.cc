// The report document and its Markdown and HTML renderings, on small hand-made documents.

#include "platoon/reproduction/document.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "platoon/reproduction/base64.h"
#include "platoon/reproduction/report.h"
#include "test_util.h"

namespace platoon::reproduction {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// A document with one of everything; `image` names a PNG in the image directory.
Document Sample(const std::string& image) {
  Document doc;
  doc.title = "Title";
  Block summary;
  summary.kind = Block::Kind::kSummary;
  summary.status = CheckStatus::kFail;
  summary.text = {Strong("✗ 1 of 2 checks fail:"), Text(" "), Link("gx", "#checks")};
  doc.preamble.push_back(summary);
  Section checks = MakeSection("Checks");
  Block table;
  table.kind = Block::Kind::kTable;
  table.table.id = "t";
  table.table.header = {"what", "value", "result"};
  table.table.align = {Align::kLeft, Align::kRight};
  table.table.rows = {{{Text("gx")}, {Text("6.2439")}, {Mark(CheckStatus::kPass)}},
                      {{Text("gv")}, {Text("9")}, {Mark(CheckStatus::kFail)}},
                      {{Text("rho")}, {Text("—")}, {Mark(CheckStatus::kNotChecked)}}};
  checks.blocks.push_back(table);
  doc.sections.push_back(checks);
  Section figures = MakeSection("Figures");
  Section fig = MakeSection("Fig. 7(a): sensitivityToFric", "figure");
  Block img;
  img.kind = Block::Kind::kImage;
  img.image_path = image;
  img.image_alt = "a plot";
  fig.blocks.push_back(img);
  figures.sections.push_back(fig);
  doc.sections.push_back(figures);
  Section beyond = MakeSection("Beyond the paper", "beyond");
  beyond.separated = true;
  doc.sections.push_back(beyond);
  return doc;
}

class DocumentTest : public ::testing::Test {
 protected:
  void SetUp() override { std::ofstream(dir_.file("plot.png"), std::ios::binary) << png_; }
  testing::TempDir dir_;
  const std::string png_ = std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
};

TEST(SlugTest, FollowsGitHubHeadingAnchors) {
  EXPECT_EQ(Slug("Predicted vs measured"), "predicted-vs-measured");
  EXPECT_EQ(Slug("Fig. 7(a): sensitivityToFric"), "fig-7a-sensitivitytofric");
  EXPECT_EQ(Slug("Fig. 4: relative_erros_comp"), "fig-4-relative_erros_comp");
  EXPECT_EQ(Slug("Beyond the paper"), "beyond-the-paper");
  EXPECT_EQ(MakeSection("Run times").id, "run-times");
}

TEST(EscapeTest, HtmlReferencesForMarkupCharacters) {
  EXPECT_EQ(EscapeHtml("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
  EXPECT_EQ(EscapeHtml("ρ_v ✔"), "ρ_v ✔");
}

TEST(EscapeTest, MarkdownBackslashesMarkupCharacters) {
  EXPECT_EQ(EscapeMarkdown("rho_v* <= 0.37 | a"), "rho\\_v\\* \\<= 0.37 \\| a");
  EXPECT_EQ(EscapeMarkdown("[x](y) `c` ~s~ $m$ &amp;"),
            "\\[x\\](y) \\`c\\` \\~s\\~ \\$m\\$ \\&amp;");
  EXPECT_EQ(EscapeMarkdown("two\nlines"), "two lines");
}

TEST_F(DocumentTest, MarkdownHasGfmTablesContentsAndRelativeImages) {
  const std::string md = RenderMarkdown(Sample("plot.png"));
  EXPECT_EQ(md.rfind("# Title\n\n", 0), 0u);
  EXPECT_THAT(md, HasSubstr("**✗ 1 of 2 checks fail:** [gx](#checks)\n\n"));
  EXPECT_THAT(md, HasSubstr("## Contents\n\n- [Checks](#checks)\n- [Figures](#figures)\n"
                            "  - [Fig. 7(a): sensitivityToFric](#fig-7a-sensitivitytofric)\n"));
  EXPECT_THAT(md, HasSubstr("| what | value | result |\n|---|---:|---|\n"
                            "| gx | 6.2439 | ✔ pass |\n| gv | 9 | **✗ FAIL** |\n"
                            "| rho | — | – not checked |\n"));
  EXPECT_THAT(md, HasSubstr("### Fig. 7(a): sensitivityToFric\n\n![a plot](plot.png)\n"));
  EXPECT_THAT(md, HasSubstr("\n\n---\n\n## Beyond the paper\n"));
  EXPECT_EQ(md.back(), '\n');
  EXPECT_NE(md.substr(md.size() - 2), "\n\n");
}

TEST_F(DocumentTest, HtmlIsSelfContainedWithRealTables) {
  const std::string html = RenderHtml(Sample("plot.png"), dir_.path());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_THAT(html, HasSubstr("<meta name=\"viewport\""));
  EXPECT_THAT(html, HasSubstr("<img src=\"data:image/png;base64," + Base64Encode(png_) + "\""));
  EXPECT_THAT(html, Not(HasSubstr("plot.png")));
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  EXPECT_EQ(Count(html, "<table"), 1);
  EXPECT_EQ(Count(html, "<tr>"), 4);  // header and three rows
  EXPECT_THAT(html, HasSubstr("<td class=\"num\">6.2439</td>"));
  EXPECT_THAT(html, HasSubstr("<span class=\"mark pass\">✔ pass</span>"));
  EXPECT_THAT(html, HasSubstr("<span class=\"mark fail\">✗ FAIL</span>"));
  EXPECT_THAT(html, HasSubstr("<span class=\"mark skip\">– not checked</span>"));
  EXPECT_THAT(html, HasSubstr("<p id=\"summary\" class=\"summary fail\">"));
  EXPECT_THAT(html, HasSubstr("<a href=\"#fig-7a-sensitivitytofric\">"));
  EXPECT_THAT(html, HasSubstr("<section id=\"fig-7a-sensitivitytofric\" class=\"figure\">"));
  EXPECT_THAT(html, HasSubstr("<hr class=\"separator\">\n<section id=\"beyond-the-paper\""));
}

TEST_F(DocumentTest, HtmlStyleHandlesPrintAndNarrowScreens) {
  const std::string html = RenderHtml(Sample("plot.png"), dir_.path());
  EXPECT_THAT(html, HasSubstr("@media print"));
  EXPECT_THAT(html, HasSubstr("section.figure { break-before: page; }"));
  EXPECT_THAT(html, HasSubstr("img { max-width: 100%;"));
  EXPECT_THAT(html, HasSubstr(".table-wrap { overflow-x: auto;"));
  EXPECT_THAT(html, HasSubstr("@media (max-width: 40rem)"));
}

TEST_F(DocumentTest, MissingImageIsAnError) {
  EXPECT_THROW(RenderHtml(Sample("absent.png"), dir_.path()), std::runtime_error);
}

Check MakeCheck(std::string what, CheckStatus status) {
  Check c;
  c.figure = std::string(1, 'f');  // not = "f": a GCC 12 -Wstringop-overflow false positive
  c.what = std::move(what);
  c.computed = 1.0;
  c.status = status;
  return c;
}

std::string Plain(const Inlines& spans) {
  std::string out;
  for (const Span& s : spans) out += s.text;
  return out;
}

TEST(SummaryTest, AllPass) {
  const std::vector<Check> checks(18, MakeCheck("x", CheckStatus::kPass));
  const Block b = SummaryBlock(checks);
  EXPECT_EQ(b.kind, Block::Kind::kSummary);
  EXPECT_EQ(b.status, CheckStatus::kPass);
  EXPECT_EQ(Plain(b.text), "✔ 18 of 18 checks pass.");
}

TEST(SummaryTest, NotCheckedAreCountedApart) {
  std::vector<Check> checks(13, MakeCheck("x", CheckStatus::kPass));
  checks.insert(checks.end(), 5, MakeCheck("y", CheckStatus::kNotChecked));
  const Block b = SummaryBlock(checks);
  EXPECT_EQ(b.status, CheckStatus::kPass);
  EXPECT_THAT(Plain(b.text), HasSubstr("✔ 13 of 13 checks pass; 5 more not checked"));
}

TEST(SummaryTest, FailuresAreNamedAndMarked) {
  std::vector<Check> checks(16, MakeCheck("fine", CheckStatus::kPass));
  checks.push_back(MakeCheck("optimized gx", CheckStatus::kFail));
  checks.push_back(MakeCheck("critical friction", CheckStatus::kFail));
  checks.push_back(MakeCheck("slope", CheckStatus::kNotChecked));
  const Block b = SummaryBlock(checks);
  EXPECT_EQ(b.status, CheckStatus::kFail);
  EXPECT_EQ(Plain(b.text),
            "✗ 2 of 18 checks fail: optimized gx; critical friction. 16 pass; 1 more not "
            "checked (they need the paper's sizes; run without --quick).");
}

TEST(CheckTest, ComputedValueIsShownAtItsTolerance) {
  Check c = MakeCheck("gx", CheckStatus::kPass);
  c.computed = 6.243922859390774;
  c.tolerance_scale = 0.05;
  EXPECT_EQ(FormatComputed(c), "6.2439");
  c.tolerance_scale = 0;
  EXPECT_EQ(FormatComputed(c), "6.244");
  c.computed = std::nan("");
  EXPECT_EQ(FormatComputed(c), "not computed");
  EXPECT_EQ(StatusName(CheckStatus::kNotChecked), "not checked");
}

}  // namespace
}  // namespace platoon::reproduction
