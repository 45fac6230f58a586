#pragma once
// Building blocks of the commands' option tables (platoon/common/option_table.h): the
// simulation fields of SimulationFields() lifted into a command's request, and typed options
// of the command's own, each with its default taken from the request's in-class default.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "platoon/common/option_table.h"
#include "platoon/common/validation.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

// Polled while a command runs (after every integration step, before every sweep point); true
// asks the command to stop as soon as it can. May be empty.
using Stop = std::function<bool()>;

// What every command says about itself, for the CLI's --help and the Python docstrings.
struct CommandHelp {
  std::string_view name;
  std::string_view summary;  // what the command does
  std::string_view footer;   // more detail (may be empty)
  // The footer of the Python docstring, where the CLI's speaks of what only the CLI does
  // (stdout, exit codes); empty: the footer.
  std::string_view python_footer = {};
};

// Throws "<field> = <value> is invalid: `platoon <command>` covers the paper's member of the
// model family ..." naming the first family option that differs from the paper's member, for
// the commands whose analyses are the paper's alone (model/family.h).
void RequirePaperMember(const PlatoonParams& params, std::string_view command);

// Parses an integer written in full ("12"; not "12.5", "1e3" or "x"), else throws
// "<field> = "<text>" is invalid: must be an integer".
std::int64_t ParseInteger(std::string_view field, std::string_view text);
// "true" or "false", else throws "<field> = "<text>" is invalid: must be true or false".
bool ParseFlag(std::string_view field, std::string_view text);

// Adds every field of SimulationFields() in `groups`, and the fields named in `extra`, in
// registry order, setting the request's SimulationSpec `spec` with SetField (a repeated field,
// FieldInfo::repeated, becomes a kRepeated option whose occurrences AddField).
template <typename Request>
void AddSimulationFields(OptionTable<Request>& table, SimulationSpec Request::*spec,
                         const std::vector<FieldGroup>& groups,
                         const std::vector<std::string_view>& extra = {}) {
  const SimulationSpec defaults;
  for (const FieldInfo& f : SimulationFields()) {
    if (std::find(groups.begin(), groups.end(), f.group) == groups.end() &&
        std::find(extra.begin(), extra.end(), f.name) == extra.end()) {
      continue;
    }
    std::string default_text = GetField(defaults, f.name);
    if (default_text.empty()) default_text = "none";
    const std::string name(f.name);
    if (f.repeated) {  // each occurrence adds its items
      table.Add({name, std::string(FieldGroupName(f.group)), std::string(f.help),
                 OptionKind::kRepeated, default_text},
                [spec, name](Request& r, std::string_view text) { AddField(r.*spec, name, text); });
      continue;
    }
    if (f.flag) {  // on when given
      table.Add({name, std::string(FieldGroupName(f.group)), std::string(f.help),
                 OptionKind::kFlag, ""},
                [spec, name](Request& r, std::string_view text) { SetField(r.*spec, name, text); });
      continue;
    }
    table.Add({name, std::string(FieldGroupName(f.group)), std::string(f.help), OptionKind::kValue,
               default_text, f.type, f.type != ValueType::kText},
              [spec, name](Request& r, std::string_view text) { SetField(r.*spec, name, text); });
  }
}

// A real number; `access(request)` returns a reference to the field.
template <typename Request, typename Access>
void AddReal(OptionTable<Request>& table, std::string name, std::string help, Access access) {
  Request defaults;
  table.Add(
      {name, "", std::move(help), OptionKind::kValue, FormatNumber(access(defaults)),
       ValueType::kReal, true},
      [name, access](Request& r, std::string_view text) { access(r) = ParseNumber(name, text); });
}

// An integer (any integral field type).
template <typename Request, typename Access>
void AddInteger(OptionTable<Request>& table, std::string name, std::string help, Access access) {
  Request defaults;
  table.Add({name, "", std::move(help), OptionKind::kValue, fmt::format("{}", access(defaults)),
             ValueType::kInteger, true},
            [name, access](Request& r, std::string_view text) {
              using T = std::remove_reference_t<decltype(access(r))>;
              const std::int64_t value = ParseInteger(name, text);
              if (value < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                  value > static_cast<std::int64_t>(std::numeric_limits<T>::max())) {
                ThrowInvalid(name, fmt::format("{}", value), "is out of range");
              }
              access(r) = static_cast<T>(value);
            });
}

// A text; its default is shown unless empty (then the help describes the absence).
template <typename Request, typename Access>
void AddText(OptionTable<Request>& table, std::string name, std::string help, Access access) {
  Request defaults;
  table.Add({name, "", std::move(help), OptionKind::kValue, access(defaults)},
            [access](Request& r, std::string_view text) { access(r) = std::string(text); });
}

// A flag: on when given (text "true"), off by default.
template <typename Request, typename Access>
void AddFlag(OptionTable<Request>& table, std::string name, std::string help, Access access) {
  table.Add(
      {name, "", std::move(help), OptionKind::kFlag, ""},
      [name, access](Request& r, std::string_view text) { access(r) = ParseFlag(name, text); });
}

}  // namespace platoon::commands
