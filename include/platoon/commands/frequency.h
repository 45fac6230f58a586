#pragma once
// `frequency`: transfer functions of the platoon (Bode data), their H-infinity norms, local
// string stability, and the growth of the norm with N (analysis/frequency.h), with the CSV
// table and the --json report.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "platoon/analysis/family_frequency.h"
#include "platoon/analysis/frequency.h"
#include "platoon/analysis/minimum_headway.h"
#include "platoon/commands/options.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

struct FrequencyRequest {
  SimulationSpec spec;              // the model fields
  std::string input = "leader";     // FrequencyInput::Parse
  std::string output = "position";  // ParseFrequencyOutput, or gamma (the model family's route)
  std::string vehicles;             // a list, or "all"; empty: N
  std::string omega;                // LO:HI:COUNT [rad/s], log-spaced, or a comma list; empty: automatic
  std::string omega_file;           // a CSV column "omega" of frequencies [rad/s]
  std::string out;                  // CSV of the Bode data (with n_list: of the norms)
  std::string plot;                 // Bode plot, FILE.png or FILE.svg
  std::string n_list;               // sizes N: the growth of the norm
  std::string stability = "auto";   // auto, argument or dense
  int threads = 0;                  // of the norm search (0: all cores)
  bool min_headway = false;         // the minimum string-stable headway instead (model family)
  double headway_cap = 10.0;        // the largest h the search tries [s]
};

const CommandHelp& FrequencyHelp();
const OptionTable<FrequencyRequest>& FrequencyOptionsTable();

// The Bode data on the grid: one row per frequency, one column per vehicle (row-major).
struct BodeTable {
  std::vector<std::int64_t> vehicles;
  std::vector<double> omega;    // [rad/s]
  std::vector<double> mag;      // |G_i(j omega)| (inf beyond the double range)
  // arg G_i(j omega) [deg]: in (-180, 180], or, for a delayed member of the model family (whose
  // phase falls without bound), continuous along the grid from omega -> 0 (frequency_family.cc).
  std::vector<double> phase;
  std::vector<double> log_mag;  // ln |G_i(j omega)|, finite beyond the double range
};

struct FrequencyRun {
  PlatoonParams params;
  FrequencyInput input;
  FrequencyOutput output = FrequencyOutput::kPosition;
  bool growth_mode = false;  // n_list given
  HinfResult norms;          // single N
  BodeTable bode;            // single N, when asked (Python, out or plot)
  HinfGrowth growth;         // n_list
  bool stopped = false;      // `stop` ended the run; nothing was written
  // The model family's route: a member other than the paper's (PlatoonParams::paper_member()
  // false), or output gamma for any member. One N: its stability, ||T_{0,N}||_inf and string
  // stability (analysis/family_frequency.h), and the Bode table of T_i (output position) or
  // Gamma_i (output gamma); with n_list, `growth` of ||T_{0,N}||_inf (family_growth set).
  std::optional<FamilyFrequency> family;
  bool family_growth = false;
  bool gamma = false;  // output gamma: the Bode table holds Gamma_i = Z_i / Z_{i-1}
  // min_headway: the search of analysis/minimum_headway.h (nothing else is computed).
  std::optional<MinimumHeadway> headway;
};

// Draws the Bode plot of a run to request.plot (the CLI and the Python module run gnuplot).
using DrawBode =
    std::function<void(const std::string& path, const std::string& title, const BodeTable& table)>;

// Validates the whole request before any work (a bad value throws std::invalid_argument naming
// the field; the output files are opened first, so a bad path fails before the computation),
// computes the norms (or the growth with n_list), the Bode table when `bode`, request.out or
// request.plot asks for it, and writes request.out (atomically) and request.plot (through
// `draw`) when set. `stop` is polled between sizes and between rows of the Bode table.
FrequencyRun RunFrequency(const FrequencyRequest& request, bool bode, const DrawBode& draw,
                          const Stop& stop = {});

// ".png" or ".svg", else throws naming "plot".
std::string PlotExtension(const std::string& path);

// The title of the Bode plot: input, output and N.
std::string BodeTitle(const FrequencyRun& run);

// The CSV of the Bode data: omega, then mag_<i>, phase_<i> [deg] per vehicle.
void WriteBodeCsv(std::ostream& os, const BodeTable& table);

// The --json of the model family's route: n, model, input, output, stable, stability_method,
// unstable_poles, max_real, hinf_norm (of T_{0,N}, leader to the last position), peak_frequency,
// string_stable, string_stability {identical_predecessor_following, worst_vehicle, worst_value,
// worst_frequency, per_vehicle}, reason, grid, out, plot; with n_list {points, growth}.
// The --json: n, input, output, stable, stability_method, unstable_poles, hinf_norm,
// peak_frequency (last listed vehicle), per_vehicle, local_string_stable (output gap), reason
// (when no norm), omega_min, omega_max, points, out, plot; with n_list {points, growth}.
nlohmann::json ToJson(const FrequencyRequest& request, const FrequencyRun& run);

}  // namespace platoon::commands
