#pragma once
// Numbers as a reader of the report sees them. The report's JSON keeps every computed value at
// full precision; the Markdown and HTML pages show only the digits a tolerance makes meaningful.
//
// Common to all three functions: NaN is "—" (never "nan"), infinities are "∞" and "-∞", a
// value that rounds to zero is "0" (so negative zero and -0.00001 at two decimals read "0"),
// and a value of magnitude >= 1e6 or below 1e-4 is written in exponent form ("1.23e+07",
// "5.3e-08") with the number of significant digits the fixed form would have had.

#include <string>

namespace platoon::reproduction {

inline constexpr const char* kNotANumberText = "—";

// `value` rounded to `decimals` digits after the point (decimals >= 0; at most 17 significant
// digits are shown). FormatDecimals(1.25, 1) == "1.2" (round half to even, as printf does).
std::string FormatDecimals(double value, int decimals);

// Digits after the point that show a value checked against `tolerance` (> 0): two beyond the
// tolerance's leading digit, e.g. 4 for +-0.05, 6 for +-0.0005, 3 for +-0.3.
int DecimalsForTolerance(double tolerance);

// FormatDecimals(value, DecimalsForTolerance(tolerance)).
std::string FormatAtTolerance(double value, double tolerance);

// `value` with `digits` (>= 1) significant digits: FormatSignificant(37617.94, 4) == "37620",
// FormatSignificant(-5.265e-8, 3) == "-5.27e-08".
std::string FormatSignificant(double value, int digits);

}  // namespace platoon::reproduction
