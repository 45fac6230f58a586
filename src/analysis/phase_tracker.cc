#include "phase_tracker.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "transfer_rows.h"

namespace platoon::frequency_detail {
namespace {

// The smallest step from omega = 0, relative to the pole bound: D(0) != 0 is known there, so
// the step may shrink far below the relative floor 1e-13 omega used elsewhere, down to the
// distance of the nearest zero (an identical path with rho_x > 1/2 has a pole pair at about
// sqrt(lambda) from the origin, lambda ~ ((1 - rho_x) / rho_x)^N the Laplacian's smallest
// eigenvalue).
constexpr double kOriginFloor = 1e-280;

// One point of the phase path of det P(j omega) (see DecideFrequencyStability).
struct PhasePoint {
  double omega = 0.0;
  bool closed = false;  // the identical-vehicle closed form, else the continuant
  // Closed form: det P = r_dom^(N-1) m / diff, m = a_dom - w a_sub, w = (r_sub / r_dom)^(N-1).
  cd r_dom, r_sub, diff, a_dom, a_sub, w, m;
  double log_w = 0.0;  // Re ln w
  // Continuant: det P = d 2^de.
  bool has_d = false;
  cd d;
  std::int64_t de = 0;
};

class PhaseTracker {
 public:
  explicit PhaseTracker(const PhaseProblem& problem)
      : problem_(problem),
        tf_(problem.closed_form),
        n_(tf_ ? tf_->params().n : 0),
        order_(tf_ ? tf_->params().order : 0),
        closed_available_(tf_ && tf_->uniform() && n_ >= 2) {}

  StabilityVerdict Run() {
    StabilityVerdict v;
    v.method = StabilityBasis::kArgument;
    const double r = problem_.pole_bound;
    const double degree = static_cast<double>(problem_.degree);
    const double omega_end = 8.0 * degree * r;
    const double direct_cap = r / (16.0 * degree);
    PhasePoint cur = Direct(0.0);
    if (cur.d == 0.0) {
      // A pole on the imaginary axis is not in the open left half plane.
      v.stable = false;
      v.reason = problem_.zero_at_origin;
      return v;
    }
    // det P(0) is real; a negative value means an odd number of positive real poles.
    const double phase0 = cur.d.real() > 0 ? 0.0 : kPi;
    double phase = phase0;
    double h = direct_cap;
    while (cur.omega < omega_end) {
      double step = std::min(h, omega_end - cur.omega);
      bool accepted = false, decided = false;
      double increment = 0.0;
      PhasePoint next;
      if (closed_available_) {
        const PhasePoint a = cur.closed ? cur : Closed(cur.omega, nullptr);
        if (a.closed) {
          const PhasePoint b = Closed(cur.omega + step, &a);
          if (b.closed) {
            decided = true;
            accepted = AcceptClosed(a, b, &increment);
            if (accepted) next = Relabel(b);
          }
        }
      }
      if (!decided) {
        // The continuant: several steps per pole spacing below the pole bound.
        if (cur.omega < r) step = std::min(step, direct_cap);
        if (!cur.has_d) {
          const PhasePoint d = Direct(cur.omega);
          cur.d = d.d;
          cur.de = d.de;
          cur.has_d = true;
        }
        next = Direct(cur.omega + step);
        if (next.d != 0.0) {
          const cd ratio = Ldexp(next.d / cur.d, next.de - cur.de);
          accepted = std::abs(ratio - 1.0) <= 0.5;
          increment = std::arg(ratio);
        }
      }
      if (accepted) {
        phase += increment;
        if (v.first_turn == 0.0 && std::abs(phase - phase0) >= 0.5 * kPi) {
          v.first_turn = next.omega;
        }
        NoteRate(cur.omega, next.omega, increment, &v);
        cur = next;
        h = step * (cur.omega > r ? 2.0 : 1.5);
      } else {
        h = step * 0.5;
        // A pole on the axis at omega > 0 (or within rounding of it) stops the halving at
        // 1e-13 omega; at omega = 0 the step may shrink to the nearest zero.
        if (h < (cur.omega > 0.0 ? 1e-13 * cur.omega : kOriginFloor * r)) {
          v.reason = fmt::format(
              "a pole on or within about {:.1e} rad/s of the imaginary axis near omega = {:.6g} "
              "rad/s",
              h, cur.omega);
          v.evaluations = evaluations_;
          return v;
        }
      }
    }
    // Beyond omega_end, arg(det P(s) / s^degree) stays within pi / 16 of zero on the line, and
    // arg s^degree = degree atan2(omega_end, shift) there; the rest of the turn of s^degree to
    // degree pi / 2 is added exactly.
    const double target = degree * std::atan2(omega_end, problem_.shift);
    const double final_phase = phase - Principal(phase - target) + (degree * kPi / 2.0 - target);
    const double count = (degree - 2.0 * (final_phase - phase0) / kPi) / 2.0;
    v.evaluations = evaluations_;
    const double rounded = std::round(count);
    if (std::abs(count - rounded) > 0.05 || rounded < 0 || rounded > degree) {
      v.reason = fmt::format(
          "the phase of det P(j omega) did not close on a whole number of quarter turns "
          "(count {:.3f})",
          count);
      return v;
    }
    v.unstable_poles = static_cast<std::int64_t>(rounded);
    v.stable = v.unstable_poles == 0;
    if (!*v.stable) {
      v.reason = fmt::format(
          "{} of the {} poles of {} lie in the closed right half plane (argument principle on "
          "det P(j omega))",
          v.unstable_poles, problem_.degree, problem_.poles_of);
    }
    return v;
  }

