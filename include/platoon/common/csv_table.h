#pragma once
// Reading back the CSV files the project writes (sweeps, figure data): plain comma-separated
// cells, no quoting (the project never writes commas inside a cell).

#include <string>
#include <vector>

namespace platoon {

// Cells of one line; a trailing comma gives a trailing empty cell.
std::vector<std::string> SplitCsvLine(const std::string& line);

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // The named column as numbers; empty cells are NaN. Throws std::invalid_argument if absent.
  std::vector<double> Column(const std::string& name) const;
};

// Throws std::invalid_argument naming the file when it cannot be read.
CsvTable ReadCsvTable(const std::string& path);

}  // namespace platoon
