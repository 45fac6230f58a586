#include "platoon/reproduction/number_format.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "platoon/common/validation.h"

namespace platoon::reproduction {
namespace {

// Digits at most that a double carries; more would print noise.
constexpr int kMaxSignificant = 17;

// The decimal exponent of a number written as "<mantissa>e<exponent>".
int ExponentOf(std::string_view e_form) {
  return std::atoi(std::string(e_form.substr(e_form.find('e') + 1)).c_str());
}

// A formatted number with no non-zero digit before any exponent rounds to zero.
bool RoundsToZero(std::string_view text) {
  const std::string_view digits = text.substr(0, text.find('e'));
  return digits.find_first_of("123456789") == std::string_view::npos;
}

// The text of NaN and infinities, or empty for a finite value.
std::string NonFinite(double value) {
  if (std::isnan(value)) return kNotANumberText;
  if (std::isinf(value)) return value > 0 ? "∞" : "-∞";
  return {};
}

bool OutsideFixedRange(int exponent) { return exponent < -4 || exponent >= 6; }

}  // namespace

std::string FormatSignificant(double value, int digits) {
  if (std::string special = NonFinite(value); !special.empty()) return special;
  digits = std::clamp(digits, 1, kMaxSignificant);
  const std::string e_form = fmt::format("{:.{}e}", value, digits - 1);
  if (RoundsToZero(e_form)) return "0";
  const int exponent = ExponentOf(e_form);
  if (OutsideFixedRange(exponent)) return e_form;
  const int decimals = digits - 1 - exponent;
  // Fewer significant digits than the integer part has: round there, as the exponent form did.
  if (decimals < 0) return fmt::format("{:.0f}", std::strtod(e_form.c_str(), nullptr));
  return fmt::format("{:.{}f}", value, decimals);
}

std::string FormatDecimals(double value, int decimals) {
  if (std::string special = NonFinite(value); !special.empty()) return special;
  decimals = std::max(decimals, 0);
  const std::string fixed = fmt::format("{:.{}f}", value, decimals);
  if (RoundsToZero(fixed)) return "0";
  const int exponent = ExponentOf(fmt::format("{:e}", std::strtod(fixed.c_str(), nullptr)));
  const int significant = exponent + decimals + 1;
  if (OutsideFixedRange(exponent) || significant > kMaxSignificant) {
    return FormatSignificant(value, significant);
  }
  return fixed;
}

int DecimalsForTolerance(double tolerance) {
  if (!std::isfinite(tolerance) || tolerance <= 0) {
    ThrowInvalid("tolerance", tolerance, "must be positive and finite");
  }
  return std::max(0, 2 - ExponentOf(fmt::format("{:e}", tolerance)));
}

std::string FormatAtTolerance(double value, double tolerance) {
  return FormatDecimals(value, DecimalsForTolerance(tolerance));
}

}  // namespace platoon::reproduction
