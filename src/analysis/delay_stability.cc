#include "platoon/analysis/delay_stability.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "platoon/common/validation.h"
#include "platoon/model/family.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// Row i's bound B_i(w) on sum_j |P_ij - [i = j] D_i| / |D_i| at s = j w (delay_stability.h):
// each term (z + s v + s^2 a) of a follower by |z| + |v| w + |a| w^2, the feedforward's
// E_{i-1} = s^2 (s + p) / q by w^2 (w + |p|) / q, over |D_i(j w)| >= w^{d_i} / lc_i.
class RowBounds {
 public:
  // The line Re s = sigma: on it |e^{-s tau}| = e^{-sigma tau} <= growth for every delay tau
  // of the model (the sum of a row's three delays bounds any product of its factors).
  RowBounds(const FamilyModel& model, double sigma) : model_(model), sigma_(sigma) {
    double longest = 0.0;
    for (const FamilyRow& r : model.rows()) {
      longest = std::max(longest, r.sensing + r.comm + r.actuation);
    }
    growth_ = sigma < 0.0 ? std::exp(-sigma * longest) : 1.0;
  }

  double Max(double w) const {
    const std::int64_t n = model_.n();
    const auto& rows = model_.rows();
    const bool ff = model_.feedforward();
    const int order = model_.params().order;
    const double h = model_.headway();
    const double m = std::hypot(sigma_, w);  // |s| on the line
    double worst = 0.0;
    for (std::int64_t i = 1; i <= n; ++i) {
      const FamilyRow& r = rows[static_cast<std::size_t>(i - 1)];
      double sum = 0.0;
      for (int t = 0; t < r.count; ++t) {
        const StencilTerm& k = r.terms[static_cast<std::size_t>(t)];
        if (k.j == 0) continue;  // the leader's terms are the input, not entries of P
        sum += std::abs(k.z) + m * (std::abs(k.v) + m * std::abs(k.a));
      }
      if (ff && i >= 2) {
        const FamilyRow& prev = rows[static_cast<std::size_t>(i - 2)];
        sum += m * m * (m + std::abs(prev.p)) / prev.q;
      }
      // |D_i(s)| >= w^2 |s + p| / q |1 + h s| >= w^3 / q (h w), or w^2 for order 2 (|s| >= w,
      // |s + p| >= w and |1 + h s| >= h w on the line).
      double d = w * w;
      if (order == 3) d *= w / r.q;
      if (ff) d *= h * w;
      worst = std::max(worst, growth_ * sum / d);
    }
    return worst;
  }

 private:
  const FamilyModel& model_;
  double sigma_ = 0.0, growth_ = 1.0;
};

// One pass of the phase of det P(j w) from 0 to omega: steps of at most h_max, starting at
// 1e-6 h_max from w = 0 (a long platoon's slowest roots sit next to the origin) and growing by
// at most 3/2, each also limited to `turn` over the phase rate of the step before (a smooth
// phase is never sampled more coarsely than `turn` a step, so it cannot wrap by 2 pi unseen),
// halved while the sampled change exceeds 2 turn (a root near the axis, straddled, turns the
// phase by about pi).
struct Pass {
  std::optional<double> change;  // Delta arg det P over [0, omega]
  std::optional<double> axis;    // a root on the axis
  std::string reason;
};

Pass FollowPhase(const FamilyTransfer& tf, double sigma, double omega, double h_max, double turn,
                 std::int64_t& evaluations, std::vector<std::pair<double, double>>* track) {
  Pass out;
  ++evaluations;
  std::optional<FamilyTransfer::Determinant> last = tf.DeterminantAt({sigma, 0.0});
  if (!last) {
    out.axis = 0.0;
    out.reason = fmt::format("a characteristic root at s = {:.9g} (det P = 0 there)", sigma);
    return out;
  }
  double w = 0.0, phase = 0.0, h = 1e-6 * h_max, rate = 0.0;
  if (track) track->assign(1, {0.0, 0.0});
  while (w < omega) {
    const double step = std::min(h, omega - w);
    const double next_w = w + step >= omega ? omega : w + step;
    ++evaluations;
    const std::optional<FamilyTransfer::Determinant> next = tf.DeterminantAt({sigma, next_w});
    bool accepted = false;
    double increment = 0.0;
    if (next) {
      increment = std::remainder(next->arg - last->arg, 2.0 * kPi);
      // Within 2 turn, and within 3/2 turn of the last step's rate: a root next to the axis,
      // straddled, adds about pi to a smooth change, and with a smooth change of its sign the
      // sum could pass pi and wrap into range; against the prediction it is off by about pi.
      accepted = std::abs(increment) <= 2.0 * turn &&
                 std::abs(increment - rate * step) <= 1.5 * turn;
    }
    if (accepted) {
      phase += increment;
      w = next_w;
      last = next;
      if (track) track->push_back({w, phase});
      h = std::min(h_max, 1.5 * step);
      rate = increment / step;
      if (std::abs(rate) * h > turn) h = turn / std::abs(rate);
      continue;
    }
    h = 0.5 * step;
    if (h < 1e-13 * std::max(w, 1e-300) || (w == 0.0 && h < 1e-280 * omega)) {
      out.axis = w;
      out.reason = fmt::format(
          "a characteristic root on or within rounding of the imaginary axis near w = {:.9g} "
          "rad/s",
          w);
      return out;
    }
  }
  out.change = phase;
  return out;
}

