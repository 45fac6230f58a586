#pragma once
// Internal to the H-infinity search of the analysis layer: local string stability, the largest
// ||G_k / G_{k-1}||_inf of the gap output (local_string_stability.cc), which ComputeHinf
// reports.

#include <cstdint>
#include <vector>

#include "platoon/analysis/frequency.h"

namespace platoon::frequency_detail {

StringStability LocalStringStability(const TransferFunction& tf, const std::vector<double>& grid,
                                     std::int64_t* evaluations);

}  // namespace platoon::frequency_detail
