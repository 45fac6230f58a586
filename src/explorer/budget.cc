#include "budget.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "platoon/common/validation.h"
#include "platoon/study/sweep_plan.h"

namespace platoon::explorer {
namespace {

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? end : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

}  // namespace

// Options that name a file to read or write: a client of the server has no business with the
// machine's files. The positional option (a scenario file) is refused by its kind.
constexpr std::array<std::string_view, 6> kFileOptions = {"out",     "plot",   "vehicle_params",
                                                          "journal", "resume", "scenario_file"};

bool NamesFile(std::string_view name) {
  std::string key(name);
  std::replace(key.begin(), key.end(), '-', '_');
  return std::find(kFileOptions.begin(), kFileOptions.end(), key) != kFileOptions.end();
}

void CheckParameters(const Parameters& parameters, const Limits& limits) {
  if (parameters.size() > limits.max_parameters) {
    ThrowInvalid("options", fmt::format("{}", parameters.size()),
                 fmt::format("the explorer takes at most {} options per request",
                             limits.max_parameters));
  }
  for (const auto& [name, value] : parameters) {
    if (value.size() > limits.max_value_length) {
      ThrowInvalid(name, fmt::format("({} characters)", value.size()),
                   fmt::format("the explorer takes at most {} characters per option",
                               limits.max_value_length));
    }
    if (NamesFile(name)) {
      ThrowInvalid(name, Quoted(value),
                   "the explorer reads and writes no files: run the command line for that");
    }
  }
}

std::string Quoted(std::string_view text) { return fmt::format("\"{}\"", text); }

void CheckModel(const SimulationSpec& spec, const Limits& limits) {
  if (spec.model.n > limits.max_n) {
    ThrowInvalid("n", fmt::format("{}", spec.model.n),
                 fmt::format("the explorer computes at most N = {} per request (its compute "
                             "budget; the CLI has no such limit)",
                             limits.max_n));
  }
}

void CheckSimulation(const SimulationSpec& spec, const Limits& limits) {
  CheckModel(spec, limits);
  if (spec.t_end > limits.max_t_end) {
    ThrowInvalid("t_end", FormatNumber(spec.t_end),
                 fmt::format("the explorer simulates at most t_end = {} s per request (its "
                             "compute budget)",
                             FormatNumber(limits.max_t_end)));
  }
  // dt and t_end are validated by the command; here only their product with the columns counts.
  if (!(spec.dt > 0) || !(spec.t_end > 0)) return;
  const double rows = std::floor(spec.t_end / spec.dt) + 1;
  const double columns =
      spec.vehicles.empty() ? static_cast<double>(spec.model.n + 1)
                            : static_cast<double>(spec.vehicles.size());
  const double cells = rows * columns * static_cast<double>(spec.quantities.size());
  if (cells > static_cast<double>(limits.max_cells)) {
    ThrowInvalid("dt", FormatNumber(spec.dt),
                 fmt::format("{} samples x {} vehicles x {} quantities exceed the explorer's "
                             "{} values per request: raise dt or choose fewer vehicles",
                             FormatNumber(rows), FormatNumber(columns), spec.quantities.size(),
                             limits.max_cells));
  }
}

void CheckSizeList(std::string_view field, const std::string& text, const Limits& limits) {
  if (text.empty()) return;
  double count = 0;
  if (text.find(':') != std::string::npos) {
    const std::vector<std::string> parts = Split(text, ':');
    if (parts.size() == 3) count = ParseNumber(field, parts[2]);
  } else {
    count = static_cast<double>(std::count(text.begin(), text.end(), ',') + 1);
  }
  if (count > static_cast<double>(limits.max_sizes)) {
    ThrowInvalid(field, Quoted(text),
                 fmt::format("the explorer computes at most {} sizes per request (its compute "
                             "budget)",
                             limits.max_sizes));
  }
  for (double n : ParseSweepAxis("n", text, field).values) {
    if (n > static_cast<double>(limits.max_n)) {
      ThrowInvalid(field, Quoted(text),
                   fmt::format("the explorer computes at most N = {} per request (its compute "
                               "budget)",
                               limits.max_n));
    }
  }
}

void CheckGridCount(std::string_view field, const std::string& text, std::int64_t max_count) {
  if (text.empty()) return;
  const std::vector<std::string> parts = Split(text, ':');
  if (parts.size() != 3) return;  // the command's parser names the syntax
  const double count = ParseNumber(field, parts[2]);
  if (count > static_cast<double>(max_count)) {
    ThrowInvalid(field, Quoted(text),
                 fmt::format("the explorer computes at most {} points per request (its compute "
                             "budget)",
                             max_count));
  }
}

}  // namespace platoon::explorer
