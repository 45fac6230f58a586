#include "platoon/design/gain_optimizer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace platoon {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

// The paper's Section 8: a = 2, gains <= 10, epsilon = 0.1 -> gx = 6.2, gv = 10, rho_v = 0.40
// (to the paper's two digits).
TEST(GainOptimizerTest, ReproducesThePapersDesign) {
  const GainDesign d = OptimizeGains(GainDesignProblem{});
  ASSERT_TRUE(d.feasible) << d.message;
  EXPECT_TRUE(d.converged) << d.message;
  EXPECT_NEAR(d.gx, 6.2, 0.05);
  EXPECT_NEAR(d.gv, 10.0, 1e-6);
  EXPECT_NEAR(d.rho_v, 0.40, 0.005);
  EXPECT_THAT(d.active_constraints, Contains("gv <= gain_max"));
  EXPECT_THAT(d.active_constraints, Contains(HasSubstr("condition III")));
  EXPECT_NEAR(d.jhat, 2 * 2 * std::sqrt(d.criterion), 1e-12);
}

// epsilon = 0: gx = 8.3, gv = 10, rho_v* = 0.37.
TEST(GainOptimizerTest, ReproducesTheUnmarginedDesign) {
  GainDesignProblem p;
  p.epsilon = 0;
  const GainDesign d = OptimizeGains(p);
  ASSERT_TRUE(d.feasible) << d.message;
  EXPECT_NEAR(d.gx, 8.3, 0.05);
  EXPECT_NEAR(d.gv, 10.0, 1e-6);
  EXPECT_NEAR(d.rho_v, 0.37, 0.005);
}

// Independent check: a brute-force grid of the criterion over the feasible set (for each
// (gx, gv) the best beta_v is the largest feasible one) never beats the optimizer by more than
// the grid's resolution allows (the optimizer must be at least as good, to 1e-9).
TEST(GainOptimizerTest, BeatsBruteForceGrid) {
  for (double a : {1.0, 2.0, 3.5}) {
    for (double eps : {0.0, 0.05, 0.1}) {
      GainDesignProblem p;
      p.friction = a;
      p.epsilon = eps;
      const GainDesign d = OptimizeGains(p);
      ASSERT_TRUE(d.feasible) << a << " " << eps;
      double grid_best = INFINITY;
      const int steps = 400;
      for (int i = 0; i <= steps; ++i) {
        for (int j = 0; j <= steps; ++j) {
          const double gx = std::max(eps, 1e-9) + (p.gain_max - std::max(eps, 1e-9)) * i / steps;
          const double gv = std::max(eps, 1e-9) + (p.gain_max - std::max(eps, 1e-9)) * j / steps;
          if (a - gx / gv < eps) continue;
          const double beta = std::min(1.0, (a * gv - gx) / std::sqrt(2 * gv * gv * gv) - eps);
          if (beta < std::max(eps, 1e-9)) continue;
          grid_best = std::min(grid_best, DesignCriterion(a, gx, gv, beta));
        }
      }
      EXPECT_LE(d.criterion, grid_best + 1e-9) << "a = " << a << ", eps = " << eps;
      EXPECT_GT(d.criterion, 0.98 * grid_best);
    }
  }
}

TEST(GainOptimizerTest, ReportsInfeasibleProblems) {
  GainDesignProblem p;
  p.gain_max = 0.05;  // below epsilon = 0.1: nothing is admissible
  const GainDesign d = OptimizeGains(p);
  EXPECT_FALSE(d.feasible);
  EXPECT_THAT(d.message, HasSubstr("infeasible"));
  p.gain_max = 10;
  p.friction = 0.05;
  p.epsilon = 0.2;
  EXPECT_FALSE(OptimizeGains(p).feasible);
}

TEST(GainOptimizerTest, RejectsBadInput) {
  GainDesignProblem p;
  p.friction = -1;
  EXPECT_THROW(OptimizeGains(p), std::invalid_argument);
  p = {};
  p.epsilon = NAN;
  EXPECT_THROW(OptimizeGains(p), std::invalid_argument);
}

// The simulation-based design never does worse than its start (the proxy optimum).
TEST(GainOptimizerTest, SimulatedObjectiveImprovesOnProxy) {
  const SimulatedDesign s = OptimizeSimulated(GainDesignProblem{}, 40, 25);
  ASSERT_TRUE(s.best.feasible);
  EXPECT_GT(s.proxy_total_abs_error, 0);
  EXPECT_LE(s.total_abs_error, s.proxy_total_abs_error);
  EXPECT_GE(s.improvement, 0.0);
  EXPECT_LE(s.evaluations, 26);
}

}  // namespace
}  // namespace platoon
