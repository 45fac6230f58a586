#include "platoon/model/vehicle_params.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "platoon/common/input_file.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

std::string Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return std::string(text.substr(first, last - first + 1));
}

std::vector<std::string> Cells(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto pos = line.find(',', start);
    cells.push_back(Trim(line.substr(start, pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return cells;
}

bool IsRho(VehicleParam p) { return p == VehicleParam::kRhoX || p == VehicleParam::kRhoV; }

std::string ParamList() {
  std::vector<std::string_view> names;
  for (VehicleParam p : kVehicleParams) names.push_back(VehicleParamName(p));
  return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

std::string_view VehicleParamName(VehicleParam p) {
  switch (p) {
    case VehicleParam::kFriction:
      return "friction";
    case VehicleParam::kGx:
      return "gx";
    case VehicleParam::kGv:
      return "gv";
    case VehicleParam::kRhoX:
      return "rho_x";
    case VehicleParam::kRhoV:
      return "rho_v";
    case VehicleParam::kTau:
      return "tau";
    case VehicleParam::kSensingDelay:
      return "sensing_delay";
    case VehicleParam::kCommDelay:
      return "comm_delay";
    case VehicleParam::kActuationDelay:
      return "actuation_delay";
  }
  return "friction";
}

bool FindVehicleParam(std::string_view name, VehicleParam& p) {
  for (VehicleParam q : kVehicleParams) {
    if (VehicleParamName(q) == name) {
      p = q;
      return true;
    }
  }
  return false;
}

std::vector<double>& ArrayOf(VehicleArrays& a, VehicleParam p) {
  switch (p) {
    case VehicleParam::kFriction:
      return a.friction;
    case VehicleParam::kGx:
      return a.gx;
    case VehicleParam::kGv:
      return a.gv;
    case VehicleParam::kRhoX:
      return a.rho_x;
    case VehicleParam::kRhoV:
      return a.rho_v;
    case VehicleParam::kTau:
      return a.tau;
    case VehicleParam::kSensingDelay:
      return a.sensing_delay;
    case VehicleParam::kCommDelay:
      return a.comm_delay;
    case VehicleParam::kActuationDelay:
      return a.actuation_delay;
  }
  return a.friction;
}

const std::vector<double>& ArrayOf(const VehicleArrays& a, VehicleParam p) {
  return ArrayOf(const_cast<VehicleArrays&>(a), p);
}

double& ScalarOf(PlatoonParams& params, VehicleParam p) {
  switch (p) {
    case VehicleParam::kFriction:
      return params.friction;
    case VehicleParam::kGx:
      return params.gx;
    case VehicleParam::kGv:
      return params.gv;
    case VehicleParam::kRhoX:
      return params.rho_x;
    case VehicleParam::kRhoV:
      return params.rho_v;
    case VehicleParam::kTau:
      return params.tau;
    case VehicleParam::kSensingDelay:
      return params.sensing_delay;
    case VehicleParam::kCommDelay:
      return params.comm_delay;
    case VehicleParam::kActuationDelay:
      return params.actuation_delay;
  }
  return params.friction;
}

double ScalarOf(const PlatoonParams& params, VehicleParam p) {
  return ScalarOf(const_cast<PlatoonParams&>(params), p);
}

bool VehicleSpread::empty() const {
  return std::all_of(s.begin(), s.end(), [](double x) { return x == 0.0; });
}

void VehicleSpread::Validate() const {
  for (VehicleParam p : kVehicleParams) {
    const double x = (*this)[p];
    if (!(x >= 0.0 && x < 1.0)) {
      ThrowInvalid("spread", fmt::format("{}={}", VehicleParamName(p), FormatNumber(x)),
                   "the relative spread s must be in [0, 1)");
    }
  }
}

VehicleTable ParseVehicleTable(std::string source, std::string_view text) {
  VehicleTable table;
  table.source = std::move(source);
  const auto where = [&](std::int64_t line, std::string_view column = {}) {
    return column.empty()
               ? fmt::format("vehicle_params ({}, line {})", table.source, line)
               : fmt::format("vehicle_params ({}, line {}, column {})", table.source, line, column);
  };
  const auto quoted = [](std::string_view s) { return fmt::format("\"{}\"", s); };
  std::istringstream in{PlainText(text)};
  std::string line;
  std::int64_t number = 0;
  bool header = false;
  std::size_t cells_per_row = 0;
  std::unordered_map<std::int64_t, std::int64_t> line_of;
  while (std::getline(in, line)) {
    ++number;
    if (Trim(line).empty()) continue;
    const std::vector<std::string> cells = Cells(line);
    if (!header) {
      header = true;
      if (cells[0] != "vehicle") {
        ThrowInvalid(where(number, "1"), quoted(cells[0]),
                     "the header must start with \"vehicle\", then any of " + ParamList());
      }
      for (std::size_t c = 1; c < cells.size(); ++c) {
        VehicleParam p{};
        if (!FindVehicleParam(cells[c], p)) {
          ThrowInvalid(where(number, fmt::format("{}", c + 1)), quoted(cells[c]),
                       "unknown column: must be one of " + ParamList());
        }
        if (std::find(table.columns.begin(), table.columns.end(), p) != table.columns.end()) {
          ThrowInvalid(where(number, fmt::format("{}", c + 1)), quoted(cells[c]),
                       "the column is repeated");
        }
        table.columns.push_back(p);
      }
      if (table.columns.empty()) {
        ThrowInvalid(where(number), quoted(Trim(line)),
                     "the header must name at least one of " + ParamList());
      }
      cells_per_row = cells.size();
      continue;
    }
    if (cells.size() != cells_per_row) {
      ThrowInvalid(
          where(number), quoted(Trim(line)),
          fmt::format("must have {} cells like the header (has {})", cells_per_row, cells.size()));
    }
    VehicleTable::Row row;
    row.line = number;
    {
      const std::string& v = cells[0];
      const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), row.vehicle);
      if (v.empty() || ec != std::errc() || ptr != v.data() + v.size() || row.vehicle < 1) {
        ThrowInvalid(where(number, "vehicle"), quoted(v),
                     "must be a follower's index, an integer >= 1");
      }
    }
    // The line of each vehicle seen, so that a repeat is found in O(1) (a scan of the rows
    // before made 2e5 rows take 9 s).
    if (const auto [seen, fresh] = line_of.emplace(row.vehicle, number); !fresh) {
      ThrowInvalid(
          where(number, "vehicle"), fmt::format("{}", row.vehicle),
          fmt::format("vehicle {} is listed twice (also on line {})", row.vehicle, seen->second));
    }
    for (std::size_t c = 1; c < cells.size(); ++c) {
      const VehicleParam p = table.columns[c - 1];
      const std::string field = where(number, VehicleParamName(p));
      if (cells[c].empty()) {
        row.values.push_back(std::nan(""));
        continue;
      }
      const double value = ParseNumber(field, cells[c]);
      if (IsRho(p)) {
        RequireInRange(field, value, 0.0, 1.0);
      } else {
        RequireFinite(field, value);
      }
      row.values.push_back(value);
    }
    table.rows.push_back(std::move(row));
  }
  if (!header) {
    ThrowInvalid("vehicle_params", quoted(table.source),
                 "the file is empty: it needs a header vehicle,<columns>");
  }
  return table;
}

VehicleArrays SpreadVehicles(const PlatoonParams& nominal, const VehicleSpread& spread,
                             std::uint64_t seed) {
  spread.Validate();
  VehicleArrays out = nominal.per_vehicle;
  SplitMix64 keys(seed);
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(nominal.n, 0));
  for (VehicleParam p : kVehicleParams) {
    // Every parameter's key is drawn, spread or not, so that each stream depends only on the
    // seed and the parameter.
    SplitMix64 stream(keys.Next());
    const double s = spread[p];
    if (s == 0.0) continue;
    const std::vector<double>& given = ArrayOf(nominal.per_vehicle, p);
    if (!given.empty() && given.size() != n) {
      ThrowInvalid(VehicleParamName(p), fmt::format("[{} values]", given.size()),
                   fmt::format("must hold one value per follower, n = {}", nominal.n));
    }
    const double scalar = ScalarOf(nominal, p);
    std::vector<double> drawn(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double u = UnitInterval(stream.Next());
      const double value = (given.empty() ? scalar : given[k]) * std::fma(s, 2.0 * u - 1.0, 1.0);
      drawn[k] = IsRho(p) ? std::clamp(value, 0.0, 1.0) : value;
    }
    ArrayOf(out, p) = std::move(drawn);
  }
  return out;
}

PlatoonParams ResolveVehicles(PlatoonParams params, const VehicleVariation& variation) {
  if (variation.empty()) return params;
  const VehicleTable& table = variation.table;
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(params.n, 0));
  for (const VehicleTable::Row& row : table.rows) {
    if (row.vehicle > params.n && row.line == 0) {
      // A set_vehicle item (simulation_spec.cc), written back from its row.
      std::vector<std::string> cells;
      for (std::size_t c = 0; c < table.columns.size(); ++c) {
        if (std::isnan(row.values[c])) continue;
        cells.push_back(
            fmt::format("{}={}", VehicleParamName(table.columns[c]), FormatNumber(row.values[c])));
      }
      ThrowInvalid("set_vehicle", fmt::format("\"{}:{}\"", row.vehicle, fmt::join(cells, ",")),
                   fmt::format("the vehicle must be a follower 1..N = 1..{}", params.n));
    }
    if (row.vehicle > params.n) {
      ThrowInvalid(fmt::format("vehicle_params ({}, line {})", table.source, row.line),
                   fmt::format("{}", row.vehicle),
                   fmt::format("must be a follower 1..N = 1..{}", params.n));
    }
  }
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    const VehicleParam p = table.columns[c];
    std::vector<double>& values = ArrayOf(params.per_vehicle, p);
    if (values.empty()) {
      values.assign(n, ScalarOf(params, p));
    } else if (values.size() != n) {
      ThrowInvalid(VehicleParamName(p), fmt::format("[{} values]", values.size()),
                   fmt::format("must hold one value per follower, n = {}", params.n));
    }
    for (const VehicleTable::Row& row : table.rows) {
      const double v = row.values[c];
      if (!std::isnan(v)) values[static_cast<std::size_t>(row.vehicle - 1)] = v;
    }
  }
  if (!variation.spread.empty()) {
    params.per_vehicle = SpreadVehicles(params, variation.spread, variation.seed);
  }
  return params;
}

}  // namespace platoon