 private:
  // Local maxima of the phase rate |d arg det P / d omega| above turn_threshold / omega:
  // near-axis poles.
  void NoteRate(double a, double b, double increment, StabilityVerdict* v) {
    const double rate = std::abs(increment) / (b - a);
    const double mid = 0.5 * (a + b);
    if (rising_ && rate < last_rate_ && last_rate_ * last_mid_ > problem_.turn_threshold &&
        v->near_axis_poles.size() < 100000) {
      v->near_axis_poles.push_back({last_mid_, 1.0 / last_rate_});
    }
    rising_ = rate > last_rate_;
    last_rate_ = rate;
    last_mid_ = mid;
  }
  double last_rate_ = 0.0, last_mid_ = 0.0;
  bool rising_ = false;

  PhasePoint Direct(double omega) {
    ++evaluations_;
    PhasePoint p;
    p.omega = omega;
    p.d = problem_.determinant(omega, &p.de);
    p.has_d = true;
    return p;
  }

  // Closed form at omega; roots labelled by continuity with `ref` (else by magnitude). Returns
  // closed = false where the form loses accuracy (nearly double roots) or overflows.
  PhasePoint Closed(double omega, const PhasePoint* ref) {
    ++evaluations_;
    PhasePoint p;
    p.omega = omega;
    const cd s(problem_.shift, omega);
    const TransferFunction::Rows& rows = tf_->rows();
    const RowAt in = RowOf(rows, order_, 0, s);
    const RowAt last = RowOf(rows, order_, static_cast<std::size_t>(n_ - 1), s);
    const UniformRoots u = RootsOf(in);
    if (u.big == 0.0) return p;
    const cd big = u.big, small = u.small, big_minus_small = u.diff;
    const cd t_of_big = u.t_big, t_of_small = u.t_small;
    bool dom_is_big = true;
    if (ref) dom_is_big = std::abs(big - ref->r_dom) <= std::abs(small - ref->r_dom);
    p.r_dom = dom_is_big ? big : small;
    p.r_sub = dom_is_big ? small : big;
    p.diff = dom_is_big ? big_minus_small : -big_minus_small;
    if (!(std::abs(p.diff) >= 1e-6 * std::abs(big)) || p.r_dom == 0.0) return p;
    // Row N: diag_N = alpha_N - sub_N (no follower), so diag_N r - sub_N sup = alpha_N r -
    // sub_N (r + sup).
    const cd t_dom = dom_is_big ? t_of_big : t_of_small, t_sub = dom_is_big ? t_of_small : t_of_big;
    p.a_dom = last.alpha * p.r_dom - last.sub * t_dom;
    p.a_sub = last.alpha * p.r_sub - last.sub * t_sub;
    const double nm1 = static_cast<double>(n_ - 1);
    if (p.r_sub == 0.0) {
      p.w = 0.0;
      p.log_w = -kInf;
    } else {
      const cd l = nm1 * std::log(p.r_sub / p.r_dom);
      if (l.real() > 600.0) return p;
      p.log_w = l.real();
      p.w = std::exp(l);
    }
    p.m = p.a_dom - p.w * p.a_sub;
    if (!std::isfinite(std::abs(p.m)) || p.m == 0.0) return p;
    p.closed = true;
    return p;
  }

