// The checks of the paper's figures (figures.cc) on hand-made tables: the growth of E at the
// first point of a sensitivity sweep is a number, a stated lower bound, or, for a run that
// diverged, not a number with the reason; never infinity.

#include "platoon/reproduction/figures.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <tuple>
#include <string>
#include <vector>

namespace platoon::reproduction {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const FigureDefinition& Named(const std::vector<FigureDefinition>& figures,
                              const std::string& name) {
  for (const FigureDefinition& f : figures) {
    if (f.name == name) return f;
  }
  throw std::logic_error("no figure " + name);
}

Check Starting(const std::vector<Check>& checks, const std::string& start) {
  for (const Check& c : checks) {
    if (c.what.rfind(start, 0) == 0) return c;
  }
  throw std::logic_error("no check " + start);
}

TEST(FiguresTest, GrowthOfESaysWhatItsFirstRunMeasured) {
  const std::vector<FigureDefinition> figures = PaperFigures(QuickSizes(), false);
  for (const auto& [figure, axis, first, start] :
       {std::tuple{"sensToRho", "rho_v", "0.34", "E(rho_v = 0.34) / min E"},
        std::tuple{"sensitivityToFric", "friction", "1.4", "E(a = 1.4) / min E(a)"}}) {
    const FigureDefinition& f = Named(figures, figure);
    const std::string csv = f.name + ".csv";
    CsvTable t{{axis, "total_abs_error", "stable", "converged"},
               {{first, "", "false", "false"},
                {"1.5", "2", "false", "true"},
                {"1.6", "1", "true", "true"}}};
    // Diverged (unstable for this N): E is unbounded; the ratio is no number, not infinity.
    Check c = Starting(f.checks({{csv, t}}), start);
    EXPECT_TRUE(std::isnan(c.computed)) << figure << ": " << c.computed;
    EXPECT_THAT(c.what, HasSubstr("diverged there: unstable for this N, E unbounded"));
    EXPECT_EQ(c.status, CheckStatus::kPass) << figure;
    // Reached its horizon unconverged: the ratio is a lower bound, and says so.
    t.rows[0] = {first, "5", "false", "false"};
    c = Starting(f.checks({{csv, t}}), start);
    EXPECT_EQ(c.computed, 5.0) << figure;
    EXPECT_THAT(c.what, HasSubstr("a lower bound"));
    t.rows[0] = {first, "5", "false", "true"};
    c = Starting(f.checks({{csv, t}}), start);
    EXPECT_EQ(c.computed, 5.0) << figure;
    EXPECT_THAT(c.what, Not(HasSubstr("lower bound")));
    EXPECT_THAT(c.what, Not(HasSubstr("unbounded")));
  }
}

}  // namespace
}  // namespace platoon::reproduction
