// Transfer functions, stability, H-infinity norms, their growth with N and local string
// stability, against dense references built in the test from testing::ReferenceSystemMatrix.

#include "platoon/analysis/frequency.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <tuple>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/stability.h"
#include "test_util.h"

namespace platoon {
namespace {

using cd = std::complex<double>;
using ::testing::HasSubstr;

PlatoonParams Paper(std::int64_t n, double rho_x = 0.5, double rho_v = 0.4) {
  PlatoonParams p;
  p.n = n;
  p.friction = 2.0;
  p.gx = 6.2;
  p.gv = 10.0;
  p.rho_x = rho_x;
  p.rho_v = rho_v;
  return p;
}

// Random per-vehicle parameters (fixed seed) in a range where the platoon is well damped.
PlatoonParams RandomPlatoon(std::int64_t n, int order, Topology topology, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> friction(1.5, 3.0), gx(2.0, 8.0), gv(5.0, 12.0),
      rho(0.3, 0.7);
  PlatoonParams p;
  p.n = n;
  p.order = order;
  p.topology = topology;
  p.friction = friction(rng);
  p.gx = gx(rng);
  p.gv = gv(rng);
  p.rho_x = rho(rng);
  p.rho_v = rho(rng);
  if (topology == Topology::kPath) {
    for (std::int64_t i = 0; i < n; ++i) {
      p.per_vehicle.friction.push_back(friction(rng));
      p.per_vehicle.gx.push_back(gx(rng));
      p.per_vehicle.gv.push_back(gv(rng));
      p.per_vehicle.rho_x.push_back(rho(rng));
      p.per_vehicle.rho_v.push_back(rho(rng));
    }
  }
  return p;
}

// The output of vehicle k from the reference positions z (z(0) the leader or ring member 0).
cd OutputOf(const Eigen::VectorXcd& z, FrequencyOutput output, std::int64_t k, bool ring,
            double* scale) {
  const auto m = static_cast<std::int64_t>(z.size());
  const cd zk = z(k);
  const cd prev = ring ? z((k + m - 1) % m) : z(k - 1);
  switch (output) {
    case FrequencyOutput::kPosition:
      *scale = std::abs(zk);
      return zk;
    case FrequencyOutput::kError:
      *scale = std::max(std::abs(z(0)), std::abs(zk));
      return z(0) - zk;
    case FrequencyOutput::kGap:
      *scale = std::max(std::abs(prev), std::abs(zk));
      return prev - zk;
  }
  return 0.0;
}

const FrequencyOutput kOutputs[] = {FrequencyOutput::kPosition, FrequencyOutput::kError,
                                    FrequencyOutput::kGap};

// Compares EvaluateAll and Evaluate with the dense reference at several s, all vehicles: each
// value to `tolerance` relative to the positions it is made of, but at least to `tolerance`
// times 1e-3 max_i |Z_i|, because Eigen's dense LU is accurate normwise only (responses far
// from a disturbance decay geometrically along the platoon).
void ExpectMatchesDense(const PlatoonParams& p, const FrequencyInput& input, double tolerance) {
  const bool ring = p.topology == Topology::kCircular;
  const int j = input.kind == FrequencyInput::Kind::kLeader ? -1 : static_cast<int>(input.vehicle);
  const cd points[] = {{0.0, 0.03}, {0.0, 0.3}, {0.0, 1.0}, {0.0, 3.7}, {0.2, 0.7}, {-0.05, 2.0}};
  const testing::ReferenceTransfer reference(p, j);
  for (const cd s : points) {
    const Eigen::VectorXcd z = reference.Positions(s);
    for (const FrequencyOutput output : kOutputs) {
      const TransferFunction tf(p, input, output);
      std::vector<cd> all;
      ASSERT_TRUE(tf.EvaluateAll(s, all));
      for (std::int64_t k = tf.first_vehicle(); k <= tf.last_vehicle(); ++k) {
        double scale = 0.0;
        const cd ref = OutputOf(z, output, k, ring, &scale);
        const cd lu = all[static_cast<std::size_t>(k - tf.first_vehicle())];
        const cd one = tf.Evaluate(s, k);
        const double bound = tolerance * std::max(scale, 1e-3 * z.cwiseAbs().maxCoeff());
        EXPECT_LE(std::abs(lu - ref), bound)
            << "LU, N = " << p.n << " order " << p.order << " " << input.Name() << " "
            << FrequencyOutputName(output) << " k = " << k << " s = " << s << " ref " << ref;
        EXPECT_LE(std::abs(one - ref), bound)
            << "single, N = " << p.n << " order " << p.order << " " << input.Name() << " "
            << FrequencyOutputName(output) << " k = " << k << " s = " << s << " ref " << ref;
        if (s.real() == 0.0 && std::abs(ref) > bound) {
          EXPECT_NEAR(tf.LogMagnitude(s.imag(), k), std::log(std::abs(ref)),
                      2.0 * bound / std::abs(ref));
        }
      }
    }
  }
}

TEST(TransferFunctionTest, PathMatchesDenseStateSpaceForRandomPlatoons) {
  // Tolerance 1e-10 relative to the size of the positions the output is made of.
  std::uint32_t seed = 11;
  for (const int order : {3, 2}) {
    for (const std::int64_t n : {1, 2, 3, 7, 20, 40}) {
      const PlatoonParams p = RandomPlatoon(n, order, Topology::kPath, seed++);
      ExpectMatchesDense(p, FrequencyInput{}, 1e-10);
      for (const std::int64_t j : {std::int64_t{1}, (n + 1) / 2, n}) {
        ExpectMatchesDense(p, {FrequencyInput::Kind::kDisturbance, j}, 1e-10);
      }
    }
  }
}

TEST(TransferFunctionTest, PathMatchesDenseStateSpaceForThePaperPlatoons) {
  for (const auto& [rx, rv] : {std::pair{0.5, 0.4}, {0.5, 0.5}, {0.4, 0.4}}) {
    const PlatoonParams p = Paper(30, rx, rv);
    ExpectMatchesDense(p, FrequencyInput{}, 1e-10);
    ExpectMatchesDense(p, {FrequencyInput::Kind::kDisturbance, 12}, 1e-10);
  }
}

TEST(TransferFunctionTest, LeaderCouplingMatchesDenseStateSpace) {
  // Every follower row also measures z_0 (the dense reference's W (z_i - z_0)); the leader
  // input then drives every row. Tolerance 1e-10 as above.
  std::uint32_t seed = 61;
  for (const int order : {3, 2}) {
    for (const std::int64_t n : {1, 2, 7, 20, 40}) {
      for (const double w : {0.05, 0.7}) {
        PlatoonParams p = RandomPlatoon(n, order, Topology::kPath, seed++);
        p.leader_coupling = w;
        ExpectMatchesDense(p, FrequencyInput{}, 1e-10);
        for (const std::int64_t j : {std::int64_t{1}, (n + 1) / 2, n}) {
          ExpectMatchesDense(p, {FrequencyInput::Kind::kDisturbance, j}, 1e-10);
        }
      }
    }
  }
  for (const auto& [rx, rv] : {std::pair{0.5, 0.4}, {0.5, 0.5}, {0.4, 0.4}}) {
    PlatoonParams p = Paper(30, rx, rv);
    p.leader_coupling = 0.25;
    ExpectMatchesDense(p, FrequencyInput{}, 1e-10);
    ExpectMatchesDense(p, {FrequencyInput::Kind::kDisturbance, 12}, 1e-10);
  }
}

TEST(TransferFunctionTest, RingMatchesDenseStateSpace) {
  std::uint32_t seed = 101;
  for (const int order : {3, 2}) {
    for (const std::int64_t n : {1, 2, 5, 24, 40}) {
      const PlatoonParams p = RandomPlatoon(n, order, Topology::kCircular, seed++);
      for (const std::int64_t j : {std::int64_t{0}, n / 2, n}) {
        ExpectMatchesDense(p, {FrequencyInput::Kind::kDisturbance, j}, 1e-10);
      }
    }
  }
}

TEST(TransferFunctionTest, CircularModesAreTheLaplacianEigenvalues) {
  PlatoonParams p = Paper(20);
  p.topology = Topology::kCircular;
  const cd s(0.1, 0.8);
  for (std::int64_t m = 0; m <= p.n; ++m) {
    const double phi = 2.0 * std::numbers::pi * static_cast<double>(m) / 21.0;
    const cd mu = s * s * (s + p.friction) + LaplacianEigenvalue(p.gx, p.rho_x, phi) +
                  s * LaplacianEigenvalue(p.gv, p.rho_v, phi);
    EXPECT_LT(std::abs(CircularModeTransfer(p, m, s) - s / mu), 1e-14 * std::abs(s / mu));
  }
  EXPECT_THROW(CircularModeTransfer(p, 21, s), std::invalid_argument);
}

TEST(TransferFunctionTest, LogMagnitudeBeyondTheDoubleRange) {
  // rho_x = rho_v = 0.4: ||G|| grows like e^(0.137 N); at N = 8000 |G| is far above 1e308.
  const PlatoonParams big = Paper(8000, 0.4, 0.4);
  const TransferFunction tf(big, {}, FrequencyOutput::kPosition);
  const double log_g = tf.LogMagnitude(0.32, 8000);
  EXPECT_TRUE(std::isfinite(log_g));
  EXPECT_GT(log_g, 900.0);
  std::vector<cd> all;
  EXPECT_FALSE(tf.EvaluateAll(cd(0.0, 0.32), all));
  // At moderate N the log form agrees with the plain value.
  const PlatoonParams small = Paper(200, 0.4, 0.4);
  const TransferFunction tf2(small, {}, FrequencyOutput::kPosition);
  EXPECT_NEAR(tf2.LogMagnitude(0.32, 200), std::log(std::abs(tf2.Evaluate(cd(0.0, 0.32), 200))),
              1e-12);
}

TEST(TransferFunctionTest, HighFrequencyLimits) {
  const PlatoonParams p = Paper(12);
  for (const FrequencyOutput output : kOutputs) {
    const TransferFunction tf(p, {}, output);
    for (std::int64_t k : {1, 5, 12}) {
      EXPECT_LT(std::abs(tf.Evaluate(cd(0.0, 1e6), k) - tf.HighFrequencyLimit(k)), 1e-5);
    }
  }
}

TEST(TransferFunctionTest, RejectsInputsThatDoNotApply) {
  PlatoonParams p = Paper(10);
  EXPECT_THAT(
      [&] {
        TransferFunction(p, {FrequencyInput::Kind::kDisturbance, 0}, FrequencyOutput::kGap);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("input")));
  EXPECT_THROW(TransferFunction(p, {FrequencyInput::Kind::kDisturbance, 11}, FrequencyOutput::kGap),
               std::invalid_argument);
  p.topology = Topology::kCircular;
  EXPECT_THAT([&] { TransferFunction(p, {}, FrequencyOutput::kGap); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("driven leader")));
  p.per_vehicle.gx.assign(10, 6.0);
  EXPECT_THAT(
      [&] {
        TransferFunction(p, {FrequencyInput::Kind::kDisturbance, 0}, FrequencyOutput::kGap);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("per_vehicle")));
  EXPECT_THROW(FrequencyInput::Parse("input", "disturbance:x"), std::invalid_argument);
  EXPECT_THROW(FrequencyInput::Parse("input", "follower"), std::invalid_argument);
  EXPECT_EQ(FrequencyInput::Parse("input", "disturbance:7").vehicle, 7);
  EXPECT_THROW(ParseFrequencyOutput("output", "velocity"), std::invalid_argument);
  FrequencyOptions o;
  o.omega_min = 2.0;
  o.omega_max = 1.0;
  o.points = 10;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.omega_min = 0.5;
  o.points = 1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Stability

std::int64_t DenseUnstableCount(const PlatoonParams& p) {
  std::int64_t count = 0;
  for (const cd& e : ComputePathSpectrum(p).eigenvalues) count += e.real() >= 0 ? 1 : 0;
  return count;
}

StabilityVerdict Argument(const PlatoonParams& p) {
  FrequencyOptions o;
  o.stability = StabilityMethod::kArgument;
  return DecideFrequencyStability(p, {}, FrequencyOutput::kPosition, o);
}

TEST(FrequencyStabilityTest, ArgumentPrincipleCountsTheDensePoles) {
  struct Case {
    std::int64_t n;
    double friction, rho_x, rho_v;
    int order;
  };
  const Case cases[] = {
      {30, 2.0, 0.5, 0.4, 3},   {30, 0.6, 0.5, 0.4, 3},  {30, 0.63, 0.5, 0.4, 3},
      {60, 2.0, 0.5, 0.5, 3},   {60, 0.5, 0.5, 0.5, 3},  {40, 2.0, 0.4, 0.4, 3},
      {1, 2.0, 0.5, 0.4, 3},    {2, 0.55, 0.5, 0.4, 3},  {25, 1.0, 0.3, 0.6, 3},
      {30, 2.0, 0.5, 0.4, 2},   {17, 2.0, 0.35, 0.7, 2}, {50, 0.61, 0.45, 0.45, 3},
      {50, 0.63, 0.45, 0.45, 3}};
  for (const Case& c : cases) {
    PlatoonParams p = Paper(c.n, c.rho_x, c.rho_v);
    p.friction = c.friction;
    p.order = c.order;
    const StabilityVerdict v = Argument(p);
    ASSERT_TRUE(v.stable.has_value()) << v.reason;
    EXPECT_EQ(v.unstable_poles, DenseUnstableCount(p))
        << "N = " << c.n << " a = " << c.friction << " rho = " << c.rho_x << ", " << c.rho_v
        << " order " << c.order;
  }
}

TEST(FrequencyStabilityTest, PerVehicleArgumentPrincipleCountsTheDensePoles) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    PlatoonParams p = RandomPlatoon(25, 3, Topology::kPath, seed);
    // Push some frictions below gx/gv so that some seeds are unstable.
    for (std::size_t i = 0; i < 5; ++i) p.per_vehicle.friction[i * 5] = 0.2 * seed;
    const StabilityVerdict v = Argument(p);
    ASSERT_TRUE(v.stable.has_value()) << v.reason;
    EXPECT_EQ(v.unstable_poles, DenseUnstableCount(p)) << "seed " << seed;
  }
}

// rho_x = rho_v = rho: Lx = Lv = L is similar to a symmetric tridiagonal matrix, so the poles
// are the roots of s^3 + a s^2 + gv mu s + gx mu for the real eigenvalues mu of L, exactly
// computable where the dense nonsymmetric spectrum is ruined by the non-normality.
std::int64_t ExactEqualRhoUnstableCount(const PlatoonParams& p) {
  const int n = static_cast<int>(p.n);
  Eigen::MatrixXd sym = Eigen::MatrixXd::Identity(n, n);
  for (int i = 1; i < n; ++i) {
    const double left = i == n - 1 ? 1.0 : 1.0 - p.rho_x;  // row i+1's weight on vehicle i
    const double off = std::sqrt(left * p.rho_x);
    sym(i, i - 1) = sym(i - 1, i) = -off;
  }
  const Eigen::VectorXd mu = testing::SymmetricEigenvalues(sym);
  std::int64_t count = 0;
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d companion;
    companion << -p.friction, -p.gv * mu(i), -p.gx * mu(i), 1, 0, 0, 0, 1, 0;
    for (const cd& root : testing::Eigenvalues(Eigen::MatrixXd(companion))) {
      count += root.real() >= 0 ? 1 : 0;
    }
  }
  return count;
}

