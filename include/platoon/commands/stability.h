#pragma once
// `stability`: Theorem stability-3rd-order, the circular and path spectra and, optionally, the
// numerical flock-stability probe, with the --json report.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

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
};

const CommandHelp& StabilityHelp();
const OptionTable<StabilityRequest>& StabilityOptions();

struct StabilityReport {
  PlatoonParams params;
  StabilityConditions conditions;
  double circular_max_real = 0.0;
  std::optional<PathSpectrum> path;
  std::optional<std::string> path_skipped;  // why the path spectrum was not computed
  std::optional<FlockProbe> flock;
};

// Validates the request and runs the analyses in the order of their cost (the theorem, the
// probe's ladder check, the probe, the circular spectrum, the dense path spectrum). With
// `cap_is_error` an N above path_cap (without no_path) throws the cap's std::invalid_argument;
// otherwise the path spectrum is skipped with the reason in path_skipped. `stop` ends the
// probe early and then skips the spectra (the report is incomplete).
StabilityReport RunStability(const StabilityRequest& request, bool cap_is_error,
                             const Stop& stop = {});

// stable, conditions {I, II, III}, margin, critical_friction, rho_v_range, circular_max_real,
// path_max_real [, path_skipped] [, flock {n, max_error, growth, exponential_rate,
// power_exponent}].
nlohmann::json ToJson(const StabilityReport& report);

}  // namespace platoon::commands
