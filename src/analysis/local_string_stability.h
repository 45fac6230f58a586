#pragma once
// Internal to the H-infinity search of the analysis layer: local string stability, the largest
// ||G_k / G_{k-1}||_inf of the gap output (local_string_stability.cc), which ComputeHinf
// reports.

#include <cstdint>
#include <functional>
#include <vector>

#include "platoon/analysis/frequency.h"

namespace platoon::frequency_detail {

// Thrown by the searches of ComputeHinf when their `stop` says stop (polled before every
// evaluation of O(N) work, so a stop ends the search within a few milliseconds); ComputeHinf
// returns with `stopped`.
struct StopRequested {};
inline void PollStop(const std::function<bool()>& stop) {
  if (stop && stop()) throw StopRequested{};
}

StringStability LocalStringStability(const TransferFunction& tf, const std::vector<double>& grid,
                                     std::int64_t* evaluations,
                                     const std::function<bool()>& stop = {});

}  // namespace platoon::frequency_detail
