#include "platoon/simulation/simulation_spec.h"

#include "platoon/model/presets.h"
#include "platoon/simulation/rational_integrator.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>

#include "platoon/common/input_file.h"
#include "platoon/common/sample_csv.h"
#include "platoon/common/validation.h"
#include "platoon/simulation/delay_integrator.h"
#include "platoon/simulation/run_limits.h"

namespace platoon {
namespace {

std::string Quoted(std::string_view text) { return fmt::format("\"{}\"", text); }

std::string Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

std::vector<std::string> SplitList(std::string_view text, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto pos = text.find(sep, start);
    parts.push_back(Trim(text.substr(start, pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return parts;
}

std::int64_t ParseInteger(std::string_view field, std::string_view text) {
  const std::string s = Trim(text);
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) {
    ThrowInvalid(field, Quoted(text), "must be an integer");
  }
  return value;
}

Quantity ParseQuantity(std::string_view field, std::string_view text) {
  if (text == "e") return Quantity::kSpacingError;
  if (text == "x") return Quantity::kPosition;
  if (text == "v") return Quantity::kVelocity;
  if (text == "g") return Quantity::kGap;
  if (text == "a") return Quantity::kAcceleration;
  ThrowInvalid(field, Quoted(text), "must be a comma-separated list of e, x, v, g, a");
}

// "gx=0.1,friction=0.2": each parameter at most once, each s in [0, 1); empty: no spread.
VehicleSpread ParseSpread(std::string_view text) {
  VehicleSpread spread;
  const std::string trimmed = Trim(text);
  if (trimmed.empty() || trimmed == "none") return spread;
  std::vector<VehicleParam> seen;
  for (const std::string& item : SplitList(trimmed, ',')) {
    const auto eq = item.find('=');
    VehicleParam p{};
    if (eq == std::string::npos || !FindVehicleParam(Trim(item.substr(0, eq)), p)) {
      ThrowInvalid("spread", Quoted(item),
                   "each item must be NAME=S with NAME one of friction, gx, gv, rho_x, rho_v");
    }
    if (std::find(seen.begin(), seen.end(), p) != seen.end()) {
      ThrowInvalid("spread", Quoted(item), "names a parameter twice");
    }
    seen.push_back(p);
    spread[p] = ParseNumber("spread", Trim(item.substr(eq + 1)));
  }
  spread.Validate();
  return spread;
}

// set_vehicle items, "I:name=value[,name=value...]": each is one row of the variation's table,
// after the rows of the --vehicle-params file (the vehicle_params field keeps them there), so
// that its cells win over the file's and a later item's over an earlier one's
// (ResolveVehicles lays the rows over the nominal values in order). Their rows have line 0
// (kSetVehicleLine); a file's rows have line >= 2.
constexpr std::int64_t kSetVehicleLine = 0;
constexpr std::string_view kSetVehicleSyntax = "must be I:name=value[,name=value...]";

// The items of a set_vehicle text: ';' separates items, and so does ',' before "I:" (a TOML
// array arrives as a comma list), so "3:gx=8,tau=0.2;7:rho_v=0.3" and "3:gx=8,tau=0.2,7:rho_v=0.3"
// are the same two items. "" and "none" are no item.
std::vector<std::string> SplitSetVehicle(std::string_view text) {
  std::vector<std::string> items;
  const std::string trimmed = Trim(text);
  if (trimmed.empty() || trimmed == "none") return items;
  for (const std::string& group : SplitList(trimmed, ';')) {
    bool first = true;
    for (const std::string& piece : SplitList(group, ',')) {
      const auto colon = piece.find(':');
      const auto eq = piece.find('=');
      const bool starts = colon != std::string::npos && (eq == std::string::npos || colon < eq);
      if (first || starts) {
        items.push_back(piece);
      } else {
        items.back() += "," + piece;
      }
      first = false;
    }
  }
  return items;
}

// One set_vehicle item as a table row (its cells in the table's columns, which it extends).
void AddSetVehicle(VehicleTable& table, const std::string& item) {
  const auto bad = [&](std::string_view rule) { ThrowInvalid("set_vehicle", Quoted(item), rule); };
  const auto colon = item.find(':');
  if (colon == std::string::npos) bad(kSetVehicleSyntax);
  const std::string vehicle_text = Trim(std::string_view(item).substr(0, colon));
  std::int64_t vehicle = 0;
  const auto [end, ec] =
      std::from_chars(vehicle_text.data(), vehicle_text.data() + vehicle_text.size(), vehicle);
  if (vehicle_text.empty() || ec != std::errc() ||
      end != vehicle_text.data() + vehicle_text.size() || vehicle < 1) {
    bad("the vehicle I must be an integer >= 1");
  }
  const std::string cells = Trim(std::string_view(item).substr(colon + 1));
  if (cells.empty()) bad(kSetVehicleSyntax);
  VehicleTable::Row row;
  row.vehicle = vehicle;
  row.line = kSetVehicleLine;
  row.values.assign(table.columns.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<VehicleParam> seen;
  for (const std::string& cell : SplitList(cells, ',')) {
    const auto eq = cell.find('=');
    if (eq == std::string::npos) bad(kSetVehicleSyntax);
    const std::string name = Trim(std::string_view(cell).substr(0, eq));
    VehicleParam p{};
    if (!FindVehicleParam(name, p)) {
      bad(
          fmt::format("unknown parameter \"{}\": the names are friction, gx, gv, rho_x, rho_v, "
                      "tau",
                      name));
    }
    if (std::find(seen.begin(), seen.end(), p) != seen.end()) {
      bad(fmt::format("names {} twice", VehicleParamName(p)));
    }
    seen.push_back(p);
    const std::string value_text = Trim(std::string_view(cell).substr(eq + 1));
    double value = 0.0;
    const auto [vend, vec] =
        std::from_chars(value_text.data(), value_text.data() + value_text.size(), value);
    if (value_text.empty() || vec != std::errc() || vend != value_text.data() + value_text.size() ||
        !std::isfinite(value)) {
      bad(fmt::format("the value of {} must be a finite number", VehicleParamName(p)));
    }
    if ((p == VehicleParam::kRhoX || p == VehicleParam::kRhoV) && (value < 0.0 || value > 1.0)) {
      bad(fmt::format("{} must be in [0, 1]", VehicleParamName(p)));
    }
    if (p == VehicleParam::kTau && !(value > 0.0)) bad("tau must be > 0");
    if ((p == VehicleParam::kSensingDelay || p == VehicleParam::kCommDelay ||
         p == VehicleParam::kActuationDelay) &&
        !(value >= 0.0 && value <= PlatoonParams::kMaxDelay)) {
      bad(fmt::format("{} must be in [0, {}] s", VehicleParamName(p), PlatoonParams::kMaxDelay));
    }
    const auto column = std::find(table.columns.begin(), table.columns.end(), p);
    std::size_t c = static_cast<std::size_t>(column - table.columns.begin());
    if (column == table.columns.end()) {
      table.columns.push_back(p);
      for (VehicleTable::Row& other : table.rows) {
        other.values.push_back(std::numeric_limits<double>::quiet_NaN());
      }
      row.values.push_back(std::numeric_limits<double>::quiet_NaN());
      c = table.columns.size() - 1;
    }
    row.values[c] = value;
  }
  table.rows.push_back(std::move(row));
}

// The set_vehicle rows of `table` as items (the cells given, in the table's column order).
std::vector<std::string> SetVehicleItems(const VehicleTable& table) {
  std::vector<std::string> items;
  for (const VehicleTable::Row& row : table.rows) {
    if (row.line != kSetVehicleLine) continue;
    std::vector<std::string> cells;
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      if (std::isnan(row.values[c])) continue;
      cells.push_back(
          fmt::format("{}={}", VehicleParamName(table.columns[c]), FormatNumber(row.values[c])));
    }
    items.push_back(fmt::format("{}:{}", row.vehicle, fmt::join(cells, ",")));
  }
  return items;
}

// `table` without its set_vehicle rows; without a file, also without the columns only they used.
VehicleTable WithoutSetVehicle(const VehicleTable& table) {
  VehicleTable out;
  out.source = table.source;
  std::vector<bool> used(table.columns.size(), !table.source.empty());
  for (const VehicleTable::Row& row : table.rows) {
    if (row.line == kSetVehicleLine) continue;
    for (std::size_t c = 0; c < used.size(); ++c) used[c] = used[c] || !std::isnan(row.values[c]);
  }
  for (std::size_t c = 0; c < used.size(); ++c) {
    if (used[c]) out.columns.push_back(table.columns[c]);
  }
  for (const VehicleTable::Row& row : table.rows) {
    if (row.line == kSetVehicleLine) continue;
    VehicleTable::Row kept{row.vehicle, {}, row.line};
    for (std::size_t c = 0; c < used.size(); ++c) {
      if (used[c]) kept.values.push_back(row.values[c]);
    }
    out.rows.push_back(std::move(kept));
  }
  return out;
}

std::string FormatSpread(const VehicleSpread& spread) {
  std::vector<std::string> items;
  for (VehicleParam p : kVehicleParams) {
    if (spread[p] != 0.0) {
      items.push_back(fmt::format("{}={}", VehicleParamName(p), FormatNumber(spread[p])));
    }
  }
  return fmt::format("{}", fmt::join(items, ","));
}

struct Field {
  FieldInfo info;
  std::function<void(SimulationSpec&, std::string_view)> set;
  std::function<std::string(const SimulationSpec&)> get;
  // Repeated fields: adds the items of the text (set replaces the list).
  std::function<void(SimulationSpec&, std::string_view)> add = {};
};

// ';'-separated KIND:J:A:T0[:P] items; "" and "none" are the empty list.
std::vector<Disturbance> ParseDisturbanceList(std::string_view text) {
  std::vector<Disturbance> out;
  const std::string trimmed = Trim(text);
  if (trimmed.empty() || trimmed == "none") return out;
  for (const std::string& item : SplitList(trimmed, ';')) {
    out.push_back(ParseDisturbance("disturbance", item));
  }
  return out;
}

template <typename Member>
Field RealField(std::string_view name, FieldGroup group, std::string_view help, Member member) {
  return {{name, group, help, false, false, ValueType::kReal},
          [name, member](SimulationSpec& s, std::string_view text) {
            std::invoke(member, s) = ParseNumber(name, text);
          },
          [member](const SimulationSpec& s) {
            return FormatNumber(std::invoke(member, const_cast<SimulationSpec&>(s)));
          }};
}

// A model parameter that is either one value for every vehicle or, given as a comma list,
// one value per follower 1..N (PlatoonParams::per_vehicle). A single value clears the list.
Field VehicleField(std::string_view name, std::string_view help, double PlatoonParams::*scalar,
                   std::vector<double> VehicleArrays::*array) {
  return {{name, FieldGroup::kModel, help},
          [name, scalar, array](SimulationSpec& s, std::string_view text) {
            std::vector<double>& values = s.model.per_vehicle.*array;
            if (text.find(',') == std::string_view::npos) {
              s.model.*scalar = ParseNumber(name, text);
              values.clear();
              return;
            }
            std::vector<double> parsed;
            for (const std::string& item : SplitList(text, ',')) {
              parsed.push_back(ParseNumber(name, item));
            }
            values = std::move(parsed);
          },
          [scalar, array](const SimulationSpec& s) {
            const std::vector<double>& values = s.model.per_vehicle.*array;
            if (values.empty()) return FormatNumber(s.model.*scalar);
            std::vector<std::string> items;
            for (double v : values) items.push_back(FormatNumber(v));
            return fmt::format("{}", fmt::join(items, ","));
          }};
}

template <typename Member>
Field IntegerField(std::string_view name, FieldGroup group, std::string_view help, Member member) {
  return {{name, group, help, false, false, ValueType::kInteger},
          [name, member](SimulationSpec& s, std::string_view text) {
            using T = std::remove_reference_t<decltype(std::invoke(member, s))>;
            const std::int64_t value = ParseInteger(name, text);
            // Range-checked before the narrowing, so that 4294967299 is not read as 3.
            if (value < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                value > static_cast<std::int64_t>(std::numeric_limits<T>::max())) {
              ThrowInvalid(name, Trim(text), "is out of range");
            }
            std::invoke(member, s) = static_cast<T>(value);
          },
          [member](const SimulationSpec& s) {
            return fmt::format("{}", std::invoke(member, const_cast<SimulationSpec&>(s)));
          }};
}

const std::vector<Field>& Fields() {
  using G = FieldGroup;
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    // First, so that every option given with it (applied in this order) overrides it.
    f.push_back({{"preset", G::kModel,
                  "a named platoon that sets the model options (model/presets.h): paper (the "
                  "paper's, Section 8), acc (lag plant, predecessor following, h = 1.5 s: string "
                  "unstable) or ploeg-cacc (Ploeg et al. 2011: lag, feedforward, h = 0.5 s); "
                  "options given with it override it"},
                 [](SimulationSpec& s, std::string_view text) {
                   const std::string name = Trim(text);
                   ApplyPreset(ParsePreset("preset", name), s.model);
                   s.preset = name;
                 },
                 [](const SimulationSpec& s) { return s.preset; }});
    f.push_back(IntegerField(
        "n", G::kModel, "number of followers N (vehicles 1..N), >= 1",
        [](SimulationSpec & s) -> auto& { return s.model.n; }));
    f.push_back(VehicleField(
        "friction",
        "viscous friction a [1/s] (order 3; refused at order 2 unless 0); a comma list: one value "
        "per follower 1..N",
        &PlatoonParams::friction, &VehicleArrays::friction));
    f.back().set = [set = f.back().set](SimulationSpec& s, std::string_view text) {
      set(s, text);
      s.friction_given = true;
    };
    f.push_back(VehicleField("gx",
                             "position gain g_x [1/s^3]; a comma list: one value per follower 1..N",
                             &PlatoonParams::gx, &VehicleArrays::gx));
    f.push_back(VehicleField("gv",
                             "velocity gain g_v [1/s^2]; a comma list: one value per follower 1..N",
                             &PlatoonParams::gv, &VehicleArrays::gv));
    f.push_back(VehicleField(
        "rho_x", "position asymmetry rho_x in [0, 1]; a comma list: one value per follower 1..N",
        &PlatoonParams::rho_x, &VehicleArrays::rho_x));
    f.push_back(VehicleField(
        "rho_v", "velocity asymmetry rho_v in [0, 1]; a comma list: one value per follower 1..N",
        &PlatoonParams::rho_v, &VehicleArrays::rho_v));
    f.push_back({{"vehicle_params", G::kModel,
                  "CSV of per-vehicle values: header vehicle, then any of friction,gx,gv,rho_x,"
                  "rho_v,tau,sensing_delay,comm_delay,actuation_delay; one row per listed "
                  "follower 1..N; others take the options above"},
                 [](SimulationSpec& s, std::string_view text) {
                   // ReadVehicleTable (io/vehicle_table_file.h) from its parts below io: the
                   // file's plain read (common) and the CSV parse (model).
                   const std::string path = Trim(text);
                   const std::vector<std::string> items = SetVehicleItems(s.variation.table);
                   s.variation.table =
                       path.empty()
                           ? VehicleTable{}
                           : ParseVehicleTable(path, ReadRegularFile("vehicle_params", path));
                   // The set_vehicle items stay after the file's rows, whatever the order.
                   for (const std::string& item : items) AddSetVehicle(s.variation.table, item);
                 },
                 [](const SimulationSpec& s) { return s.variation.table.source; }});
    f.push_back({{"set_vehicle", G::kModel,
                  "per-vehicle values of one follower, I:name=value[,name=value...] with name "
                  "one of friction, gx, gv, rho_x, rho_v, tau, sensing_delay, comm_delay, actuation_delay "
                  "(e.g. 3:gx=8,tau=0.2); repeat the "
                  "option (or separate with ';') for several; laid over --vehicle-params, later "
                  "items win; the spread is drawn around the result",
                  true},
                 [](SimulationSpec& s, std::string_view text) {
                   VehicleTable table = WithoutSetVehicle(s.variation.table);
                   for (const std::string& item : SplitSetVehicle(text)) AddSetVehicle(table, item);
                   s.variation.table = std::move(table);
                 },
                 [](const SimulationSpec& s) {
                   return fmt::format("{}", fmt::join(SetVehicleItems(s.variation.table), ";"));
                 },
                 [](SimulationSpec& s, std::string_view text) {
                   for (const std::string& item : SplitSetVehicle(text)) {
                     AddSetVehicle(s.variation.table, item);
                   }
                 }});
    f.push_back(
        {{"spread", G::kModel,
          "relative uniform spread per follower, e.g. gx=0.1,gv=0.1: each listed "
          "parameter drawn in nominal x [1 - s, 1 + s] (rho clipped to [0, 1]), "
          "s in [0, 1)"},
         [](SimulationSpec& s, std::string_view text) { s.variation.spread = ParseSpread(text); },
         [](const SimulationSpec& s) { return FormatSpread(s.variation.spread); }});
    f.push_back(
        {{"seed", G::kModel, "seed of the spread draw (SplitMix64), an integer in [0, 2^64 - 1]",
          false, false, ValueType::kInteger},
         [](SimulationSpec& s, std::string_view text) {
           // SplitMix64 takes every 64-bit seed: read as an unsigned integer, so that
           // 2^63 and above are taken as written.
           const std::string t = Trim(text);
           if (!t.empty() && t.front() == '-') {
             ThrowInvalid("seed", t, "must be >= 0");
           }
           std::uint64_t seed = 0;
           const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), seed);
           if (ec == std::errc::result_out_of_range) {
             ThrowInvalid("seed", Quoted(text), "must be at most 2^64 - 1");
           }
           if (t.empty() || ec != std::errc() || ptr != t.data() + t.size()) {
             ThrowInvalid("seed", Quoted(text), "must be an integer");
           }
           s.variation.seed = seed;
         },
         [](const SimulationSpec& s) { return fmt::format("{}", s.variation.seed); }});
    f.push_back(RealField(
        "leader_coupling", G::kModel,
        "leader coupling W >= 0 (path only): each follower also measures its error to the "
        "leader, W (z_0 - z_i), with its gains gx_i, gv_i; 0: nearest neighbours only",
        [](SimulationSpec & s) -> auto& { return s.model.leader_coupling; }));
    f.push_back(
        {{"topology", G::kModel, "path (regular boundary) or circular (ring)"},
         [](SimulationSpec& s, std::string_view t) {
           s.model.topology = ParseTopology("topology", Trim(t));
         },
         [](const SimulationSpec& s) { return std::string(TopologyName(s.model.topology)); }});
    f.push_back(IntegerField(
        "order", G::kModel, "3: friction + integral controller; 2: double integrator",
        [](SimulationSpec & s) -> auto& { return s.model.order; }));
    f.push_back({{"plant", G::kModel,
                  "the vehicle (model/family.h): paper (x'' = -a v + c, c' = U) or lag "
                  "(x'' = al, tau al' = -al + U)"},
                 [](SimulationSpec& s, std::string_view t) {
                   s.model.plant = ParsePlant("plant", Trim(t));
                 },
                 [](const SimulationSpec& s) { return std::string(PlantName(s.model.plant)); }});
    f.push_back(VehicleField(
        "tau", "actuator time constant tau [s] of the lag plant, > 0; a comma list: one value per "
        "follower 1..N", &PlatoonParams::tau, &VehicleArrays::tau));
    f.push_back(VehicleField(
        "sensing_delay",
        "sensing delay theta_s [s] in [0, 1e4]: follower i takes every other vehicle's (and the "
        "leader's) quantities at t - theta_s, its own at t; a comma list: one value per "
        "follower 1..N",
        &PlatoonParams::sensing_delay, &VehicleArrays::sensing_delay));
    f.push_back(VehicleField(
        "comm_delay",
        "communication delay theta_c [s] in [0, 1e4] of the feedforward signal, h U_i' = -U_i + "
        "fb_i + F_{i-1}(t - theta_c) (feedforward only); a comma list: one value per follower",
        &PlatoonParams::comm_delay, &VehicleArrays::comm_delay));
    f.push_back(VehicleField(
        "actuation_delay",
        "actuation delay phi [s] in [0, 1e4]: the plant receives U_i(t - phi) (order 3); a comma "
        "list: one value per follower",
        &PlatoonParams::actuation_delay, &VehicleArrays::actuation_delay));
    f.push_back(RealField(
        "headway", G::kModel,
        "time headway h [s] >= 0: desired gap d + h v_i (constant time-headway spacing)",
        [](SimulationSpec & s) -> auto& { return s.model.headway; }));
    f.push_back(IntegerField(
        "look_ahead", G::kModel, "predecessors r each follower measures, 1..3",
        [](SimulationSpec & s) -> auto& { return s.model.look_ahead; }));
    f.push_back({{"look_ahead_weights", G::kModel,
                  "weights w_1..w_r >= 0 of the predecessors' gaps, a comma list of r values; "
                  "empty: all 1"},
                 [](SimulationSpec& s, std::string_view text) {
                   std::vector<double> w;
                   const std::string trimmed = Trim(text);
                   if (!trimmed.empty()) {
                     for (const std::string& item : SplitList(trimmed, ',')) {
                       w.push_back(ParseNumber("look_ahead_weights", item));
                     }
                   }
                   s.model.look_ahead_weights = std::move(w);
                 },
                 [](const SimulationSpec& s) {
                   std::vector<std::string> items;
                   for (double w : s.model.look_ahead_weights) items.push_back(FormatNumber(w));
                   return fmt::format("{}", fmt::join(items, ","));
                 }});
    f.push_back({{"feedforward", G::kModel,
                  "Ploeg's cooperative feedforward (CACC): h U_i' = -U_i + fb_i + U_{i-1}; "
                  "needs plant lag and headway > 0",
                  false, true},
                 [](SimulationSpec& s, std::string_view t) {
                   const std::string text = Trim(t);
                   if (text != "true" && text != "false") {
                     ThrowInvalid("feedforward", Quoted(text), "must be true or false");
                   }
                   s.model.feedforward = text == "true";
                 },
                 [](const SimulationSpec& s) {
                   return std::string(s.model.feedforward ? "true" : "false");
                 }});
    f.push_back(
        {{"scenario", G::kScenario, "leader-step, initial, profile or positions"},
         [](SimulationSpec& s, std::string_view t) {
           s.scenario.kind = ParseScenario("scenario", Trim(t));
         },
         [](const SimulationSpec& s) { return std::string(ScenarioName(s.scenario.kind)); }});
    f.push_back(RealField(
        "leader_velocity", G::kScenario, "leader-step: leader velocity after t = 0 [m/s]",
        [](SimulationSpec & s) -> auto& { return s.scenario.leader_velocity; }));
    f.push_back(IntegerField(
        "vehicle", G::kScenario, "initial: index k of the displaced vehicle, 0..N",
        [](SimulationSpec & s) -> auto& { return s.scenario.vehicle; }));
    f.push_back(RealField(
        "delta", G::kScenario, "initial: displacement of vehicle k [m]",
        [](SimulationSpec & s) -> auto& { return s.scenario.delta; }));
    f.push_back({{"profile", G::kScenario,
                  "profile: leader velocity points t:v,t:v,... [s]:[m/s], piecewise linear "
                  "(Python: also leader_velocity=(t, v), which sets scenario profile)"},
                 [](SimulationSpec& s, std::string_view text) {
                   std::vector<ProfilePoint> points;
                   const std::string trimmed = Trim(text);
                   if (!trimmed.empty()) {
                     for (const std::string& item : SplitList(trimmed, ',')) {
                       const auto parts = SplitList(item, ':');
                       if (parts.size() != 2) {
                         ThrowInvalid("profile", Quoted(item), "each point must be t:v");
                       }
                       points.push_back(
                           {ParseNumber("profile", parts[0]), ParseNumber("profile", parts[1])});
                     }
                   }
                   s.scenario.profile = std::move(points);
                 },
                 [](const SimulationSpec& s) {
                   std::vector<std::string> items;
                   for (const auto& p : s.scenario.profile) {
                     items.push_back(FormatNumber(p.t) + ":" + FormatNumber(p.v));
                   }
                   return fmt::format("{}", fmt::join(items, ","));
                 }});
    f.push_back({{"leader_positions", G::kScenario,
                  "positions: leader position samples t:x,t:x,... [s]:[m], at least 2, times "
                  "increasing, through a natural cubic spline (C^2, uniform motion beyond the "
                  "ends; docs/inputs.md; Python: leader=(t, x), which sets scenario positions)"},
                 [](SimulationSpec& s, std::string_view text) {
                   std::vector<PositionSample> samples;
                   const std::string trimmed = Trim(text);
                   if (!trimmed.empty()) {
                     for (const std::string& item : SplitList(trimmed, ',')) {
                       const auto parts = SplitList(item, ':');
                       if (parts.size() != 2) {
                         ThrowInvalid("leader_positions", Quoted(item), "each sample must be t:x");
                       }
                       samples.push_back({ParseNumber("leader_positions", parts[0]),
                                          ParseNumber("leader_positions", parts[1])});
                     }
                   }
                   s.scenario.positions = LeaderSpline(std::move(samples));
                 },
                 [](const SimulationSpec& s) {
                   std::vector<std::string> items;
                   for (const auto& p : s.scenario.positions.samples()) {
                     items.push_back(FormatNumber(p.t) + ":" + FormatNumber(p.x));
                   }
                   return fmt::format("{}", fmt::join(items, ","));
                 }});
    f.push_back({{"leader_file", G::kScenario,
                  "CSV of the leader's motion, header t,v (velocity samples: scenario profile, "
                  "piecewise linear) or t,x (position samples: scenario positions, cubic "
                  "spline); sets the scenario and its samples"},
                 [](SimulationSpec& s, std::string_view text) {
                   const std::string path = Trim(text);
                   s.leader_file = path;
                   if (path.empty()) return;
                   const SampleCsv csv =
                       ReadSampleCsv("leader_file", path, {"v", "x"},
                                     "leader velocity or position samples");
                   if (csv.column == "v") {
                     s.scenario.kind = ScenarioKind::kProfile;
                     s.scenario.profile.clear();
                     for (std::size_t k = 0; k < csv.t.size(); ++k) {
                       s.scenario.profile.push_back({csv.t[k], csv.value[k]});
                     }
                   } else {
                     s.scenario.kind = ScenarioKind::kPositions;
                     std::vector<PositionSample> samples;
                     for (std::size_t k = 0; k < csv.t.size(); ++k) {
                       samples.push_back({csv.t[k], csv.value[k]});
                     }
                     s.scenario.positions = LeaderSpline(std::move(samples));
                   }
                 },
                 [](const SimulationSpec& s) { return s.leader_file; }});
    f.push_back({{"leader_sine", G::kScenario,
                  "A:W: the leader's position gains A sin(W t) [m] for t >= 0 (W [rad/s]), on "
                  "top of the leader-step or profile leader; A, W finite and > 0; \"none\": no "
                  "sine"},
                 [](SimulationSpec& s, std::string_view text) {
                   const std::string trimmed = Trim(text);
                   if (trimmed.empty() || trimmed == "none") {
                     s.scenario.sine_amplitude = s.scenario.sine_frequency = 0.0;
                     return;
                   }
                   const auto parts = SplitList(trimmed, ':');
                   if (parts.size() != 2) ThrowInvalid("leader_sine", Quoted(text), "must be A:W");
                   const double a = ParseNumber("leader_sine", parts[0]);
                   const double w = ParseNumber("leader_sine", parts[1]);
                   if (!(std::isfinite(a) && a > 0 && std::isfinite(w) && w > 0)) {
                     ThrowInvalid("leader_sine", Quoted(text),
                                  "A and W must be finite and > 0");
                   }
                   s.scenario.sine_amplitude = a;
                   s.scenario.sine_frequency = w;
                 },
                 [](const SimulationSpec& s) {
                   if (s.scenario.sine_amplitude == 0.0) return std::string("none");
                   return FormatNumber(s.scenario.sine_amplitude) + ":" +
                          FormatNumber(s.scenario.sine_frequency);
                 }});
    f.push_back(RealField(
        "spacing", G::kScenario, "desired spacing d [m]; positions are x_i = z_i - i d",
        [](SimulationSpec & s) -> auto& { return s.scenario.spacing; }));
    f.push_back(
        {{"disturbance", G::kScenario,
          "force d_j [m/s^2] on vehicle j's acceleration (eq. vehmod), with any scenario: "
          "step:J:A:T0 (A from T0 on), pulse:J:A:T0:P (A during [T0, T0 + P)), sine:J:A:T0:W "
          "(A sin(W (t - T0)) from T0) or samples:J:t/d,t/d,... (piecewise linear through the "
          "samples on [t_0, t_K), 0 outside); J in 1..N (path) or 0..N (ring); repeat the "
          "option (or separate with ';') for several, which add",
          true},
         [](SimulationSpec& s, std::string_view text) {
           s.scenario.disturbances = ParseDisturbanceList(text);
         },
         [](const SimulationSpec& s) {
           std::vector<std::string> items;
           for (const Disturbance& d : s.scenario.disturbances) items.push_back(d.Text());
           return fmt::format("{}", fmt::join(items, ";"));
         },
         [](SimulationSpec& s, std::string_view text) {
           for (const Disturbance& d : ParseDisturbanceList(text)) {
             s.scenario.disturbances.push_back(d);
           }
         }});
    {
      // Each J:PATH adds a sampled force; set and add alike, so that the disturbances given
      // inline and from files add up in any order.
      const auto add_file = [](SimulationSpec& s, std::string_view text) {
        const std::string trimmed = Trim(text);
        if (trimmed.empty()) return;
        const auto colon = trimmed.find(':');
        if (colon == std::string::npos) {
          ThrowInvalid("disturbance_file", Quoted(trimmed),
                       "must be J:PATH (the vehicle, then the CSV with header t,d)");
        }
        Disturbance d;
        d.kind = DisturbanceKind::kSamples;
        d.vehicle = ParseInteger("disturbance_file", trimmed.substr(0, colon));
        const SampleCsv csv = ReadSampleCsv("disturbance_file", trimmed.substr(colon + 1), {"d"},
                                            "force samples [s], [m/s^2]");
        for (std::size_t k = 0; k < csv.t.size(); ++k) d.samples.push_back({csv.t[k], csv.value[k]});
        d.t0 = d.samples.front().t;
        s.scenario.disturbances.push_back(std::move(d));
      };
      f.push_back({{"disturbance_file", G::kScenario,
                    "J:PATH: a force on vehicle J from a CSV with header t,d ([s], [m/s^2]), "
                    "piecewise linear through the samples on [t_0, t_K) and 0 outside (the "
                    "disturbance samples:J:t/d,...); repeat the option for several; they add "
                    "to the disturbances",
                    true},
                   add_file, [](const SimulationSpec&) { return std::string(); }, add_file});
    }
    f.push_back(RealField(
        "t_end", G::kSolver, "end of the simulated interval [s], > 0",
        [](SimulationSpec & s) -> auto& { return s.t_end; }));
    f.push_back(RealField(
        "dt", G::kSolver, "output sample interval [s], > 0",
        [](SimulationSpec & s) -> auto& { return s.dt; }));
    f.push_back(RealField(
        "rtol", G::kSolver, "relative tolerance of the step control, > 0",
        [](SimulationSpec & s) -> auto& { return s.solver.rtol; }));
    f.push_back(RealField(
        "atol", G::kSolver, "absolute tolerance of the step control [m], > 0",
        [](SimulationSpec & s) -> auto& { return s.solver.atol; }));
    f.push_back(RealField(
        "divergence_bound", G::kSolver,
        "stop as diverged when max |e_i| exceeds this [m]; 0: 1e6 N",
        [](SimulationSpec & s) -> auto& { return s.solver.divergence_bound; }));
    f.push_back(IntegerField(
        "max_steps", G::kSolver, "stop with status step_limit after this many steps",
        [](SimulationSpec & s) -> auto& { return s.solver.max_steps; }));
    f.push_back(
        {{"integrator", G::kSolver,
          "auto (rational where it applies: friction, gx, gv >= 0 and rtol >= 1e-11; else "
          "dopri5), dopri5 (the reference) or rational"},
         [](SimulationSpec& s, std::string_view t) {
           s.solver.integrator = ParseIntegrator("integrator", Trim(t));
         },
         [](const SimulationSpec& s) { return std::string(IntegratorName(s.solver.integrator)); }});
    f.push_back({{"active_window", G::kSolver,
                  "on: integrate only the vehicles the motion has reached (exact for dopri5, "
                  "truncated below 1e-3 atol for rational); off: every vehicle throughout"},
                 [](SimulationSpec& s, std::string_view t) {
                   const std::string text = Trim(t);
                   if (text != "on" && text != "off") {
                     ThrowInvalid("active_window", fmt::format("\"{}\"", text),
                                  "must be \"on\" or \"off\"");
                   }
                   s.solver.active_window = text == "on";
                 },
                 [](const SimulationSpec& s) {
                   return std::string(s.solver.active_window ? "on" : "off");
                 }});
    f.push_back({{"vehicles", G::kOutput, "vehicles to output: all, or a list like 1,10,250"},
                 [](SimulationSpec& s, std::string_view text) {
                   const std::string trimmed = Trim(text);
                   s.vehicles.clear();
                   if (trimmed == "all") return;
                   if (trimmed.empty())
                     ThrowInvalid("vehicles", "\"\"", "must be all or a list of indices");
                   for (const std::string& item : SplitList(trimmed, ',')) {
                     s.vehicles.push_back(ParseInteger("vehicles", item));
                   }
                 },
                 [](const SimulationSpec& s) {
                   return s.vehicles.empty() ? std::string("all")
                                             : fmt::format("{}", fmt::join(s.vehicles, ","));
                 }});
    f.push_back({{"quantities", G::kOutput,
                  "columns per vehicle: e (spacing error z_0 - z_i [m]), x (position [m]), "
                  "v (velocity [m/s]), g (gap error x_{i-1} - x_i - d - h v_i [m]; empty for the "
                  "leader), a (acceleration [m/s^2], order 3); list like e,v"},
                 [](SimulationSpec& s, std::string_view text) {
                   s.quantities.clear();
                   for (const std::string& item : SplitList(text, ',')) {
                     const Quantity q = ParseQuantity("quantities", item);
                     if (std::find(s.quantities.begin(), s.quantities.end(), q) !=
                         s.quantities.end()) {
                       ThrowInvalid("quantities", Quoted(text), "must not repeat a quantity");
                     }
                     s.quantities.push_back(q);
                   }
                 },
                 [](const SimulationSpec& s) {
                   std::vector<std::string_view> names;
                   for (Quantity q : s.quantities) names.push_back(QuantityName(q));
                   return fmt::format("{}", fmt::join(names, ","));
                 }});
    f.push_back(IntegerField(
        "max_output_rows", G::kOutput,
        "refuse a run that would write more rows (sample times, t_end / dt + 1) than this",
        [](SimulationSpec & s) -> auto& { return s.max_output_rows; }));
    f.push_back({{"out", G::kOutput, "CSV file to write (written whole or not at all)"},
                 [](SimulationSpec& s, std::string_view t) { s.out = std::string(t); },
                 [](const SimulationSpec& s) { return s.out; }});
    return f;
  }();
  return fields;
}

const Field& FindField(std::string_view key, std::string_view context) {
  const std::string k = NormalizeKey(key);
  for (const Field& f : Fields()) {
    if (f.info.name == k) return f;
  }
  std::vector<std::string_view> names;
  for (const Field& f : Fields()) names.push_back(f.info.name);
  throw std::invalid_argument(EscapeControl(fmt::format(
      "{}unknown key \"{}\": the known keys are {}", context, key, fmt::join(names, ", "))));
}

}  // namespace