TEST(FrequencyStabilityTest, ArgumentPrincipleIsRightWhereTheDenseSpectrumIsNot) {
  // Eigen's dense spectrum of this platoon reports max Re = +0.024 (exact: -0.0356).
  PlatoonParams p = Paper(300, 0.4, 0.4);
  EXPECT_EQ(ExactEqualRhoUnstableCount(p), 0);
  const StabilityVerdict v = Argument(p);
  ASSERT_TRUE(v.stable.has_value()) << v.reason;
  EXPECT_TRUE(*v.stable);
  p.friction = 0.5;  // a < gx / gv: unstable
  const StabilityVerdict u = Argument(p);
  ASSERT_TRUE(u.stable.has_value()) << u.reason;
  EXPECT_EQ(u.unstable_poles, ExactEqualRhoUnstableCount(p));
}

TEST(FrequencyStabilityTest, LargePlatoonsAreDecidedQuickly) {
  const StabilityVerdict v = Argument(Paper(100000));
  ASSERT_TRUE(v.stable.has_value()) << v.reason;
  EXPECT_TRUE(*v.stable);
  EXPECT_LT(v.evaluations, 200000);
  PlatoonParams p = Paper(100000, 0.5, 0.5);
  p.friction = 0.6;
  const StabilityVerdict u = Argument(p);
  ASSERT_TRUE(u.stable.has_value()) << u.reason;
  EXPECT_GT(u.unstable_poles, 0);
}

