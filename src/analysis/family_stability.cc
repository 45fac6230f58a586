#include "platoon/analysis/family_stability.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "platoon/analysis/delay_stability.h"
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

// The phase of det P(j w) followed from w = a (phase arg_a) to b in steps of at most h, each
// halved while its sampled change exceeds pi / 4: the total change, or absent (with `why`) at a
// pole on or within rounding of the axis.
struct Tracker {
  const FamilyTransfer& tf;
  std::int64_t& evaluations;
  std::string why;

  std::optional<FamilyTransfer::Determinant> At(double w) {
    ++evaluations;
    return tf.DeterminantAt({0.0, w});
  }
  std::optional<double> Change(double a, double arg_a, double b, double h_max) {
    constexpr double kPi = std::numbers::pi;
    double w = a, last = arg_a, total = 0.0;
    while (w < b) {
      double h = std::min(h_max, b - w);
      while (true) {
        const std::optional<FamilyTransfer::Determinant> next = At(w + h);
        if (!next) {
          why = fmt::format("a pole on the imaginary axis at w = {:.6g} rad/s", w + h);
          return std::nullopt;
        }
        const double d = std::remainder(next->arg - last, 2.0 * kPi);
        if (std::abs(d) <= 0.25 * kPi) {
          total += d;
          last = next->arg;
          w = h == b - w ? b : w + h;
          break;
        }
        h *= 0.5;
        if (h < 1e-13 * std::max(w, 1e-300)) {
          why = fmt::format("a pole within rounding of the imaginary axis near w = {:.6g} rad/s", w);
          return std::nullopt;
        }
      }
    }
    return total;
  }
};

// One count of the argument principle on det P(j w) with base steps R / (per_pole deg) below
// 2 R (StabilityBasis::kArgument): the unstable count, or Undecided with the reason.
// Wherever the sampled ln |det P| has a local minimum (a pole near the axis, whose phase turns
// by pi within its damping) the two steps around it are followed again with 1/256 of the step.
FamilyStability CountOnce(const FamilyTransfer& tf, double per_pole, std::int64_t& evaluations) {
  constexpr double kPi = std::numbers::pi;
  const auto deg = static_cast<double>(tf.degree());
  const double r = std::max(tf.PoleBound(), 1e-300);
  Tracker track{tf, evaluations, {}};
  const std::optional<FamilyTransfer::Determinant> start = track.At(0.0);
  if (!start) {
    FamilyStability out;
    out.method = StabilityBasis::kArgument;
    out.stable = false;
    out.reason = "a pole at s = 0 (det P(0) = 0): not asymptotically stable";
    return out;
  }
  const double fine = r / (per_pole * deg);
  const double w_end = r / std::sin(kPi / (8.0 * deg));
  // The last three points of the fine region: w, arg, ln |det|, and the change since the one
  // before.
  struct Point {
    double w, arg, log_abs, change;
  };
  std::vector<Point> recent = {{0.0, start->arg, start->log_abs, 0.0}};
  double phase = start->arg;
  while (recent.back().w < 2.0 * r) {
    const Point& p = recent.back();
    // Geometric steps w / 16 from 1e-12 R up to the fixed step: the slowest modes of a long
    // platoon sit next to the origin, at every scale below the poles' mean spacing.
    const double step = p.w == 0.0 ? 1e-12 * r : std::min(fine, p.w / 16.0);
    const double b = std::min(p.w + step, 2.0 * r);
    const std::optional<double> d = track.Change(p.w, p.arg, b, step);
    if (!d) return Undecided(track.why, 0);
    const std::optional<FamilyTransfer::Determinant> at = track.At(b);
    if (!at) return Undecided(fmt::format("a pole on the imaginary axis at w = {:.6g} rad/s", b), 0);
    recent.push_back({b, at->arg, at->log_abs, *d});
    phase += *d;
    if (recent.size() > 3) recent.erase(recent.begin());
    if (recent.size() == 3 && recent[1].log_abs < recent[0].log_abs &&
        recent[1].log_abs < recent[2].log_abs) {
      const double span = recent[2].w - recent[0].w;
      const std::optional<double> refined =
          track.Change(recent[0].w, recent[0].arg, recent[2].w, span / 256.0);
      if (!refined) return Undecided(track.why, 0);
      phase += *refined - (recent[1].change + recent[2].change);
      recent[2].change = *refined - recent[1].change;
    }
  }
  // Beyond 2 R no pole is nearer than w - R: steps of (pi / 4)(w - R) / deg.
  double w = 2.0 * r, last = recent.back().arg;
  while (w < w_end) {
    const double h = std::min(0.25 * kPi * (w - r) / deg, w_end - w);
    const std::optional<double> d = track.Change(w, last, w + h, h);
    if (!d) return Undecided(track.why, 0);
    phase += *d;
    last = std::remainder(last + *d, 2.0 * kPi);
    w += h;
  }
  // arg det P(j w) -> deg pi / 2 (mod 2 pi) as w -> infinity, within pi / 8 at w_end.
  const double k = std::round((phase - deg * 0.5 * kPi) / (2.0 * kPi));
  const double total = deg * 0.5 * kPi + 2.0 * kPi * k - start->arg;
  const double quarter = total / (0.5 * kPi);  // n_L - n_R
  const double left_minus_right = std::round(quarter);
  const double unstable = 0.5 * (deg - left_minus_right);
  if (std::abs(quarter - left_minus_right) > 0.05 || unstable < 0 || unstable > deg ||
      unstable != std::floor(unstable)) {
    return Undecided(fmt::format("the phase of det P turned by {:.6g} quarter turns, not a whole "
                                 "count of poles",
                                 quarter),
                     0);
  }
  FamilyStability out;
  out.method = StabilityBasis::kArgument;
  out.unstable_poles = static_cast<std::int64_t>(unstable);
  out.stable = out.unstable_poles == 0;
  if (!*out.stable) {
    out.reason = fmt::format("{} poles in the open right half plane", out.unstable_poles);
  }
  return out;
}

