#include "platoon/analysis/frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/common/validation.h"

// The frequency domain of analysis/frequency.h, one idea a file:
//   frequency.cc                 inputs, outputs and options (this file);
//   scaled_complex.h             the shared complex type and constants, complex numbers m 2^e;
//   transfer_rows.h              the rows of P(s) at one s, the identical-vehicle roots;
//   transfer_function.cc         TransferFunction: construction, the banded solves, the ring's
//                                mode sum; CircularModeTransfer;
//   transfer_continuants.cc      TransferFunction on the path: the continuant recurrences in
//                                SIMD lanes, the closed-form screen, the gap ratios;
//   frequency_stability.cc       DecideFrequencyStability: the path's argument principle and
//                                dense spectrum, the ring's verdict;
//   phase_tracker.h/cc           the argument principle on the phase of a determinant;
//   ring_stability.cc            DecideRingStability (ring_stability.h): the circular modes,
//                                the cyclic continuant of per-vehicle rings;
//   brent_search.h               Brent's minimizer, one proposal at a time;
//   hinf_norm.cc                 FrequencyGrid, ComputeHinf: the search for the norms' peaks;
//   local_string_stability.h/cc  the norms of the gap ratios (ComputeHinf's string stability);
//   hinf_growth.cc               ComputeHinfGrowth: the norm's growth with N.

namespace platoon {

// ---------------------------------------------------------------------------------------------
// Inputs and outputs

FrequencyInput FrequencyInput::Parse(std::string_view field, std::string_view text) {
  if (text == "leader") return {};
  constexpr std::string_view prefix = "disturbance:";
  if (text.substr(0, prefix.size()) == prefix) {
    // J is a vehicle index, written as an integer: "3.0" or "3e0" is refused like any other
    // float where an integer is meant.
    std::string_view number = text.substr(prefix.size());
    number.remove_prefix(std::min(number.find_first_not_of(" \t"), number.size()));
    number.remove_suffix(number.size() - (number.find_last_not_of(" \t") + 1));
    std::int64_t j = -1;
    const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), j);
    if (number.empty() || ec != std::errc() || ptr != number.data() + number.size() || j < 0) {
      ThrowInvalid(field, fmt::format("\"{}\"", text),
                   "the disturbance vehicle J in disturbance:J must be an integer >= 0 (a "
                   "vehicle index)");
    }
    return {Kind::kDisturbance, j};
  }
  ThrowInvalid(field, fmt::format("\"{}\"", text),
               "must be \"leader\" or \"disturbance:J\" (the force on vehicle J)");
}

std::string FrequencyInput::Name() const {
  return kind == Kind::kLeader ? std::string("leader") : fmt::format("disturbance:{}", vehicle);
}

FrequencyOutput ParseFrequencyOutput(std::string_view field, std::string_view text) {
  if (text == "position") return FrequencyOutput::kPosition;
  if (text == "error") return FrequencyOutput::kError;
  if (text == "gap") return FrequencyOutput::kGap;
  ThrowInvalid(field, fmt::format("\"{}\"", text),
               "must be \"position\" (Z_i), \"error\" (Z_0 - Z_i) or \"gap\" (Z_{i-1} - Z_i)");
}

std::string_view FrequencyOutputName(FrequencyOutput output) {
  switch (output) {
    case FrequencyOutput::kPosition:
      return "position";
    case FrequencyOutput::kError:
      return "error";
    case FrequencyOutput::kGap:
      return "gap";
  }
  return "position";
}

Applicability FrequencyResponseApplies(const PlatoonParams& params, const FrequencyInput& input) {
  // The tridiagonal rows here are the paper member's; the other members' transfer functions
  // are FamilyTransfer (analysis/family_frequency.h).
  if (Applicability member = PaperMemberApplies(params); !member) return member;
  if (params.topology == Topology::kCircular) {
    if (input.kind == FrequencyInput::Kind::kLeader) {
      return Applicability::No("input", "\"leader\"",
                               "the leader input needs a driven leader (topology \"path\"); on "
                               "the ring use disturbance:J");
    }
    return CircularSpectrumApplies(params);
  }
  return Applicability::Yes();
}

void FrequencyOptions::Validate() const {
  const bool automatic = omega_min == 0.0 && omega_max == 0.0;
  if (!automatic) {
    RequirePositive("omega_min", omega_min);
    RequirePositive("omega_max", omega_max);
    if (!(omega_min < omega_max)) {
      ThrowInvalid("omega_min", omega_min,
                   fmt::format("must be < omega_max = {}", FormatNumber(omega_max)));
    }
  }
  if (points != 0 && (points < 2 || points > 10000000)) {
    ThrowInvalid("points", fmt::format("{}", points), "must be in [2, 1e7] (or 0: automatic)");
  }
  if (automatic != (points == 0)) {
    ThrowInvalid("points", fmt::format("{}", points),
                 "the grid is given as omega_min, omega_max and points together (all three "
                 "0 for the automatic grid)");
  }
  RequireAtLeast("dense_cap", dense_cap, 1);
  RequireAtLeast("threads", threads, 0);
}

}  // namespace platoon
