#include "platoon/io/scenario_file.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "platoon/common/input_file.h"
#include "platoon/common/validation.h"
#include "platoon/model/vehicle_params.h"

namespace platoon {
namespace {

std::string Quoted(std::string_view text) { return fmt::format("\"{}\"", text); }

// Whether the whole of `text` (spaces aside) reads as a number.
bool IsNumberText(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return false;
  const auto last = text.find_last_not_of(" \t");
  const std::string s = text.substr(first, last - first + 1);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// Text form of a TOML value for SetField; arrays become the comma lists SetField reads.
std::string TomlToText(const toml::node& node, std::string_view key) {
  const auto wrong = [&](std::string_view expected) -> std::string {
    throw std::invalid_argument(EscapeControl(
        fmt::format("{} has the wrong type in the scenario file: expected {}", key, expected)));
  };
  if (const auto* s = node.as_string()) {
    // TOML types its values: a number in quotes is most likely a slip, and read as text it
    // would pass where a number is expected.
    if (IsNumberText(s->get())) {
      ThrowInvalid(key, Quoted(s->get()), "a number is written without quotes in TOML");
    }
    return s->get();
  }
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* d = node.as_floating_point()) {
    // A float keeps its point ("3.0", not "3"), so an integer field refuses it.
    std::string text = FormatNumber(d->get());
    if (text.find_first_of(".eEni") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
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

// The [vehicles] table: per-vehicle arrays, set as such (one value per follower even for N = 1,
// where the comma-list form would read a single number as the scalar).
void LoadVehicleArrays(SimulationSpec& spec, const toml::table& table, const std::string& path) {
  for (const auto& [key, node] : table) {
    VehicleParam p{};
    if (!FindVehicleParam(NormalizeKey(key.str()), p)) {
      throw std::invalid_argument(EscapeControl(fmt::format(
          "scenario file \"{}\": unknown key \"vehicles.{}\": the [vehicles] table "
          "takes friction, gx, gv, rho_x, rho_v, tau, sensing_delay, comm_delay, actuation_delay",
          path, key.str())));
    }
    const std::string field = fmt::format("vehicles.{}", VehicleParamName(p));
    const toml::array* arr = node.as_array();
    if (!arr || arr->empty()) {
      throw std::invalid_argument(EscapeControl(fmt::format(
          "{} has the wrong type in the scenario file: expected an array of numbers", field)));
    }
    std::vector<double> values;
    for (const toml::node& item : *arr) {
      values.push_back(ParseNumber(field, TomlToText(item, field)));
    }
    ArrayOf(spec.model.per_vehicle, p) = std::move(values);
  }
}

// The text form "KIND:J:A:T0[:P];..." of a TOML array of tables
//   [[disturbance]]  kind = "pulse"  vehicle = 10  amplitude = 0.5  t0 = 20  duration = 2
// (sine: omega instead of duration).
std::string DisturbanceTablesText(const toml::array& tables) {
  std::vector<std::string> items;
  for (std::size_t k = 0; k < tables.size(); ++k) {
    const toml::table& t = *tables.get(k)->as_table();
    const std::string field = fmt::format("disturbance[{}]", k);
    for (const auto& [key, value] : t) {
      const std::string_view name = key.str();
      if (name != "kind" && name != "vehicle" && name != "amplitude" && name != "t0" &&
          name != "duration" && name != "omega") {
        ThrowInvalid(field, Quoted(name),
                     "unknown key: the keys are kind, vehicle, amplitude, t0, duration (pulse) "
                     "and omega (sine)");
      }
    }
    const auto part = [&](std::string_view name) -> std::string {
      const toml::node* node = t.get(name);
      if (node == nullptr) ThrowInvalid(field, "{...}", fmt::format("needs the key {}", name));
      return TomlToText(*node, fmt::format("{}.{}", field, name));
    };
    const std::string kind = part("kind");
    std::string text =
        fmt::format("{}:{}:{}:{}", kind, part("vehicle"), part("amplitude"), part("t0"));
    if (kind == "pulse") text += fmt::format(":{}", part("duration"));
    if (kind == "sine") text += fmt::format(":{}", part("omega"));
    if ((kind != "pulse" && t.contains("duration")) || (kind != "sine" && t.contains("omega"))) {
      ThrowInvalid(field, Quoted(text), "duration belongs to a pulse and omega to a sine only");
    }
    items.push_back(std::move(text));
  }
  return fmt::format("{}", fmt::join(items, ";"));
}

}  // namespace

void LoadSpecFile(SimulationSpec& spec, const std::string& path) {
  // A FIFO would block the open, a directory or a device read as an empty scenario.
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw std::invalid_argument(EscapeControl(
        fmt::format("scenario file = \"{}\" is invalid: must be a regular file", path)));
  }
  if (!std::ifstream(path)) {
    throw std::invalid_argument(EscapeControl(fmt::format(
        "scenario file = \"{}\" is invalid: cannot be read ({})", path, std::strerror(errno))));
  }
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw std::invalid_argument(
        EscapeControl(fmt::format("scenario file = \"{}\" is invalid: cannot be read", path)));
  }
  RecordInput("scenario file", path);
  LoadSpecText(spec, text, path);
}

void LoadSpecText(SimulationSpec& spec, std::string_view text, const std::string& path) {
  toml::table table;
  try {
    table = toml::parse(PlainText(text), path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw std::invalid_argument(EscapeControl(fmt::format(
        "scenario file = \"{}\" is invalid: {} at line {}", path, e.description(), where.line)));
  }
  // A preset sets several fields; the file's other keys override it, wherever they stand.
  if (const toml::node* preset = table.get("preset")) {
    SetField(spec, "preset", TomlToText(*preset, "preset"));
  }
  std::map<std::string, std::string, std::less<>> spelled;  // field -> the key that gave it
  for (const auto& [key, node] : table) {
    if (key.str() == "preset") continue;
    if (key.str() == "disturbance" && node.is_array_of_tables()) {
      SetField(spec, "disturbance", DisturbanceTablesText(*node.as_array()));
      continue;
    }
    if (key.str() == "vehicles" && node.is_table()) {
      LoadVehicleArrays(spec, *node.as_table(), path);
      continue;
    }
    const FieldInfo& field = FindFieldInfo(key.str(), fmt::format("scenario file \"{}\": ", path));
    if (const auto [it, fresh] = spelled.emplace(std::string(field.name), std::string(key.str()));
        !fresh) {
      throw std::invalid_argument(
          EscapeControl(fmt::format("scenario file \"{}\": {} is given twice, as \"{}\" and \"{}\"",
                                    path, field.name, it->second, key.str())));
    }
    std::string text = TomlToText(node, field.name);
    if (field.name == "vehicle_params" && !text.empty()) {
      text = (std::filesystem::path(path).parent_path() / text).string();
    }
    SetField(spec, field.name, text);
  }
}

}  // namespace platoon
