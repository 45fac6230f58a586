#include "platoon/analysis/critical_delay.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <utility>
#include <vector>

#include "platoon/analysis/delay_stability.h"
#include "platoon/analysis/family_transfer.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

struct KindName {
  DelayKind kind;
  std::string_view name, field;
};
constexpr std::array<KindName, 3> kKinds = {{
    {DelayKind::kSensing, "sensing", "sensing_delay"},
    {DelayKind::kComm, "comm", "comm_delay"},
    {DelayKind::kActuation, "actuation", "actuation_delay"},
}};

const std::vector<double>& PerVehicle(const PlatoonParams& p, DelayKind kind) {
  switch (kind) {
    case DelayKind::kSensing:
      return p.per_vehicle.sensing_delay;
    case DelayKind::kComm:
      return p.per_vehicle.comm_delay;
    case DelayKind::kActuation:
      break;
  }
  return p.per_vehicle.actuation_delay;
}

// The count at one delay of the kind, with its phase path.
struct Sample {
  double tau = 0.0;
  DelayRootCount count;
  bool unstable() const { return count.axis_frequency || (count.unstable && *count.unstable > 0); }
};

class Search {
 public:
  Search(const PlatoonParams& params, const CriticalDelayOptions& options, CriticalDelay& out)
      : params_(params), options_(options), out_(out) {}

  Sample At(double tau, bool keep_track, bool confirm = false) {
    const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
    DelayCountOptions count;
    count.keep_track = keep_track;
    count.confirm = confirm;
    Sample s{tau, CountDelayedRoots(tf, count)};
    ++out_.counts;
    out_.evaluations += s.count.evaluations;
    return s;
  }

  // det P(j w; tau) relative to e^{log_ref}, absent at a zero pivot.
  std::optional<Complex> Det(double tau, double w, double log_ref) {
    const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
    ++out_.evaluations;
    const std::optional<FamilyTransfer::Determinant> d = tf.DeterminantAt({0.0, w});
    if (!d) return std::nullopt;
    return std::polar(std::exp(std::clamp(d->log_abs - log_ref, -700.0, 700.0)), d->arg);
  }

  // The minimum of ln |det P(j w; tau)| over [a, b] by golden sections (40, a relative 1e-8 of
  // the interval): the crossing root's imaginary part, next to the axis at the bracket's ends.
  double Dip(double tau, double a, double b) {
    const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
    const auto at = [&](double w) {
      ++out_.evaluations;
      const std::optional<FamilyTransfer::Determinant> d = tf.DeterminantAt({0.0, w});
      return d ? d->log_abs : -HUGE_VAL;
    };
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a), fc = at(c), fd = at(d);
    for (int k = 0; k < 40; ++k) {
      if (fc < fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - g * (b - a);
        fc = at(c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + g * (b - a);
        fd = at(d);
      }
    }
    return 0.5 * (a + b);
  }

  // The characteristic root near s by Newton's method on det P(s; tau) (the ratio
  // det P(s + h) / det P(s) from the logarithms, no overflow), to a relative 1e-14; absent when
  // it does not converge in 30 steps.
  std::optional<Complex> Root(double tau, Complex s) {
    const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
    for (int it = 0; it < 30; ++it) {
      const double h = 1e-7 * std::max(1.0, std::abs(s));
      out_.evaluations += 2;
      const std::optional<FamilyTransfer::Determinant> f = tf.DeterminantAt(s);
      if (!f) return s;
      const std::optional<FamilyTransfer::Determinant> g = tf.DeterminantAt(s + h);
      if (!g) return s + h;
      const Complex ratio = std::polar(std::exp(std::clamp(g->log_abs - f->log_abs, -700.0, 700.0)),
                                       g->arg - f->arg);
      if (ratio == 1.0) return std::nullopt;
      const Complex step = -h / (ratio - 1.0);
      s += step;
      if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return std::nullopt;
      if (std::abs(step) <= 1e-14 * std::max(1.0, std::abs(s))) return s;
    }
    return std::nullopt;
  }

