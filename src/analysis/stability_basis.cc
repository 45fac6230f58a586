#include "platoon/analysis/stability_basis.h"

namespace platoon {

std::string_view StabilityBasisName(StabilityBasis basis) {
  switch (basis) {
    case StabilityBasis::kVehicleBlocks:
      return "vehicle blocks";
    case StabilityBasis::kArgument:
      return "argument principle";
    case StabilityBasis::kDense:
      return "dense spectrum";
    case StabilityBasis::kCircularModes:
      return "circular modes";
    case StabilityBasis::kUndecided:
      return "undecided";
  }
  return "undecided";
}

}  // namespace platoon
