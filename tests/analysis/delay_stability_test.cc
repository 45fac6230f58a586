// The argument principle's count of a delayed platoon's characteristic roots in the closed
// right half plane (analysis/delay_stability.h) against the Chebyshev collocation of the
// generator (analysis/delay_spectrum.h), whose roots are checked on the characteristic equation
// built by the test from issue 24's equations (tests/delay_reference.h), and against
// the delay-free verdict.

#include "platoon/analysis/delay_stability.h"

#include <gtest/gtest.h>

#include <random>

#include "platoon/analysis/delay_spectrum.h"
#include "platoon/analysis/family_stability.h"
#include "delay_reference.h"
#include "test_util.h"

namespace platoon {
namespace {

TEST(DelayStabilityTest, CountAgreesWithTheCollocation) {
  const unsigned offset = testing::SeedOffset();
  int checked = 0, unstable = 0;
  for (unsigned k = 0; k < 40; ++k) {
    std::mt19937_64 rng(424200u + offset + k);
    const auto uniform = [&](double lo, double hi) {
      return std::uniform_real_distribution<double>(lo, hi)(rng);
    };
    PlatoonParams p;
    p.n = 2 + static_cast<std::int64_t>(rng() % 4);
    p.plant = rng() % 2 == 0 ? Plant::kPaper : Plant::kLag;
    p.rho_x = uniform(0.0, 0.6);
    p.rho_v = uniform(0.0, 0.6);
    p.gx = uniform(0.2, 3.0);
    p.gv = uniform(0.5, 4.0);
    p.friction = uniform(0.3, 2.0);
    p.tau = uniform(0.05, 0.4);
    p.headway = uniform(0.2, 1.2);
    p.look_ahead = 1 + static_cast<int>(rng() % 2);
    p.feedforward = p.plant == Plant::kLag && rng() % 2 == 0;
    p.sensing_delay = rng() % 3 == 0 ? 0.0 : uniform(0.0, 0.6);
    p.actuation_delay = rng() % 3 == 0 ? 0.0 : uniform(0.0, 0.4);
    if (p.feedforward) p.comm_delay = uniform(0.0, 0.5);
    if (!p.delayed()) p.sensing_delay = 0.1;
    SCOPED_TRACE(::testing::Message() << "draw " << k << " n " << p.n << " plant "
                                      << PlantName(p.plant) << " ff " << p.feedforward << " ts "
                                      << p.sensing_delay << " tc " << p.comm_delay << " phi "
                                      << p.actuation_delay);
    CollocationOptions co;
    co.max_size = 2000;
    co.convergence_margin = 0.5;
    const CollocationRoots roots = FamilyRightmostRoots(p, co);
    if (roots.unstable < 0) continue;  // not converged: no truth here
    // The collocation's rightmost roots solve the independent characteristic equation.
    const testing::DelayedFamilyReference ref(p);
    bool near_axis = false;
    for (const std::complex<double>& z : roots.rightmost) {
      const Eigen::MatrixXcd m = ref.Characteristic(z);
      ASSERT_LT(testing::SmallestSingularValue(m) / m.norm(), 1e-6) << z;
      near_axis = near_axis || std::abs(z.real()) < 1e-6;
    }
    if (near_axis) continue;  // too near the axis for either method to be the truth
    const DelayRootCount count = CountDelayedRoots(FamilyTransfer(p));
    ASSERT_TRUE(count.unstable.has_value()) << count.reason;
    EXPECT_EQ(*count.unstable, roots.unstable);
    const FamilyStability verdict = DecideFamilyStability(p);
    EXPECT_EQ(verdict.method, StabilityBasis::kArgument);
    EXPECT_EQ(verdict.unstable_poles, roots.unstable);
    EXPECT_EQ(verdict.stable, std::optional<bool>(roots.unstable == 0));
    ++checked;
    unstable += roots.unstable > 0;
  }
  EXPECT_GE(checked, 30);
  EXPECT_GE(unstable, 3);          // the draws cover unstable members
  EXPECT_LE(unstable, checked - 3);  // and stable ones
}

// The count on a line Re s = sigma left of the axis: between two of the collocation's rightmost
// roots (checked on the test's characteristic equation as above), the roots right of sigma are
// exactly the collocation's roots there.
TEST(DelayStabilityTest, ShiftedCountAgreesWithTheCollocation) {
  const unsigned offset = testing::SeedOffset();
  int checked = 0;
  for (unsigned k = 0; k < 24; ++k) {
    std::mt19937_64 rng(515100u + offset + k);
    const auto uniform = [&](double lo, double hi) {
      return std::uniform_real_distribution<double>(lo, hi)(rng);
    };
    PlatoonParams p;
    p.n = 2 + static_cast<std::int64_t>(rng() % 3);
    p.plant = rng() % 2 == 0 ? Plant::kPaper : Plant::kLag;
    p.gx = uniform(0.5, 2.0);
    p.gv = uniform(1.0, 3.0);
    p.friction = uniform(0.5, 2.0);
    p.tau = uniform(0.1, 0.3);
    p.headway = uniform(0.3, 1.0);
    p.feedforward = p.plant == Plant::kLag && rng() % 2 == 0;
    p.sensing_delay = uniform(0.05, 0.4);
    p.actuation_delay = rng() % 2 == 0 ? 0.0 : uniform(0.0, 0.3);
    if (p.feedforward) p.comm_delay = uniform(0.0, 0.4);
    SCOPED_TRACE(::testing::Message() << "draw " << k);
    CollocationOptions co;
    co.max_size = 2000;
    co.convergence_margin = 0.5;
    const CollocationRoots roots = FamilyRightmostRoots(p, co);
    if (roots.unstable < 0 || roots.rightmost.size() < 4) continue;
    const testing::DelayedFamilyReference ref(p);
    for (const std::complex<double>& z : roots.rightmost) {
      const Eigen::MatrixXcd m = ref.Characteristic(z);
      ASSERT_LT(testing::SmallestSingularValue(m) / m.norm(), 1e-6) << z;
    }
    // Every gap between consecutive distinct real parts of the known roots.
    const std::vector<std::complex<double>>& r = roots.rightmost;
    for (std::size_t j = 0; j + 1 < r.size(); ++j) {
      const double gap = r[j].real() - r[j + 1].real();
      if (gap < 1e-3 * (1.0 + std::abs(r[j].real()))) continue;
      DelayCountOptions o;
      o.shift = 0.5 * (r[j].real() + r[j + 1].real());
      const DelayRootCount count = CountDelayedRoots(FamilyTransfer(p), o);
      ASSERT_TRUE(count.unstable.has_value()) << count.reason << " shift " << o.shift;
      EXPECT_EQ(*count.unstable, static_cast<std::int64_t>(j + 1)) << "shift " << o.shift;
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(DelayStabilityTest, EveryDelayAtZeroGivesTheDelayFreeVerdict) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    if (c.params.order != 3) continue;
    SCOPED_TRACE(c.name);
    PlatoonParams p = c.params;
    p.sensing_delay = 0.0;
    p.actuation_delay = 0.0;
    p.comm_delay = 0.0;
    const FamilyStability free = DecideFamilyStability(p);
    ASSERT_GE(free.unstable_poles, 0) << free.reason;
    // The delayed count on the delay-free member, and on delays far below every time scale.
    const DelayRootCount count = CountDelayedRoots(FamilyTransfer(p));
    ASSERT_TRUE(count.unstable.has_value()) << count.reason;
    EXPECT_EQ(*count.unstable, free.unstable_poles);
    p.sensing_delay = 1e-9;
    p.actuation_delay = 1e-9;
    if (p.feedforward) p.comm_delay = 1e-9;
    const FamilyStability tiny = DecideFamilyStability(p);
    EXPECT_EQ(tiny.unstable_poles, free.unstable_poles) << tiny.reason;
    EXPECT_EQ(tiny.stable, free.stable);
  }
}

TEST(DelayStabilityTest, HighFrequencyPivotsStayInTheDisc) {
  // Beyond Omega the pivots of D^-1 P lie in |u - 1| <= 1/2 (the bound of delay_stability.h):
  // checked here at multiples of Omega for a delayed CACC platoon.
  PlatoonParams p;
  p.n = 30;
  p.plant = Plant::kLag;
  p.headway = 0.5;
  p.feedforward = true;
  p.rho_x = 0.3;
  p.rho_v = 0.3;
  p.gx = 1.0;
  p.gv = 2.0;
  p.sensing_delay = 0.1;
  p.comm_delay = 0.2;
  p.actuation_delay = 0.05;
  const FamilyTransfer tf(p);
  const DelayRootCount count = CountDelayedRoots(tf);
  ASSERT_TRUE(count.unstable.has_value()) << count.reason;
  ASSERT_GT(count.omega, 0.0);
  std::vector<std::complex<double>> u;
  for (const double f : {1.0, 1.37, 2.0, 10.0, 1e3}) {
    ASSERT_TRUE(tf.UnpivotedRatios({0.0, f * count.omega}, u));
    for (const std::complex<double>& x : u) EXPECT_LE(std::abs(x - 1.0), 0.5 + 1e-12);
  }
}

// Order 2 with a headway would make the sensed acceleration a neutral term (x'' = U with U
// holding a delayed x''): the model refuses the headway for order 2 before any count is made.
TEST(DelayStabilityTest, NeutralOrderTwoIsRefusedByTheModel) {
  PlatoonParams p;
  p.n = 3;
  p.order = 2;
  p.gx = 1.0;
  p.gv = 2.0;
  p.headway = 0.5;
  p.sensing_delay = 0.1;
  const std::string error = testing::ErrorOf([&] { p.Validate(); });
  EXPECT_EQ(error.rfind("headway = 0.5 is invalid: ", 0), 0u) << error;
  EXPECT_THROW(FamilyTransfer{p}, std::invalid_argument);
}

}  // namespace
}  // namespace platoon