// The dense count of unstable poles of the follower block of the test's own system matrix, or
// -1 where some eigenvalue has |Re| < 1e-7 (its side is then below the dense rounding).
std::int64_t ReferenceUnstableCount(const PlatoonParams& p) {
  const Eigen::MatrixXd sys = testing::ReferenceSystemMatrix(p);
  const Eigen::Index m = p.vehicles();
  std::vector<Eigen::Index> followers;
  for (int b = 0; b < p.order; ++b) {
    for (Eigen::Index i = 1; i < m; ++i) followers.push_back(b * m + i);
  }
  std::int64_t count = 0;
  for (const cd& e : testing::Eigenvalues(Eigen::MatrixXd(sys(followers, followers)))) {
    if (std::abs(e.real()) < 1e-7) return -1;
    count += e.real() > 0 ? 1 : 0;
  }
  return count;
}

TEST(FrequencyStabilityTest, WholeRhoRangeAgreesWithTheDensePoles) {
  // Issue 28: identical vehicles with rho_x in (1/2, 1) were left undecided ("a pole within
  // 2.9e-13 rad/s of the axis near omega = 0") by the closed form. Every (rho_x, rho_v) of a
  // grid over [0, 1]^2 (rho_x = 1/2 +- 1e-6 included), N = 2, 3, 8, both orders: the default
  // route decides, and its count equals the dense count of the matrix built here wherever
  // that decides. rho_x = 1 has a pole at s = 0 (det Lx = 0): not stable.
  int compared = 0;
  for (const int order : {3, 2}) {
    for (const std::int64_t n : {2, 3, 8}) {
      for (const double rho_x : {0.0, 0.2, 0.4, 0.499999, 0.5, 0.500001, 0.55, 0.6, 0.75, 0.9,
                                 0.99, 1.0}) {
        for (const double rho_v : {0.0, 0.3, 0.5, 0.7, 1.0}) {
          PlatoonParams p = Paper(n, rho_x, rho_v);
          p.order = order;
          const StabilityVerdict v = DecideFrequencyStability(p, {}, FrequencyOutput::kError);
          const std::string where = "order " + std::to_string(order) + " N = " +
                                    std::to_string(n) + " rho = " + std::to_string(rho_x) +
                                    ", " + std::to_string(rho_v);
          ASSERT_TRUE(v.stable.has_value()) << where << ": " << v.reason;
          if (rho_x == 1.0) {
            EXPECT_FALSE(*v.stable) << where;
            EXPECT_THAT(v.reason, HasSubstr("s = 0")) << where;
            continue;
          }
          const std::int64_t dense = ReferenceUnstableCount(p);
          if (dense < 0) continue;
          EXPECT_EQ(v.unstable_poles, dense) << where;
          ++compared;
        }
      }
    }
  }
  EXPECT_GE(compared, 250);
}

