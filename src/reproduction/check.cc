#include "platoon/reproduction/check.h"

#include "platoon/reproduction/number_format.h"

namespace platoon::reproduction {

std::string_view StatusName(CheckStatus status) {
  switch (status) {
    case CheckStatus::kPass:
      return "pass";
    case CheckStatus::kFail:
      return "fail";
    case CheckStatus::kNotChecked:
      return "not checked";
  }
  return "fail";
}

std::string FormatComputed(const Check& check) {
  if (std::isnan(check.computed)) return "not computed";
  return check.tolerance_scale > 0 ? FormatAtTolerance(check.computed, check.tolerance_scale)
                                   : FormatSignificant(check.computed, 4);
}

CheckSummary Summarize(const std::vector<Check>& checks) {
  CheckSummary s;
  for (const Check& c : checks) {
    ++s.total;
    if (c.status == CheckStatus::kPass) ++s.passed;
    if (c.status == CheckStatus::kFail) ++s.failed;
    if (c.status == CheckStatus::kNotChecked) ++s.not_checked;
  }
  return s;
}

}  // namespace platoon::reproduction
