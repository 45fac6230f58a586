#include "platoon/reproduction/report.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/reproduction/number_format.h"

namespace platoon::reproduction {
namespace {

std::string FigureSectionTitle(const FigureDefinition& f) {
  return fmt::format("Fig. {}: {}", f.number, f.name);
}

Block Paragraph(Inlines text, std::string css_class = {}) {
  Block b;
  b.kind = Block::Kind::kParagraph;
  b.text = std::move(text);
  b.css_class = std::move(css_class);
  return b;
}

Block TableBlock(Table table) {
  Block b;
  b.kind = Block::Kind::kTable;
  b.table = std::move(table);
  return b;
}

Block ImageBlock(std::string path, std::string alt) {
  Block b;
  b.kind = Block::Kind::kImage;
  b.image_path = std::move(path);
  b.image_alt = std::move(alt);
  return b;
}

Inlines Cell(std::string text) { return {Text(std::move(text))}; }

Inlines ResultCell(const Check& c) {
  Inlines cell = {Mark(c.status)};
  if (c.status == CheckStatus::kNotChecked && !c.reason.empty()) {
    cell.push_back(Text(": " + c.reason));
  }
  return cell;
}

// A parameter value as given: numbers in their shortest exact form.
std::string ParamText(const nlohmann::ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (v.is_number()) return FormatNumber(v.get<double>());
  return v.dump();
}

Table ChecksTable(const std::vector<Check>& checks, std::string id) {
  Table t;
  t.id = std::move(id);
  t.header = {"check", "paper", "computed", "tolerance", "result"};
  t.align = {Align::kLeft, Align::kRight, Align::kRight, Align::kLeft, Align::kLeft};
  for (const Check& c : checks) {
    t.rows.push_back(
        {Cell(c.what), Cell(c.paper), Cell(FormatComputed(c)), Cell(c.tolerance), ResultCell(c)});
  }
  return t;
}

Section ChecksSection(const std::vector<FigureDefinition>& figures,
                      const std::vector<Check>& checks) {
  std::map<std::string, const FigureDefinition*> by_name;
  for (const FigureDefinition& f : figures) by_name[f.name] = &f;
  Section s = MakeSection("Checks");
  s.blocks.push_back(Paragraph(
      {Text("Each number the paper states, next to the value computed here. Values are rounded "
            "to two digits beyond their tolerance; "),
       Link("report.json", "report.json"),
       Text(" keeps full precision. A check that is not checked needs the paper's sizes; the "
            "value of this run is shown all the same. The checks of the figures beyond the paper "
            "(B1, ...) come last.")}));
  Table t;
  t.id = "checks-table";
  t.header = {"#", "figure", "check", "paper", "computed", "tolerance", "result"};
  t.align = {Align::kRight, Align::kLeft, Align::kLeft, Align::kRight,
             Align::kRight, Align::kLeft, Align::kLeft};
  int k = 0;
  for (const Check& c : checks) {
    Inlines figure = Cell(c.figure);
    if (const auto it = by_name.find(c.figure); it != by_name.end()) {
      const std::string title = FigureSectionTitle(*it->second);
      figure = {Link(fmt::format("Fig. {} {}", it->second->number, c.figure), "#" + Slug(title))};
    }
    t.rows.push_back({Cell(std::to_string(++k)), figure, Cell(c.what), Cell(c.paper),
                      Cell(FormatComputed(c)), Cell(c.tolerance), ResultCell(c)});
  }
  s.blocks.push_back(TableBlock(std::move(t)));
  return s;
}

// theta of eq. relative_error_verif for a pair the sweep does not report.
double Theta(double predicted, double measured) {
  return std::log(std::abs(predicted / measured - 1));
}

Section PredictionsSection(const CsvTable& table) {
  Section s = MakeSection("Predicted vs measured");
  s.blocks.push_back(Paragraph(
      {Text("The predictions of Theorem velocities-3rd-order (A₁ = N/|c+|, A₂/A₁ = A₃/A₂ = "
            "|c-|/|c+|, T = N (1/|c+| + 1/|c-|)) and of eq. totalErrEst for E, against the "
            "simulated leader step, at the N of Fig. 4 (relative_erros_comp). θ = "
            "ln|χ_pred/χ_meas − 1| (eq. relative_error_verif): the more negative, the closer.")}));
  const auto col = [&](const char* name) { return table.Column(name); };
  const auto n = col("n"), a1p = col("predicted_first_amplitude"), a1 = col("first_amplitude"),
             th_a1 = col("theta_first_amplitude"), rp = col("predicted_amplitude_ratio"),
             r = col("amplitude_ratio"), th_r = col("theta_amplitude_ratio"),
             r32 = col("amplitude_ratio_3_2"), th_r32 = col("theta_amplitude_ratio_3_2"),
             tp = col("predicted_half_period"), t = col("half_period"),
             th_t = col("theta_half_period"), ep = col("predicted_total_abs_error"),
             e = col("total_abs_error");
  Table tab;
  tab.id = "predictions-table";
  tab.header = {"N",          "A₁ pred",  "A₁ meas",    "θ(A₁)",    "A₂/A₁ pred",
                "A₂/A₁ meas", "θ(A₂/A₁)", "A₃/A₂ meas", "θ(A₃/A₂)", "T pred",
                "T meas",     "θ(T)",     "E pred",     "E meas",   "θ(E)"};
  tab.align.assign(tab.header.size(), Align::kRight);
  const auto sig = [](double v) { return Cell(FormatSignificant(v, 6)); };
  const auto ratio = [](double v) { return Cell(FormatSignificant(v, 4)); };
  const auto theta = [](double v) { return Cell(FormatDecimals(v, 2)); };
  for (std::size_t i = 0; i < n.size(); ++i) {
    tab.rows.push_back({Cell(FormatDecimals(n[i], 0)), sig(a1p[i]), sig(a1[i]), theta(th_a1[i]),
                        ratio(rp[i]), ratio(r[i]), theta(th_r[i]), ratio(r32[i]), theta(th_r32[i]),
                        sig(tp[i]), sig(t[i]), theta(th_t[i]), sig(ep[i]), sig(e[i]),
                        theta(Theta(ep[i], e[i]))});
  }
  s.blocks.push_back(TableBlock(std::move(tab)));
  return s;
}

Section FigureSection(const FigureDefinition& f, const FigureRun* run,
                      const std::vector<Check>& checks) {
  Section s = MakeSection(FigureSectionTitle(f), "figure");
  std::string lead = f.title;
  if (!lead.empty() && lead.front() >= 'a' && lead.front() <= 'z') lead.front() -= 'a' - 'A';
  s.blocks.push_back(Paragraph({Text(lead + ".")}, "lead"));
  s.blocks.push_back(Paragraph(
      {Strong(f.beyond ? "Caption. " : "The paper's caption. "), Text(f.caption)}, "caption"));
  for (const Plot& plot : f.plots) {
    s.blocks.push_back(
        ImageBlock(plot.stem + ".png", fmt::format("Fig. {}: {}", f.number, plot.stem)));
  }
  Inlines files = {Strong("Files: ")};
  const auto add = [&](const std::string& file) {
    if (files.size() > 1) files.push_back(Text(", "));
    files.push_back(Link(file, file));
  };
  for (const Plot& plot : f.plots) {
    add(plot.stem + ".svg");
    add(plot.stem + ".gp");
  }
  for (const std::string& csv : f.data_files) add(csv);
  add(f.name + ".params.json");
  files.push_back(Text("."));
  s.blocks.push_back(Paragraph(std::move(files)));

  s.blocks.push_back(Paragraph({Strong("Parameters of this run")}));
  Table params;
  params.id = "params-" + f.name;
  params.header = {"parameter", "value"};
  for (const auto& [key, value] : f.params.items()) {
    params.rows.push_back({Cell(key), Cell(ParamText(value))});
  }
  s.blocks.push_back(TableBlock(std::move(params)));

  std::vector<Check> own;
  for (const Check& c : checks) {
    if (c.figure == f.name) own.push_back(c);
  }
  if (own.empty()) {
    s.blocks.push_back(Paragraph(
        {Text("The paper states no number for this figure; compare the curves with the paper's "
              "figure.")},
        "note"));
  } else {
    s.blocks.push_back(Paragraph({Strong("Checks of this figure")}));
    s.blocks.push_back(TableBlock(ChecksTable(own, "checks-" + f.name)));
  }
  if (run != nullptr) {
    s.blocks.push_back(Paragraph(
        {Text(fmt::format(
            "Wall time {} s{}.", FormatDecimals(run->seconds, 1),
            run->reused ? " (reused: parameters and files unchanged since an earlier run)" : ""))},
        "note"));
  }
  return s;
}

Section RunTimesSection(const ReproductionResult& result) {
  Section s = MakeSection("Run times");
  Table t;
  t.id = "runtimes-table";
  t.header = {"figure", "wall time [s]", "reused"};
  t.align = {Align::kLeft, Align::kRight, Align::kLeft};
  for (const FigureRun& run : result.figures) {
    t.rows.push_back(
        {Cell(run.name), Cell(FormatDecimals(run.seconds, 1)), Cell(run.reused ? "yes" : "no")});
  }
  s.blocks.push_back(TableBlock(std::move(t)));
  s.blocks.push_back(
      Paragraph({Text(fmt::format("Total {} s.", FormatDecimals(result.total_seconds, 1)))}));
  return s;
}

// The figures with FigureDefinition::beyond, each as a figure section.
Section BeyondSection(const std::vector<FigureDefinition>& figures,
                      const ReproductionResult& result) {
  Section s = MakeSection("Beyond the paper", "beyond");
  s.separated = true;
  std::vector<std::size_t> beyond;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    if (figures[i].beyond) beyond.push_back(i);
  }
  s.blocks.push_back(Paragraph(
      {Text(beyond.empty()
                ? "Figures of extensions of the paper's model go here, apart from the "
                  "reproduction above: they are not in the paper and are not checked against "
                  "it. None yet."
                : "Figures of extensions of the paper, apart from the reproduction above: they "
                  "are not in the paper, and their checks test the literature each caption "
                  "cites or a value measured here, not a number of the paper.")},
      "note"));
  for (const std::size_t i : beyond) {
    s.sections.push_back(FigureSection(
        figures[i], i < result.figures.size() ? &result.figures[i] : nullptr, result.checks));
  }
  return s;
}

}  // namespace