TEST(FrequencyStabilityTest, EqualAsymmetriesAboveOneHalfMatchTheExactCount) {
  // rho_x = rho_v = rho > 1/2 at N = 30: the poles from the symmetric similarity of L, exact
  // where the dense spectrum is not. The Laplacian's smallest eigenvalue lambda ~ ((1 - rho) /
  // rho)^N puts a pole pair at about sqrt(lambda) from the origin, lambda gv / 2a from the
  // axis: decided while that is above 1e-13 of its frequency, undecided with that reason
  // below (rho = 0.9: 1e-27 rad/s from the axis).
  for (const double rho : {0.55, 0.6, 0.7, 0.8}) {
    for (const double friction : {2.0, 0.5}) {
      PlatoonParams p = Paper(30, rho, rho);
      p.friction = friction;
      const StabilityVerdict v = DecideFrequencyStability(p, {}, FrequencyOutput::kError);
      ASSERT_TRUE(v.stable.has_value()) << "rho " << rho << ": " << v.reason;
      EXPECT_EQ(v.unstable_poles, ExactEqualRhoUnstableCount(p)) << "rho " << rho;
    }
  }
  const StabilityVerdict near = DecideFrequencyStability(Paper(30, 0.9, 0.9), {},
                                                         FrequencyOutput::kError);
  EXPECT_FALSE(near.stable.has_value());
  EXPECT_THAT(near.reason, HasSubstr("of the imaginary axis"));
}

