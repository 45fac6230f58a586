#pragma once
// Frequency domain of the model family (model/family.h) on the path: the transfer functions
// T_i(s) = Z_i / Z_0 from the leader's position to every follower's, the stability of the
// platoon, the H-infinity norm of T_{0,N}, and string stability by the per-vehicle ratios
//   Gamma_i(j w) = X_i / X_{i-1} = T_i / T_{i-1}   (Ploeg et al. 2014; T_0 = 1),
// string stable when sup_w |Gamma_i(j w)| <= 1 for every i >= 2.
//
// T_i comes from FamilyTransfer (family_transfer.h), one O(N) banded solve per frequency, and the
// verdict from DecideFamilyStability (family_stability.h). For identical predecessor-following vehicles Gamma is
// the same for every i >= 2 and has the closed forms
//   ACC:  K / ((1 + h s) K + s^2 (tau s + 1)),   CACC: (G K + 1) / ((1 + h s)(1 + G K)),
// G = 1 / (s^2 (tau s + 1)), K = kp + kd s (kp = gx, kd = gv), which the tests check.

#include <complex>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/analysis/family_stability.h"
#include "platoon/analysis/family_transfer.h"
#include "platoon/analysis/frequency.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

struct FamilyFrequencyOptions {
  // The search grid: `points` log-spaced frequencies in [omega_min, omega_max] [rad/s];
  // 0: the automatic grid 1e-4 .. 1e3 rad/s with 250 points per decade.
  double omega_min = 0.0, omega_max = 0.0;
  std::int64_t points = 0;

  void Validate() const;
};

// The grid of `options`: omega_min .. omega_max, log-spaced (the search grid of the norms and
// the frequencies of the Bode table).
std::vector<double> FamilyFrequencyGrid(const FamilyFrequencyOptions& options);

// Identical vehicles, predecessor following (rho_x = rho_v = 0, look-ahead 1, no leader
// coupling) on the path: every Gamma_i, i >= 2, is the one Gamma of the closed forms above (and
// Gamma_1 = T_1 too without feedforward; with it, vehicle 1 receives the leader's acceleration).
bool IdenticalPredecessorFollowing(const PlatoonParams& params);

struct GammaPeak {
  std::int64_t vehicle = 0;
  double value = 0.0;      // sup_w |Gamma_i(j w)| on the grid, refined at the worst vehicle
  double frequency = 0.0;  // [rad/s]
};

struct FamilyFrequency {
  FamilyStability stability;
  std::string reason;  // why the norms are absent
  // ||T_{0,N}||_inf and where it is reached (grid, then refined).
  // The sup is taken over the grid, each grid maximum refined, and w = 0.
  std::optional<double> hinf_norm;
  double peak_frequency = 0.0;
  // String stability: sup |Gamma_i| <= 1 + 1e-9 for every i >= 2 (the tolerance covers the
  // rounding of |Gamma| -> 1 as w -> 0). Absent for N = 1 (no i >= 2) or when not stable.
  std::optional<bool> string_stable;
  std::vector<GammaPeak> gamma;  // per vehicle 2..N
  GammaPeak worst;
  // IdenticalPredecessorFollowing: every Gamma_i (i >= 2) is Gamma, so worst is sup |Gamma|.
  bool identical_following = false;
  double omega_min = 0.0, omega_max = 0.0;
  std::int64_t points = 0;
  std::int64_t evaluations = 0;  // banded solves
};

// Throws std::invalid_argument for invalid parameters or options. Where |T_i| leaves the range
// of double on the grid the norms are absent with the reason.
FamilyFrequency ComputeFamilyFrequency(const PlatoonParams& params,
                                       const FamilyFrequencyOptions& options = {});

// ||T_{0,N}||_inf for each N of `ns` (the other parameters from `params`) and its growth class
// by the rule of ComputeHinfGrowth (frequency.h); `stop` is polled before each size.
HinfGrowth ComputeFamilyHinfGrowth(const PlatoonParams& params, const std::vector<std::int64_t>& ns,
                                   const FamilyFrequencyOptions& options = {},
                                   const std::function<bool()>& stop = {});

}  // namespace platoon
