#include "platoon/model/disturbance.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "platoon/common/validation.h"

namespace platoon {
namespace {

std::string_view Trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

}  // namespace

std::string_view DisturbanceKindName(DisturbanceKind kind) {
  switch (kind) {
    case DisturbanceKind::kStep:
      return "step";
    case DisturbanceKind::kPulse:
      return "pulse";
    case DisturbanceKind::kSine:
      return "sine";
  }
  return "step";
}

void Disturbance::Validate(const PlatoonParams& params) const {
  const std::string text = fmt::format("\"{}\"", Text());
  const auto fail = [&](std::string_view rule) { ThrowInvalid("disturbance", text, rule); };
  const std::int64_t lo = params.topology == Topology::kPath ? 1 : 0;
  if (vehicle < lo || vehicle > params.n) {
    fail(params.topology == Topology::kPath
             ? fmt::format("the vehicle J must be a follower in 1..N = 1..{} (the path leader is "
                           "driven)",
                           params.n)
             : fmt::format("the vehicle J must be a ring member in 0..N = 0..{}", params.n));
  }
  if (!std::isfinite(amplitude)) fail("the amplitude A must be a finite number");
  if (!std::isfinite(t0) || t0 < 0) fail("the start T0 must be a finite number >= 0");
  if (kind == DisturbanceKind::kPulse && !(std::isfinite(p) && p > 0)) {
    fail("the pulse duration P must be a finite number > 0");
  }
  if (kind == DisturbanceKind::kSine && !(std::isfinite(p) && p > 0)) {
    fail("the angular frequency W must be a finite number > 0");
  }
}

bool Disturbance::Active(double segment) const {
  return segment >= t0 && (kind != DisturbanceKind::kPulse || segment < t0 + p);
}

double Disturbance::Force(double t) const {
  if (!Active(t)) return 0.0;
  return kind == DisturbanceKind::kSine ? amplitude * std::sin(p * (t - t0)) : amplitude;
}

bool Disturbance::OnlyJumps(int order) const {
  return order == 3 && kind != DisturbanceKind::kSine;
}

double Disturbance::Forcing(int order, double t, double segment) const {
  if (!Active(segment)) return 0.0;
  if (order == 3) {
    // d' of eq. vehmod's force; the jumps of step and pulse are state jumps.
    return kind == DisturbanceKind::kSine ? amplitude * p * std::cos(p * (t - t0)) : 0.0;
  }
  return kind == DisturbanceKind::kSine ? amplitude * std::sin(p * (t - t0)) : amplitude;
}

std::string Disturbance::Text() const {
  std::string text = fmt::format("{}:{}:{}:{}", DisturbanceKindName(kind), vehicle,
                                 FormatNumber(amplitude), FormatNumber(t0));
  if (kind != DisturbanceKind::kStep) text += fmt::format(":{}", FormatNumber(p));
  return text;
}

Disturbance ParseDisturbance(std::string_view field, std::string_view text) {
  const std::string quoted = fmt::format("\"{}\"", text);
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const auto pos = text.find(':', start);
    parts.push_back(Trimmed(text.substr(start, pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  Disturbance d;
  if (parts[0] == "step") {
    d.kind = DisturbanceKind::kStep;
  } else if (parts[0] == "pulse") {
    d.kind = DisturbanceKind::kPulse;
  } else if (parts[0] == "sine") {
    d.kind = DisturbanceKind::kSine;
  } else {
    ThrowInvalid(field, quoted,
                 "must be step:J:A:T0, pulse:J:A:T0:P or sine:J:A:T0:W (unknown kind)");
  }
  const std::size_t expected = d.kind == DisturbanceKind::kStep ? 4 : 5;
  if (parts.size() != expected) {
    ThrowInvalid(field, quoted,
                 fmt::format("a {} has {} parts: {}", DisturbanceKindName(d.kind), expected,
                             d.kind == DisturbanceKind::kStep    ? "step:J:A:T0"
                             : d.kind == DisturbanceKind::kPulse ? "pulse:J:A:T0:P"
                                                                 : "sine:J:A:T0:W"));
  }
  const auto [ptr, ec] =
      std::from_chars(parts[1].data(), parts[1].data() + parts[1].size(), d.vehicle);
  if (parts[1].empty() || ec != std::errc() || ptr != parts[1].data() + parts[1].size()) {
    ThrowInvalid(field, quoted, "the vehicle J must be an integer");
  }
  const auto number = [&](std::string_view part, std::string_view name) {
    const std::string s(part);
    char* end = nullptr;
    const double value = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size()) {
      ThrowInvalid(field, quoted, fmt::format("{} must be a number", name));
    }
    return value;
  };
  d.amplitude = number(parts[2], "the amplitude A");
  d.t0 = number(parts[3], "the start T0");
  if (expected == 5) {
    d.p = number(parts[4], d.kind == DisturbanceKind::kPulse ? "the pulse duration P"
                                                             : "the angular frequency W");
  }
  return d;
}

}  // namespace platoon