std::string_view QuantityName(Quantity q) {
  switch (q) {
    case Quantity::kSpacingError:
      return "e";
    case Quantity::kPosition:
      return "x";
    case Quantity::kVelocity:
      return "v";
    case Quantity::kGap:
      return "g";
    case Quantity::kAcceleration:
      return "a";
  }
  return "e";
}

std::string_view FieldGroupName(FieldGroup group) {
  switch (group) {
    case FieldGroup::kModel:
      return "Model";
    case FieldGroup::kScenario:
      return "Scenario";
    case FieldGroup::kSolver:
      return "Solver";
    case FieldGroup::kOutput:
      return "Output";
  }
  return "Options";
}

std::string NormalizeKey(std::string_view key) {
  std::string k(key);
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}

const std::vector<FieldInfo>& SimulationFields() {
  static const std::vector<FieldInfo> infos = [] {
    std::vector<FieldInfo> out;
    for (const Field& f : Fields()) out.push_back(f.info);
    return out;
  }();
  return infos;
}

const FieldInfo& FindFieldInfo(std::string_view key, std::string_view context) {
  return FindField(key, context).info;
}

void SetField(SimulationSpec& spec, std::string_view key, std::string_view text) {
  FindField(key, "").set(spec, text);
}

std::string GetField(const SimulationSpec& spec, std::string_view key) {
  return FindField(key, "").get(spec);
}

