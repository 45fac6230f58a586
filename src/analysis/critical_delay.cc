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
#include "platoon/model/family.h"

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

  // The count at tau: one pass at density `density` (DelayCountOptions::first_density), or
  // passes until two agree (`confirm`).
  Sample At(double tau, bool keep_track, bool confirm = false, int density = 1) {
    const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
    DelayCountOptions count;
    count.keep_track = keep_track;
    count.confirm = confirm;
    count.first_density = density;
    count.max_density = std::max(count.max_density, density);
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

  // A crossing (w_c, tau_c) in [lo, hi]: det P(j w; tau) = 0 is one complex equation in the
  // two real unknowns, solved by Newton's method from (w, tau) with a forward-difference
  // Jacobian of the ratios det P(j (w + dw); tau) / det P(j w; tau) - 1 and likewise in tau (no
  // overflow, and exact however small det P is next to the crossing), steps limited to the
  // bracket's width in tau and to `w_span` in w, the path kept within 4 widths of the bracket.
  // The solutions are the pairs' crossings, isolated points. Absent when the solution lies
  // outside [lo, hi] or Newton's method does not converge in 60 steps.
  std::optional<std::pair<double, double>> CrossingFrom(double lo, double hi, double tau, double w,
                                                        double w_span) {
    const auto ratio = [&](double t1, double w1, const FamilyTransfer::Determinant& f0)
        -> std::optional<Complex> {
      const FamilyTransfer tf(WithDelay(params_, options_.kind, t1));
      ++out_.evaluations;
      const std::optional<FamilyTransfer::Determinant> f = tf.DeterminantAt({0.0, w1});
      if (!f) return std::nullopt;
      return std::polar(std::exp(std::clamp(f->log_abs - f0.log_abs, -700.0, 700.0)),
                        f->arg - f0.arg) -
             1.0;
    };
    for (int it = 0; it < 60; ++it) {
      const FamilyTransfer tf(WithDelay(params_, options_.kind, tau));
      ++out_.evaluations;
      const std::optional<FamilyTransfer::Determinant> f0 = tf.DeterminantAt({0.0, w});
      if (!f0) return std::pair{tau, w};  // a zero pivot: on the root
      const double dw = 1e-8 * w, dt = 1e-8 * tau;
      const std::optional<Complex> rw = ratio(tau, w + dw, *f0), rt = ratio(tau + dt, w, *f0);
      if (!rw || !rt) return std::nullopt;
      // (rw / dw) step_w + (rt / dt) step_t = -1, real and imaginary parts.
      const Complex jw = *rw / dw, jt = *rt / dt;
      const double det = jw.real() * jt.imag() - jt.real() * jw.imag();
      if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return std::nullopt;
      double step_w = -jt.imag() / det, step_t = jw.imag() / det;
      const double limit = std::max(std::abs(step_w) / w_span, std::abs(step_t) / (hi - lo));
      if (limit > 1.0) {
        step_w /= limit;
        step_t /= limit;
      }
      w += step_w;
      tau += step_t;
      // Newton's path may leave the bracket on its way; the solution may not.
      const double width = hi - lo;
      if (!(w > 0.0) || tau < lo - 4.0 * width || tau > hi + 4.0 * width) return std::nullopt;
      if (std::abs(step_t) <= options_.tolerance * tau && std::abs(step_w) <= 1e-12 * w) {
        if (tau < lo * (1.0 - 1e-12) || tau > hi * (1.0 + 1e-12)) return std::nullopt;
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

// Whether det P(s) does not depend on the delay of `kind`: no term of a row reads a vehicle
// behind it (predecessor following, rho = 0), so P is lower triangular (the feedforward reads
// the one ahead), and no diagonal entry carries that delay (a vehicle's own terms are delayed
// by its actuation alone). Then det P = prod_i P_ii is the same at every such delay and the
// roots do not move. O(N).
bool LeavesTheRootsAlone(const PlatoonParams& params, DelayKind kind) {
  const FamilyModel none(WithDelay(params, kind, 0.0)), some(WithDelay(params, kind, 1.0));
  for (std::int64_t i = 1; i <= params.n; ++i) {
    const FamilyRow a = none.Row(i), b = some.Row(i);
    for (int t = 0; t < a.count; ++t) {
      const StencilTerm& k = a.terms[static_cast<std::size_t>(t)];
      if (k.j > i && (k.z != 0.0 || k.v != 0.0 || k.a != 0.0)) return false;
      if (k.j == i && FamilyModel::LaplaceTermDelay(a, i, k) !=
                          FamilyModel::LaplaceTermDelay(b, i, b.terms[static_cast<std::size_t>(t)])) {
        return false;
      }
    }
  }
  return true;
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

Applicability CriticalDelayApplies(const PlatoonParams& params, DelayKind kind) {
  const std::string_view field = DelayKindField(kind);
  if (!PerVehicle(params, kind).empty()) {
    return Applicability::No(
        std::string(field), "per vehicle",
        fmt::format("the critical delay sets one {} for every follower", field));
  }
  if (params.topology != Topology::kPath) {
    return Applicability::No("topology", "\"circular\"",
                             "the critical delay is computed on the path topology only");
  }
  // The rules of PlatoonParams::ValidateDelays for a nonzero delay of the kind.
  if (kind == DelayKind::kComm && !params.feedforward) {
    return Applicability::No("feedforward", "false",
                             "the communication delay delays the feedforward signal F_{i-1}: "
                             "needs feedforward = true");
  }
  if (kind == DelayKind::kActuation && params.order == 2) {
    return Applicability::No("order", "2", "the actuation delay is defined for the order-3 plants");
  }
  return Applicability::Yes();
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
  if (LeavesTheRootsAlone(params, options.kind)) {
    out.reason = fmt::format(
        "stable for every {0}: the {0} does not move the characteristic roots (no vehicle reads "
        "one behind it, so P(s) is lower triangular, and its diagonal, whose product is det P, "
        "carries no {0})",
        field);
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
  // Bisection to a relative width of 1e-2, and on while the unstable end counts more than one
  // pair (a long platoon's pairs cross within 1e-5 of each other); then rounds of: the
  // crossing by Newton's method in the bracket; a crossing with no root in the closed right
  // half plane just below it (tau* (1 - 1e-8)) is the first; one with roots there gives the
  // bracket its new unstable end; no crossing, one bisection more. Down to a width of
  // `bracket`, at most 64 rounds.
  std::optional<std::pair<double, double>> root;
  std::optional<double> w;
  std::string undecided;
  const auto bisect = [&] {
    Sample mid = search.At(0.5 * (lo.tau + hi->tau), true);
    if (!mid.count.unstable && !mid.count.axis_frequency) {
      undecided = fmt::format("the count at {} = {:.9g} s is undecided: {}", field, mid.tau,
                              mid.count.reason);
      return false;
    }
    (mid.unstable() ? *hi : lo) = std::move(mid);
    return true;
  };
  const auto wide = [&](double width) { return hi->tau - lo.tau > width * hi->tau; };
  const auto pairs = [](const Sample& s) { return s.count.unstable.value_or(2); };
  const auto narrow = [&](double width) {
    while (wide(width) || (pairs(*hi) > 2 && wide(1e-12))) {
      if (!bisect()) return false;
    }
    return true;
  };
  if (!narrow(std::max(1e-2, options.bracket))) {
    out.reason = undecided;
    return out;
  }
  for (int round = 0; round < 64 && !root; ++round) {
    w = hi->count.axis_frequency;
    std::pair<double, double> part{0.0, 0.0};
    if (w) {
      part = {*w, *w};
    } else if (const auto found = PartingInterval(lo.count.track, hi->count.track)) {
      part = *found;
      w = search.Dip(hi->tau, part.first, part.second);
    }
    std::optional<std::pair<double, double>> candidate;
    if (w) {
      // Starts at the dip and across the parting interval, at both ends of the bracket and in
      // its middle.
      const double span = std::max(part.second - part.first, 1e-6 * *w);
      for (const double t : {hi->tau, 0.5 * (lo.tau + hi->tau), lo.tau}) {
        for (const double w0 : {*w, part.first, 0.5 * (part.first + part.second), part.second}) {
          if (!candidate) candidate = search.CrossingFrom(lo.tau, hi->tau, t, w0, span);
        }
      }
    }
    if (candidate) {
      Sample below = search.At(candidate->first * (1.0 - 1e-8), true);
      if (!below.count.unstable && !below.count.axis_frequency) {
        out.reason = fmt::format("the count at {} = {:.12g} s is undecided: {}", field,
                                 below.tau, below.count.reason);
        return out;
      }
      if (!below.unstable()) {
        root = candidate;
        break;
      }
      hi = std::move(below);
      if (!narrow(1.0)) {
        out.reason = undecided;
        return out;
      }
      continue;
    }
    if (!wide(options.bracket)) break;
    if (!bisect() || !narrow(1.0)) {
      out.reason = undecided;
      return out;
    }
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
  // Within the bracket, so that where it holds one pair the counts differ by that pair.
  const double below_tau =
      root ? std::max(*out.delay * (1.0 - options.check), 0.5 * (lo.tau + *out.delay)) : lo.tau;
  const double above_tau =
      root ? std::min(*out.delay * (1.0 + options.check), 0.5 * (hi->tau + *out.delay)) : hi->tau;
  // At the bracket's ends the first pass (m = 1) is the bisection's own: the second pass alone
  // (m = 2) confirms it, or the count starts over.
  const auto confirmed = [&](double tau, const Sample* known) {
    if (known && known->count.unstable) {
      const Sample second = search.At(tau, false, false, 2);
      if (second.count.unstable == known->count.unstable) return *second.count.unstable;
    }
    return search.At(tau, false, true).count.unstable.value_or(-1);
  };
  out.unstable_below = confirmed(below_tau, root ? nullptr : &lo);
  out.unstable_above = confirmed(above_tau, root ? nullptr : &*hi);
  return out;
}

}  // namespace platoon
