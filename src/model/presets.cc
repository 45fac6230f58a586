#include "platoon/model/presets.h"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "platoon/common/validation.h"

namespace platoon {
namespace {

constexpr std::array<std::pair<Preset, std::string_view>, 3> kNames = {
    {{Preset::kPaper, "paper"}, {Preset::kAcc, "acc"}, {Preset::kPloegCacc, "ploeg-cacc"}}};

}  // namespace

std::string_view PresetName(Preset preset) {
  for (const auto& [p, name] : kNames) {
    if (p == preset) return name;
  }
  return "paper";
}

Preset ParsePreset(std::string_view field, std::string_view text) {
  for (const auto& [p, name] : kNames) {
    if (name == text) return p;
  }
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be \"paper\", \"acc\" or \"ploeg-cacc\"");
}

void ApplyPreset(Preset preset, PlatoonParams& params) {
  const PlatoonParams paper;
  VehicleArrays& a = params.per_vehicle;
  for (auto* v : {&a.friction, &a.gx, &a.gv, &a.rho_x, &a.rho_v, &a.tau}) v->clear();
  params.order = 3;
  params.look_ahead = 1;
  params.look_ahead_weights.clear();
  params.tau = paper.tau;
  if (preset == Preset::kPaper) {
    params.plant = Plant::kPaper;
    params.friction = paper.friction;
    params.gx = paper.gx;
    params.gv = paper.gv;
    params.rho_x = paper.rho_x;
    params.rho_v = paper.rho_v;
    params.headway = 0.0;
    params.feedforward = false;
    return;
  }
  params.plant = Plant::kLag;
  params.tau = 0.1;
  params.gx = 0.2;  // kp [1/s^2]
  params.gv = 0.7;  // kd [1/s]
  params.rho_x = params.rho_v = 0.0;
  params.headway = preset == Preset::kAcc ? 1.5 : 0.5;
  params.feedforward = preset == Preset::kPloegCacc;
}

}  // namespace platoon