TEST(FrequencyStabilityTest, RingModesAndTheMeanMotion) {
  PlatoonParams p = Paper(40);
  p.topology = Topology::kCircular;
  const FrequencyInput j{FrequencyInput::Kind::kDisturbance, 3};
  EXPECT_TRUE(*DecideFrequencyStability(p, j, FrequencyOutput::kGap).stable);
  const StabilityVerdict position = DecideFrequencyStability(p, j, FrequencyOutput::kPosition);
  EXPECT_FALSE(*position.stable);
  EXPECT_THAT(position.reason, HasSubstr("mean motion"));
  p.rho_v = 0.3;  // condition III fails
  EXPECT_FALSE(*DecideFrequencyStability(p, j, FrequencyOutput::kGap).stable);
}

// ---------------------------------------------------------------------------------------------
// H-infinity norms

// Golden-section maximization of g on [a, b] to 1e-14 relative width.
std::pair<double, double> GoldenMax(const std::function<double(double)>& g, double a, double b) {
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - phi * (b - a), d = a + phi * (b - a);
  double fc = g(c), fd = g(d);
  for (int it = 0; it < 300 && b - a > 1e-14 * b; ++it) {
    if (fc > fd) {
      b = d, d = c, fd = fc, c = b - phi * (b - a), fc = g(c);
    } else {
      a = c, c = d, fc = fd, d = a + phi * (b - a), fd = g(d);
    }
  }
  const double x = 0.5 * (a + b);
  return {g(x), x};
}

// sup |g| of a scalar function by an extremely fine log grid with golden-section refinement of
// every local maximum above a third of the sampled maximum, and of every window [w - 10 sigma,
// w + 10 sigma] around a lightly damped pole -sigma + j w (sigma < 0.05 w) of the dense system
// matrix, where a peak narrower than the grid can hide: the reference, independent of the
// library's search.
std::pair<double, double> ReferenceSup(const std::function<double(double)>& mag, double lo,
                                       double hi, int points, const std::vector<cd>& poles = {}) {
  std::vector<double> w(static_cast<std::size_t>(points)), g(w.size());
  for (int i = 0; i < points; ++i) {
    w[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, static_cast<double>(i) / (points - 1));
    g[static_cast<std::size_t>(i)] = mag(w[static_cast<std::size_t>(i)]);
  }
  double best = 0, at = 0;
  for (int i = 0; i < points; ++i) {
    if (g[static_cast<std::size_t>(i)] > best) best = g[static_cast<std::size_t>(i)], at = w[i];
  }
  const auto consider = [&](std::pair<double, double> r) {
    if (r.first > best) std::tie(best, at) = r;
  };
  const double sampled = best;
  for (int i = 1; i + 1 < points; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(g[k] >= g[k - 1] && g[k] >= g[k + 1]) || g[k] < sampled / 3.0) continue;
    consider(GoldenMax(mag, w[k - 1], w[k + 1]));
  }
  for (const cd& pole : poles) {
    const double sigma = -pole.real(), omega = pole.imag();
    if (!(omega > lo && omega < hi && sigma > 0 && sigma < 0.05 * omega)) continue;
    consider(GoldenMax(mag, omega - 10.0 * sigma, omega + 10.0 * sigma));
  }
  return {best, at};
}

