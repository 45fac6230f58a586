#pragma once
// One function per endpoint of the JSON API (explorer/api.h): each builds its command's request
// from the parameters, checks the compute budget, runs the library call and returns the
// command's --json document with the arrays the page plots. Bad input throws
// std::invalid_argument with the CLI's message.

#include <nlohmann/json.hpp>

#include "platoon/explorer/api.h"

namespace platoon::explorer {

// RunStability (no cap error: a skipped dense spectrum is reported, as with --json).
nlohmann::json StabilityEndpoint(const Parameters& parameters, const Limits& limits,
                                 const commands::Stop& stop);
// RunWaves: c+, c- (eq. velc).
nlohmann::json WavesEndpoint(const Parameters& parameters, const Limits& limits);
// RunSimulation with the samples in memory: the --json summary, "t", "vehicles" and per
// quantity a row-major table "values": {"e": [t0 v0, t0 v1, ...]}.
nlohmann::json SimulateEndpoint(const Parameters& parameters, const Limits& limits,
                                const commands::Stop& stop);
// RunTransient: predicted against measured T, A_k and E.
nlohmann::json TransientEndpoint(const Parameters& parameters, const Limits& limits,
                                 const commands::Stop& stop);
// RunFrequency with the Bode table: the --json plus "vehicles", "omega", "mag", "phase"
// (row-major, one row per frequency) for one N.
nlohmann::json FrequencyEndpoint(const Parameters& parameters, const Limits& limits,
                                 const commands::Stop& stop);
// The stability map: RunStability (without the dense path spectrum) at every point of the grid
// rho_x_grid x rho_v_grid ("LO:HI:COUNT", defaults 0:1:21 each), the other options as for
// stability. {"rho_x": [...], "rho_v": [...], "stable": [[row of rho_v[0]], ...] (the verdict:
// true, false or null, undecided), "stable_this_n" and "stable_every_n" (the --json fields of
// the same names, by point), "basis": the verdict's basis at the first point}.
nlohmann::json MapEndpoint(const Parameters& parameters, const Limits& limits,
                           const commands::Stop& stop);
// Every endpoint's options: {endpoint: [{name, group, help, default, kind}]}, the files refused.
nlohmann::json OptionsEndpoint();

}  // namespace platoon::explorer
