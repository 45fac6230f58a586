#pragma once
// `transient`: predicted versus measured transient of the leader step for one N or a list, the
// table of Fig. relative_erros_comp and the --json report.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "platoon/analysis/transient.h"
#include "platoon/commands/options.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

struct TransientRequest {
  SimulationSpec spec;       // the model fields and the integrator
  TransientOptions options;  // amplitudes, error_rtol, horizon and the tolerances
  std::string n_list;        // N values (a list or start:stop:count); empty: spec.model.n
  std::string out;           // CSV table, one row per N; empty: none
};

const CommandHelp& TransientHelp();
const OptionTable<TransientRequest>& TransientOptionsTable();

struct TransientPoint {
  std::int64_t n = 0;
  TransientReport report;
  PlatoonParams params;  // the model as used (vehicles resolved for this N)
};

struct TransientRun {
  std::vector<TransientPoint> points;  // in the order of the sizes
  bool stopped = false;                // `stop` ended the run; points holds the finished ones
};

// Called before each N starts (with the number of sizes) and after it is done.
struct TransientCallbacks {
  std::function<void(std::int64_t n, std::size_t sizes)> start;
  std::function<void(const TransientPoint& point)> done;
};

// Validates the request, analyzes the transient for every N (AnalyzeTransient) and writes the
// table to request.out when set and every N is done (the file is opened first, so a bad path
// fails before any simulation).
TransientRun RunTransient(const TransientRequest& request, const Stop& stop = {},
                          const TransientCallbacks& callbacks = {});

// The --json of one N: ToJson(TransientReport) with "n".
nlohmann::json ToJson(const TransientPoint& point);
// The --json: one object for a single N without n_list, else an array of them; each with
// "parameters", the model as used (ModelJson; with out set and N > 1000 per-vehicle values go
// to "<out>.vehicles.csv", or "<out>.n<N>.vehicles.csv" with n_list).
nlohmann::json ToJson(const TransientRequest& request, const TransientRun& run);

// The CSV table: header and one row per N (empty cells where a value does not exist).
std::string TransientTableHeader();
std::string TransientTableRow(const TransientPoint& point);

}  // namespace platoon::commands
