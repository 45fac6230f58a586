#include "platoon/analysis/minimum_headway.h"

#include <fmt/format.h>

#include <cmath>

#include "platoon/common/validation.h"

namespace platoon {

void MinimumHeadwayOptions::Validate() const {
  RequireFinite("headway_cap", cap);
  if (!(cap > 0 && cap <= 1e4)) ThrowInvalid("headway_cap", cap, "must be in (0, 1e4] s");
  if (!(start > 0 && start <= cap)) {
    ThrowInvalid("headway_start", start, "must be in (0, headway_cap]");
  }
  if (!(rtol >= 1e-12 && rtol <= 1e-2)) {
    ThrowInvalid("headway_tolerance", rtol, "must be in [1e-12, 1e-2]");
  }
  frequency.Validate();
}

Applicability MinimumHeadwayApplies(const PlatoonParams& params) {
  if (params.topology != Topology::kPath) {
    return Applicability::No(
        "topology", "\"circular\"",
        "the minimum headway is a property of the model family's path (the ring takes "
        "the paper's member at h = 0 only)");
  }
  if (params.order == 2) {
    return Applicability::No(
        "order", "2", "the double integrator is defined at headway 0 only: no headway to search");
  }
  if (params.n < 2) {
    return Applicability::No(
        "n", std::to_string(params.n),
        "string stability compares vehicles i >= 2 with their predecessors: needs n >= 2");
  }
  return Applicability::Yes();
}

MinimumHeadway FindMinimumHeadway(const PlatoonParams& params, const MinimumHeadwayOptions& options,
                                  const FamilyStabilityDecider& decide) {
  options.Validate();
  if (const Applicability a = MinimumHeadwayApplies(params); !a) {
    ThrowInvalid(a.field, a.value, a.rule);
  }
  PlatoonParams p = params;
  p.headway = options.cap;
  p.Validate();
  p.ValidateFamily();
  if (IdenticalPredecessorFollowing(p)) p.n = 2;

  MinimumHeadway out;
  out.cap = options.cap;
  out.rtol = options.rtol;
  std::string undecided;
  // String stable at h: true / false, or absent (undecided: the search ends).
  std::optional<FamilyFrequency> last;
  const auto test = [&](double h) -> std::optional<bool> {
    p.headway = h;
    ++out.analyses;
    const FamilyStability verdict = decide(p);
    if (!verdict.stable) {
      undecided = fmt::format("stability undecided at h = {:.9g} s: {}", h, verdict.reason);
      return std::nullopt;
    }
    last = ComputeFamilyFrequency(p, options.frequency, verdict);
    if (!*verdict.stable) return false;
    if (!last->string_stable) {
      undecided = fmt::format("string stability not evaluated at h = {:.9g} s: {}", h, last->reason);
      return std::nullopt;
    }
    return *last->string_stable;
  };
  const auto fail = [&](std::string reason) {
    out.min_headway.reset();
    out.reason = std::move(reason);
    return out;
  };

  if (!p.feedforward) {
    const std::optional<bool> zero = test(0.0);
    if (!zero) return fail(undecided);
    if (*zero) {
      out.min_headway = 0.0;
      out.at_minimum = last;
      out.reason = "string stable at h = 0";
      return out;
    }
  }
  double lo = 0.0, hi = options.start;
  while (true) {
    const std::optional<bool> ss = test(hi);
    if (!ss) return fail(undecided);
    if (*ss) break;
    if (hi >= options.cap) {
      const FamilyFrequency& f = *last;
      return fail(
          f.stability.stable == true
              ? fmt::format("not string stable for any h tested up to the cap {:.6g} s: at the "
                            "cap sup |Gamma_i| = {:.9g} (vehicle {}, omega = {:.6g} rad/s)",
                            options.cap, f.worst.value, f.worst.vehicle, f.worst.frequency)
              : fmt::format("not string stable for any h tested up to the cap {:.6g} s: at the "
                            "cap the platoon is not stable: {}",
                            options.cap, f.stability.reason));
    }
    lo = hi;
    hi = std::min(2.0 * hi, options.cap);
  }
  std::optional<FamilyFrequency> best = last;
  const double floor = options.rtol * options.start;
  while (hi - lo > options.rtol * hi) {
    if (lo == 0.0 && hi <= floor) {
      // Feedforward (h = 0 excluded), string stable down to the floor.
      out.min_headway = 0.0;
      out.attained = false;
      out.lower = 0.0;
      out.at_minimum = best;
      out.reason = fmt::format(
          "string stable for every h tested down to {:.3g} s: the infimum 0 is not attained ({})",
          hi, p.feedforward ? "feedforward needs h > 0" : "h = 0 itself is not string stable");
      return out;
    }
    const double mid = 0.5 * (lo + hi);
    const std::optional<bool> ss = test(mid);
    if (!ss) return fail(undecided);
    if (*ss) {
      hi = mid;
      best = last;
    } else {
      lo = mid;
    }
  }
  out.min_headway = hi;
  out.lower = lo;
  out.at_minimum = best;
  return out;
}

}  // namespace platoon