void ExpectNormMatchesDense(const PlatoonParams& p, const FrequencyInput& input,
                            FrequencyOutput output, std::int64_t vehicle, double tolerance) {
  const bool ring = p.topology == Topology::kCircular;
  const int j = input.kind == FrequencyInput::Kind::kLeader ? -1 : static_cast<int>(input.vehicle);
  const testing::ReferenceTransfer reference(p, j);
  const auto mag = [&](double omega) {
    double scale = 0.0;
    return std::abs(
        OutputOf(reference.PositionsFast(cd(0.0, omega)), output, vehicle, ring, &scale));
  };
  const auto [ref, ref_at] =
      ReferenceSup(mag, 1e-4, 50.0, 8000, testing::Eigenvalues(testing::ReferenceSystemMatrix(p)));
  const HinfResult r = ComputeHinf(p, input, output, {vehicle});
  ASSERT_TRUE(r.reason.empty()) << r.reason;
  ASSERT_TRUE(r.per_vehicle[0].hinf_norm.has_value());
  const double norm = *r.per_vehicle[0].hinf_norm;
  // The supremum may be a limit (omega -> 0 or inf) that the grid approaches from inside.
  EXPECT_NEAR(norm, ref, tolerance * ref)
      << "N = " << p.n << " " << input.Name() << " " << FrequencyOutputName(output)
      << " k = " << vehicle << " peak at " << r.per_vehicle[0].peak_frequency << " (reference "
      << ref_at << ")";
}

TEST(HinfTest, RhoXAboveOneHalfMatchesDenseReference) {
  // The norms that rho_x > 1/2 lost with the verdict (issue 28: N = 2, rho_x = 0.6 gives
  // 1.795), against the dense sup; tolerance 1e-6 relative.
  ExpectNormMatchesDense(Paper(2, 0.6, 0.4), {}, FrequencyOutput::kPosition, 2, 1e-6);
  EXPECT_NEAR(*ComputeHinf(Paper(2, 0.6, 0.4), {}, FrequencyOutput::kPosition).per_vehicle[0]
                   .hinf_norm,
              1.7952608884, 1e-9);
  for (const double rho_x : {0.500001, 0.6, 0.75, 0.9}) {
    for (const double rho_v : {0.3, 0.5, 0.8}) {
      const PlatoonParams p = Paper(6, rho_x, rho_v);
      if (!*DecideFrequencyStability(p, {}, FrequencyOutput::kError).stable) continue;
      ExpectNormMatchesDense(p, {}, FrequencyOutput::kError, 6, 1e-6);
      ExpectNormMatchesDense(p, {}, FrequencyOutput::kGap, 3, 1e-6);
    }
  }
}

TEST(HinfTest, MatchesDenseReference) {
  // Tolerance 1e-6 relative.
  for (const auto& [rx, rv] : {std::pair{0.5, 0.4}, {0.5, 0.5}, {0.4, 0.4}}) {
    const PlatoonParams p = Paper(30, rx, rv);
    for (const FrequencyOutput output : kOutputs) ExpectNormMatchesDense(p, {}, output, 30, 1e-6);
    ExpectNormMatchesDense(p, {FrequencyInput::Kind::kDisturbance, 2}, FrequencyOutput::kGap, 17,
                           1e-6);
  }
  ExpectNormMatchesDense(Paper(5), {}, FrequencyOutput::kError, 3, 1e-6);
  PlatoonParams two = Paper(20);
  two.order = 2;
  ExpectNormMatchesDense(two, {}, FrequencyOutput::kPosition, 20, 1e-6);
  ExpectNormMatchesDense(two, {FrequencyInput::Kind::kDisturbance, 20}, FrequencyOutput::kPosition,
                         7, 1e-6);
  ExpectNormMatchesDense(RandomPlatoon(25, 3, Topology::kPath, 5), {}, FrequencyOutput::kError, 25,
                         1e-6);
}

TEST(HinfTest, LeaderCouplingMatchesDenseReference) {
  // Tolerance 1e-6 relative; the stability verdict against the dense spectrum.
  for (const auto& [rx, rv] : {std::pair{0.5, 0.4}, {0.5, 0.5}, {0.4, 0.4}}) {
    PlatoonParams p = Paper(30, rx, rv);
    p.leader_coupling = 0.2;
    EXPECT_EQ(*Argument(p).stable, ComputePathSpectrum(p).max_real < 0);
    for (const FrequencyOutput output : kOutputs) ExpectNormMatchesDense(p, {}, output, 30, 1e-6);
    ExpectNormMatchesDense(p, {FrequencyInput::Kind::kDisturbance, 2}, FrequencyOutput::kGap, 17,
                           1e-6);
  }
  PlatoonParams random = RandomPlatoon(25, 3, Topology::kPath, 7);
  random.leader_coupling = 0.5;
  ExpectNormMatchesDense(random, {}, FrequencyOutput::kError, 25, 1e-6);
  ExpectNormMatchesDense(random, {}, FrequencyOutput::kPosition, 12, 1e-6);
}

