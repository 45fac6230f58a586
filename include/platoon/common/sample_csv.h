#pragma once
// A file of time samples (--leader-file, the sampled disturbance): a CSV whose header names the
// time column t and one value column, then one row t,value per line, as common/csv_table.h
// splits them. The rules, checked here with the line and column of the first that fails:
// exactly two cells per line, numbers that are finite, times strictly increasing, at least 2
// rows (blank lines are skipped).

#include <string>
#include <string_view>
#include <vector>

namespace platoon {

struct SampleCsv {
  std::string column;  // the header's value column, one of the allowed names
  std::vector<double> t, value;
};

// Reads `path` (recorded as an input of the run: no output may overwrite it) and checks it.
// Throws std::invalid_argument
//   <field> = "<path>" is invalid: line <L>, column "<c>": <rule>
// (or without line and column for a file that cannot be read). `columns` lists the value
// columns the header may name, `meaning` says what each is, for the header's message.
SampleCsv ReadSampleCsv(std::string_view field, const std::string& path,
                        const std::vector<std::string>& columns, std::string_view meaning);

// A one-column file: the header `column`, then one number per line (blank lines skipped), at
// least one, each finite. The same errors, with the line; the order is kept.
std::vector<double> ReadValueCsv(std::string_view field, const std::string& path,
                                 std::string_view column);

}  // namespace platoon