void AddField(SimulationSpec& spec, std::string_view key, std::string_view text) {
  const Field& field = FindField(key, "");
  if (field.add) {
    field.add(spec, text);
  } else {
    field.set(spec, text);
  }
}

PlatoonParams SimulationSpec::ResolvedModel() const {
  RequireFrictionApplies();
  return ResolveVehicles(model, variation);
}

void SimulationSpec::RequireFrictionApplies() const {
  if (model.order != 2) return;
  const std::string rule =
      "order 2 is the double integrator, which has no friction term (friction is the viscous "
      "friction a of order 3), so it would be ignored: leave friction out (or 0), or give "
      "order 3";
  if (friction_given && model.per_vehicle.friction.empty() && model.friction != 0.0) {
    ThrowInvalid("friction", model.friction, rule);
  }
  const std::vector<double>& per_vehicle = model.per_vehicle.friction;
  if (std::any_of(per_vehicle.begin(), per_vehicle.end(), [](double a) { return a != 0.0; })) {
    std::vector<std::string> items;
    for (const double a : per_vehicle) items.push_back(FormatNumber(a));
    ThrowInvalid("friction", fmt::format("{}", fmt::join(items, ",")), rule);
  }
  const VehicleTable& table = variation.table;
  const auto column =
      std::find(table.columns.begin(), table.columns.end(), VehicleParam::kFriction);
  if (column != table.columns.end()) {
    const auto k = static_cast<std::size_t>(column - table.columns.begin());
    for (const VehicleTable::Row& row : table.rows) {
      const double a = row.values[k];
      if (std::isnan(a) || a == 0.0) continue;  // NaN: not given for this vehicle
      ThrowInvalid(
          "vehicle_params", Quoted(table.source),
          fmt::format("vehicle {} has friction {}, and {}", row.vehicle, FormatNumber(a), rule));
    }
  }
  if (variation.spread[VehicleParam::kFriction] != 0.0) {
    ThrowInvalid(
        "spread",
        fmt::format("friction={}", FormatNumber(variation.spread[VehicleParam::kFriction])),
        fmt::format("a friction spread draws frictions, and {}", rule));
  }
}

