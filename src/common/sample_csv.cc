#include "platoon/common/sample_csv.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "platoon/common/csv_table.h"
#include "platoon/common/input_file.h"
#include "platoon/common/validation.h"

namespace platoon {

SampleCsv ReadSampleCsv(std::string_view field, const std::string& path,
                        const std::vector<std::string>& columns, std::string_view meaning) {
  const std::string quoted = fmt::format("\"{}\"", path);
  const std::string text = PlainText(ReadRegularFile(field, path));
  const auto fail = [&](std::size_t line, std::string_view column, std::string_view rule) {
    ThrowInvalid(field, quoted,
                 line == 0 ? std::string(rule)
                           : fmt::format("line {}, column \"{}\": {}", line, column, rule));
  };
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  bool header = true;
  SampleCsv out;
  std::vector<std::string> quoted_columns;
  for (const std::string& c : columns) quoted_columns.push_back(fmt::format("t,{}", c));
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> cells = SplitCsvLine(line);
    for (std::string& cell : cells) {
      const auto first = cell.find_first_not_of(" \t");
      const auto last = cell.find_last_not_of(" \t");
      cell = first == std::string::npos ? std::string() : cell.substr(first, last - first + 1);
    }
    if (header) {
      header = false;
      if (cells.size() != 2 || cells[0] != "t" ||
          std::find(columns.begin(), columns.end(), cells[1]) == columns.end()) {
        fail(number, cells.empty() ? "" : cells[0],
             fmt::format("the header must be {} ({}), not \"{}\"", fmt::join(quoted_columns, " or "),
                         meaning, line));
      }
      out.column = cells[1];
      continue;
    }
    if (cells.size() != 2) {
      fail(number, cells.size() > 2 ? cells[2] : "", fmt::format("must hold 2 cells (t,{}), not {}",
                                                                out.column, cells.size()));
    }
    double values[2];
    for (int c = 0; c < 2; ++c) {
      const std::string& cell = cells[static_cast<std::size_t>(c)];
      const std::string_view name = c == 0 ? std::string_view("t") : std::string_view(out.column);
      char* end = nullptr;
      values[c] = cell.empty() ? NAN : std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size()) {
        fail(number, name, fmt::format("\"{}\" must be a number", cell));
      }
      if (!std::isfinite(values[c])) fail(number, name, fmt::format("{} must be finite", cell));
    }
    if (!out.t.empty() && !(values[0] > out.t.back())) {
      fail(number, "t", fmt::format("times must increase strictly (previous {}, here {})",
                                    FormatNumber(out.t.back()), FormatNumber(values[0])));
    }
    out.t.push_back(values[0]);
    out.value.push_back(values[1]);
  }
  if (header) fail(0, "", "is empty: it needs a header t,<column> and at least 2 rows");
  if (out.t.size() < 2) {
    fail(0, "", fmt::format("must hold at least 2 samples below its header (it has {})",
                            out.t.size()));
  }
  return out;
}

std::vector<double> ReadValueCsv(std::string_view field, const std::string& path,
                                 std::string_view column) {
  const std::string quoted = fmt::format("\"{}\"", path);
  const std::string text = PlainText(ReadRegularFile(field, path));
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  bool header = true;
  std::vector<double> out;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    const std::string cell = line.substr(first, line.find_last_not_of(" \t") - first + 1);
    if (header) {
      header = false;
      if (cell != column) {
        ThrowInvalid(field, quoted,
                     fmt::format("line {}: the header must be {} (one value per line), not \"{}\"",
                                 number, column, cell));
      }
      continue;
    }
    char* end = nullptr;
    const double value = std::strtod(cell.c_str(), &end);
    if (end != cell.c_str() + cell.size()) {
      ThrowInvalid(field, quoted,
                   fmt::format("line {}, column \"{}\": \"{}\" must be a number", number, column, cell));
    }
    if (!std::isfinite(value)) {
      ThrowInvalid(field, quoted,
                   fmt::format("line {}, column \"{}\": {} must be finite", number, column, cell));
    }
    out.push_back(value);
  }
  if (out.empty()) {
    ThrowInvalid(field, quoted, fmt::format("must hold a header {} and at least one value", column));
  }
  return out;
}

}  // namespace platoon
