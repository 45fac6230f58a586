#include "platoon/analysis/circular_spectrum.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "platoon/analysis/stability.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/model/system_matrix.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;
using testing::Eigenvalues;
using testing::MatchedDistances;

double Phi(std::int64_t m, std::int64_t n) {
  return 2.0 * std::numbers::pi * static_cast<double>(m) / static_cast<double>(n + 1);
}

// |p(nu)| / (sum of the moduli of its terms), in long double so that the check itself adds
// no rounding at the level tested.
double RelativeResidual(double a, Complex lv, Complex lx, Complex nu) {
  using L = std::complex<long double>;
  const L z(nu.real(), nu.imag());
  const L v(lv.real(), lv.imag());
  const L x(lx.real(), lx.imag());
  const long double a_l = a;
  const L value = z * z * z + a_l * z * z + v * z + x;
  const long double scale =
      std::abs(z * z * z) + std::abs(a_l * z * z) + std::abs(v * z) + std::abs(x);
  return static_cast<double>(std::abs(value) / scale);
}

// The circulant is normal, so Eigen's eigenvalues are accurate to ~1e-15 ||L|| ~ 1e-15:
// 1e-10 is a wide margin that a wrong sign or factor in the formula would still fail.
TEST(CircularSpectrumTest, LaplacianEigenvaluesMatchDenseCirculant) {
  for (std::int64_t n : {1, 2, 7, 50}) {
    for (double rho : {0.0, 0.33, 0.4, 0.5, 1.0}) {
      std::vector<Complex> expected;
      for (std::int64_t m = 0; m <= n; ++m) {
        expected.push_back(LaplacianEigenvalue(1.0, rho, Phi(m, n)));
      }
      const auto dist =
          MatchedDistances(expected, Eigenvalues(Laplacian(n, rho, Topology::kCircular)));
      for (std::size_t i = 0; i < dist.size(); ++i) {
        EXPECT_LT(dist[i], 1e-10) << "n = " << n << ", rho = " << rho << ", m = " << i;
      }
    }
  }
}

TEST(CircularSpectrumTest, LaplacianEigenvalueKeepsRelativeAccuracyAtSmallPhi) {
  // 1 - cos(1e-9) is 0 in double; 2 sin^2(phi/2) gives phi^2/2 = 5e-19 to full precision.
  const Complex l = LaplacianEigenvalue(2.0, 0.25, 1e-9);
  EXPECT_NEAR(l.real(), 1e-18, 1e-30);
  EXPECT_NEAR(l.imag(), 2.0 * 0.5 * 1e-9, 1e-24);
}

// The three roots against the eigenvalues of the companion matrix (Eigen's complex QR):
// distinct roots of moduli O(1) are accurate to ~1e-14 there, so 1e-10 relative is safe.
TEST(CubicRootsTest, MatchCompanionMatrixForRandomCoefficients) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  int checked = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const double a = u(rng);
    const Complex lv(u(rng), u(rng));
    const Complex lx(u(rng), u(rng));
    Eigen::Matrix3cd companion = Eigen::Matrix3cd::Zero();
    companion(0, 1) = 1.0;
    companion(1, 2) = 1.0;
    companion(2, 0) = -lx;
    companion(2, 1) = -lv;
    companion(2, 2) = -a;
    const std::vector<Complex> ref = Eigenvalues(Eigen::MatrixXcd(companion));
    // Near-multiple roots are ill conditioned for both methods; skip them.
    double separation = std::abs(ref[0] - ref[1]);
    separation = std::min({separation, std::abs(ref[0] - ref[2]), std::abs(ref[1] - ref[2])});
    if (separation < 1e-2) continue;
    ++checked;
    const auto roots = CubicRoots(a, lv, lx);
    const auto dist = MatchedDistances(ref, {roots.begin(), roots.end()});
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(dist[k], 1e-10 * std::max(1.0, std::abs(ref[k]))) << "trial " << trial;
    }
    // Sorted by real part, descending.
    EXPECT_GE(roots[0].real(), roots[1].real());
    EXPECT_GE(roots[1].real(), roots[2].real());
  }
  EXPECT_GT(checked, 400);
}

TEST(CubicRootsTest, TrivialModeIsZeroZeroMinusA) {
  const auto roots = CubicRoots(2.0, 0.0, 0.0);
  EXPECT_EQ(roots[0], Complex(0.0));
  EXPECT_EQ(roots[1], Complex(0.0));
  EXPECT_NEAR(std::abs(roots[2] - Complex(-2.0)), 0.0, 1e-15);
}

struct SpectrumCase {
  std::int64_t n;
  double friction, gx, gv, rho_x, rho_v;
  int order;
};