void SimulationSpec::Validate() const {
  const PlatoonParams used = ResolvedModel();
  used.Validate();
  // Only scenario profile reads the points; given with another scenario they would be ignored
  // without a word.
  if (scenario.kind != ScenarioKind::kProfile && !scenario.profile.empty()) {
    std::vector<std::string> points;
    for (const ProfilePoint& p : scenario.profile) {
      points.push_back(fmt::format("{}:{}", FormatNumber(p.t), FormatNumber(p.v)));
    }
    ThrowInvalid("profile", Quoted(fmt::format("{}", fmt::join(points, ","))),
                 fmt::format("is the leader of scenario \"profile\" only (here scenario = "
                             "\"{}\"): give scenario profile, or no profile",
                             ScenarioName(scenario.kind)));
  }
  if (scenario.kind != ScenarioKind::kPositions && !scenario.positions.samples().empty()) {
    ThrowInvalid("leader_positions", Quoted(GetField(*this, "leader_positions")),
                 fmt::format("is the leader of scenario \"positions\" only (here scenario = "
                             "\"{}\"): give scenario positions, or no leader_positions",
                             ScenarioName(scenario.kind)));
  }
  scenario.Validate(used);
  solver.Validate();
  // Refused before any output is written (the stepper refuses them too).
  if (solver.integrator == Integrator::kRational) RequireRationalScenario(scenario);
  ValidateDelayHistory(used);
  RequireTractableRun(used, scenario.disturbances, solver);
  RequirePositive("t_end", t_end);
  RequirePositive("dt", dt);
  RequireAtLeast("max_output_rows", max_output_rows, 1);
  // Positions must stay numbers: the leader's travel over [0, t_end] and the offsets i d of
  // x_i = z_i - i d, far from the overflow of doubles (1.8e308), so no inf or NaN is written.
  constexpr double kFar = 1e300;
  if (scenario.kind == ScenarioKind::kProfile) {
    double fastest = 0.0;
    for (const ProfilePoint& p : scenario.profile) fastest = std::max(fastest, std::abs(p.v));
    if (!(fastest * t_end <= kFar)) {
      ThrowInvalid("profile", FormatNumber(fastest),
                   fmt::format("the leader would travel |v| t_end = {:.3g} m, beyond 1e300 m",
                               fastest * t_end));
    }
  } else if (scenario.kind == ScenarioKind::kPositions) {
    double farthest = 0.0;
    const double x0 = scenario.positions.At(0.0).x;
    for (const PositionSample& p : scenario.positions.samples()) {
      const SplineState at = scenario.positions.At(p.t);
      farthest = std::max(farthest, std::abs(at.x - x0) + std::abs(at.v) * t_end);
    }
    if (!(farthest <= kFar)) {
      ThrowInvalid("leader_positions", FormatNumber(farthest),
                   "the leader would travel beyond 1e300 m over [0, t_end]");
    }
  } else if (!(std::abs(scenario.leader_velocity) * t_end <= kFar)) {
    ThrowInvalid("leader_velocity", scenario.leader_velocity,
                 fmt::format("the leader would travel |v| t_end = {:.3g} m, beyond 1e300 m",
                             std::abs(scenario.leader_velocity) * t_end));
  }
  if (!(std::abs(scenario.spacing) * (static_cast<double>(used.n) + 1.0) <= kFar)) {
    ThrowInvalid("spacing", scenario.spacing,
                 "the offsets i d of the positions x_i = z_i - i d must stay below 1e300 m");
  }
  if (const double rows = std::floor(t_end / dt) + 1; rows > static_cast<double>(max_output_rows)) {
    ThrowInvalid("dt", dt,
                 fmt::format("gives {} output rows for t_end = {}, more than max_output_rows "
                             "= {} (raise --max-output-rows to allow them)",
                             rows < 1e15 ? fmt::format("{:.0f}", rows) : fmt::format("{:.3g}", rows),
                             FormatNumber(t_end), max_output_rows));
  }
  for (std::int64_t i : vehicles) {
    if (i < 0 || i > model.n) {
      ThrowInvalid("vehicles", fmt::format("{}", i),
                   fmt::format("must be vehicle indices in [0, n] = [0, {}]", model.n));
    }
  }
  if (quantities.empty()) {
    ThrowInvalid("quantities", "\"\"", "must name at least one of e, x, v, g, a");
  }
  for (Quantity q : quantities) {
    if (q == Quantity::kAcceleration && used.order != 3) {
      ThrowInvalid("quantities", "\"a\"",
                   "needs order 3 (the double integrator has no acceleration state)");
    }
    if (q == Quantity::kGap && used.topology != Topology::kPath) {
      ThrowInvalid("quantities", "\"g\"", "needs topology \"path\" (a predecessor chain)");
    }
  }
}

std::vector<std::int64_t> SimulationSpec::SelectedVehicles() const {
  if (!vehicles.empty()) return vehicles;
  std::vector<std::int64_t> all(static_cast<std::size_t>(model.n + 1));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int64_t>(i);
  return all;
}

}  // namespace platoon