  // The delay in [lo, hi] where the root followed from j w crosses the axis: the root at both
  // ends (Newton's method in s), then the secant method (safeguarded by bisection) on
  // Re lambda(tau) = 0, each root continued from the last. (tau_c, w_c), or absent when the
  // roots at the ends do not lie on either side of the axis or it does not converge.
  std::optional<std::pair<double, double>> Crossing(double lo, double hi, double w0, double w1) {
    // The unstable end's root with Re >= 0 from starts across [w0, w1], then the same root at
    // the stable end.
    std::optional<Complex> b;
    for (int k = 0; k <= 16 && !b; ++k) {
      const std::optional<Complex> r = Root(hi, {0.0, w0 + (w1 - w0) * k / 16.0});
      if (r && r->real() >= 0.0 && r->imag() > 0.0) b = r;
    }
    if (!b) return std::nullopt;
    std::optional<Complex> a = Root(lo, *b);
    if (!a || !(a->real() < 0.0) || std::abs(*a - *b) > 0.1 * std::abs(*b)) return std::nullopt;
    for (int it = 0; it < 60; ++it) {
      double t = lo - a->real() * (hi - lo) / (b->real() - a->real());
      if (!(t > lo && t < hi) || it % 4 == 3) t = 0.5 * (lo + hi);
      const std::optional<Complex> c = Root(t, a->real() > -b->real() ? *a : *b);
      if (!c) return std::nullopt;
      if (std::abs(c->real()) <= 1e-13 * std::abs(*c) || hi - lo <= options_.tolerance * t) {
        return std::pair{t, std::abs(c->imag())};
      }
      if (c->real() < 0.0) {
        lo = t;
        a = c;
      } else {
        hi = t;
        b = c;
      }
    }
    return std::nullopt;
  }

 private:
  const PlatoonParams& params_;
  const CriticalDelayOptions& options_;
  CriticalDelay& out_;
};

// Where the phase path of the unstable end first falls pi below the stable end's (interpolated
// linearly in w): the interval between that sample of the unstable path and the one before,
// which holds the crossing's frequency; absent when the paths never part by pi.
std::optional<std::pair<double, double>> PartingInterval(
    const std::vector<std::pair<double, double>>& stable,
    const std::vector<std::pair<double, double>>& unstable) {
  if (stable.size() < 2) return std::nullopt;
  std::size_t k = 0;
  for (std::size_t i = 1; i < unstable.size(); ++i) {
    const auto& [w, phase] = unstable[i];
    while (k + 2 < stable.size() && stable[k + 1].first < w) ++k;
    const auto& [w0, p0] = stable[k];
    const auto& [w1, p1] = stable[k + 1];
    const double t = w1 > w0 ? std::clamp((w - w0) / (w1 - w0), 0.0, 1.0) : 0.0;
    if (phase - (p0 + t * (p1 - p0)) < -kPi) return std::pair{unstable[i - 1].first, w};
  }
  return std::nullopt;
}

std::string CountWords(const Sample& s) {
  if (s.count.axis_frequency) return s.count.reason;
  return fmt::format("{} characteristic roots with Re >= 0", *s.count.unstable);
}

}  // namespace

std::string_view DelayKindName(DelayKind kind) {
  for (const KindName& k : kKinds) {
    if (k.kind == kind) return k.name;
  }
  return "sensing";
}

std::string_view DelayKindField(DelayKind kind) {
  for (const KindName& k : kKinds) {
    if (k.kind == kind) return k.field;
  }
  return "sensing_delay";
}

DelayKind ParseDelayKind(std::string_view field, std::string_view text) {
  for (const KindName& k : kKinds) {
    if (k.name == text) return k.kind;
  }
  ThrowInvalid(field, text, "must be one of sensing, comm, actuation");
}

PlatoonParams WithDelay(PlatoonParams params, DelayKind kind, double value) {
  switch (kind) {
    case DelayKind::kSensing:
      params.sensing_delay = value;
      break;
    case DelayKind::kComm:
      params.comm_delay = value;
      break;
    case DelayKind::kActuation:
      params.actuation_delay = value;
      break;
  }
  return params;
}

void CriticalDelayOptions::Validate() const {
  RequirePositive("delay_cap", cap);
  if (cap > PlatoonParams::kMaxDelay) ThrowInvalid("delay_cap", cap, "must be at most 1e4 s");
  RequirePositive("bracket", bracket);
  if (bracket > 0.5) ThrowInvalid("bracket", bracket, "must be in (0, 0.5]");
  RequirePositive("tolerance", tolerance);
  if (tolerance > 1e-3) ThrowInvalid("tolerance", tolerance, "must be in (0, 1e-3]");
  RequirePositive("check", check);
  if (check > 0.1) ThrowInvalid("check", check, "must be in (0, 0.1]");
}

