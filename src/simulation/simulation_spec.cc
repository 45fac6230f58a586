#include "platoon/simulation/simulation_spec.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>

#include "platoon/common/validation.h"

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
  ThrowInvalid(field, Quoted(text), "must be a comma-separated list of e, x, v");
}

struct Field {
  FieldInfo info;
  std::function<void(SimulationSpec&, std::string_view)> set;
  std::function<std::string(const SimulationSpec&)> get;
};

template <typename Member>
Field RealField(std::string_view name, FieldGroup group, std::string_view help, Member member) {
  return {{name, group, help},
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
  return {{name, group, help},
          [name, member](SimulationSpec& s, std::string_view text) {
            std::invoke(member, s) =
                static_cast<std::remove_reference_t<decltype(std::invoke(member, s))>>(
                    ParseInteger(name, text));
          },
          [member](const SimulationSpec& s) {
            return fmt::format("{}", std::invoke(member, const_cast<SimulationSpec&>(s)));
          }};
}

const std::vector<Field>& Fields() {
  using G = FieldGroup;
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    f.push_back(IntegerField(
        "n", G::kModel, "number of followers N (vehicles 1..N), >= 1",
        [](SimulationSpec & s) -> auto& { return s.model.n; }));
    f.push_back(VehicleField(
        "friction", "viscous friction a [1/s] (order 3); a comma list: one value per follower 1..N",
        &PlatoonParams::friction, &VehicleArrays::friction));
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
    f.push_back(
        {{"topology", G::kModel, "path (regular boundary) or circular (ring)"},
         [](SimulationSpec& s, std::string_view t) { s.model.topology = ParseTopology(Trim(t)); },
         [](const SimulationSpec& s) { return std::string(TopologyName(s.model.topology)); }});
    f.push_back(IntegerField(
        "order", G::kModel, "3: friction + integral controller; 2: double integrator",
        [](SimulationSpec & s) -> auto& { return s.model.order; }));
    f.push_back(
        {{"scenario", G::kScenario, "leader-step, initial or profile"},
         [](SimulationSpec& s, std::string_view t) { s.scenario.kind = ParseScenario(Trim(t)); },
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
                  "profile: leader velocity points t:v,t:v,... [s]:[m/s], piecewise linear"},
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
    f.push_back(RealField(
        "spacing", G::kScenario, "desired spacing d [m]; positions are x_i = z_i - i d",
        [](SimulationSpec & s) -> auto& { return s.scenario.spacing; }));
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
           s.solver.integrator = ParseIntegrator(Trim(t));
         },
         [](const SimulationSpec& s) { return std::string(IntegratorName(s.solver.integrator)); }});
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
                  "v (velocity [m/s]); list like e,v"},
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
    f.push_back({{"out", G::kOutput, "CSV file to write (written whole or not at all)"},
                 [](SimulationSpec& s, std::string_view t) { s.out = std::string(t); },
                 [](const SimulationSpec& s) { return s.out; }});
    return f;
  }();
  return fields;
}

std::string NormalizeKey(std::string_view key) {
  std::string k(key);
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}

const Field& FindField(std::string_view key, std::string_view context) {
  const std::string k = NormalizeKey(key);
  for (const Field& f : Fields()) {
    if (f.info.name == k) return f;
  }
  std::vector<std::string_view> names;
  for (const Field& f : Fields()) names.push_back(f.info.name);
  throw std::invalid_argument(fmt::format("{}unknown key \"{}\": the known keys are {}", context,
                                          key, fmt::join(names, ", ")));
}

// Text form of a TOML value for SetField; arrays become the comma lists SetField reads.
std::string TomlToText(const toml::node& node, std::string_view key) {
  const auto wrong = [&](std::string_view expected) -> std::string {
    throw std::invalid_argument(
        fmt::format("{} has the wrong type in the scenario file: expected {}", key, expected));
  };
  if (const auto* s = node.as_string()) return s->get();
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* d = node.as_floating_point()) return FormatNumber(d->get());
  if (const auto* arr = node.as_array()) {
    std::vector<std::string> items;
    for (const toml::node& item : *arr) {
      if (const auto* pair = item.as_array()) {
        if (pair->size() != 2) return wrong("[t, v] pairs");
        items.push_back(TomlToText(*pair->get(0), key) + ":" + TomlToText(*pair->get(1), key));
      } else {
        items.push_back(TomlToText(item, key));
      }
    }
    return fmt::format("{}", fmt::join(items, ","));
  }
  return wrong("a number, a string or an array");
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

const std::vector<FieldInfo>& SimulationFields() {
  static const std::vector<FieldInfo> infos = [] {
    std::vector<FieldInfo> out;
    for (const Field& f : Fields()) out.push_back(f.info);
    return out;
  }();
  return infos;
}

void SetField(SimulationSpec& spec, std::string_view key, std::string_view text) {
  FindField(key, "").set(spec, text);
}

std::string GetField(const SimulationSpec& spec, std::string_view key) {
  return FindField(key, "").get(spec);
}

void SimulationSpec::Validate() const {
  model.Validate();
  scenario.Validate(model);
  solver.Validate();
  RequirePositive("t_end", t_end);
  RequirePositive("dt", dt);
  for (std::int64_t i : vehicles) {
    if (i < 0 || i > model.n) {
      ThrowInvalid("vehicles", fmt::format("{}", i),
                   fmt::format("must be vehicle indices in [0, n] = [0, {}]", model.n));
    }
  }
  if (quantities.empty()) ThrowInvalid("quantities", "\"\"", "must name at least one of e, x, v");
}

std::vector<std::int64_t> SimulationSpec::SelectedVehicles() const {
  if (!vehicles.empty()) return vehicles;
  std::vector<std::int64_t> all(static_cast<std::size_t>(model.n + 1));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int64_t>(i);
  return all;
}

void LoadSpecFile(SimulationSpec& spec, const std::string& path) {
  if (!std::ifstream(path)) {
    throw std::invalid_argument(fmt::format(
        "scenario file = \"{}\" is invalid: cannot be read ({})", path, std::strerror(errno)));
  }
  toml::table table;
  try {
    table = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw std::invalid_argument(fmt::format("scenario file = \"{}\" is invalid: {} at line {}",
                                            path, e.description(), where.line));
  }
  for (const auto& [key, node] : table) {
    const Field& field = FindField(key.str(), fmt::format("scenario file \"{}\": ", path));
    field.set(spec, TomlToText(node, field.info.name));
  }
}

}  // namespace platoon
