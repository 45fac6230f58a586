#pragma once
// A number or claim the paper states, set against the value this reproduction computes.

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace platoon::reproduction {

enum class CheckStatus {
  kPass,
  kFail,
  // The check needs the paper's sizes and the run used small ones (--quick): the value is
  // shown, but a pass or fail would mean nothing.
  kNotChecked,
};

// "pass", "fail", "not checked" (the report.json spelling).
std::string_view StatusName(CheckStatus status);

struct Check {
  std::string figure;  // label of the figure the check belongs to (FigureDefinition::name)
  std::string what;
  std::string paper;               // the paper's value or claim, as text
  double computed = std::nan("");  // full precision; NaN when it could not be computed
  std::string tolerance;           // the rule, as text ("+-0.05", "sign", "ratio > 1")
  double tolerance_scale = 0.0;    // > 0: the size of the tolerance, which sets the digits
                                   // shown; 0: shown with 4 significant digits
  CheckStatus status = CheckStatus::kFail;
  std::string reason;  // why it was not checked (kNotChecked only)
};

// `computed` with the digits its tolerance makes meaningful; "not computed" for NaN.
std::string FormatComputed(const Check& check);

struct CheckSummary {
  int total = 0;
  int passed = 0;
  int failed = 0;
  int not_checked = 0;
};
CheckSummary Summarize(const std::vector<Check>& checks);

}  // namespace platoon::reproduction