// Omega: max_i B_i(w) <= 1/2 for every w >= Omega (B_i decreasing in w).
double HighFrequencyStart(const RowBounds& bounds) {
  double hi = 1e-3;
  while (bounds.Max(hi) > 0.5) hi *= 2.0;
  double lo = hi / 2.0;
  if (bounds.Max(lo) <= 0.5) return lo;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    (bounds.Max(mid) <= 0.5 ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

void DelayCountOptions::Validate() const {
  if (first_density < 1 || first_density > 4096) {
    ThrowInvalid("first_density", first_density, "must be in 1..4096");
  }
  if (max_density < first_density || max_density > 4096) {
    ThrowInvalid("max_density", max_density, "must be in first_density..4096");
  }
  if (!(std::abs(shift) <= 1e3)) ThrowInvalid("shift", shift, "must be finite, |shift| <= 1e3");
}

DelayRootCount CountDelayedRoots(const FamilyTransfer& tf, const DelayCountOptions& options) {
  options.Validate();
  DelayRootCount out;
  const FamilyModel& model = tf.model();
  const std::int64_t n = model.n();
  if (model.params().order == 2) {
    for (const FamilyRow& r : model.rows()) {
      for (int t = 0; t < r.count; ++t) {
        if (r.terms[static_cast<std::size_t>(t)].a != 0.0) {
          out.reason =
              "order 2 with a time headway feeds back accelerations: the delay equation is not "
              "retarded (neutral), so the argument principle's count does not converge";
          return out;
        }
      }
    }
  }
  const double sigma = options.shift;
  const RowBounds bounds(model, sigma);
  const double omega = HighFrequencyStart(bounds);
  out.omega = omega;
  // The exact part beyond Omega: the pivots' ratios u_k in the disc |u_k - 1| <= 1/2.
  std::vector<Complex> ratios;
  if (!tf.UnpivotedRatios({sigma, omega}, ratios)) {
    out.reason = fmt::format("a zero pivot of P(j Omega) at Omega = {:.6g} rad/s", omega);
    return out;
  }
  double tail = 0.0;
  for (const Complex& u : ratios) {
    if (!(std::abs(u - 1.0) <= 0.5 + 1e-9)) {
      out.reason = fmt::format("a pivot of D^-1 P(j Omega) left the disc |u - 1| <= 1/2 (|u - 1| "
                               "= {:.6g}): rounding at Omega = {:.6g} rad/s",
                               std::abs(u - 1.0), omega);
      return out;
    }
    tail += std::arg(u);
  }
  out.tail_phase = tail;
  // The diagonals' phase from s = sigma + j Omega to sigma + j infinity: arg s^2 turns by
  // 2 (pi/2 - atan2(Omega, sigma)), arg (s + p_i) by pi/2 - atan2(Omega, sigma + p_i), arg
  // (1 + h s) by pi/2 - atan2(h Omega, 1 + h sigma) (on the axis: 0, atan(p_i / Omega),
  // atan(1 / (h Omega))).
  double diagonals = 0.0;
  const double square = 2.0 * (0.5 * kPi - std::atan2(omega, sigma));
  for (std::int64_t i = 1; i <= n; ++i) {
    const FamilyRow& r = model.rows()[static_cast<std::size_t>(i - 1)];
    diagonals += square;
    if (model.params().order == 3) diagonals += 0.5 * kPi - std::atan2(omega, sigma + r.p);
    if (model.feedforward()) {
      const double h = model.headway();
      diagonals += 0.5 * kPi - std::atan2(h * omega, 1.0 + h * sigma);
    }
  }
  const auto deg = static_cast<double>(tf.degree());
  std::int64_t previous = -1;  // the last pass's count, -1: none
  for (int m = options.first_density; m <= options.max_density; m *= 2) {
    std::vector<std::pair<double, double>> track;
    const Pass pass = FollowPhase(tf, sigma, omega, omega / (m * deg), kPi / (3.0 * m), out.evaluations,
                                  options.keep_track ? &track : nullptr);
    if (!pass.change) {
      out.axis_frequency = pass.axis;
      out.reason = pass.reason;
      out.density = m;
      return out;
    }
    const double count = -(*pass.change + diagonals - tail - 0.5 * kPi * deg) / kPi;
    const double rounded = std::round(count);
    if (std::abs(count - rounded) > 0.05 || rounded < 0) {
      previous = -1;
      continue;
    }
    const auto z = static_cast<std::int64_t>(rounded);
    if (previous == z || !options.confirm) {
      out.unstable = z;
      out.density = m;
      out.track = std::move(track);
      return out;
    }
    previous = z;
  }
  out.reason = fmt::format("the argument principle's counts did not settle with steps down to "
                           "Omega / ({} deg)",
                           options.max_density);
  return out;
}

}  // namespace platoon
