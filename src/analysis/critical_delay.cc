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

  Sample At(double tau, bool keep_track) {
    const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
    DelayCountOptions count;
    count.keep_track = keep_track;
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

  // Newton's method on Re, Im det P(j w; tau) = 0 in (tau, w); absent when it does not
  // converge to `tolerance` within the bracket.
  std::optional<std::pair<double, double>> Newton(double tau, double w, double lo, double hi) {
    const FamilyTransfer tf0(WithDelay(params_, options_.kind, tau));
    const std::optional<FamilyTransfer::Determinant> d0 = tf0.DeterminantAt({0.0, w});
    if (!d0) return std::pair{tau, w};
    const double ref = d0->log_abs;
    for (int it = 0; it < 40; ++it) {
      const std::optional<Complex> f = Det(tau, w, ref);
      if (!f) return std::pair{tau, w};
      const double dt = 1e-7 * std::max(tau, 1e-6), dw = 1e-7 * std::max(w, 1e-6);
      const std::optional<Complex> ft = Det(tau + dt, w, ref), fw = Det(tau, w + dw, ref);
      if (!ft || !fw) return std::nullopt;
      const Complex jt = (*ft - *f) / dt, jw = (*fw - *f) / dw;
      // [Re jt, Re jw; Im jt, Im jw] (d tau, d w) = -(Re f, Im f).
      const double det = jt.real() * jw.imag() - jw.real() * jt.imag();
      if (det == 0.0 || !std::isfinite(det)) return std::nullopt;
      const double step_t = -(f->real() * jw.imag() - jw.real() * f->imag()) / det;
      const double step_w = -(jt.real() * f->imag() - f->real() * jt.imag()) / det;
      tau += step_t;
      w += step_w;
      if (!(tau > 0.0) || !(w > 0.0) || tau < lo - (hi - lo) || tau > hi + (hi - lo)) {
        return std::nullopt;
      }
      if (std::abs(step_t) <= options_.tolerance * tau && std::abs(step_w) <= options_.tolerance * w) {
        return std::pair{tau, w};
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
// linearly in w): the crossing's frequency; absent when the paths never part by pi.
std::optional<double> PartingFrequency(const std::vector<std::pair<double, double>>& stable,
                                       const std::vector<std::pair<double, double>>& unstable) {
  if (stable.size() < 2) return std::nullopt;
  std::size_t k = 0;
  for (const auto& [w, phase] : unstable) {
    while (k + 2 < stable.size() && stable[k + 1].first < w) ++k;
    const auto& [w0, p0] = stable[k];
    const auto& [w1, p1] = stable[k + 1];
    const double t = w1 > w0 ? std::clamp((w - w0) / (w1 - w0), 0.0, 1.0) : 0.0;
    if (phase - (p0 + t * (p1 - p0)) < -kPi) return w;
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
  while (hi->tau - lo.tau > options.bracket * hi->tau) {
    Sample mid = search.At(0.5 * (lo.tau + hi->tau), true);
    if (!mid.count.unstable && !mid.count.axis_frequency) {
      out.reason = fmt::format("the count at {} = {:.9g} s is undecided: {}", field, mid.tau,
                               mid.count.reason);
      return out;
    }
    (mid.unstable() ? *hi : lo) = std::move(mid);
  }
  out.bracket_low = lo.tau;
  out.bracket_high = hi->tau;
  const double middle = 0.5 * (lo.tau + hi->tau);
  std::optional<double> w = hi->count.axis_frequency;
  if (!w) w = PartingFrequency(lo.count.track, hi->count.track);
  if (!w) {
    out.reason = fmt::format("the count changes between {} = {:.9g} and {:.9g} s, but no crossing "
                             "frequency was found on the phase paths",
                             field, lo.tau, hi->tau);
    return out;
  }
  out.delay = middle;
  out.frequency = *w;
  if (const auto root = search.Newton(middle, *w, lo.tau, hi->tau)) {
    out.delay = root->first;
    out.frequency = root->second;
    out.refined = true;
  }
  const Sample below = search.At(*out.delay * (1.0 - options.check), false);
  const Sample above = search.At(*out.delay * (1.0 + options.check), false);
  out.unstable_below = below.count.unstable.value_or(-1);
  out.unstable_above = above.count.unstable.value_or(-1);
  return out;
}

}  // namespace platoon
