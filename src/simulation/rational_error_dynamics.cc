// The rational method's error dynamics (rational_error_dynamics.h): f = M u + B C (+ E d), the
// leader's drive and forcing, the disturbances' forces as states of the augmented system, the
// ghosts that hold the far value beyond the window, and the frame between the integrated u and
// the user's y.

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "rational_error_dynamics.h"

namespace platoon::rational_detail {

void ErrorDynamics::Apply(const double* u, double* f, std::int64_t lo, std::int64_t hi, Clock c,
                          bool forced) const {
  rhs_.EvaluateRows(u, f, 0.0, lo, hi);
  if (forced) AddForces(f + top_block() * m_, lo, hi, 1.0);
  if (ring_) return;
  if (errors_) {
    AddForcing(f + top_block() * m_, lo, hi, 1.0, c.a);
  } else {
    AddDrive(f + top_block() * m_, lo, hi, 1.0, c);
  }
}

void ErrorDynamics::AddDrive(double* out, std::int64_t lo, std::int64_t hi, double scale,
                             Clock c) const {
  if ((c.z == 0.0 && c.v == 0.0) || lo > 1 || hi < 1) return;
  const CouplingRow r = coupling().row(1);
  out[1] += scale * ((r.gx * r.x.left) * c.z + (r.gv * r.v.left) * c.v);
}

void ErrorDynamics::AddForcing(double* out, std::int64_t lo, std::int64_t hi, double scale,
                               double a0) const {
  if (a0 == 0.0) return;
  if (!third_) {
    for (std::int64_t i = lo; i <= hi; ++i) out[i] += scale * a0;
    return;
  }
  const Coupling& k = coupling();
  for (std::int64_t i = std::max<std::int64_t>(lo, 1); i <= std::min(hi, n_ - 1); ++i) {
    out[i] += scale * (k.interior_row(i).friction * a0);
  }
  for (const Coupling::Neighbours& b : k.BoundaryRows()) {
    if (b.i >= lo && b.i <= hi) out[b.i] += scale * (b.row.friction * a0);
  }
}

void ErrorDynamics::SetForces(const Scenario& scenario, double t) {
  for (const std::int64_t j : forced_) force_[static_cast<std::size_t>(j)] = 0.0;
  forced_.clear();
  constants_.clear();
  sines_.clear();
  for (const Disturbance& d : scenario.disturbances) {
    if (!d.Active(t)) continue;
    if (d.kind == DisturbanceKind::kSine) {
      sines_.push_back({d.vehicle, third_ ? d.amplitude * d.p : d.amplitude, d.p, d.t0});
    } else if (!third_) {
      constants_.push_back({d.vehicle, d.amplitude});
    } else {
      continue;
    }
    if (force_.size() == 0) force_.Reset(static_cast<std::size_t>(m_));
    if (std::find(forced_.begin(), forced_.end(), d.vehicle) == forced_.end()) {
      forced_.push_back(d.vehicle);
    }
  }
  phase_.resize(sines_.size());
  ForcesAt(t);
}

void ErrorDynamics::ForcesAt(double t) {
  if (forced_.empty()) return;
  for (std::size_t k = 0; k < sines_.size(); ++k) {
    const double angle = sines_[k].omega * (t - sines_[k].t0);
    phase_[k] = {std::sin(angle), std::cos(angle)};
  }
  WriteForces();
}

void ErrorDynamics::NextForces(double s) {
  if (sines_.empty()) return;
  for (std::size_t k = 0; k < sines_.size(); ++k) {
    const double sw = s * sines_[k].omega, scale = 1.0 / (1.0 + sw * sw);
    const auto [sine, cosine] = phase_[k];
    phase_[k] = {(sine + sw * cosine) * scale, (cosine - sw * sine) * scale};
  }
  WriteForces();
}

void ErrorDynamics::AddForceRates(double* out, std::int64_t lo, std::int64_t hi, double scale,
                                  double t) const {
  const double sign = force_sign();
  for (const Sine& q : sines_) {
    if (q.vehicle < lo || q.vehicle > hi) continue;
    const double angle = q.omega * (t - q.t0);
    const double rate = third_ ? -q.coefficient * q.omega * std::sin(angle)
                               : q.coefficient * q.omega * std::cos(angle);
    out[q.vehicle] += scale * (sign * rate);
  }
}

void ErrorDynamics::AddForces(double* out, std::int64_t lo, std::int64_t hi, double scale) const {
  const double* d = forces();
  if (d == nullptr) return;
  const double sign = force_sign();
  for (std::int64_t i = lo; i <= hi; ++i) out[i] += scale * (sign * d[i]);
}

void ErrorDynamics::SetGhosts(double* u, std::int64_t lo, std::int64_t hi, Clock c) const {
  if (ring_ || !errors_) return;
  const int blocks = third_ ? 3 : 2;
  for (int b = 0; b < blocks; ++b) {
    if (lo > 1) u[b * m_ + lo - 1] = c.Block(b);
    if (hi < n_) u[b * m_ + hi + 1] = c.Block(b);
  }
}

void ErrorDynamics::WriteForces() {
  for (const std::int64_t j : forced_) force_[static_cast<std::size_t>(j)] = 0.0;
  for (const Constant& c : constants_) force_[static_cast<std::size_t>(c.vehicle)] += c.value;
  for (std::size_t k = 0; k < sines_.size(); ++k) {
    const auto [sine, cosine] = phase_[k];
    force_[static_cast<std::size_t>(sines_[k].vehicle)] +=
        sines_[k].coefficient * (third_ ? cosine : sine);
  }
}

double Frame::Offset(double t, int block) const {
  if (ring) return RingMean(t, block);
  if (!errors) return far.Block(block, t);
  if (block == 2) return a0;  // also at the segment's end, where Leader() has the next a0
  const LeaderState leader = scenario->Leader(t);
  return block == 0 ? leader.z : leader.v;
}

// Order 3: mean'' = w0 e^{-a t}, mean' = v0 + w0 (1 - e^{-a t}) / a,
// mean = z0 + v0 t + w0 (a t - (1 - e^{-a t})) / a^2 (series for small a t, t^2/2 at a = 0).
double Frame::RingMean(double time, int block) const {
  const double t = time - base;
  const double z0 = mean0[0], v0 = mean0[1], w0 = order == 3 ? mean0[2] : 0.0;
  const double x = friction * t;
  const double decay = std::exp(-x);
  const double one_minus = -std::expm1(-x);                      // 1 - e^{-a t}
  const double first = friction > 0 ? one_minus / friction : t;  // integral of e^{-a s}
  const double second = std::abs(x) < 1e-3 ? t * t * (0.5 - x / 6.0 + x * x / 24.0)
                                           : (x - one_minus) / (friction * friction);
  if (block == 0) return z0 + v0 * t + w0 * second;
  if (block == 1) return v0 + w0 * first;
  return w0 * decay;
}

// The rows the dynamics act on: the window's, without the path leader (u_0 = 0).
VehicleRange DynamicRows(const ActiveWindow& window, bool ring, std::int64_t n) {
  if (ring) return {0, n};
  const VehicleRange span = window.span();
  return {std::max<std::int64_t>(span.first, 1), span.last};
}

}  // namespace platoon::rational_detail