Block SummaryBlock(const std::vector<Check>& checks) {
  const CheckSummary s = Summarize(checks);
  const int ran = s.passed + s.failed;
  Block b;
  b.kind = Block::Kind::kSummary;
  b.status = s.failed > 0 ? CheckStatus::kFail : CheckStatus::kPass;
  if (s.failed == 0) {
    b.text.push_back(Strong(fmt::format("✔ {} of {} checks pass", s.passed, ran)));
  } else {
    b.text.push_back(Strong(fmt::format("✗ {} of {} checks fail:", s.failed, ran)));
    b.text.push_back(Text(" "));
    bool first = true;
    for (const Check& c : checks) {
      if (c.status != CheckStatus::kFail) continue;
      if (!first) b.text.push_back(Text("; "));
      first = false;
      b.text.push_back(Link(c.what, "#checks"));
    }
    b.text.push_back(Text(fmt::format(". {} pass", s.passed)));
  }
  if (s.not_checked > 0) {
    b.text.push_back(
        Text(fmt::format("; {} more not checked (they need the paper's sizes; run without --quick)",
                         s.not_checked)));
  }
  b.text.push_back(Text("."));
  return b;
}

Document BuildReport(const ReproductionOptions& options,
                     const std::vector<FigureDefinition>& figures,
                     const ReproductionResult& result) {
  Document doc;
  doc.title = "platoon: reproduction of Herman, Martinec, Veerman (2016)";
  doc.preamble.push_back(SummaryBlock(result.checks));
  doc.preamble.push_back(
      Paragraph({Text("I. Herman, D. Martinec, J. J. P. Veerman, "),
                 Strong("Transients of platoons with "
                        "asymmetric and different "
                        "Laplacians"),
                 Text(", Systems & Control Letters (2016): every figure and stated number.")}));
  doc.preamble.push_back(Paragraph(
      {Text(fmt::format("Mode: {}. Total wall time {} s. Generated by ",
                        options.quick ? "quick (small sizes)" : "paper sizes",
                        FormatDecimals(result.total_seconds, 1))),
       Code(options.quick ? "platoon reproduce --quick" : "platoon reproduce"), Text(".")}));

  doc.sections.push_back(ChecksSection(figures, result.checks));
  for (std::size_t i = 0; i < figures.size() && i < result.figures.size(); ++i) {
    if (figures[i].name != kPredictionFigure) continue;
    const auto it = result.figures[i].tables.find(kPredictionTable);
    if (it != result.figures[i].tables.end())
      doc.sections.push_back(PredictionsSection(it->second));
  }
  Section all = MakeSection("Figures");
  all.blocks.push_back(Paragraph(
      {Text("The paper's figures in its order, each with the paper's caption, the parameters of "
            "this run, its data and the checks that belong to it.")}));
  for (std::size_t i = 0; i < figures.size(); ++i) {
    if (figures[i].beyond) continue;
    all.sections.push_back(FigureSection(
        figures[i], i < result.figures.size() ? &result.figures[i] : nullptr, result.checks));
  }
  doc.sections.push_back(std::move(all));
  doc.sections.push_back(RunTimesSection(result));
  doc.sections.push_back(BeyondSection(figures, result));
  return doc;
}

