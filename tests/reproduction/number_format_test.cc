// Numbers as the report shows them; the expected texts are written out by hand.

#include "platoon/reproduction/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace platoon::reproduction {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(NumberFormatTest, DecimalsAreTwoBeyondTheToleranceLeadingDigit) {
  EXPECT_EQ(DecimalsForTolerance(0.05), 4);
  EXPECT_EQ(DecimalsForTolerance(0.005), 5);
  EXPECT_EQ(DecimalsForTolerance(0.0005), 6);
  EXPECT_EQ(DecimalsForTolerance(0.015), 4);
  EXPECT_EQ(DecimalsForTolerance(0.3), 3);
  EXPECT_EQ(DecimalsForTolerance(0.001), 5);  // an exact power of ten: leading digit 1e-3
  EXPECT_EQ(DecimalsForTolerance(1), 2);
  EXPECT_EQ(DecimalsForTolerance(250), 0);  // never negative
  EXPECT_THROW(DecimalsForTolerance(0), std::invalid_argument);
  EXPECT_THROW(DecimalsForTolerance(-0.1), std::invalid_argument);
  EXPECT_THROW(DecimalsForTolerance(kNan), std::invalid_argument);
}

TEST(NumberFormatTest, RoundsAtTheTolerance) {
  EXPECT_EQ(FormatAtTolerance(6.243922859390774, 0.05), "6.2439");
  EXPECT_EQ(FormatAtTolerance(0.3962023820493335, 0.005), "0.39620");
  EXPECT_EQ(FormatAtTolerance(1.5144271909999159, 0.0005), "1.514427");
  EXPECT_EQ(FormatAtTolerance(10, 0.05), "10.0000");
  EXPECT_EQ(FormatAtTolerance(3.0074247076556997, 0.3), "3.007");
  EXPECT_EQ(FormatAtTolerance(0.99994, 0.05), "0.9999");
  EXPECT_EQ(FormatAtTolerance(0.999951, 0.05), "1.0000");
}

TEST(NumberFormatTest, NegativeZeroAndValuesRoundingToZeroPrintAsZero) {
  EXPECT_EQ(FormatDecimals(-0.0, 3), "0");
  EXPECT_EQ(FormatDecimals(0.0, 3), "0");
  EXPECT_EQ(FormatDecimals(-0.00001, 2), "0");
  EXPECT_EQ(FormatAtTolerance(-1e-9, 0.05), "0");
  EXPECT_EQ(FormatSignificant(-0.0, 4), "0");
  EXPECT_EQ(FormatDecimals(-0.004, 2), "0");
  EXPECT_EQ(FormatDecimals(-0.006, 2), "-0.01");
}

TEST(NumberFormatTest, NanIsNeverPrinted) {
  EXPECT_EQ(FormatDecimals(kNan, 2), "—");
  EXPECT_EQ(FormatAtTolerance(kNan, 0.05), "—");
  EXPECT_EQ(FormatSignificant(kNan, 4), "—");
  EXPECT_EQ(FormatSignificant(-kNan, 4), "—");
}

TEST(NumberFormatTest, InfinitiesAreSymbols) {
  EXPECT_EQ(FormatDecimals(kInf, 2), "∞");
  EXPECT_EQ(FormatSignificant(-kInf, 4), "-∞");
}

TEST(NumberFormatTest, SmallAndLargeValuesUseExponentForm) {
  EXPECT_EQ(FormatSignificant(-5.26536344658495e-08, 4), "-5.265e-08");
  EXPECT_EQ(FormatSignificant(0.0008143083113168609, 4), "0.0008143");  // 1e-4 <= |v|: fixed
  EXPECT_EQ(FormatSignificant(0.00008143083113168609, 4), "8.143e-05");
  EXPECT_EQ(FormatSignificant(843345414.9400018, 6), "8.43345e+08");
  EXPECT_EQ(FormatSignificant(999999.7, 6), "1.00000e+06");  // rounding crosses the bound
  EXPECT_EQ(FormatSignificant(1.5e300, 3), "1.50e+300");
  // Fixed decimals keep their absolute precision in exponent form.
  EXPECT_EQ(FormatDecimals(1234567.891, 2), "1.23456789e+06");
  EXPECT_EQ(FormatDecimals(0.00005, 6), "5.0e-05");
  EXPECT_EQ(FormatDecimals(6.02214076e23, 0), "6.0221407599999999e+23");  // 17 digits at most
}

TEST(NumberFormatTest, SignificantDigitsInFixedForm) {
  EXPECT_EQ(FormatSignificant(5.429944, 6), "5.42994");
  EXPECT_EQ(FormatSignificant(37617.94, 6), "37617.9");
  EXPECT_EQ(FormatSignificant(37617.94, 4), "37620");  // rounded at the tens, not "37618"
  EXPECT_EQ(FormatSignificant(9.9996, 4), "10.00");
  EXPECT_EQ(FormatSignificant(-0.7383698759491855, 4), "-0.7384");
  EXPECT_EQ(FormatSignificant(2.774919964595959, 1), "3");
  EXPECT_EQ(FormatDecimals(1200, 0), "1200");
}

}  // namespace
}  // namespace platoon::reproduction
