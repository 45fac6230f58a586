#include "platoon/analysis/family_stability.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "platoon/analysis/family_transfer.h"
#include "platoon/model/family.h"
#include "platoon/model/system_matrix.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

// Roots of c[0] + c[1] s + ... + c[d] s^d (c[d] != 0) as the companion matrix's eigenvalues.
std::vector<Complex> PolynomialRoots(const std::vector<double>& c) {
  std::size_t d = c.size() - 1;
  while (d > 0 && c[d] == 0.0) --d;
  if (d == 0) return {};
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
  for (std::size_t k = 1; k < d; ++k) m(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k - 1)) = 1.0;
  for (std::size_t k = 0; k < d; ++k) {
    m(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d - 1)) = -c[k] / c[d];
  }
  const Eigen::VectorXcd ev = m.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

FamilyStability FromPoles(const std::vector<Complex>& poles, StabilityBasis method) {
  FamilyStability out;
  out.method = method;
  double worst = -HUGE_VAL;
  std::int64_t unstable = 0;
  for (const Complex& p : poles) {
    worst = std::max(worst, p.real());
    if (p.real() >= 0) ++unstable;
  }
  out.max_real = worst;
  out.unstable_poles = unstable;
  out.stable = unstable == 0;
  if (unstable > 0) {
    out.reason = fmt::format("{} poles in the closed right half plane (max Re = {:.6g})", unstable,
                             worst);
  }
  return out;
}

constexpr std::int64_t kDenseCap = 1200;  // blocks * N

FamilyStability Undecided(std::string reason, std::int64_t evaluations) {
  FamilyStability out;
  out.method = StabilityBasis::kUndecided;
  out.reason = std::move(reason);
  out.evaluations = evaluations;
  return out;
}

// The argument principle on det P(j w) (StabilityBasis::kArgument).
FamilyStability ArgumentPrincipleStability(const FamilyTransfer& tf) {
  constexpr double kPi = std::numbers::pi;
  const auto deg = static_cast<double>(tf.degree());
  const double r = std::max(tf.PoleBound(), 1e-300);
  std::int64_t evaluations = 0;
  const auto arg_at = [&](double w) {
    ++evaluations;
    return tf.ArgDeterminant({0.0, w});
  };
  const std::optional<double> start = arg_at(0.0);
  if (!start) {
    FamilyStability out = FromPoles({}, StabilityBasis::kArgument);
    out.stable = false;
    out.unstable_poles = -1;
    out.max_real.reset();
    out.reason = "a pole at s = 0 (det P(0) = 0): not asymptotically stable";
    out.evaluations = evaluations;
    return out;
  }
  const double fine = r / (16.0 * deg);
  const double w_end = r / std::sin(kPi / (8.0 * deg));
  double w = 0.0, phase = *start, last = *start;
  while (w < w_end) {
    // Below 2 R: a fixed fraction of the poles' spacing; beyond: the rigorous bound.
    double h = w < 2.0 * r ? fine : 0.25 * kPi * (w - r) / deg;
    h = std::min(h, w_end - w);
    while (true) {
      const std::optional<double> next = arg_at(w + h);
      if (!next) {
        return Undecided(fmt::format("a pole on the imaginary axis at w = {:.6g} rad/s", w + h),
                         evaluations);
      }
      const double d = std::remainder(*next - last, 2.0 * kPi);
      if (std::abs(d) <= 0.25 * kPi) {
        phase += d;
        last = *next;
        w += h;
        break;
      }
      h *= 0.5;
      if (h < 1e-13 * std::max(w, r)) {
        return Undecided(fmt::format("a pole within rounding of the imaginary axis near "
                                     "w = {:.6g} rad/s",
                                     w),
                         evaluations);
      }
    }
  }
  // arg det P(j w) -> deg pi / 2 (mod 2 pi) as w -> infinity, within pi / 8 at w_end.
  const double k = std::round((phase - deg * 0.5 * kPi) / (2.0 * kPi));
  const double total = deg * 0.5 * kPi + 2.0 * kPi * k - *start;
  const double quarter = total / (0.5 * kPi);  // n_L - n_R
  const double left_minus_right = std::round(quarter);
  const double unstable = 0.5 * (deg - left_minus_right);
  if (std::abs(quarter - left_minus_right) > 0.05 || unstable < 0 || unstable > deg ||
      unstable != std::floor(unstable)) {
    return Undecided(fmt::format("the phase of det P turned by {:.6g} quarter turns, not a whole "
                                 "count of poles",
                                 quarter),
                     evaluations);
  }
  FamilyStability out;
  out.method = StabilityBasis::kArgument;
  out.unstable_poles = static_cast<std::int64_t>(unstable);
  out.stable = out.unstable_poles == 0;
  if (!*out.stable) {
    out.reason = fmt::format("{} poles in the open right half plane", out.unstable_poles);
  }
  out.evaluations = evaluations;
  return out;
}

}  // namespace

FamilyStability DenseFamilyStability(const PlatoonParams& params) {
  const std::int64_t n = params.n;
  if (params.blocks() * n > kDenseCap) {
    FamilyStability out;
    out.reason = fmt::format("the dense spectrum is computed up to blocks x N = {}; here {} x {} = {}",
                             kDenseCap, params.blocks(), n, params.blocks() * n);
    return out;
  }
  const Eigen::MatrixXd sys = SystemMatrix(params);
  const std::int64_t m = n + 1;
  std::vector<Eigen::Index> keep;
  for (int b = 0; b < params.blocks(); ++b) {
    for (std::int64_t i = 1; i <= n; ++i) keep.push_back(static_cast<Eigen::Index>(b * m + i));
  }
  Eigen::MatrixXd f(keep.size(), keep.size());
  for (std::size_t r = 0; r < keep.size(); ++r) {
    for (std::size_t c = 0; c < keep.size(); ++c) f(r, c) = sys(keep[r], keep[c]);
  }
  const Eigen::VectorXcd ev = f.eigenvalues();
  return FromPoles({ev.data(), ev.data() + ev.size()}, StabilityBasis::kDense);
}

FamilyStability DecideFamilyStability(const PlatoonParams& params) {
  const FamilyModel model(params);
  const std::int64_t n = params.n;
  bool following = true;
  for (std::int64_t i = 1; i <= n && following; ++i) {
    const VehicleParams v = params.Vehicle(i);
    following = v.rho_x == 0.0 && v.rho_v == 0.0;
  }
  if (following) {
    // Row i's own polynomial: D_i(s) - (z + s v + s^2 a) of its own term, times q_i.
    std::vector<Complex> poles;
    for (std::int64_t i = 1; i <= n; ++i) {
      const FamilyRow r = model.Row(i);
      StencilTerm own;
      for (int t = 0; t < r.count; ++t) {
        if (r.terms[static_cast<std::size_t>(t)].j == i) own = r.terms[static_cast<std::size_t>(t)];
      }
      std::vector<double> c;
      if (params.order == 2) {
        c = {-own.z, -own.v, 1.0};
      } else {
        // s^2 (s + p) (1 + h s [ff]) - q (z + s v + s^2 a)
        const double h = params.feedforward ? params.headway : 0.0;
        c = {-r.q * own.z, -r.q * own.v, r.p - r.q * own.a, 1.0 + h * r.p, h};
      }
      for (const Complex& p : PolynomialRoots(c)) poles.push_back(p);
    }
    return FromPoles(poles, StabilityBasis::kVehicleBlocks);
  }
  return ArgumentPrincipleStability(FamilyTransfer(params));
}

}  // namespace platoon
