#include "platoon/simulation/active_window.h"

#include <algorithm>

namespace platoon {

ActiveWindow ActiveWindow::Full(std::int64_t vehicles, bool cyclic) {
  ActiveWindow w(vehicles, cyclic);
  w.length_ = vehicles;
  return w;
}

void ActiveWindow::Cover(std::int64_t i, std::int64_t margin) {
  const std::int64_t m = vehicles_;
  if (full()) return;
  if (!cyclic_) {
    const std::int64_t lo = std::max<std::int64_t>(0, i - margin);
    const std::int64_t hi = std::min<std::int64_t>(m - 1, i + margin);
    if (empty()) {
      start_ = lo;
      length_ = hi - lo + 1;
      return;
    }
    const std::int64_t first = std::min(start_, lo);
    const std::int64_t last = std::max(start_ + length_ - 1, hi);
    start_ = first;
    length_ = last - first + 1;
    return;
  }
  if (2 * margin + 1 >= m) {
    start_ = 0;
    length_ = m;
    return;
  }
  const std::int64_t lo = ((i - margin) % m + m) % m;
  const std::int64_t len = 2 * margin + 1;
  if (empty()) {
    start_ = lo;
    length_ = len;
    return;
  }
  // The union as an arc from start_, with the new arc placed at each of its two positions
  // relative to it; the shorter cover wins.
  std::int64_t best_start = 0, best_length = m;
  for (const std::int64_t offset : {lo - start_, lo - start_ - m, lo - start_ + m}) {
    const std::int64_t first = std::min<std::int64_t>(0, offset);
    const std::int64_t last = std::max(length_ - 1, offset + len - 1);
    if (last - first + 1 < best_length) {
      best_length = last - first + 1;
      best_start = start_ + first;
    }
  }
  start_ = best_length >= m ? 0 : (best_start % m + m) % m;
  length_ = std::min(best_length, m);
}

ActiveWindow::Ranges ActiveWindow::ranges() const {
  Ranges r;
  if (length_ == 0) return r;
  const std::int64_t end = start_ + length_;  // one past the last, unwrapped
  if (end <= vehicles_) {
    r.range[r.count++] = {start_, end - 1};
  } else {
    r.range[r.count++] = {0, end - vehicles_ - 1};
    r.range[r.count++] = {start_, vehicles_ - 1};
  }
  return r;
}

ActiveWindow::Ranges ActiveWindow::outside() const {
  Ranges r;
  if (length_ == vehicles_) return r;
  if (length_ == 0) {
    r.range[r.count++] = {0, vehicles_ - 1};
    return r;
  }
  const std::int64_t end = start_ + length_;
  if (end <= vehicles_) {
    if (start_ > 0) r.range[r.count++] = {0, start_ - 1};
    if (end < vehicles_) r.range[r.count++] = {end, vehicles_ - 1};
  } else {
    r.range[r.count++] = {end - vehicles_, start_ - 1};
  }
  return r;
}

FarField ScenarioFarField(const Scenario& scenario) {
  FarField far;
  if (scenario.kind == ScenarioKind::kProfile || scenario.kind == ScenarioKind::kPositions) {
    far.velocity = scenario.BaseLeader(0.0).v;
  }
  return far;
}

Scenario RelativeScenario(const Scenario& scenario) {
  Scenario relative = scenario;
  const double v = ScenarioFarField(scenario).velocity;
  if (v != 0.0) {
    for (ProfilePoint& p : relative.profile) p.v -= v;
    if (relative.kind == ScenarioKind::kPositions) relative.positions_drift += v;
  }
  return relative;
}

bool LeaderDrives(const Scenario& relative) {
  if (relative.sine_amplitude != 0.0) return true;
  switch (relative.kind) {
    case ScenarioKind::kLeaderStep:
      return relative.leader_velocity != 0.0;
    case ScenarioKind::kInitial:
      return relative.vehicle == 0 && relative.delta != 0.0;
    case ScenarioKind::kProfile:
      for (const ProfilePoint& p : relative.profile) {
        if (p.v != 0.0) return true;
      }
      return false;
    case ScenarioKind::kPositions:
      return true;  // the spline, less its initial velocity, is not at rest unless linear
  }
  return true;
}

ActiveWindow InitialSupport(const PlatoonParams& params, const std::vector<double>& y0,
                            FarField far, std::int64_t margin) {
  const std::int64_t m = params.vehicles();
  ActiveWindow window(m, params.topology == Topology::kCircular);
  const auto blocks = static_cast<int>(static_cast<std::int64_t>(y0.size()) / m);
  for (std::int64_t i = 0; i < m; ++i) {
    for (int b = 0; b < blocks; ++b) {
      if (y0[static_cast<std::size_t>(b * m + i)] != far.Block(b, 0.0)) {
        window.Cover(i, 0);
        break;
      }
    }
  }
  const VehicleRange extent = window.Extent([](std::int64_t) { return true; });
  if (extent.first >= 0) {
    window.Cover(extent.first, margin);
    window.Cover(extent.last, margin);
  }
  return window;
}

void FillFarField(const ActiveWindow& window, FarField far, double t, int blocks, double* y) {
  const std::int64_t m = window.vehicles();
  const std::int64_t lowest = window.cyclic() ? 0 : 1;
  for (const VehicleRange& r : window.outside()) {
    const std::int64_t first = std::max(r.first, lowest);
    for (int b = 0; b < blocks; ++b) {
      std::fill(y + b * m + first, y + b * m + std::max(first, r.last + 1), far.Block(b, t));
    }
  }
}

}  // namespace platoon
