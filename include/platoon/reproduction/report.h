#pragma once
// The reproduction's report, built once as a Document and written as report.md (GitHub
// Flavored Markdown), report.html (self-contained) and report.json (full precision).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "platoon/reproduction/document.h"
#include "platoon/reproduction/figures.h"
#include "platoon/reproduction/reproduction.h"

namespace platoon::reproduction {

// The verdict line: "✔ 18 of 18 checks pass", "✗ 2 of 18 checks fail: …" (naming and linking
// the failed ones), with the not-checked ones counted apart.
Block SummaryBlock(const std::vector<Check>& checks);

// Sections: checks, predicted vs measured (theta of eq. relative_error_verif), one section per
// figure (caption, parameters, images, links to CSV/SVG/gnuplot, its checks), run times, and
// "Beyond the paper" for figures of extensions, set apart.
Document BuildReport(const ReproductionOptions& options,
                     const std::vector<FigureDefinition>& figures,
                     const ReproductionResult& result);

// Keys: "checks" (each with full-precision "computed", "status", "pass", "figure"), "figures"
// (seconds, reused), "total_seconds", "quick", "summary".
nlohmann::json ReportJson(const ReproductionOptions& options, const ReproductionResult& result);

// Writes report.md, report.html and report.json into options.out, each atomically.
void WriteReport(const ReproductionOptions& options, const std::vector<FigureDefinition>& figures,
                 const ReproductionResult& result);

}  // namespace platoon::reproduction
