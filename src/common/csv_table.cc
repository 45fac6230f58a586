#include "platoon/common/csv_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "platoon/common/validation.h"

namespace platoon {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::vector<double> CsvTable::Column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) {
    throw std::invalid_argument(EscapeControl(fmt::format("column \"{}\" is missing", name)));
  }
  const auto k = static_cast<std::size_t>(it - header.begin());
  std::vector<double> out;
  for (const auto& r : rows) {
    out.push_back(k >= r.size() || r[k].empty() ? NAN : std::strtod(r[k].c_str(), nullptr));
  }
  return out;
}

CsvTable ReadCsvTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(EscapeControl(fmt::format("\"{}\" cannot be read", path)));
  CsvTable t;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      t.header = SplitCsvLine(line);
      first = false;
    } else {
      t.rows.push_back(SplitCsvLine(line));
    }
  }
  return t;
}

}  // namespace platoon