nlohmann::json ReportJson(const ReproductionOptions& options, const ReproductionResult& result) {
  nlohmann::json checks = nlohmann::json::array();
  for (const Check& c : result.checks) {
    nlohmann::json j = {{"figure", c.figure},
                        {"what", c.what},
                        {"paper", c.paper},
                        {"computed", FormatNumber(c.computed)},
                        {"tolerance", c.tolerance},
                        {"pass", c.status == CheckStatus::kPass},
                        {"status", StatusName(c.status)}};
    if (c.status == CheckStatus::kNotChecked) j["reason"] = c.reason;
    checks.push_back(std::move(j));
  }
  nlohmann::json figures = nlohmann::json::object();
  for (const FigureRun& run : result.figures) {
    figures[run.name] = {{"seconds", run.seconds}, {"reused", run.reused}};
  }
  const CheckSummary& s = result.summary;
  return {{"checks", std::move(checks)},
          {"figures", std::move(figures)},
          {"total_seconds", result.total_seconds},
          {"quick", options.quick},
          {"summary",
           {{"total", s.total},
            {"passed", s.passed},
            {"failed", s.failed},
            {"not_checked", s.not_checked}}}};
}

void WriteReport(const ReproductionOptions& options, const std::vector<FigureDefinition>& figures,
                 const ReproductionResult& result) {
  const std::filesystem::path dir(options.out);
  const Document doc = BuildReport(options, figures, result);
  const auto write = [&](const char* name, const std::string& text) {
    OutputFile f((dir / name).string());
    f.stream() << text;
    f.Commit();
  };
  write("report.md", RenderMarkdown(doc));
  write("report.html", RenderHtml(doc, dir));
  write("report.json", ReportJson(options, result).dump(2) + "\n");
}

}  // namespace platoon::reproduction
