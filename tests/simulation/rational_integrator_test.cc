#include "platoon/simulation/rational_integrator.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "platoon/analysis/circular_spectrum.h"
#include "test_util.h"

namespace platoon {
namespace {

using testing::ExpmSolution;
using testing::SimulateWith;

// L_6(x) = sum_k binom(6, k) (-x)^k / k!, expanded here independently of the library.
double Laguerre6(double x) {
  return 1 - 6 * x + 7.5 * x * x - 20.0 / 6 * std::pow(x, 3) + 15.0 / 24 * std::pow(x, 4) -
         6.0 / 120 * std::pow(x, 5) + std::pow(x, 6) / 720;
}

TEST(RationalMethodTest, GammaIsTheThirdRootOfLaguerre6) {
  const RationalMethod& m = RationalMethod::Get();
  EXPECT_NEAR(Laguerre6(1 / m.gamma), 0.0, 1e-13);
  // Hairer & Wanner II, Table IV.6.3: L-stable SDIRK with p = s = 6 has gamma = 0.33414236.
  EXPECT_NEAR(m.gamma, 0.33414236706807, 1e-13);
}

double Binomial(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// R(z) - e^z = C_7 z^7 + O(z^8): the Taylor coefficients of R(z) = sum_j c_j w^j,
// w = 1 / (1 - gamma z), are sum_j c_j binom(j+k-1, k) gamma^k; they equal 1/k! for k <= 6
// and 1/7! + C_7 for k = 7. Then the observed order: halving z divides the error by ~2^7.
TEST(RationalMethodTest, HasOrderSixWithTheStatedErrorConstant) {
  const RationalMethod& m = RationalMethod::Get();
  double factorial = 1;
  for (int k = 0; k <= 7; ++k) {
    if (k > 0) factorial *= k;
    double coefficient = 0;
    for (int j = 1; j <= RationalMethod::kPoles; ++j) {
      coefficient += m.c[j - 1] * Binomial(j + k - 1, k) * std::pow(m.gamma, k);
    }
    const double expected = 1 / factorial + (k == 7 ? m.error_constant : 0.0);
    EXPECT_NEAR(coefficient, expected, 1e-12) << "z^" << k;
  }
  EXPECT_NEAR(m.error_constant, -3.414e-4, 1e-7);
  for (std::complex<double> dir :
       {std::complex<double>(1, 0), std::complex<double>(-0.6, 0.8), std::complex<double>(0, 1)}) {
    const auto err = [&](std::complex<double> x) { return std::abs(m.Stability(x) - std::exp(x)); };
    EXPECT_NEAR(std::log2(err(0.2 * dir) / err(0.1 * dir)), 7.0, 0.4) << dir;
  }
}

// |R(z)| <= 1 on the closed left half-plane (A-stability) and R(z) -> 0 at infinity (L).
TEST(RationalMethodTest, IsLStable) {
  const RationalMethod& m = RationalMethod::Get();
  for (double y = 1e-3; y < 1e7; y *= 1.05) {
    EXPECT_LE(std::abs(m.Stability({0.0, y})), 1.0 + 1e-12) << y;
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(M_PI / 2, 3 * M_PI / 2), logr(-3, 6);
  for (int k = 0; k < 20000; ++k) {
    const std::complex<double> z = std::polar(std::pow(10.0, logr(rng)), angle(rng));
    EXPECT_LE(std::abs(m.Stability(z)), 1.0 + 1e-12) << z;
  }
  EXPECT_LT(std::abs(m.Stability(-1e8)), 1e-7);
}

TEST(RationalIntegratorTest, AppliesWithNonNegativeGains) {
  PlatoonParams p;
  p.n = 5;
  Scenario s;
  EXPECT_TRUE(RationalIntegratorApplies(p, s));
  s.kind = ScenarioKind::kInitial;
  EXPECT_TRUE(RationalIntegratorApplies(p, s));
  s.kind = ScenarioKind::kProfile;
  s.profile = {{0.0, 1.0}, {5.0, 2.0}};
  EXPECT_TRUE(RationalIntegratorApplies(p, s));
  SolverOptions opt;  // auto
  NullObserver null;
  EXPECT_EQ(Simulate(p, s, 10.0, opt, null).stats.integrator, Integrator::kRational);
  opt.rtol = 1e-12;  // below the rational method's round-off floor: the reference
  EXPECT_EQ(Simulate(p, s, 10.0, opt, null).stats.integrator, Integrator::kDopri5);
  opt.rtol = SolverOptions{}.rtol;
  // The leader's clock needs no steady errors, so a profile also runs with gx = 0.
  p.gx = 0.0;
  EXPECT_TRUE(RationalIntegratorApplies(p, s));
  s.kind = ScenarioKind::kLeaderStep;
  EXPECT_TRUE(RationalIntegratorApplies(p, s));
  // Negative gains would break the diagonal dominance of the tridiagonal solves.
  p.gx = 6.2;
  p.friction = -0.1;
  EXPECT_FALSE(RationalIntegratorApplies(p, s));
  EXPECT_EQ(Simulate(p, s, 10.0, opt, null).stats.integrator, Integrator::kDopri5);
  opt.integrator = Integrator::kRational;
  EXPECT_THROW(Simulate(p, s, 10.0, opt, null), std::invalid_argument);
  p.friction = 2.0;
  p.topology = Topology::kCircular;  // the ring: circulant solves
  EXPECT_TRUE(RationalIntegratorApplies(p, s));
  opt.integrator = Integrator::kAuto;
  EXPECT_EQ(Simulate(p, s, 10.0, opt, null).stats.integrator, Integrator::kRational);
}

// Every state component (z, z', z'') between step ends against exp(M t) y0, and the error
// falls with the tolerance: at rtol = atol = tol the error stays below 100 tol (scaled by
// max(1, |y|)), and tightening tol by 100 lowers it by at least 10.
TEST(RationalIntegratorTest, DenseStateMatchesMatrixExponentialAndConverges) {
  for (int order : {3, 2})
    for (Topology topology : {Topology::kPath, Topology::kCircular}) {
      SCOPED_TRACE(std::string(TopologyName(topology)) + " order " + std::to_string(order));
      PlatoonParams p;
      p.n = 20;
      p.order = order;
      p.topology = topology;
      Scenario s;
      const std::vector<double> times = {0.37, 2.9, 13.3, 31.7, 77.1};
      const std::vector<double> y0 = s.InitialState(p);
      const Eigen::VectorXd y0v = Eigen::Map<const Eigen::VectorXd>(y0.data(), y0.size());
      double last = 0;
      for (double tol : {1e-6, 1e-8, 1e-10}) {
        SolverOptions opt;
        opt.integrator = Integrator::kRational;
        opt.rtol = opt.atol = tol;
        testing::FullStateRecorder rec(times);
        const SimulationResult r = Simulate(p, s, 80.0, opt, rec);
        ASSERT_EQ(r.status, SimulationStatus::kCompleted);
        ASSERT_EQ(rec.states.size(), times.size());
        double worst = 0;
        for (std::size_t k = 0; k < times.size(); ++k) {
          const Eigen::VectorXd ref = ExpmSolution(p, y0v, times[k]);
          const double scale = std::max(1.0, ref.cwiseAbs().maxCoeff());
          for (Eigen::Index i = 0; i < ref.size(); ++i) {
            worst = std::max(worst, std::abs(rec.states[k][i] - ref[i]) / scale);
          }
        }
        EXPECT_LT(worst, 100 * tol) << "order " << order << " tol " << tol;
        if (last > 0) {
          EXPECT_LT(worst, last / 10) << "order " << order << " tol " << tol;
        }
        last = worst;
      }
    }
}

// A model that violates condition I (a gv < gx) grows at every N: both integrators stop it
// as diverged, near the same time.
TEST(RationalIntegratorTest, UnstablePathIsReportedDiverged) {
  PlatoonParams p;
  p.n = 5;
  p.friction = 0.3;
  const SimulationResult a = SimulateWith(p, Scenario{}, 1e5, Integrator::kRational);
  const SimulationResult b = SimulateWith(p, Scenario{}, 1e5, Integrator::kDopri5);
  EXPECT_EQ(a.status, SimulationStatus::kDiverged);
  EXPECT_EQ(b.status, SimulationStatus::kDiverged);
  EXPECT_NEAR(a.t_final / b.t_final, 1.0, 0.05);
  EXPECT_GT(a.max_abs_spacing_error, SolverOptions{}.EffectiveBound(p));
}

// Not a timing: the step counts on a long leader-step run (dopri5 is held by stability).
TEST(RationalIntegratorTest, TakesFarFewerStepsThanDopri5) {
  PlatoonParams p;
  p.n = 200;
  const SimulationResult a = SimulateWith(p, Scenario{}, 5000.0, Integrator::kRational);
  const SimulationResult b = SimulateWith(p, Scenario{}, 5000.0, Integrator::kDopri5);
  EXPECT_LT(a.stats.steps * 5, b.stats.steps) << a.stats.steps << " vs " << b.stats.steps;
}

TEST(RationalIntegratorTest, SameInputGivesBitwiseSameOutput) {
  PlatoonParams p;
  p.n = 50;
  const std::vector<double> times = {1.0, 10.0, 100.0};
  SolverOptions opt;
  opt.integrator = Integrator::kRational;
  testing::FullStateRecorder a(times), b(times);
  Simulate(p, Scenario{}, 100.0, opt, a);
  Simulate(p, Scenario{}, 100.0, opt, b);
  EXPECT_EQ(a.states, b.states);
}

}  // namespace
}  // namespace platoon

namespace platoon {
namespace {

// A profile on a path with rho_x > 1/2: the steady errors under the leader's acceleration grow
// geometrically with N, and the path amplifies the rational method's rounding alike (a frame
// about the steady errors gave e_25 = 0.000194 instead of -2.0716 here). auto takes dopri5,
// which agrees with the segment-wise matrix exponential; the rational integrator refuses.
TEST(RationalIntegratorTest, ProfileWithLargeSteadyOffsetUsesTheReference) {
  PlatoonParams p;
  p.n = 48;
  p.order = 2;
  p.rho_x = 0.636;
  p.rho_v = 0.5742;
  p.gx = 4.626;
  p.gv = 5.813;
  Scenario s;
  s.kind = ScenarioKind::kProfile;
  s.profile = {{0.0, -0.183}, {48.35, -1.936}};
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-10;
  EXPECT_GT(RationalSteadyOffset(p, s), 1e6);
  EXPECT_FALSE(RationalIntegratorAccurate(p, s, opt));
  const auto samples = testing::Sample(p, s, {0.0, 10.69}, opt);
  ASSERT_EQ(samples.result.status, SimulationStatus::kCompleted);
  EXPECT_EQ(samples.result.stats.integrator, Integrator::kDopri5);
  // Order 2 with constant leader acceleration a0 on [0, 48.35), carried exactly by the matrix
  // exponential.
  const Eigen::VectorXd y = testing::ReferenceState(p, s, 10.69);
  const double e25 = y[0] - y[25];
  EXPECT_NEAR(e25, -2.0716, 1e-4);
  EXPECT_NEAR(samples.z[1][0] - samples.z[1][25], e25, 1e-8);
  opt.integrator = Integrator::kRational;
  NullObserver null;
  EXPECT_THROW(Simulate(p, s, 10.69, opt, null), std::invalid_argument);
  // The paper's braking manoeuvre keeps the rational method: its offsets are moderate.
  PlatoonParams paper;
  paper.n = 100;
  Scenario braking;
  braking.kind = ScenarioKind::kProfile;
  braking.profile = {{0, 25}, {30, 25}, {40, 15}, {200, 15}, {220, 25}};
  EXPECT_TRUE(RationalIntegratorAccurate(paper, braking, SolverOptions{}));
}

}  // namespace
}  // namespace platoon

namespace platoon {
namespace {

// A path whose ring is unstable is strongly non-normal: the rational method's rounding grew to
// 1e-3 of the state there whatever the tolerance (issue example: N = 53, order 2). auto takes
// dopri5, which agrees with the matrix exponential; the rational integrator refuses the case.
TEST(RationalIntegratorTest, UnstableSymbolOnThePathUsesTheReference) {
  PlatoonParams p;
  p.n = 53;
  p.order = 2;
  p.rho_x = 0.767337;
  p.rho_v = 0.3698;
  p.gx = 2.56684;
  p.gv = 0.325916;
  EXPECT_GT(RationalSymbolAbscissa(p), 0.4);
  EXPECT_NEAR(RationalSymbolAbscissa(p), CircularMaxReal(p), 1e-12);
  // sqrt(rho_x / (1 - rho_x)) for each of the 51 interior ratios of the followers' rows.
  EXPECT_NEAR(RationalNonNormality(p), 25.5 * std::log10(0.767337 / 0.232663), 1e-9);
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-10;
  EXPECT_FALSE(RationalIntegratorAccurate(p, Scenario{}, opt));
  const double t = 79.5641;
  const auto samples = testing::Sample(p, Scenario{}, {0.0, t}, opt);
  EXPECT_EQ(samples.result.stats.integrator, Integrator::kDopri5);
  const Eigen::VectorXd y = testing::ReferenceState(p, Scenario{}, t);
  EXPECT_NEAR(samples.z[1][1], y[1], 1e-7 * 80.0);
  opt.integrator = Integrator::kRational;
  NullObserver null;
  EXPECT_THAT(testing::ErrorOf([&] { Simulate(p, Scenario{}, t, opt, null); }),
              ::testing::HasSubstr("is not accurate on this path: it is strongly non-normal"));
  // The ring of the same gains is normal (circulant): the rational method keeps it.
  p.topology = Topology::kCircular;
  EXPECT_TRUE(RationalIntegratorAccurate(p, Scenario{}, opt));
  // The paper's design has a stable symbol and D = I but for the last row; with 10% spread in every
  // parameter the local symbols of vehicles with rho_x != 1/2 are unstable, but D stays well
  // conditioned.
  PlatoonParams paper;
  EXPECT_LT(RationalSymbolAbscissa(paper), 0.0);
  EXPECT_NEAR(RationalSymbolAbscissa(paper), CircularMaxReal(paper), 1e-12);
  EXPECT_NEAR(RationalNonNormality(paper), 0.5 * std::log10(2.0), 1e-12);  // the last row
  const PlatoonParams spread = testing::Heterogeneous(paper, 7, 0.1);
  EXPECT_GT(RationalSymbolAbscissa(spread), 0.0);
  EXPECT_LT(RationalNonNormality(spread), kNonNormalDecades);
  EXPECT_TRUE(RationalIntegratorAccurate(spread, Scenario{}, SolverOptions{}));
}

}  // namespace
}  // namespace platoon
