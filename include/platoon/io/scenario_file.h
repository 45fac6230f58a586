#pragma once
// TOML scenario files: the field registry's keys (simulation/simulation_spec.h) read from a file.

#include <string>
#include <string_view>

#include "platoon/simulation/simulation_spec.h"

namespace platoon {

// Reads a TOML scenario file of top-level `key = value` pairs with the field names of
// SimulationFields() (`profile = [[t, v], ...]`, `vehicles = "all"` or `[i, ...]`,
// `quantities = ["e", ...]`), an optional `[vehicles]` table of per-vehicle arrays
// (`gx = [6.0, 6.2, ...]`, one value per follower; keys friction, gx, gv, rho_x, rho_v, tau) and
// `[[disturbance]]` tables (kind, vehicle, amplitude, t0, and duration for a pulse or omega for a
// sine). A relative `vehicle_params` path is relative to the scenario file's folder.
// Unknown keys, wrong types and an unreadable file throw std::invalid_argument.
void LoadSpecFile(SimulationSpec& spec, const std::string& path);
// The same for the file's text; `path` names it in messages and anchors a relative
// `vehicle_params`.
void LoadSpecText(SimulationSpec& spec, std::string_view text, const std::string& path);

}  // namespace platoon
