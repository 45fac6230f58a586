#pragma once
// Where the per-vehicle parameters of a platoon come from (PlatoonParams::per_vehicle): a table
// of per-vehicle values (the --vehicle-params CSV) laid over the scalars and comma lists, and a
// reproducible random spread around those nominal values.
//
// Resolution, in this order (ResolveVehicles):
//   1. the nominal value of follower i is its entry of the comma list / TOML array where given,
//      else the scalar option;
//   2. each cell of the table replaces the nominal value of its vehicle and column;
//   3. each parameter p with a spread s_p > 0 is drawn, for every follower i = 1..N, uniformly
//      in nominal_i x [1 - s_p, 1 + s_p] (rho_x, rho_v then clipped to [0, 1]).
// The draw does not depend on the platform or the standard library: it uses SplitMix64 (written
// out below) and its own map to [0, 1). Each parameter has its own stream, so vehicle i's draw of
// gx is the same whatever other parameters are spread, and vehicles 1..N of a platoon are the
// first N vehicles of any larger one with the same seed.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

// SplitMix64 (G. Steele, D. Lea, C. Flood, OOPSLA 2014; S. Vigna's splitmix64.c): the state
// advances by the golden-ratio increment and each output is the state through the MurmurHash3
// finalizer variant. Seed 1234567 gives 6457827717110365317, 3203168211198807973, ...
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

// The top 53 bits as a double in [0, 1): (bits >> 11) 2^-53, exact.
inline double UnitInterval(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

// The per-vehicle parameters, in the fixed order of the spread streams and of the CSV columns.
// tau (the lag plant's time constant, model/family.h) came last, so the streams of the first
// five are those they always were.
// The delays (PlatoonParams::sensing_delay, ...) came after tau, likewise.
enum class VehicleParam {
  kFriction,
  kGx,
  kGv,
  kRhoX,
  kRhoV,
  kTau,
  kSensingDelay,
  kCommDelay,
  kActuationDelay
};
inline constexpr std::array<VehicleParam, 9> kVehicleParams = {
    VehicleParam::kFriction,     VehicleParam::kGx,        VehicleParam::kGv,
    VehicleParam::kRhoX,         VehicleParam::kRhoV,      VehicleParam::kTau,
    VehicleParam::kSensingDelay, VehicleParam::kCommDelay, VehicleParam::kActuationDelay};
// "friction", "gx", "gv", "rho_x", "rho_v", "tau", "sensing_delay", "comm_delay",
// "actuation_delay"
std::string_view VehicleParamName(VehicleParam p);
// The parameter called `name`, or false.
bool FindVehicleParam(std::string_view name, VehicleParam& p);
std::vector<double>& ArrayOf(VehicleArrays& arrays, VehicleParam p);
const std::vector<double>& ArrayOf(const VehicleArrays& arrays, VehicleParam p);
double& ScalarOf(PlatoonParams& params, VehicleParam p);
double ScalarOf(const PlatoonParams& params, VehicleParam p);

// The relative half-widths s_p of the uniform spread, each in [0, 1); 0: not drawn.
struct VehicleSpread {
  std::array<double, kVehicleParams.size()> s{};  // by VehicleParam

  double& operator[](VehicleParam p) { return s[static_cast<std::size_t>(p)]; }
  double operator[](VehicleParam p) const { return s[static_cast<std::size_t>(p)]; }
  bool empty() const;
  // Throws std::invalid_argument "spread = gx=<s> is invalid: ..." unless 0 <= s < 1.
  void Validate() const;
};

// Per-vehicle values for some vehicles and some parameters (the rows of a --vehicle-params
// file). A NaN cell is not given: that vehicle keeps its nominal value.
struct VehicleTable {
  std::string source;                 // the file, for messages and the JSON
  std::vector<VehicleParam> columns;  // distinct
  struct Row {
    std::int64_t vehicle = 0;    // >= 1; distinct; <= N is checked by ResolveVehicles
    std::vector<double> values;  // one per column
    std::int64_t line = 0;       // in the source, for messages
  };
  std::vector<Row> rows;
  bool empty() const { return columns.empty() && rows.empty(); }
};

// Parses CSV text: a header `vehicle,` then any subset of friction, gx, gv, rho_x, rho_v; one
// row per listed vehicle, cells trimmed, empty cells not given, blank lines skipped. Numbers
// must be finite and rho_x, rho_v in [0, 1]. Throws std::invalid_argument
// "vehicle_params (<source>, line L[, column C]) = <value> is invalid: <rule>" for a missing or
// unknown column, a repeated column, a wrong cell count, a vehicle that is not an integer >= 1,
// a repeated vehicle, a non-number.
// The file itself is read by ReadVehicleTable (io/vehicle_table_file.h).
VehicleTable ParseVehicleTable(std::string source, std::string_view text);

// Everything that turns the scalars and lists of PlatoonParams into the per-vehicle values.
struct VehicleVariation {
  VehicleTable table;
  VehicleSpread spread;
  std::uint64_t seed = 0;
  bool empty() const { return table.empty() && spread.empty(); }
};

// The spread of `spread` drawn around the nominal values of `nominal` (per_vehicle entries where
// given, else the scalars): a pure function of its arguments. Parameter p's stream is
// SplitMix64(k_p), where k_0..k_5 are the first six outputs of SplitMix64(seed) in VehicleParam
// order; follower i = 1..N takes the stream's i-th output x and the value
//   nominal_i * fma(s_p, 2 u - 1, 1),   u = UnitInterval(x)
// (2 u - 1 is exact, and the explicit fma leaves no rounding to the compiler). Parameters
// without spread keep nominal.per_vehicle's array (possibly empty). Throws as
// VehicleSpread::Validate.
VehicleArrays SpreadVehicles(const PlatoonParams& nominal, const VehicleSpread& spread,
                             std::uint64_t seed);

// `params` with the table laid over its nominal values and then the spread drawn (the order of
// the file comment). A table row for a vehicle > N throws "vehicle_params (<source>, line L) =
// <vehicle> is invalid: must be a follower 1..N = 1..<n>"; per-vehicle lists of the wrong length
// throw as PlatoonParams::Validate. An empty variation returns `params` unchanged.
PlatoonParams ResolveVehicles(PlatoonParams params, const VehicleVariation& variation);

}  // namespace platoon
