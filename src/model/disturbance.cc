#include "platoon/model/disturbance.h"

#include <fmt/format.h>

#include <algorithm>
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
    case DisturbanceKind::kSamples:
      return "samples";
  }
  return "step";
}

void Disturbance::Validate(const PlatoonParams& params) const {
  // A long list of samples is quoted by its start.
  std::string shown = Text();
  if (shown.size() > 80) shown = shown.substr(0, 77) + "...";
  const std::string text = fmt::format("\"{}\"", shown);
  const auto fail = [&](std::string_view rule) { ThrowInvalid("disturbance", text, rule); };
  const std::int64_t lo = params.topology == Topology::kPath ? 1 : 0;
  if (vehicle < lo || vehicle > params.n) {
    fail(params.topology == Topology::kPath
             ? fmt::format("the vehicle J must be a follower in 1..N = 1..{} (the path leader is "
                           "driven)",
                           params.n)
             : fmt::format("the vehicle J must be a ring member in 0..N = 0..{}", params.n));
  }
  if (kind == DisturbanceKind::kSamples) {
    if (samples.size() < 2) {
      fail(fmt::format("must hold at least 2 samples t/d (here {})", samples.size()));
    }
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (!std::isfinite(samples[k].t) || samples[k].t < 0) {
        fail(fmt::format("sample {}: the time {} must be a finite number >= 0", k,
                         FormatNumber(samples[k].t)));
      }
      if (!std::isfinite(samples[k].d)) {
        fail(fmt::format("sample {}: the force {} must be a finite number", k,
                         FormatNumber(samples[k].d)));
      }
      if (k > 0 && !(samples[k].t > samples[k - 1].t)) {
        fail(fmt::format("sample {}: times must increase strictly (previous {}, here {})", k,
                         FormatNumber(samples[k - 1].t), FormatNumber(samples[k].t)));
      }
      if (k > 0 && !std::isfinite((samples[k].d - samples[k - 1].d) /
                                  (samples[k].t - samples[k - 1].t))) {
        fail(fmt::format("sample {}: the slope from the previous sample is not a finite "
                         "number: the samples are too close",
                         k));
      }
    }
    return;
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

namespace {

// The sample interval [t_k, t_{k+1}) that holds `segment` (clamped to the last).
std::size_t SampleInterval(const std::vector<ForceSample>& samples, double segment) {
  const auto after =
      std::upper_bound(samples.begin(), samples.end(), segment,
                       [](double value, const ForceSample& s) { return value < s.t; });
  const auto k = static_cast<std::size_t>(after - samples.begin());
  return std::clamp<std::size_t>(k, 1, samples.size() - 1) - 1;
}

}  // namespace

bool Disturbance::Active(double segment) const {
  if (kind == DisturbanceKind::kSamples) {
    return samples.size() >= 2 && segment >= samples.front().t && segment < samples.back().t;
  }
  return segment >= t0 && (kind != DisturbanceKind::kPulse || segment < t0 + p);
}

double Disturbance::Force(double t) const {
  if (!Active(t)) return 0.0;
  if (kind == DisturbanceKind::kSamples) {
    const std::size_t k = SampleInterval(samples, t);
    const ForceSample& lo = samples[k];
    const ForceSample& hi = samples[k + 1];
    return lo.d + (hi.d - lo.d) / (hi.t - lo.t) * (t - lo.t);
  }
  return kind == DisturbanceKind::kSine ? amplitude * std::sin(p * (t - t0)) : amplitude;
}

bool Disturbance::OnlyJumps(int order) const {
  return order == 3 && kind != DisturbanceKind::kSine && kind != DisturbanceKind::kSamples;
}

double Disturbance::Forcing(int order, double t, double segment) const {
  if (!Active(segment)) return 0.0;
  if (kind == DisturbanceKind::kSamples) {
    // The interval is the segment's: the integrator restarts at every sample, and the
    // right-hand side at the end of a segment sees that segment's slope.
    const std::size_t k = SampleInterval(samples, segment);
    const ForceSample& lo = samples[k];
    const ForceSample& hi = samples[k + 1];
    const double slope = (hi.d - lo.d) / (hi.t - lo.t);
    return order == 3 ? slope : lo.d + slope * (t - lo.t);
  }
  if (order == 3) {
    // d' of eq. vehmod's force; the jumps of step and pulse are state jumps.
    return kind == DisturbanceKind::kSine ? amplitude * p * std::cos(p * (t - t0)) : 0.0;
  }
  return kind == DisturbanceKind::kSine ? amplitude * std::sin(p * (t - t0)) : amplitude;
}

std::string Disturbance::Text() const {
  if (kind == DisturbanceKind::kSamples) {
    std::string text = fmt::format("samples:{}:", vehicle);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (k > 0) text += ',';
      text += FormatNumber(samples[k].t) + "/" + FormatNumber(samples[k].d);
    }
    return text;
  }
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
  } else if (parts[0] == "samples") {
    d.kind = DisturbanceKind::kSamples;
  } else {
    ThrowInvalid(field, quoted,
                 "must be step:J:A:T0, pulse:J:A:T0:P, sine:J:A:T0:W or samples:J:t/d,t/d,... "
                 "(unknown kind)");
  }
  const std::size_t expected = d.kind == DisturbanceKind::kStep      ? 4
                               : d.kind == DisturbanceKind::kSamples ? 3
                                                                     : 5;
  if (parts.size() != expected) {
    ThrowInvalid(field, quoted,
                 fmt::format("a {} has {} parts: {}", DisturbanceKindName(d.kind), expected,
                             d.kind == DisturbanceKind::kStep      ? "step:J:A:T0"
                             : d.kind == DisturbanceKind::kPulse   ? "pulse:J:A:T0:P"
                             : d.kind == DisturbanceKind::kSamples ? "samples:J:t/d,t/d,..."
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
  if (d.kind == DisturbanceKind::kSamples) {
    const std::string_view list = parts[2];
    for (std::size_t begin = 0; begin <= list.size();) {
      const std::size_t end = std::min(list.find(',', begin), list.size());
      const std::string_view item = Trimmed(list.substr(begin, end - begin));
      const auto slash = item.find('/');
      if (slash == std::string_view::npos) {
        ThrowInvalid(field, quoted, fmt::format("each sample must be t/d, not \"{}\"", item));
      }
      d.samples.push_back({number(Trimmed(item.substr(0, slash)), "a sample's time t"),
                           number(Trimmed(item.substr(slash + 1)), "a sample's force d")});
      begin = end + 1;
    }
    d.t0 = d.samples.front().t;
    return d;
  }
  d.amplitude = number(parts[2], "the amplitude A");
  d.t0 = number(parts[3], "the start T0");
  if (expected == 5) {
    d.p = number(parts[4], d.kind == DisturbanceKind::kPulse ? "the pulse duration P"
                                                             : "the angular frequency W");
  }
  return d;
}

}  // namespace platoon