TEST(HinfTest, LeaderCouplingLocalStringStabilityMatchesDenseRatios) {
  PlatoonParams p = Paper(8, 0.4, 0.4);
  p.leader_coupling = 0.3;
  const HinfResult r = ComputeHinf(p, {}, FrequencyOutput::kGap);
  ASSERT_TRUE(r.local_string_stability.has_value()) << r.string_stability_reason;
  double worst = 0;
  std::int64_t worst_vehicle = 0;
  const testing::ReferenceTransfer reference(p, -1);
  for (std::int64_t k = 2; k <= p.n; ++k) {
    const auto ratio = [&](double omega) {
      const Eigen::VectorXcd z = reference.PositionsFast(cd(0.0, omega));
      return std::abs((z(k - 1) - z(k)) / (z(k - 2) - z(k - 1)));
    };
    const double value = ReferenceSup(ratio, r.omega_min, r.omega_max, 4000).first;
    if (value > worst) worst = value, worst_vehicle = k;
  }
  EXPECT_EQ(r.local_string_stability->worst_vehicle, worst_vehicle);
  EXPECT_NEAR(r.local_string_stability->worst_value, worst, 1e-6 * worst);
}

// The path's own stability boundary in friction (bisection on the dense spectrum).
double PathCriticalFriction(PlatoonParams p) {
  double lo = 0.3, hi = 2.0;
  for (int it = 0; it < 50; ++it) {
    p.friction = 0.5 * (lo + hi);
    (ComputePathSpectrum(p).max_real < 0 ? hi : lo) = p.friction;
  }
  return hi;
}

TEST(HinfTest, NarrowPeaksNextToTheStabilityBoundary) {
  // Path, N = 30: stable down to a = 0.6336. At 1e-3 above it the slowest pole has Re = -3e-4;
  // at 1e-5 above, Re = -4.9e-6 at omega = 4.37, a peak 1e-6 wide that hides between the grid
  // points behind a neighbouring peak.
  const PlatoonParams paper = Paper(30);
  const double critical = PathCriticalFriction(paper);
  for (const double offset : {1e-3, 1e-5}) {
    PlatoonParams p = paper;
    p.friction = critical + offset;
    EXPECT_GT(ComputePathSpectrum(p).max_real, -offset);
    ExpectNormMatchesDense(p, {}, FrequencyOutput::kPosition, 30, 1e-6);
    ExpectNormMatchesDense(p, {}, FrequencyOutput::kGap, 30, 1e-6);
    ExpectNormMatchesDense(p, {FrequencyInput::Kind::kDisturbance, 9}, FrequencyOutput::kPosition,
                           21, 1e-6);
  }
  // Ring at 1e-3 above the critical friction 1.51443 of Theorem stability-3rd-order.
  PlatoonParams ring = Paper(30);
  ring.topology = Topology::kCircular;
  ring.friction = 1.5154;
  ExpectNormMatchesDense(ring, {FrequencyInput::Kind::kDisturbance, 0}, FrequencyOutput::kGap, 15,
                         1e-6);
  ExpectNormMatchesDense(ring, {FrequencyInput::Kind::kDisturbance, 4}, FrequencyOutput::kError, 30,
                         1e-6);
}

TEST(HinfTest, ManyVehiclesAndThreadsGiveTheSameNorms) {
  // More than eight vehicles are screened by one banded solve per frequency for all of them;
  // the refined norms match the one-vehicle search (1e-9), and any thread count gives the
  // same bits.
  const PlatoonParams p = Paper(30);
  std::vector<std::int64_t> all;
  for (std::int64_t k = 1; k <= 30; ++k) all.push_back(k);
  const HinfResult many = ComputeHinf(p, {}, FrequencyOutput::kError, all);
  for (std::int64_t k : {1, 7, 19, 30}) {
    const HinfResult one = ComputeHinf(p, {}, FrequencyOutput::kError, {k});
    EXPECT_NEAR(*many.per_vehicle[static_cast<std::size_t>(k - 1)].hinf_norm,
                *one.per_vehicle[0].hinf_norm, 1e-9 * *one.per_vehicle[0].hinf_norm);
  }
  FrequencyOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const PlatoonParams big = Paper(2000, 0.5, 0.5);
  const HinfResult a = ComputeHinf(big, {}, FrequencyOutput::kPosition, {1000, 2000}, o1);
  const HinfResult b = ComputeHinf(big, {}, FrequencyOutput::kPosition, {1000, 2000}, o2);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(*a.per_vehicle[i].hinf_norm, *b.per_vehicle[i].hinf_norm);
    EXPECT_EQ(a.per_vehicle[i].peak_frequency, b.per_vehicle[i].peak_frequency);
  }
}

