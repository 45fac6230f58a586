#pragma once
// The critical delay of a platoon (issue 24, item 3): the smallest delay of one kind (sensing
// theta_s, communication theta_c or actuation phi; one value for every follower, the other
// delays as given) at which the platoon loses stability, and the crossing frequency w_c, where
// a pair of characteristic roots +-j w_c crosses the imaginary axis: det P(j w_c; tau_c) = 0.
//
// The count of roots with Re >= 0 (CountDelayedRoots, analysis/delay_stability.h) at delay 0
// must be 0 (else there is no critical delay: unstable at 0). It is then taken on a scan, cap
// 2^-k for k = 10..5 and cap k / 16 for k = 1..16, up to the first delay with a positive count
// (or a root on the axis); none: stable up to the cap. These counts take one pass of the phase
// (DelayCountOptions::confirm false). The bracket [stable, unstable] is bisected on the count to
// a relative width of 1e-2, and on until its unstable end counts one pair (2 roots): a long
// platoon's pairs cross within 1e-5 of each other (the paper's platoon at N = 1000), and the
// crossing sought is the first. The difference of the two ends' phase paths arg det P(j w)
// drops by 2 pi at the crossing, which places w_c between two samples (w_0, w_1). The crossing
// is the solution (w_c, tau_c) of det P(j w; tau) = 0, one complex equation in two real
// unknowns, by Newton's method (forward-difference Jacobian of the ratios of det P, so exact
// however small det P is) from starts at the least |det P| on [w_0, w_1] and across it, at the
// bracket's ends and middle, to a relative `tolerance` in tau and 1e-12 in w; the pairs'
// crossings are isolated points and the bracket holds one, so a solution inside it is the
// first. Failing that, the bracket is bisected on to `bracket` and the crossing sought again;
// failing again, the bracket's middle is reported (refined false, tolerance `bracket`) with w_c
// where |det P(j w)| is least on [w_0, w_1] at the unstable end (golden sections). The result is
// confirmed by counts with two agreeing passes at tau_c (1 -+ check), or nearer (halfway to
// the bracket's end) where the bracket is narrower, or at the bracket's ends when not refined
// (`unstable_below`, `unstable_above`: 0 and 2 where the bracket holds one pair).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "platoon/analysis/applicability.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

enum class DelayKind { kSensing, kComm, kActuation };
// "sensing", "comm", "actuation".
std::string_view DelayKindName(DelayKind kind);
// One of the names; otherwise std::invalid_argument naming `field`.
DelayKind ParseDelayKind(std::string_view field, std::string_view text);
// The field of PlatoonParams: "sensing_delay", "comm_delay", "actuation_delay".
std::string_view DelayKindField(DelayKind kind);
// `params` with the scalar delay of `kind` set to `value`.
PlatoonParams WithDelay(PlatoonParams params, DelayKind kind, double value);

struct CriticalDelayOptions {
  DelayKind kind = DelayKind::kSensing;
  double cap = 10.0;         // [s] the largest delay searched, in (0, 1e4]
  double bracket = 1e-3;     // the bisection's relative width, in (0, 0.5]
  double tolerance = 1e-12;  // the crossing's relative tolerance on tau_c, in (0, 1e-3]
  double check = 1e-4;       // the counts at tau_c (1 -+ check), in (0, 0.1]
  // Throws std::invalid_argument naming the field.
  void Validate() const;
};

struct CriticalDelay {
  std::optional<double> delay;      // tau_c [s]; absent with the reason
  std::optional<double> frequency;  // w_c [rad/s]
  std::string reason;
  bool refined = false;             // tau_c and w_c from the root's crossing (else the bracket's middle)
  double bracket_low = 0.0, bracket_high = 0.0;  // the bisection's last stable and unstable delay
  std::int64_t unstable_below = -1, unstable_above = -1;  // the confirming counts
  std::int64_t counts = 0;          // argument-principle counts made
  std::int64_t evaluations = 0;     // det P evaluations in all
};

// Whether the search for `kind` applies to a valid `params`: one value of the kind for every
// follower (none per vehicle), the path, and a model that defines the kind (comm: feedforward;
// actuation: order 3). The rules of FindCriticalDelayApplies as an answer, for a sweep's empty
// cell.
Applicability CriticalDelayApplies(const PlatoonParams& params, DelayKind kind);

// Throws std::invalid_argument naming the field when the options or the model are invalid, when
// the delay of that kind is given per vehicle, or where the model does not define it.
void FindCriticalDelayApplies(const PlatoonParams& params, const CriticalDelayOptions& options);
// The search; throws as FindCriticalDelayApplies.
CriticalDelay FindCriticalDelay(const PlatoonParams& params, const CriticalDelayOptions& options);

}  // namespace platoon