// The count with base steps of 1/16 and 1/32 of the poles' mean spacing, halved until two
// consecutive counts agree (a winding missed by the coarser path shows as a disagreement).
FamilyStability ArgumentPrincipleStability(const FamilyTransfer& tf) {
  std::int64_t evaluations = 0;
  FamilyStability previous = CountOnce(tf, 16.0, evaluations);
  for (double per_pole = 32.0; per_pole <= 512.0; per_pole *= 2.0) {
    FamilyStability next = CountOnce(tf, per_pole, evaluations);
    if (next.method == StabilityBasis::kArgument &&
        previous.method == StabilityBasis::kArgument &&
        next.unstable_poles == previous.unstable_poles && next.stable == previous.stable) {
      next.evaluations = evaluations;
      return next;
    }
    previous = std::move(next);
  }
  return Undecided("the argument principle's counts did not settle with steps down to 1/512 of "
                   "the poles' mean spacing",
                   evaluations);
}

// The delay equation's roots in the closed right half plane (analysis/delay_stability.h).
FamilyStability DelayedFamilyStability(const FamilyTransfer& tf) {
  const DelayRootCount count = CountDelayedRoots(tf);
  FamilyStability out;
  out.evaluations = count.evaluations;
  out.method = StabilityBasis::kArgument;
  if (count.axis_frequency) {
    out.stable = false;
    out.reason = count.reason + ": not asymptotically stable";
    return out;
  }
  if (!count.unstable) {
    out.method = StabilityBasis::kUndecided;
    out.reason = count.reason;
    return out;
  }
  out.unstable_poles = *count.unstable;
  out.stable = *count.unstable == 0;
  if (!*out.stable) {
    out.reason = fmt::format("{} characteristic roots of the delay equation in the closed right "
                             "half plane",
                             *count.unstable);
  }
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
  if (model.delayed()) return DelayedFamilyStability(FamilyTransfer(params));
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
