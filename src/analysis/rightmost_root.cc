#include "platoon/analysis/rightmost_root.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <utility>
#include <vector>

#include "phase_tracker.h"
#include "platoon/analysis/frequency.h"
#include "platoon/common/validation.h"

namespace platoon {

void RightmostRootOptions::Validate() const {
  if (!(rtol >= 1e-12 && rtol <= 0.1)) ThrowInvalid("rtol", rtol, "must be in [1e-12, 0.1]");
  if (max_counts < 4 || max_counts > 1000) {
    ThrowInvalid("max_counts", fmt::format("{}", max_counts), "must be in [4, 1000]");
  }
  if (!(per_vehicle_work_limit >= 0.0 && per_vehicle_work_limit <= 5e7)) {
    ThrowInvalid("per_vehicle_work_limit", per_vehicle_work_limit, "must be in [0, 5e7]");
  }
}

namespace {

using frequency_detail::cd;
using frequency_detail::Ldexp;

// The zeros of det P with Re s >= sigma: their count, or -1 when a zero lies on the line within
// rounding (then Re of that zero is sigma, so alpha >= sigma as for a count >= 1), or -2 when
// the count failed otherwise.
struct LineCount {
  std::int64_t count = -2;
  StabilityVerdict verdict;
};

class Bisection {
 public:
  explicit Bisection(const TransferFunction& tf) : tf_(tf) {}

  LineCount Count(double sigma) {
    frequency_detail::PhaseProblem problem;
    problem.degree = static_cast<std::int64_t>(tf_.params().order) * tf_.params().n;
    problem.pole_bound = tf_.PoleBound();
    problem.shift = sigma;
    problem.determinant = [this, sigma](double omega, std::int64_t* e) {
      return tf_.PathDeterminant(cd(sigma, omega), e);
    };
    problem.closed_form = &tf_;
    // Every clear turn: the zeros next to a line a coarse bracket away are not near the axis
    // in the sense of the H-infinity search.
    problem.turn_threshold = 2.0;
    problem.poles_of = "the path platoon";
    problem.zero_at_origin = "det P(sigma) = 0";
    LineCount c;
    c.verdict = frequency_detail::CountByArgument(problem);
    ++counts_;
    evaluations_ += c.verdict.evaluations;
    if (c.verdict.unstable_poles >= 0) {
      c.count = c.verdict.unstable_poles;
    } else if (c.verdict.reason.starts_with("a pole on or within") ||
               c.verdict.reason == problem.zero_at_origin) {
      c.count = -1;
    }
    return c;
  }

  // ln det P(s) up to a constant, as a complex number whose imaginary part is the argument.
  cd LogDet(cd s) {
    ++evaluations_;
    std::int64_t e = 0;
    const cd m = tf_.PathDeterminant(s, &e);
    if (m == 0.0) return cd(-frequency_detail::kInf, 0.0);
    return std::log(m) + static_cast<double>(e) * std::log(2.0);
  }

  // Newton's method on det P from s0: s <- s - 1 / (d ln det P / ds), the derivative by a
  // central difference of ln det P (a ratio of determinants, free of over- and underflow) over
  // a width of 1e-3 of the last step, so that it stays well inside the distance to the zero
  // (ln det P is singular there) as the steps shrink.
  std::optional<cd> Newton(cd s) {
    double last = 1e-4 * std::max(std::abs(s), 1e-6 * tf_.PoleBound());
    for (int it = 0; it < 60; ++it) {
      const double h = std::max(1e-3 * last, 1e-13 * std::abs(s));
      const cd up = LogDet(s + h), down = LogDet(s - h);
      if (!std::isfinite(up.real()) || !std::isfinite(down.real())) return s;  // on a zero
      cd diff = up - down;
      diff.imag(frequency_detail::Principal(diff.imag()));
      const cd g = diff / (2.0 * h);
      if (g == 0.0 || !std::isfinite(std::abs(g))) return std::nullopt;
      const cd step = -1.0 / g;
      s += step;
      last = std::abs(step);
      if (!std::isfinite(std::abs(s))) return std::nullopt;
      if (last <= 1e-12 * std::abs(s) + 1e-300) return s;
    }
    return std::nullopt;
  }

  int counts() const { return counts_; }
  std::int64_t evaluations() const { return evaluations_; }