TEST(HinfTest, UnstablePlatoonHasNoNorm) {
  PlatoonParams p = Paper(30);
  p.friction = 0.6;
  const HinfResult r = ComputeHinf(p, {}, FrequencyOutput::kPosition);
  EXPECT_FALSE(*r.stability.stable);
  EXPECT_THAT(r.reason, HasSubstr("right half plane"));
  ASSERT_EQ(r.per_vehicle.size(), 1u);
  EXPECT_FALSE(r.per_vehicle[0].hinf_norm.has_value());
  PlatoonParams ring = Paper(30);
  ring.topology = Topology::kCircular;
  const HinfResult rp =
      ComputeHinf(ring, {FrequencyInput::Kind::kDisturbance, 1}, FrequencyOutput::kPosition);
  EXPECT_FALSE(rp.per_vehicle[0].hinf_norm.has_value());
  EXPECT_THAT(rp.reason, HasSubstr("s = 0"));
}

TEST(HinfTest, LocalStringStabilityMatchesDenseRatios) {
  for (const auto& [rx, rv] : {std::pair{0.5, 0.4}, {0.5, 0.5}, {0.4, 0.4}}) {
    const PlatoonParams p = Paper(8, rx, rv);
    const HinfResult r = ComputeHinf(p, {}, FrequencyOutput::kGap);
    ASSERT_TRUE(r.local_string_stability.has_value()) << r.string_stability_reason;
    double worst = 0;
    std::int64_t worst_vehicle = 0;
    const testing::ReferenceTransfer reference(p, -1);
    for (std::int64_t k = 2; k <= p.n; ++k) {
      const auto ratio = [&](double omega) {
        const Eigen::VectorXcd z = reference.PositionsFast(cd(0.0, omega));
        return std::abs((z(k - 1) - z(k)) / (z(k - 2) - z(k - 1)));
      };
      const double value = ReferenceSup(ratio, r.omega_min, r.omega_max, 4000).first;
      if (value > worst) worst = value, worst_vehicle = k;
    }
    EXPECT_EQ(r.local_string_stability->worst_vehicle, worst_vehicle);
    EXPECT_NEAR(r.local_string_stability->worst_value, worst, 1e-6 * worst);
    EXPECT_EQ(r.local_string_stability->stable, worst <= 1.0);
  }
  const HinfResult position = ComputeHinf(Paper(8), {}, FrequencyOutput::kPosition);
  EXPECT_FALSE(position.local_string_stability.has_value());
  EXPECT_THAT(position.string_stability_reason, HasSubstr("gap output"));
}

// ---------------------------------------------------------------------------------------------
// Growth with N

TEST(HinfGrowthTest, SymmetricGrowsLinearly) {
  const HinfGrowth g =
      ComputeHinfGrowth(Paper(1, 0.5, 0.5), {}, FrequencyOutput::kPosition, {50, 100, 200, 400});
  ASSERT_TRUE(g.growth.has_value()) << g.reason;
  EXPECT_EQ(g.growth->growth_class, GrowthClass::kPolynomial);
  EXPECT_NEAR(g.growth->exponent, 1.0, 0.1);
}

TEST(HinfGrowthTest, AsymmetricGrowsExponentially) {
  const HinfGrowth g =
      ComputeHinfGrowth(Paper(1, 0.4, 0.4), {}, FrequencyOutput::kPosition, {25, 50, 100, 200});
  ASSERT_TRUE(g.growth.has_value()) << g.reason;
  EXPECT_EQ(g.growth->growth_class, GrowthClass::kExponential);
  EXPECT_NEAR(g.growth->rate, 0.137, 0.01);
}

TEST(HinfGrowthTest, DifferentAsymmetriesStayBounded) {
  // The paper's (rho_x, rho_v) = (0.5, 0.4): the norm creeps up from 2.37 at N = 25 and levels
  // off below 3.
  const HinfGrowth g =
      ComputeHinfGrowth(Paper(1), {}, FrequencyOutput::kPosition, {25, 100, 400, 1600});
  ASSERT_TRUE(g.growth.has_value()) << g.reason;
  EXPECT_EQ(g.growth->growth_class, GrowthClass::kBounded);
  for (const GrowthPoint& point : g.points) {
    EXPECT_GT(*point.hinf_norm, 2.3);
    EXPECT_LT(*point.hinf_norm, 3.0);
  }
}

TEST(HinfGrowthTest, NeedsThreeSizes) {
  const HinfGrowth g = ComputeHinfGrowth(Paper(1), {}, FrequencyOutput::kPosition, {25, 100});
  EXPECT_FALSE(g.growth.has_value());
  EXPECT_THAT(g.reason, HasSubstr("three"));
  EXPECT_EQ(g.points.size(), 2u);
}

}  // namespace
}  // namespace platoon
