#pragma once
// The grid of a parameter sweep: axes of model parameters, the grid size, and the map from a
// point index to its parameters and coordinates (mixed radix, last axis fastest).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/vehicle_params.h"

namespace platoon {

// A model parameter a sweep can vary: a field of PlatoonParams (`set`) or of the per-vehicle
// draw (`vary`: a spread or the seed, VehicleVariation); exactly one of the two is set.
struct SweepableParam {
  std::string_view name;  // as in --param and the CSV header
  std::string_view help;
  bool integer = false;  // coordinates are written without a decimal point
  void (*set)(PlatoonParams& params, double value) = nullptr;
  void (*vary)(VehicleVariation& variation, double value) = nullptr;
};

// friction, rho_v, rho_x, gx, gv, n, leader_coupling, the model family's headway, tau,
// look_ahead, look_ahead_weight_2, look_ahead_weight_3, then spread_friction, spread_gx,
// spread_gv, spread_rho_x, spread_rho_v, spread_tau and seed, in this order.
const std::vector<SweepableParam>& SweepableParams();

struct SweepAxis {
  std::string param;  // one of SweepableParams()
  std::vector<double> values;
};

// `spec` is "start:stop:count" (count >= 1 evenly spaced values, both ends included) or a
// comma-separated list. Throws std::invalid_argument naming `field` (default
// "values (<param>)"), the value and the rule. An integer parameter (n, look_ahead, seed) is
// refused from 2^53 on, where a double no longer holds every integer (2^53 + 1 would read as
// 2^53); 2^53 itself is taken when written in digits.
SweepAxis ParseSweepAxis(std::string_view param, std::string_view spec,
                         std::string_view field = {});

// The most points a sweep may have (every point keeps its finished row in memory).
inline constexpr std::int64_t kMaxSweepPoints = 1'000'000'000;

// The number of grid points, the product of the axis lengths (1 for no axes). Throws
// std::invalid_argument "grid size = <size> is invalid: must be at most 1000000000 points ..."
// when the product exceeds kMaxSweepPoints, also where it would overflow std::int64_t.
std::int64_t GridSize(const std::vector<SweepAxis>& axes);

// One grid point.
struct SweepPoint {
  std::int64_t index = 0;
  std::vector<double> coordinates;  // the value of each axis, in axis order
  PlatoonParams params;             // the base with the swept fields set, vehicles resolved
};

// The grid: `base` with the fields of `axes` varied over the Cartesian product of their
// values. Point `index` has the axis positions i_0 .. i_{K-1} with
//   index = sum_k i_k * prod_{j > k} len_j,
// so the last axis runs fastest and the order is the same on every machine and thread.
// With a per-vehicle `variation` (a table, a spread, a seed; any of them swept) every point's
// vehicles are ResolveVehicles(point's params, point's variation): the table is laid over the
// point's nominal values and the spread drawn with the point's seed, so a sweep over `seed` is
// a Monte Carlo over the draw.
class SweepPlan {
 public:
  // Checks the axes: at least one, each a sweepable parameter swept once with at least one
  // value and no value twice (rows are found again on --resume by their coordinates, so a
  // repeated value is refused rather than computed again on every resume), the grid size
  // (GridSize), and that a swept seed has a spread to draw. Throws
  // std::invalid_argument naming the field. The points' parameters are checked by
  // ValidatePoints().
  SweepPlan(PlatoonParams base, std::vector<SweepAxis> axes, VehicleVariation variation = {});

  const PlatoonParams& base() const { return base_; }
  const VehicleVariation& variation() const { return variation_; }
  const std::vector<SweepAxis>& axes() const { return axes_; }
  std::int64_t size() const { return size_; }

  // The point's axis positions i_k; throws std::out_of_range unless 0 <= index < size().
  std::vector<std::int64_t> Positions(std::int64_t index) const;
  // The inverse of Positions(); throws std::out_of_range for a position outside its axis.
  std::int64_t Index(const std::vector<std::int64_t>& positions) const;
  std::vector<double> Coordinates(std::int64_t index) const;
  PlatoonParams Params(std::int64_t index) const;
  SweepPoint Point(std::int64_t index) const;
  // Sets the swept fields of `params` to those of point `index` and leaves the others, so that
  // one copy of the base serves a pass over many points.
  void Apply(std::int64_t index, PlatoonParams& params) const;

  // The coordinates as CSV cells ("n" as an integer, others as shortest round-trip numbers),
  // joined by commas: the key of the point's row.
  std::string CoordinateKey(std::int64_t index) const;
  // The point for people: "friction = 1.6, n = 100".
  std::string Describe(std::int64_t index) const;

  // PlatoonParams::Validate() at every point (O(size) cheap checks); the first failure is
  // rethrown as std::invalid_argument, its message followed by the point's coordinates.
  void ValidatePoints() const;

 private:
  PlatoonParams base_;
  VehicleVariation variation_;
  bool resolves_ = false;  // a variation or a swept spread/seed: resolve every point
  std::vector<SweepAxis> axes_;
  std::vector<const SweepableParam*> params_;  // per axis
  std::vector<std::int64_t> strides_;          // per axis: prod_{j > k} len_j
  std::int64_t size_ = 1;
};

}  // namespace platoon
