#include "platoon/io/trajectory_csv.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

namespace platoon {

CsvTrajectoryWriter::CsvTrajectoryWriter(std::ostream& out, std::vector<std::int64_t> vehicles,
                                         std::vector<Quantity> quantities)
    : out_(out), vehicles_(std::move(vehicles)), quantities_(std::move(quantities)) {}

void CsvTrajectoryWriter::WriteHeader() {
  line_.assign(1, 't');
  for (std::int64_t i : vehicles_) {
    for (Quantity q : quantities_)
      fmt::format_to(std::back_inserter(line_), ",{}_{}", QuantityName(q), i);
  }
  line_ += '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
}

void CsvTrajectoryWriter::WriteRow(const StateView& state) {
  line_.clear();
  auto it = std::back_inserter(line_);
  fmt::format_to(it, "{}", state.t());
  for (std::int64_t i : vehicles_) {
    for (Quantity q : quantities_) {
      if (q == Quantity::kGap && i == 0) {  // the leader has no predecessor: an empty cell
        line_ += ',';
        continue;
      }
      const double value = q == Quantity::kSpacingError ? state.e(i)
                           : q == Quantity::kPosition   ? state.x(i)
                           : q == Quantity::kVelocity   ? state.v(i)
                           : q == Quantity::kGap        ? state.g(i)
                                                        : state.a(i);
      // The driver stops a run whose state leaves the divergence bound, so this is the last
      // line of defence: no inf or NaN ever reaches a file.
      if (!std::isfinite(value)) {
        throw std::runtime_error(
            fmt::format("{}_{} at t = {} is not a finite number; the row "
                        "is not written",
                        QuantityName(q), i, state.t()));
      }
      fmt::format_to(it, ",{}", value);
    }
  }
  line_ += '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  ++rows_;
}

}  // namespace platoon