// Every mode's roots against Eigen's eigenvalues of the assembled circular system matrix.
// Tolerance 1e-8 max(1, |nu|), except for the double eigenvalue 0 of mode m = 0: it is a
// 2x2 Jordan block of M, which any eigen-solver resolves only to ~sqrt(eps ||M||) ~ 1e-7.
TEST(CircularSpectrumTest, MatchesEigenvaluesOfAssembledSystemMatrix) {
  const std::vector<SpectrumCase> cases = {
      {200, 2.0, 6.2, 10.0, 0.5, 0.4, 3},  // the paper's optimized platoon
      {100, 2.0, 6.2, 10.0, 0.4, 0.4, 3},  // rho_x != 1/2: unstable circular system
      {70, 3.0, 2.0, 3.0, 0.33, 0.33, 3},  // Fig. pathCircResp
      {60, 1.0, 6.2, 10.0, 0.5, 0.1, 3},   // condition III violated
      {33, 0.5, 1.0, 0.7, 0.8, 0.25, 3},  {1, 2.0, 6.2, 10.0, 0.5, 0.4, 3},
      {2, 2.0, 6.2, 10.0, 0.3, 0.6, 3},   {50, 0.0, 1.0, 2.0, 0.5, 0.3, 2},  // double integrator
      {41, 0.0, 3.0, 1.0, 0.2, 0.7, 2},
  };
  for (const SpectrumCase& c : cases) {
    PlatoonParams p;
    p.n = c.n;
    p.friction = c.friction;
    p.gx = c.gx;
    p.gv = c.gv;
    p.rho_x = c.rho_x;
    p.rho_v = c.rho_v;
    p.order = c.order;
    p.topology = Topology::kCircular;
    const std::vector<CircularMode> modes = CircularSpectrum(p);
    ASSERT_EQ(modes.size(), static_cast<std::size_t>(c.n + 1));
    std::vector<Complex> expected;
    std::vector<double> tolerance;
    for (const CircularMode& mode : modes) {
      EXPECT_DOUBLE_EQ(mode.phi, Phi(mode.m, c.n));
      for (int k = 0; k < c.order; ++k) {
        expected.push_back(mode.nu[k]);
        const bool jordan_zero = mode.m == 0 && std::abs(mode.nu[k]) == 0.0;
        tolerance.push_back(jordan_zero ? 1e-6 : 1e-8 * std::max(1.0, std::abs(mode.nu[k])));
      }
      if (c.order == 2) {
        EXPECT_TRUE(std::isnan(mode.nu[2].real()));
      }
    }
    const auto dist = MatchedDistances(expected, Eigenvalues(SystemMatrix(p)));
    for (std::size_t i = 0; i < dist.size(); ++i) {
      EXPECT_LT(dist[i], tolerance[i]) << "case n = " << c.n << ", rho_x = " << c.rho_x << ", root "
                                       << i << " = " << expected[i];
    }
  }
}

// phi = 1e-7: the two small roots are ~1e-7. Plain Cardano would lose about half the digits
// here; the residual must be at rounding level (1e-12 relative), and the roots must match
// the first Taylor term nu = i n1 phi with n1 = -c± (eq. eigmTaylorExp, eq. velc). The
// next term is O(phi^2), i.e. relative O(1e-7): 1e-5 is the tolerance.
TEST(CubicRootsTest, SmallPhiRootsAreAccurate) {
  for (double rho_v : {0.4, 0.3, 0.55}) {
    PlatoonParams p;
    p.rho_v = rho_v;
    const double phi = 1e-7;
    const Complex lv = LaplacianEigenvalue(p.gv, p.rho_v, phi);
    const Complex lx = LaplacianEigenvalue(p.gx, p.rho_x, phi);
    const auto roots = CubicRoots(p.friction, lv, lx);
    std::vector<Complex> small;
    for (const Complex& nu : roots) {
      EXPECT_LT(RelativeResidual(p.friction, lv, lx, nu), 1e-12) << nu;
      if (std::abs(nu) < 1e-3) small.push_back(nu);
    }
    ASSERT_EQ(small.size(), 2u);
    const WaveSpeeds w = SignalVelocities(p);
    ASSERT_TRUE(SignalVelocitiesApply(p));
    const std::vector<Complex> taylor = {Complex(0.0, -w.c_plus * phi),
                                         Complex(0.0, -w.c_minus * phi)};
    const auto dist = MatchedDistances(taylor, small);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_LT(dist[k], 1e-5 * std::abs(taylor[k])) << "rho_v = " << rho_v;
    }
  }
}

