#pragma once
// CSV of sampled trajectories: header "t,e_1,x_1,...", one row per sample time, numbers in
// the shortest form that parses back to the same double.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"

namespace platoon {

class CsvTrajectoryWriter {
 public:
  CsvTrajectoryWriter(std::ostream& out, std::vector<std::int64_t> vehicles,
                      std::vector<Quantity> quantities);
  void WriteHeader();
  void WriteRow(const StateView& state);
  std::int64_t rows() const { return rows_; }

 private:
  std::ostream& out_;
  std::vector<std::int64_t> vehicles_;
  std::vector<Quantity> quantities_;
  std::string line_;
  std::int64_t rows_ = 0;
};

}  // namespace platoon
