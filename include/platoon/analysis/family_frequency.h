#pragma once
// Frequency domain of the model family (model/family.h) on the path: the transfer functions
// T_i(s) = Z_i / Z_0 from the leader's position to every follower's, the stability of the
// platoon, the H-infinity norm of T_{0,N}, and string stability by the per-vehicle ratios
//   Gamma_i(j w) = X_i / X_{i-1} = T_i / T_{i-1}   (Ploeg et al. 2014; T_0 = 1),
// string stable when sup_w |Gamma_i(j w)| <= 1 for every i >= 2.
//
// T_i comes from FamilyTransfer (family_transfer.h), one O(N) banded solve per frequency, and the
// verdict from DecideFamilyStability (family_stability.h), or from the caller. For identical
// predecessor-following vehicles Gamma is the same for every i >= 2 and has the closed forms
//   ACC:  K / ((1 + h s) K + s^2 (tau s + 1)),   CACC: (G K + 1) / ((1 + h s)(1 + G K)),
// G = 1 / (s^2 (tau s + 1)), K = kp + kd s (kp = gx, kd = gv), which the tests check.
//
// Delays (issue 24; model/family.h) enter T_i exactly as the factors e^{-s tau} of the Laplace
// rows. For identical predecessor following with sensing delay theta_s, communication delay
// theta_c and actuation delay phi (from Z_i = G e^{-s phi} U_i, fb_i = K (e^{-s theta_s}
// Z_{i-1} - (1 + h s) Z_i) and (1 + h s) U_i = fb_i + e^{-s theta_c} U_{i-1}):
//   ACC:  G K e^{-s (phi + theta_s)} / (1 + (1 + h s) G K e^{-s phi}),
//   CACC: (G K e^{-s (phi + theta_s)} + e^{-s theta_c}) / ((1 + h s)(1 + G K e^{-s phi}))
// (Ploeg et al. 2014, eq. 14, with their D(s) = e^{-s theta}). Every quantity here is a
// function of s along the axis that the delays leave continuous: the grid, w = 0 (T_i(0) = 1,
// e^0 = 1) and the refinement need no change; the automatic grid is refined where |Gamma_i|
// ripples with period 2 pi / tau (FamilyFrequencyGrid).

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
// the frequencies of the Bode table). The automatic grid of a delayed platoon also takes steps
// of at most pi / (8 tau) [rad/s], tau = the largest theta_s + theta_c + phi of any follower
// (FamilyDelaySpan), so that e^{-j w tau} turns by at most pi / 8 between neighbours and the
// ripple of |Gamma_i| (period 2 pi / tau in w) is sampled 16 times a period up to 1e3 rad/s.
// Where that would exceed kMaxDelayGridPoints the delay field is refused with the reason (give
// omega LO:HI:COUNT). A grid given by the options is used as it is.
std::vector<double> FamilyFrequencyGrid(const FamilyFrequencyOptions& options,
                                        const PlatoonParams& params);
std::vector<double> FamilyFrequencyGrid(const FamilyFrequencyOptions& options);
inline constexpr std::int64_t kMaxDelayGridPoints = 2'000'000;
// The grid that ComputeFamilyFrequency searches: the automatic grid as it is; a given grid
// (the Bode table's, which may be coarse) with every interval cut by the automatic grid's rule,
// steps of at most a factor 10^(1/250) and, delayed, of at most pi / (8 tau) rad/s, the given
// points kept, so that a coarse grid sets the range of the search, not how well it resolves
// a peak. Where the delay steps would take more than kMaxDelayGridPoints (a given grid is the
// way out of that cap), only the factor applies.
std::vector<double> FamilySearchGrid(const FamilyFrequencyOptions& options,
                                     const PlatoonParams& params);
// max over followers of theta_s + theta_c + phi [s]; 0 without delays.
double FamilyDelaySpan(const PlatoonParams& params);

// Identical vehicles, predecessor following (rho_x = rho_v = 0, look-ahead 1, no leader
// coupling) on the path: every Gamma_i, i >= 2, is the one Gamma of the closed forms above (and
// Gamma_1 = T_1 too without feedforward; with it, vehicle 1 receives the leader's acceleration).
// Identical includes the delays (PlatoonParams::identical): uniform delays keep the closed
// forms, per-vehicle delays that differ do not.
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
  // The sup is taken over the search grid (FamilySearchGrid), its largest sample refined, and
  // w = 0.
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
  std::int64_t points = 0;  // of the search grid
  std::int64_t evaluations = 0;  // banded solves
};

// Throws std::invalid_argument for invalid parameters or options. Where |T_i| leaves the range
// of double on the grid the norms are absent with the reason. The norms and string stability
// are reported only where `verdict` (the platoon's internal stability; DecideFamilyStability
// by default) is stable: this code does not decide stability itself.
FamilyFrequency ComputeFamilyFrequency(const PlatoonParams& params,
                                       const FamilyFrequencyOptions& options = {});
FamilyFrequency ComputeFamilyFrequency(const PlatoonParams& params,
                                       const FamilyFrequencyOptions& options,
                                       const FamilyStability& verdict);

// Decides a platoon's internal stability for the analyses that need it (DecideFamilyStability,
// or a caller's own decision, e.g. a test's).
using FamilyStabilityDecider = std::function<FamilyStability(const PlatoonParams&)>;

// ||T_{0,N}||_inf for each N of `ns` (the other parameters from `params`) and its growth class
// by the rule of ComputeHinfGrowth (frequency.h); `stop` is polled before each size;
// `platoon_of_size` (may be empty) gives the platoon of size N, as there.
HinfGrowth ComputeFamilyHinfGrowth(const PlatoonParams& params, const std::vector<std::int64_t>& ns,
                                   const FamilyFrequencyOptions& options = {},
                                   const std::function<bool()>& stop = {},
                                   const PlatoonOfSize& platoon_of_size = {});

}  // namespace platoon