// eq. velc against the computed branches: -Im(nu)/phi at phi = 1e-4 differs from c± by the
// phi^2 term of eq. eigmTaylorExp, relative O(1e-8); 1e-6 relative is the tolerance.
TEST(CircularSpectrumTest, SmallPhiSlopeGivesSignalVelocities) {
  for (auto [friction, gx, gv, rho_v] : std::vector<std::array<double, 4>>{{2.0, 6.2, 10.0, 0.4},
                                                                           {2.0, 8.3, 10.0, 0.37},
                                                                           {3.0, 2.0, 3.0, 0.33},
                                                                           {1.0, 1.0, 1.0, 0.6}}) {
    PlatoonParams p;
    p.friction = friction;
    p.gx = gx;
    p.gv = gv;
    p.rho_v = rho_v;
    const double phi = 1e-4;
    const auto roots = CubicRoots(friction, LaplacianEigenvalue(gv, rho_v, phi),
                                  LaplacianEigenvalue(gx, 0.5, phi));
    std::vector<Complex> velocities;  // as complex numbers to reuse the set matcher
    for (const Complex& nu : roots) {
      if (std::abs(nu) < 1e-2) velocities.emplace_back(-nu.imag() / phi, 0.0);
    }
    ASSERT_EQ(velocities.size(), 2u);
    const WaveSpeeds w = SignalVelocities(p);
    const std::vector<Complex> expected = {w.c_plus, w.c_minus};
    const auto dist = MatchedDistances(expected, velocities);
    EXPECT_LT(dist[0], 1e-6 * std::abs(w.c_plus)) << "rho_v = " << rho_v;
    EXPECT_LT(dist[1], 1e-6 * std::abs(w.c_minus)) << "rho_v = " << rho_v;
  }
}

// The max over modes m = 1..N (using the conjugate symmetry of modes m, N+1-m) against the
// eigenvalues of the assembled matrix with the m = 0 eigenvalues 0, 0, -a removed.
TEST(CircularSpectrumTest, MaxRealMatchesDenseEigenvalues) {
  for (double rho_v : {0.4, 0.1}) {
    for (std::int64_t n : {59, 60}) {
      PlatoonParams p;
      p.n = n;
      p.rho_v = rho_v;
      p.topology = Topology::kCircular;
      std::vector<Complex> eig = Eigenvalues(SystemMatrix(p));
      // Remove the two eigenvalues nearest 0 and the one nearest -a (mode m = 0).
      for (Complex target : {Complex(0.0), Complex(0.0), Complex(-p.friction)}) {
        const auto it = std::min_element(eig.begin(), eig.end(), [&](Complex x, Complex y) {
          return std::abs(x - target) < std::abs(y - target);
        });
        eig.erase(it);
      }
      double dense_max = -1e300;
      for (const Complex& e : eig) dense_max = std::max(dense_max, e.real());
      // The smallest |Re| of a non-trivial root is ~1e-3 here; 1e-9 is far below it.
      EXPECT_NEAR(CircularMaxReal(p), dense_max, 1e-9) << "n = " << n << ", rho_v = " << rho_v;
    }
  }
}

// Theorem stability-3rd-order, condition III: with beta_v = margin -/+ 1e-3 the circular
// system is stable / unstable. Just past the margin the unstable band is
// 0 < phi < 2 arccos(margin / |beta_v|) (proof of the theorem), which N = 5000 resolves.
TEST(CircularSpectrumTest, TheoremBoundaryInRhoV) {
  PlatoonParams p;
  p.n = 5000;
  const double margin = CheckStability(p).margin;
  // The theorem's margin, written out independently: (a gv - gx) / sqrt(2 gv^3).
  ASSERT_NEAR(margin, (2.0 * 10.0 - 6.2) / std::sqrt(2000.0), 1e-15);
  for (double sign : {1.0, -1.0}) {
    const double inside = margin - 1e-3;
    const double outside = margin + 1e-3;
    const double band = 2.0 * std::acos(margin / outside);
    ASSERT_GT(band, 5.0 * Phi(1, p.n)) << "no mode would land in the unstable band";
    p.rho_v = 0.5 * (1.0 - sign * inside);
    EXPECT_LT(CircularMaxReal(p), 0.0) << "beta_v = " << sign * inside;
    EXPECT_TRUE(CheckStability(p).stable);
    p.rho_v = 0.5 * (1.0 - sign * outside);
    EXPECT_GT(CircularMaxReal(p), 0.0) << "beta_v = " << sign * outside;
    EXPECT_FALSE(CheckStability(p).stable);
  }
}

// Lemma x-symm-3rd-order: rho_x != 1/2 puts two small-phi roots in the right half-plane.
TEST(CircularSpectrumTest, AsymmetricPositionCouplingIsUnstable) {
  PlatoonParams p;
  p.n = 1000;
  p.rho_x = 0.4;
  EXPECT_GT(CircularMaxReal(p), 0.0);
}

}  // namespace
}  // namespace platoon