  // Makes the larger root the dominant one at an accepted point (|w| <= 1 at a step's start).
  PhasePoint Relabel(const PhasePoint& p) {
    if (std::abs(p.r_sub) <= std::abs(p.r_dom)) return p;
    PhasePoint q = Closed(p.omega, nullptr);
    return q.closed ? q : p;
  }

  static double ArgStep(cd a, cd b) { return Principal(std::arg(b) - std::arg(a)); }
  static double LogRatio(cd a, cd b) { return std::log(std::abs(b) / std::abs(a)); }

  bool AcceptClosed(const PhasePoint& a, const PhasePoint& b, double* increment) const {
    constexpr double kTurn = kPi / 8.0;
    const double span = std::min(std::abs(a.diff), std::abs(b.diff));
    // The labels are unambiguous along the step.
    if (std::abs(b.r_dom - a.r_dom) > 0.25 * span || std::abs(b.r_sub - a.r_sub) > 0.25 * span) {
      return false;
    }
    const double d_dom = ArgStep(a.r_dom, b.r_dom);
    if (std::abs(d_dom) > kTurn || std::abs(LogRatio(a.r_dom, b.r_dom)) > 0.25) return false;
    const double d_diff = ArgStep(a.diff, b.diff);
    if (std::abs(d_diff) > kTurn || std::abs(LogRatio(a.diff, b.diff)) > 0.25) return false;
    const cd wa = a.w * a.a_sub, wb = b.w * b.a_sub;
    const double m_min = std::min(std::abs(a.m), std::abs(b.m));
    // a_dom = alpha_N r_dom - sub_N (r_dom + sup) vanishes at omega = 0 where the dominant root
    // is -sup (rho_x > 1/2), so its argument jumps there; negligible next to m, its rotation
    // cannot turn m (the rule of the w term below).
    if (std::max(std::abs(a.a_dom), std::abs(b.a_dom)) > 1e-3 * m_min &&
        std::abs(ArgStep(a.a_dom, b.a_dom)) > kTurn) {
      return false;
    }
    if (std::abs(b.a_dom - a.a_dom) + std::abs(wb - wa) > 0.5 * m_min) return false;
    if (std::max(std::abs(wa), std::abs(wb)) > 1e-3 * m_min) {
      // (r_sub / r_dom)^(N-1) matters: its rotation is followed through arg(r_sub / r_dom).
      const double d_sub = ArgStep(a.r_sub, b.r_sub);
      if (std::abs(d_sub) > kTurn) return false;
      const double rotation = static_cast<double>(n_ - 1) * Principal(d_sub - d_dom);
      if (std::abs(rotation) > kTurn || std::abs(b.log_w - a.log_w) > 0.25) return false;
      if (std::abs(ArgStep(a.a_sub, b.a_sub)) > kTurn) return false;
    }
    *increment = static_cast<double>(n_ - 1) * d_dom + ArgStep(a.m, b.m) - d_diff;
    return true;
  }

  const PhaseProblem& problem_;
  const TransferFunction* tf_;
  std::int64_t n_;
  int order_;
  bool closed_available_;
  std::int64_t evaluations_ = 0;
};

}  // namespace

StabilityVerdict CountByArgument(const PhaseProblem& problem) { return PhaseTracker(problem).Run(); }

StabilityVerdict TooCostlyToCount(double work, std::string_view what, std::string_view size,
                                  std::string_view advice) {
  StabilityVerdict v;
  v.method = StabilityBasis::kArgument;
  v.reason = fmt::format("not decided for {} with {} = {:.3g} > 5e7 (the count costs O(N^2)){}",
                         what, size, work, advice);
  return v;
}

}  // namespace platoon::frequency_detail
