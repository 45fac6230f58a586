#pragma once
// A complete simulation request (model, scenario, solver, output) and its named fields.
// The same field names are used by TOML scenario files (io/scenario_file.h) and, with '-' for
// '_', by the CLI.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/common/option_table.h"
#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/model/vehicle_params.h"
#include "platoon/simulation/simulator.h"

namespace platoon {

// e = z_0 - z_i, x, v; g the gap error g_i1 = x_{i-1} - x_i - d - h v_i (followers; the leader's
// column is empty); a the acceleration (order 3).
enum class Quantity { kSpacingError, kPosition, kVelocity, kGap, kAcceleration };
std::string_view QuantityName(Quantity q);  // "e", "x", "v", "g", "a"

struct SimulationSpec {
  // The scalars and per-vehicle lists as given; the vehicles as used are ResolvedModel().
  PlatoonParams model;
  // The last preset applied (model/presets.h), for the record; the model fields hold its values.
  std::string preset = "paper";
  // The --vehicle-params table (read when the option is set) and the --spread/--seed draw,
  // applied by ResolvedModel() once every option is known (so --n may come after the file).
  VehicleVariation variation;
  Scenario scenario;
  // The --leader-file read into the scenario, for the record; empty when none.
  std::string leader_file;
  SolverOptions solver;
  double t_end = 1000.0;  // [s]
  double dt = 1.0;        // sample interval of the output [s]
  // Vehicles written to the output; empty means all of 0..N.
  std::vector<std::int64_t> vehicles;
  std::vector<Quantity> quantities = {Quantity::kSpacingError};
  std::string out;  // CSV path; empty: none (the CLI writes to stdout)
  // The most output rows (sample times) a run may write, so that a mistyped dt cannot fill the
  // disk or the memory; raise it to allow more.
  std::int64_t max_output_rows = 10'000'000;

  // Set by the friction option (command line, Python, scenario file), so that a friction the
  // user gave is told from the model's default, which order 2 ignores.
  bool friction_given = false;

  // Validates ResolvedModel() and the rest.
  void Validate() const;
  // The model as used: ResolveVehicles(model, variation) (platoon/model/vehicle_params.h).
  // Throws std::invalid_argument for a table row beyond N or a bad spread, and as
  // RequireFrictionApplies.
  PlatoonParams ResolvedModel() const;
  // At order 2 (the double integrator, which has no friction term) a nonzero friction that the
  // user gave is refused with the reason instead of being ignored: the friction option, a
  // per-vehicle friction array (option or [vehicles] table), a nonzero cell of a vehicle file's
  // friction column and a friction spread. The model's default friction is not the user's and
  // stays (the library's PlatoonParams keeps every field whatever the order). Throws
  // std::invalid_argument naming the field, the value and the rule.
  void RequireFrictionApplies() const;
  // The chosen vehicles, expanded ("all" becomes 0..N).
  std::vector<std::int64_t> SelectedVehicles() const;
};

enum class FieldGroup { kModel, kScenario, kSolver, kOutput };
std::string_view FieldGroupName(FieldGroup group);  // "Model", "Scenario", "Solver", "Output"

struct FieldInfo {
  std::string_view name;  // snake_case key
  FieldGroup group;
  std::string_view help;  // meaning, unit and syntax
  // A list whose CLI option may be given several times, each adding items (AddField).
  bool repeated = false;
  // An on/off switch: the CLI's --name alone, text "true" or "false" (TOML booleans).
  bool flag = false;
  // One integer or one number (n, seed, t_end, ...): its option is OptionInfo::single, so a
  // list is refused where a caller could pass one (Python's n=[5] is not 5). kText: anything
  // else, per-vehicle lists included.
  ValueType type = ValueType::kText;
};

// Every settable field, in the order --help lists them.
const std::vector<FieldInfo>& SimulationFields();

// Sets the field `key` ('-' and '_' are the same) from its text form:
// numbers as written, lists comma separated, profile as "t:v,t:v,...", vehicles as "all" or
// a list. friction, gx, gv, rho_x and rho_v take one number (every vehicle; clears the
// per-vehicle values) or a comma list of one number per follower 1..N
// (PlatoonParams::per_vehicle). Throws std::invalid_argument naming the field, the text and the
// rule.
// disturbance takes a ';'-separated list of KIND:J:A:T0[:P] (model/disturbance.h; "" or
// "none": no disturbance).
void SetField(SimulationSpec& spec, std::string_view key, std::string_view text);

// For a repeated field (FieldInfo::repeated: disturbance) adds the items of `text` to the
// field's list; for any other field the same as SetField.
void AddField(SimulationSpec& spec, std::string_view key, std::string_view text);

// The current value of `key` as SetField would accept it.
std::string GetField(const SimulationSpec& spec, std::string_view key);

// `key` with '-' for '_': the spelling of the field names.
std::string NormalizeKey(std::string_view key);

// The field `key` names ('-' and '_' are the same), for readers of other forms of the fields
// (TOML scenario files: io/scenario_file.h); an unknown key throws std::invalid_argument
// "<context>unknown key "<key>": the known keys are preset, n, ...".
const FieldInfo& FindFieldInfo(std::string_view key, std::string_view context = "");

}  // namespace platoon