void FindCriticalDelayApplies(const PlatoonParams& params, const CriticalDelayOptions& options) {
  options.Validate();
  params.Validate();
  const std::string_view field = DelayKindField(options.kind);
  if (!PerVehicle(params, options.kind).empty()) {
    ThrowInvalid("critical_delay", DelayKindName(options.kind),
                 fmt::format("the critical delay sets one {} for every follower, and per-vehicle "
                             "{} values are given",
                             field, field));
  }
  if (params.topology != Topology::kPath) {
    ThrowInvalid("critical_delay", DelayKindName(options.kind),
                 "the critical delay is computed on the path topology only");
  }
  // Where the model does not define the kind, its own validation says why.
  WithDelay(params, options.kind, options.cap).Validate();
}

CriticalDelay FindCriticalDelay(const PlatoonParams& params, const CriticalDelayOptions& options) {
  FindCriticalDelayApplies(params, options);
  const std::string_view field = DelayKindField(options.kind);
  CriticalDelay out;
  Search search(params, options, out);
  Sample lo = search.At(0.0, true);
  if (!lo.count.unstable && !lo.count.axis_frequency) {
    out.reason = fmt::format("the count at {} = 0 is undecided: {}", field, lo.count.reason);
    return out;
  }
  if (lo.unstable()) {
    out.reason = fmt::format("unstable at {} = 0 ({})", field, CountWords(lo));
    return out;
  }
  std::vector<double> scan;
  for (int k = 10; k >= 5; --k) scan.push_back(options.cap * std::ldexp(1.0, -k));
  for (int k = 1; k <= 16; ++k) scan.push_back(options.cap * k / 16.0);
  std::optional<Sample> hi;
  for (const double tau : scan) {
    Sample s = search.At(tau, true);
    if (!s.count.unstable && !s.count.axis_frequency) {
      out.reason = fmt::format("the count at {} = {:.6g} s is undecided: {}", field, tau, s.count.reason);
      return out;
    }
    if (s.unstable()) {
      hi = std::move(s);
      break;
    }
    lo = std::move(s);
  }
  if (!hi) {
    out.reason = fmt::format("stable for every {} up to the cap {:.6g} s (scanned at {} delays)",
                             field, options.cap, scan.size());
    return out;
  }
  // Bisection to a relative width of 1e-2 and the root's crossing; failing that, bisection to
  // `bracket` and the crossing again.
  std::optional<std::pair<double, double>> root;
  std::optional<double> w;
  for (const double width : {std::max(1e-2, options.bracket), options.bracket}) {
    while (hi->tau - lo.tau > width * hi->tau) {
      Sample mid = search.At(0.5 * (lo.tau + hi->tau), true);
      if (!mid.count.unstable && !mid.count.axis_frequency) {
        out.reason = fmt::format("the count at {} = {:.9g} s is undecided: {}", field, mid.tau,
                                 mid.count.reason);
        return out;
      }
      (mid.unstable() ? *hi : lo) = std::move(mid);
    }
    w = hi->count.axis_frequency;
    std::pair<double, double> part{0.0, 0.0};
    if (w) {
      part = {*w, *w};
    } else if (const auto found = PartingInterval(lo.count.track, hi->count.track)) {
      part = *found;
      w = search.Dip(hi->tau, part.first, part.second);
    }
    if (w) root = search.Crossing(lo.tau, hi->tau, part.first, part.second);
    if (root) break;
  }
  out.bracket_low = lo.tau;
  out.bracket_high = hi->tau;
  if (!w) {
    out.reason = fmt::format("the count changes between {} = {:.9g} and {:.9g} s, but no crossing "
                             "frequency was found on the phase paths",
                             field, lo.tau, hi->tau);
    return out;
  }
  if (root) {
    out.delay = root->first;
    out.frequency = root->second;
    out.refined = true;
  } else {
    out.delay = 0.5 * (lo.tau + hi->tau);
    out.frequency = *w;
  }
  // Confirmed by counts with two agreeing passes: at tau_c (1 -+ check), or at the bracket's
  // ends where the crossing was not found.
  const double below_tau = root ? *out.delay * (1.0 - options.check) : lo.tau;
  const double above_tau = root ? *out.delay * (1.0 + options.check) : hi->tau;
  const Sample below = search.At(below_tau, false, true);
  const Sample above = search.At(above_tau, false, true);
  out.unstable_below = below.count.unstable.value_or(-1);
  out.unstable_above = above.count.unstable.value_or(-1);
  return out;
}

}  // namespace platoon
