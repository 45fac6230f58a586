#pragma once
// The continuous (unwrapped) phase of a transfer function along a frequency grid, as MATLAB's
// bode and python-control report it: TransferFunction::Log gives arg G in (-pi, pi], whose
// jumps of 2 pi draw vertical lines across a Bode plot wherever the phase passes -180 degrees.

#include <cstdint>
#include <vector>

#include "platoon/analysis/frequency.h"

namespace platoon {

// arg G_vehicle(j omega) in degrees at each omega (increasing, > 0), unwrapped: the first value
// is the principal one, and each next one adds the change of the phase from the previous
// frequency, followed by bisection (at the geometric midpoint) until every sub-step turns the
// phase by at most pi/4 (or 40 halvings: a zero or pole on the axis), so that a turn of
// more than pi between two grid points is counted, not folded back.
// `principal` (optional, one per omega): arg G in degrees at omega already computed (a Bode
// table's), so that only the bisection's midpoints are evaluated.
std::vector<double> UnwrappedPhaseDegrees(const TransferFunction& tf, std::int64_t vehicle,
                                          const std::vector<double>& omega,
                                          const std::vector<double>& principal = {});

}  // namespace platoon
