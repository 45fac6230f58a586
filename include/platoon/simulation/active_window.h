#pragma once
// The active window: the vehicles whose state an integrator computes. A disturbance travels
// along the platoon at finite speed (the wave speeds c+, c- of eq. velc), so in a large platoon
// most vehicles are still in the far field: they move exactly as they started, at rest or with
// the platoon's initial velocity (FarField), and cost nothing. The integrators grow the window
// as the front moves; how each keeps the result exact is stated with it (stepper.h).

#include <array>
#include <cstdint>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"

namespace platoon {

// Vehicles first..last, inclusive.
struct VehicleRange {
  std::int64_t first = 0, last = -1;
};

// Every vehicle outside the window moves uniformly, z_i(t) = velocity t, z_i' = velocity,
// z_i'' = 0 (its initial position is z_i(0) = 0 in every scenario).
struct FarField {
  double velocity = 0.0;
  double z(double t) const { return velocity * t; }
  // Block b (0: z, 1: z', 2: z'') of the far field's state at t.
  double Block(int b, double t) const { return b == 0 ? z(t) : b == 1 ? velocity : 0.0; }
};

// A set of consecutive vehicles of a platoon of `vehicles` members (indices 0..vehicles-1);
// cyclic on the ring, where vehicle N neighbours vehicle 0. It only grows.
class ActiveWindow {
 public:
  ActiveWindow() = default;
  // The empty window (Full(): every vehicle).
  ActiveWindow(std::int64_t vehicles, bool cyclic) : vehicles_(vehicles), cyclic_(cyclic) {}
  static ActiveWindow Full(std::int64_t vehicles, bool cyclic);

  bool empty() const { return length_ == 0; }
  bool full() const { return length_ == vehicles_; }
  std::int64_t size() const { return length_; }
  std::int64_t vehicles() const { return vehicles_; }
  bool cyclic() const { return cyclic_; }
  bool Contains(std::int64_t i) const {
    const std::int64_t d = i - start_;
    return d >= 0 ? d < length_ : d + vehicles_ < length_;
  }

  // Grows the window to the smallest one that holds it and vehicles i - margin .. i + margin
  // (clipped to 0..N on the path; on the ring the shorter way round).
  void Cover(std::int64_t i, std::int64_t margin);

  // The window as at most two increasing index ranges (two when it wraps past vehicle N).
  struct Ranges {
    std::array<VehicleRange, 2> range;
    int count = 0;
    const VehicleRange* begin() const { return range.data(); }
    const VehicleRange* end() const { return range.data() + count; }
  };
  Ranges ranges() const;
  // The vehicles outside the window, likewise.
  Ranges outside() const;

  // The first and the last vehicle along the window for which nonzero(i) holds, scanning
  // inwards from both ends (so O(1) when the edges are occupied); {-1, -1} when none does.
  template <class Pred>
  VehicleRange Extent(Pred nonzero) const {
    std::int64_t p = 0;
    while (p < length_ && !nonzero(At(p))) ++p;
    if (p == length_) return {-1, -1};
    std::int64_t q = length_ - 1;
    while (q > p && !nonzero(At(q))) --q;
    return {At(p), At(q)};
  }

  // The path's window as one range (the path's windows never wrap).
  VehicleRange span() const { return {start_, start_ + length_ - 1}; }

 private:
  std::int64_t At(std::int64_t p) const {
    const std::int64_t i = start_ + p;
    return i < vehicles_ ? i : i - vehicles_;
  }
  std::int64_t vehicles_ = 0, start_ = 0, length_ = 0;
  bool cyclic_ = false;
};

// The far field of a scenario: its followers' initial uniform motion (a profile's velocity at
// t = 0; at rest otherwise).
FarField ScenarioFarField(const Scenario& scenario);

// The scenario seen from its far field: the same, with a profile's velocities less the far
// field's, so that every vehicle the leader has not yet reached is exactly at rest (z = 0).
// The integrators run this one; the user's state is it plus the far field.
Scenario RelativeScenario(const Scenario& scenario);

// True when the leader of a relative scenario (path) ever leaves the rest state, so that it
// drives row 1 of the platoon (and every row under leader coupling).
bool LeaderDrives(const Scenario& relative);

// The smallest window that holds, with `margin` vehicles around them, the vehicles whose
// initial state y0 (blocks of N+1) differs from the far field's at t = 0 (empty when none
// does).
ActiveWindow InitialSupport(const PlatoonParams& params, const std::vector<double>& y0,
                            FarField far, std::int64_t margin);

// Writes the far field's state at t into the entries of every vehicle outside the window
// (blocks of N+1, `blocks` of them; the path leader, whose state is the scenario's, is left
// as it is).
void FillFarField(const ActiveWindow& window, FarField far, double t, int blocks, double* y);

}  // namespace platoon