 private:
  const TransferFunction& tf_;
  int counts_ = 0;
  std::int64_t evaluations_ = 0;
};

// A lower bound of alpha: the mean real part of the order N zeros, -(coefficient of
// s^(order N - 1)) / (order N), i.e. -sum a_i / (3N) (order 3) or -trace(Gv Lv) / (2N) (order 2).
double MeanRealPart(const TransferFunction& tf) {
  const TransferFunction::Rows& rows = tf.rows();
  const int order = tf.params().order;
  double sum = 0.0;
  const std::vector<double>& terms = order == 3 ? rows.friction : rows.kv_diag;
  for (const double t : terms) sum += t;
  return -sum / (static_cast<double>(order) * static_cast<double>(tf.params().n));
}

}  // namespace

RightmostRoot EstimateRightmostRoot(const PlatoonParams& params,
                                    const RightmostRootOptions& options) {
  options.Validate();
  params.Validate();
  if (params.topology != Topology::kPath) {
    ThrowInvalid("topology", "\"circular\"",
                 "the rightmost root by the shifted argument principle is the path's; the ring's "
                 "modes give it in closed form (circular_max_real)");
  }
  const TransferFunction tf(params, FrequencyInput{}, FrequencyOutput::kError);
  RightmostRoot r;
  const double work = static_cast<double>(params.order) * static_cast<double>(params.n) *
                      static_cast<double>(params.n);
  if (!tf.uniform() && work > options.per_vehicle_work_limit) {
    r.reason = fmt::format(
        "not estimated for per-vehicle parameters with order N^2 = {:.3g} > {:.3g} (each of its "
        "counts costs O(N^2))",
        work, options.per_vehicle_work_limit);
    return r;
  }
  Bisection b(tf);
  const double big = tf.PoleBound();
  const double tiny = 1e-15 * big;
  auto fail = [&](std::string reason) {
    r.reason = std::move(reason);
    r.counts = b.counts();
    r.evaluations = b.evaluations();
    return r;
  };
  // at_or_right(sigma): some zero has Re s >= sigma.
  std::string failure;
  StabilityVerdict lo_verdict;  // the count's verdict on the line Re s = lo (when counted)
  auto at_or_right = [&](double sigma) -> std::optional<bool> {
    LineCount c = b.Count(sigma);
    if (c.count == -2) {
      failure = fmt::format("the count on Re s = {:.6g} failed: {}", sigma, c.verdict.reason);
      return std::nullopt;
    }
    if (c.count != 0) lo_verdict = std::move(c.verdict);
    return c.count != 0;
  };
  const std::optional<bool> unstable = at_or_right(0.0);
  if (!unstable) return fail(failure);
  // The bracket [lo, hi] with a zero at Re >= lo and none at Re >= hi.
  double lo = 0.0, hi = 0.0;
  if (!*unstable) {
    lo = std::min(MeanRealPart(tf) * (1.0 + 1e-3), -tiny);
    const std::optional<bool> below = at_or_right(lo);
    if (!below) return fail(failure);
    if (!*below) lo = -big;  // the mean bound cannot fail; the pole bound is a second guard
  } else {
    hi = 1.001 * big;
    const std::optional<bool> above = at_or_right(hi);
    if (!above) return fail(failure);
    if (*above) return fail(fmt::format("a zero beyond the pole bound {:.6g}", big));
  }
  // The end at 0 moves to +-tiny first, so that the geometric halving has two ends of one sign.
  {
    const double probe = *unstable ? tiny : -tiny;
    const std::optional<bool> right = at_or_right(probe);
    if (!right) return fail(failure);
    (*right ? lo : hi) = probe;
  }
  // Bisection to a coarse bracket first; Newton's method from there finds the zero, and one
  // count just right of it certifies that none lies further right. Where it does not, the
  // bisection goes on to a ten times narrower bracket (options.rtol at last) and Newton's
  // method tries again from the zeros nearest to the new line.
  for (const double stage : {1e-2, 1e-3, 1e-4, 0.0}) {
    const double rel = std::max(stage, options.rtol);
    while (b.counts() < options.max_counts) {
      const double width = hi - lo;
      const double scale = std::min(std::abs(lo), std::abs(hi));
      if (width <= std::max(rel * scale, 1e-14 * big)) break;
      const bool same_sign = (lo > 0.0) == (hi > 0.0) && lo != 0.0 && hi != 0.0;
      const bool geometric = same_sign && std::max(std::abs(lo), std::abs(hi)) > 2.0 * scale;
      const double mid = geometric ? std::copysign(std::sqrt(lo * hi), lo) : 0.5 * (lo + hi);
      const std::optional<bool> right = at_or_right(mid);
      if (!right) return fail(failure);
      (*right ? lo : hi) = mid;
    }
    // The rightmost zero is among the nearest to the line Re s = lo: the fastest turns of the
    // phase there (StabilityVerdict::near_axis_poles, damping ~ distance) and the real axis
    // are the starting points of Newton's method.
    std::vector<StabilityVerdict::NearAxisPole> near = lo_verdict.near_axis_poles;
    std::sort(near.begin(), near.end(),
              [](const auto& x, const auto& y) { return x.damping < y.damping; });
    if (near.size() > 2) near.resize(2);
    std::vector<cd> starts{cd(lo, 0.0)};
    for (const auto& p : near) starts.push_back(cd(lo, p.omega));
    const double slack = std::max(hi - lo, 1e-12 * std::max(std::abs(lo), tiny));
    std::optional<cd> best;
    for (const cd& s0 : starts) {
      const std::optional<cd> z = b.Newton(s0);
      if (!z || z->real() < lo - slack || z->real() > hi + slack) continue;
      const cd root(z->real(), std::abs(z->imag()));
      if (!best || root.real() > best->real()) best = root;
    }
    if (!best) continue;
    const double delta = std::max(1e-9 * std::abs(best->real()), 1e-14 * big);
    const std::optional<bool> beyond = at_or_right(best->real() + delta);
    if (!beyond) return fail(failure);
    if (!*beyond) {
      r.root = best;
      lo = best->real() - delta;  // the zero itself is at Re = best->real()
      hi = best->real() + delta;
      break;
    }
    lo = best->real() + delta;
  }
  r.lower = lo;
  r.upper = hi;
  r.real_part = r.root ? r.root->real() : 0.5 * (lo + hi);
  r.counts = b.counts();
  r.evaluations = b.evaluations();
  return r;
}

}  // namespace platoon
