#pragma once
// `waves`: the signal velocities (eq. velc) and the phase velocity and damping of every mode of
// the circular system (eq. wvgen), as in Fig. sigVel, with the mode table and the --json report.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/commands/options.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

struct WavesRequest {
  SimulationSpec spec;  // the model fields
  std::string out;      // CSV of the modes; empty: none
};

const CommandHelp& WavesHelp();
const OptionTable<WavesRequest>& WavesOptions();

struct WavesReport {
  PlatoonParams params;
  // eq. velc where SignalVelocitiesApply(); otherwise absent with the reason.
  std::optional<WaveSpeeds> speeds;
  std::string speeds_reason;
  std::int64_t modes = 0;  // N + 1
  int roots = 3;           // roots per mode: the order
  // CircularSpectrum(params): computed when asked or when the table is written.
  std::vector<CircularMode> spectrum;
};

// Validates the request (the circular spectrum must apply), computes the signal velocities
// and, with `spectrum` or request.out, every mode; writes request.out (atomically) when set.
WavesReport RunWaves(const WavesRequest& request, bool spectrum);

// One CSV row per mode: m, phi, then per root velocity_k = -Im(nu)/phi [vehicles/s] and
// damping_k = Re(nu) [1/s] (eq. wvgen); at phi = 0 the velocity cell is empty.
void WriteModesCsv(std::ostream& os, const std::vector<CircularMode>& modes, int roots);

// c_plus, c_minus (null with c_reason where eq. velc does not apply), n, modes, out.
nlohmann::json ToJson(const WavesRequest& request, const WavesReport& report);

}  // namespace platoon::commands
