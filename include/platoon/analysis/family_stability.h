#pragma once
// Stability of a member of the model family (model/family.h) on the path: every pole of the
// followers' system matrix in the open left half plane.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "platoon/analysis/stability_basis.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

struct FamilyStability {
  std::optional<bool> stable;  // absent: undecided (reason)
  StabilityBasis method = StabilityBasis::kUndecided;  // never kCircularModes
  std::int64_t unstable_poles = -1;  // in the closed right half plane; -1 when undecided
  std::optional<double> max_real;    // max Re over the poles (vehicle blocks and dense only)
  std::string reason;                // why not stable or undecided; empty when stable
  std::int64_t evaluations = 0;      // determinant evaluations of the argument principle
};

// Vehicle blocks for predecessor following, else the argument principle.
FamilyStability DecideFamilyStability(const PlatoonParams& params);
// The dense spectrum of the follower block; undecided (with the reason) above blocks N = 1200.
FamilyStability DenseFamilyStability(const PlatoonParams& params);

}  // namespace platoon
