#pragma once
// `stability`: Theorem stability-3rd-order, the circular and path spectra and, optionally, the
// numerical flock-stability probe, with the --json report.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "platoon/analysis/critical_delay.h"
#include "platoon/analysis/delay_spectrum.h"
#include "platoon/analysis/frequency.h"
#include "platoon/analysis/rightmost_root.h"
#include "platoon/analysis/stability.h"
#include "platoon/commands/options.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

struct StabilityRequest {
  SimulationSpec spec;  // the model fields
  bool flock = false;
  std::vector<std::int64_t> flock_n;  // the probe's ladder; given, it implies `flock`
  std::int64_t path_cap = 2000;       // largest N for the dense path spectrum
  bool no_path = false;
  // The dense path spectrum above kAutoDense (up to path_cap); by default it is computed up to
  // kAutoDense only, where it costs about a second, and the verdict is the argument
  // principle's, O(N), at every N.
  bool dense_spectrum = false;
  static constexpr std::int64_t kAutoDense = 250;
  // --critical-delay sensing|comm|actuation: the smallest delay of that kind at which the
  // platoon loses stability (analysis/critical_delay.h), searched up to delay_cap [s].
  std::optional<DelayKind> critical_delay;
  double delay_cap = 10.0;
  // The rightmost path pole (path_rightmost_root, some 16 counts of the argument principle);
  // off where only the verdict is wanted (the explorer's stability map).
  bool rightmost = true;
};

const CommandHelp& StabilityHelp();
const OptionTable<StabilityRequest>& StabilityOptions();

struct StabilityReport {
  PlatoonParams params;         // the model as used (vehicles resolved)
  VehicleVariation variation;   // where its per-vehicle values came from
  // Theorem stability-3rd-order; absent where it does not apply (order 2, per-vehicle
  // parameters, leader coupling), with the reason.
  std::optional<StabilityConditions> conditions;
  std::string theorem_reason;
  // Max Re over the circular modes m = 1..N (eq. chareqNoPlug); absent for per-vehicle
  // parameters and leader coupling, with the reason.
  std::optional<double> circular_max_real;
  std::string circular_reason;
  // The poles of this path platoon, counted by the argument principle
  // (DecideFrequencyStability, reliable where the dense eigenvalues are not).
  StabilityVerdict path_verdict;
  // The rightmost pole of this path platoon in O(N) (EstimateRightmostRoot: the argument
  // principle on shifted lines, then Newton's method on det P); the paper's member only.
  std::optional<RightmostRoot> path_rightmost;
  // Topology circular: the poles of this ring (DecideRingStability: the circular modes, or the
  // argument principle for per-vehicle rings); absent on the path.
  std::optional<StabilityVerdict> ring_verdict;
  std::optional<PathSpectrum> path;         // the dense eigenvalues (path_cap, no_path)
  std::optional<std::string> path_skipped;  // why the dense path spectrum was not computed
  std::optional<FlockProbe> flock;
  std::string flock_reason;  // why the requested probe did not run
  // The verdict: on the ring (topology circular) this ring's poles (ring_verdict); on the path
  // the theorem's where it applies (every N, by Assumption flockUnstab also the path), else
  // this path platoon's poles; `stable_basis` says which. Absent when the poles could not be
  // counted (the verdict's reason says why).
  std::optional<bool> stable;
  std::string stable_basis;
  // Delayed members (PlatoonParams::delayed): the count of characteristic roots with Re >= 0 by
  // the argument principle (analysis/delay_stability.h) and the rightmost roots by Chebyshev
  // collocation (analysis/delay_spectrum.h; empty above its size cap, with the reason).
  struct Delayed {
    std::optional<bool> stable;
    std::int64_t unstable_roots = -1;  // -1: undecided (reason)
    std::string reason;
    CollocationRoots rightmost;
  };
  std::optional<Delayed> delayed;
  std::optional<CriticalDelay> critical;  // --critical-delay
  DelayKind critical_kind = DelayKind::kSensing;
};

// Validates the request and runs the analyses in the order of their cost (the theorem, the
// probe's ladder check, the probe, the circular spectrum, the path's poles, the dense path
// spectrum). With `cap_is_error` an N above path_cap (without no_path) throws the cap's
// std::invalid_argument; otherwise the path spectrum is skipped with the reason in
// path_skipped. `stop` ends the probe early and then skips the spectra (the report is
// incomplete). `platoon_of_size` gives the flock probe its family for per-vehicle parameters
// (ProbeFlockStability); empty, the probe of a heterogeneous platoon is reported as not run.
StabilityReport RunStability(const StabilityRequest& request, bool cap_is_error,
                             const Stop& stop = {}, const PlatoonOfSize& platoon_of_size = {});

// stable, stable_basis, stable_every_n (the Theorem; null where it does not apply),
// stable_this_n (the poles of this N), conditions {I, II, III}, margin, critical_friction,
// rho_v_range (null, with theorem_reason, where the theorem does not apply), circular_max_real
// (null with circular_reason), path_stable, path_unstable_poles, path_stability_reason,
// path_rightmost_root ([re, im] or null), path_spectral_abscissa (its real part, or the
// bracket's midpoint), path_spectral_abscissa_bracket [lower, upper], path_rightmost_method
// [, path_rightmost_reason (when null)], path_max_real [, path_skipped] [, ring_stable, ring_unstable_poles, ring_stability_method
// [, ring_stability_reason] (topology circular)] [, flock {n, max_error, growth,
// exponential_rate, power_exponent, horizon (simulated time per N [s]), wall_seconds (the
// probe's cost)}, or flock_reason] [, delay_stable, unstable_roots,
// unstable_roots_method ("argument principle"), rightmost_roots ([re, im] pairs, the 6 with
// the largest real part, or null), rightmost_roots_method ("Chebyshev collocation (M nodes)"
// or null), rightmost_roots_reason (when null) (delayed members)] [, critical_delay,
// crossing_frequency (null with critical_delay_reason), critical_delay_refined and
// critical_delay_bracket [low, high] (with a delay), critical_delay_kind,
// critical_delay_counts {below, above} (--critical-delay)], parameters (ModelJson: the model
// as used).
nlohmann::json ToJson(const StabilityReport& report);

}  // namespace platoon::commands
