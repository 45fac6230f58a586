#pragma once
// The minimum string-stable time headway of a member of the model family (issue 24, item 4):
// the smallest h for which the platoon is stable and
//   sup_w |Gamma_i(j w)| <= 1 + 1e-9   for every i >= 2,   Gamma_i = T_i / T_{i-1}
// (family_frequency.h, with its tolerance), all other parameters as given. For Ploeg's CACC
// with communication delay theta_c this is the headline design number of CACC papers (Ploeg et
// al. 2014: with theta_c = 0 every h > 0 is string stable, Gamma = 1 / (1 + h s); a delay makes
// a positive minimum).
//
// The search: h = 0 first where it is a member (no feedforward); then h = start, 2 start, ...
// until string stable or the cap (tested itself last); then bisection of the bracket
// (lo not string stable, hi string stable) until hi - lo <= rtol hi. It assumes that string
// stability is monotone in h across the bracket (true of the closed forms of identical
// predecessor following, where h scales the spacing policy 1 + h s) and reports the bracket.
// With feedforward h = 0 is not a member (h U' = -U + fb + F needs h > 0): where every tested h
// down to rtol start is string stable the infimum 0 is reported, `attained` false.
// Identical predecessor following is searched at N = 2: every Gamma_i (i >= 2) is the same
// Gamma and vehicle 1's row does not depend on N.

#include <cstdint>
#include <optional>
#include <string>

#include "platoon/analysis/applicability.h"
#include "platoon/analysis/family_frequency.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

struct MinimumHeadwayOptions {
  double cap = 10.0;    // the largest h tried [s]: > 0, finite, <= 1e4
  double start = 0.01;  // the first h > 0 of the geometric growth [s], in (0, cap]
  double rtol = 1e-6;   // the bracket's final relative width, in [1e-12, 1e-2]
  FamilyFrequencyOptions frequency;  // the grid of every sup |Gamma_i|

  void Validate() const;
};

struct MinimumHeadway {
  // The smallest string-stable h found (the bracket's upper end) [s]; absent with `reason`.
  std::optional<double> min_headway;
  bool attained = true;  // false: the infimum 0 of feedforward's h > 0 (see the top)
  double lower = 0.0;    // the bracket's lower end: the largest h tested not string stable
  std::string reason;    // why min_headway is absent; or how 0 was reached
  double cap = 0.0, rtol = 0.0;
  std::int64_t analyses = 0;  // frequency analyses (ComputeFamilyFrequency), one per h tested
  // The analysis at min_headway (its worst sup |Gamma_i|), when present.
  std::optional<FamilyFrequency> at_minimum;
};

// Whether the search applies to `params`: the path, order 3, n >= 2 (the rules that
// FindMinimumHeadway throws for; a sweep leaves its cell empty with the reason instead).
Applicability MinimumHeadwayApplies(const PlatoonParams& params);

// Throws std::invalid_argument for invalid parameters or options (params are validated with h
// = cap), for the ring, for order 2 (the double integrator is defined at h = 0 only) and for
// N = 1 (no Gamma_i with i >= 2). Stability at each h comes from `decide`; an undecided
// verdict ends the search with the reason.
MinimumHeadway FindMinimumHeadway(const PlatoonParams& params,
                                  const MinimumHeadwayOptions& options = {},
                                  const FamilyStabilityDecider& decide = DecideFamilyStability);

}  // namespace platoon
