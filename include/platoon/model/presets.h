#pragma once
// Named members of the model family (model/family.h), each with its source. A preset sets the
// model fields below; options given with it override it.
//
//   paper       the paper's optimized platoon (Section 8): plant paper, a = 2, gx = 6.2,
//               gv = 10, rho_x = 1/2, rho_v = 0.4, no headway.
//   acc         ACC by predecessor following: lag plant tau = 0.1 s, kp = gx = 0.2, kd = gv = 0.7,
//               h = 1.5 s, rho_x = rho_v = 0. String unstable at this headway: with these gains
//               the smallest string-stable headway is about 3.2 s, which is why CACC exists.
//   ploeg-cacc  Ploeg et al., "Design and experimental evaluation of cooperative adaptive cruise
//               control", ITSC 2011: the same vehicle and gains with h = 0.5 s and the
//               feedforward of the predecessor's input (string stable).

#include <string_view>

#include "platoon/model/platoon_params.h"

namespace platoon {

enum class Preset { kPaper, kAcc, kPloegCacc };

std::string_view PresetName(Preset preset);  // "paper", "acc", "ploeg-cacc"
Preset ParsePreset(std::string_view field, std::string_view text);

// Sets the model fields of the preset (and clears their per-vehicle lists); n, the topology and
// the leader coupling are left as they are.
void ApplyPreset(Preset preset, PlatoonParams& params);

}  // namespace platoon
