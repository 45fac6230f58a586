// Stability of the model family's members (analysis/family_stability.h): the argument principle
// on det P(j w) against the dense eigenvalues of the reference state space built from the
// equations (tests/test_util.cc), on random bidirectional members, stable and unstable.

#include "platoon/analysis/family_stability.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

namespace platoon {
namespace {

TEST(FamilyStabilityTest, ArgumentPrincipleCountsTheDensePoles) {
  const unsigned offset = testing::SeedOffset();
  int unstable_draws = 0, checked = 0, undecided = 0;
  for (unsigned k = 0; k < 60; ++k) {
    std::mt19937_64 rng(200000u + offset + k);
    const auto uniform = [&](double lo, double hi) {
      return std::uniform_real_distribution<double>(lo, hi)(rng);
    };
    PlatoonParams p;
    p.n = 3 + static_cast<std::int64_t>(rng() % 25);
    p.plant = rng() % 2 == 0 ? Plant::kPaper : Plant::kLag;
    p.rho_x = uniform(0.05, 0.7);
    p.rho_v = uniform(0.05, 0.7);
    p.gx = uniform(0.1, 3.0);
    p.gv = uniform(-0.5, 3.0);  // some unstable
    p.friction = uniform(0.3, 3.0);
    p.tau = uniform(0.05, 0.5);
    p.headway = uniform(0.0, 1.5);
    p.look_ahead = 1 + static_cast<int>(rng() % 3);
    if (rng() % 3 == 0) p.leader_coupling = uniform(0.0, 0.5);
    p.feedforward = p.plant == Plant::kLag && rng() % 2 == 0;
    if (p.feedforward) p.headway = std::max(p.headway, 0.2);
    if (p.paper_member()) p.headway = 0.4;
    const testing::FamilyReference ref(p);
    std::vector<Eigen::Index> keep;
    for (std::int64_t i = 1; i <= p.n; ++i) {
      for (int s = 0; s < ref.stride(); ++s) {
        if (p.order == 3 || s != 2) keep.push_back(ref.index(i, s));
      }
    }
    Eigen::MatrixXd a(keep.size(), keep.size());
    for (std::size_t r = 0; r < keep.size(); ++r) {
      for (std::size_t c = 0; c < keep.size(); ++c) a(r, c) = ref.a(keep[r], keep[c]);
    }
    std::int64_t right = 0;
    double nearest = HUGE_VAL;
    for (const std::complex<double>& e : testing::Eigenvalues(a)) {
      if (e.real() >= 0) ++right;
      nearest = std::min(nearest, std::abs(e.real()));
    }
    if (nearest < 1e-6) continue;  // too near the axis for either method to be the truth
    const FamilyStability got = DecideFamilyStability(p);
    SCOPED_TRACE(::testing::Message() << "draw " << k << " n " << p.n << " plant "
                                      << PlantName(p.plant) << " r " << p.look_ahead << " h "
                                      << p.headway << " ff " << p.feedforward << " gv " << p.gv);
    if (got.method == StabilityBasis::kUndecided) {
      // Strongly non-normal unstable members (rho_x near 0.65, dozens of unstable poles) leave
      // |det P| at rounding level on the axis: undecided, with the reason, never a wrong count.
      EXPECT_FALSE(got.reason.empty());
      ++undecided;
      continue;
    }
    ASSERT_EQ(got.method, StabilityBasis::kArgument) << got.reason;
    EXPECT_EQ(got.unstable_poles, right);
    EXPECT_EQ(got.stable, std::optional<bool>(right == 0));
    unstable_draws += right > 0;
    ++checked;
  }
  EXPECT_GE(checked, 50);
  EXPECT_LE(undecided, 3);
  EXPECT_GE(unstable_draws, 5);  // the draws cover unstable members too
}

}  // namespace
}  // namespace platoon
