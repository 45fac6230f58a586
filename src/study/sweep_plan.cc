#include "platoon/study/sweep_plan.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "platoon/common/validation.h"

namespace platoon {
namespace {

const SweepableParam* FindParam(std::string_view name) {
  for (const SweepableParam& p : SweepableParams()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

// w_k of the look-ahead weights, the list filled with 1 up to max(r, k) (a k beyond r is then
// refused by the validation, naming look_ahead_weights).
void SetWeight(PlatoonParams& p, int k, double v) {
  const auto size = static_cast<std::size_t>(std::max(p.look_ahead, k));
  if (p.look_ahead_weights.size() < size) p.look_ahead_weights.resize(size, 1.0);
  p.look_ahead_weights[static_cast<std::size_t>(k - 1)] = v;
}

// Whether `item` is 2^53 written in digits ("9007199254740992", "+9007199254740992", with
// blanks or leading zeros).
bool IsTwoToThe53(std::string_view item) {
  const auto first = item.find_first_not_of(" \t");
  const auto last = item.find_last_not_of(" \t");
  if (first == std::string_view::npos) return false;
  std::string_view digits = item.substr(first, last - first + 1);
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  while (digits.size() > 1 && digits.front() == '0') digits.remove_prefix(1);
  return digits == "9007199254740992";
}

std::string ParamNames() {
  std::vector<std::string_view> names;
  for (const SweepableParam& p : SweepableParams()) names.push_back(p.name);
  return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

const std::vector<SweepableParam>& SweepableParams() {
  static const std::vector<SweepableParam> params = {
      {"friction", "viscous friction a [1/s]", false,
       [](PlatoonParams& p, double v) { p.friction = v; }},
      {"rho_v", "velocity asymmetry rho_v, in [0, 1]", false,
       [](PlatoonParams& p, double v) { p.rho_v = v; }},
      {"rho_x", "position asymmetry rho_x, in [0, 1]", false,
       [](PlatoonParams& p, double v) { p.rho_x = v; }},
      {"gx", "position gain g_x", false, [](PlatoonParams& p, double v) { p.gx = v; }},
      {"gv", "velocity gain g_v", false, [](PlatoonParams& p, double v) { p.gv = v; }},
      {"n", "number of followers N, an integer >= 1", true,
       [](PlatoonParams& p, double v) { p.n = static_cast<std::int64_t>(v); }},
      {"leader_coupling", "leader coupling W >= 0 (path only)", false,
       [](PlatoonParams& p, double v) { p.leader_coupling = v; }},
      {"headway", "time headway h [s] >= 0 (model/family.h)", false,
       [](PlatoonParams& p, double v) { p.headway = v; }},
      {"tau", "actuator time constant tau [s] of the lag plant, > 0", false,
       [](PlatoonParams& p, double v) {
         p.tau = v;
         p.per_vehicle.tau.clear();
       }},
      {"sensing_delay", "sensing delay theta_s [s] >= 0 of every follower (model/platoon_params.h)",
       false,
       [](PlatoonParams& p, double v) {
         p.sensing_delay = v;
         p.per_vehicle.sensing_delay.clear();
       }},
      {"comm_delay", "communication delay theta_c [s] >= 0 of every follower (feedforward)", false,
       [](PlatoonParams& p, double v) {
         p.comm_delay = v;
         p.per_vehicle.comm_delay.clear();
       }},
      {"actuation_delay", "actuation delay phi [s] >= 0 of every follower (order 3)", false,
       [](PlatoonParams& p, double v) {
         p.actuation_delay = v;
         p.per_vehicle.actuation_delay.clear();
       }},
      {"look_ahead", "predecessors r each follower measures, 1..3", true,
       [](PlatoonParams& p, double v) { p.look_ahead = static_cast<int>(v); }},
      {"look_ahead_weight_2", "weight w_2 of the second predecessor (the others keep theirs, 1 "
       "by default)", false, [](PlatoonParams& p, double v) { SetWeight(p, 2, v); }},
      {"look_ahead_weight_3", "weight w_3 of the third predecessor", false,
       [](PlatoonParams& p, double v) { SetWeight(p, 3, v); }},
      {"spread_friction", "relative spread s of the friction, in [0, 1) (as --spread)", false,
       nullptr, [](VehicleVariation& w, double v) { w.spread[VehicleParam::kFriction] = v; }},
      {"spread_gx", "relative spread s of gx, in [0, 1)", false, nullptr,
       [](VehicleVariation& w, double v) { w.spread[VehicleParam::kGx] = v; }},
      {"spread_gv", "relative spread s of gv, in [0, 1)", false, nullptr,
       [](VehicleVariation& w, double v) { w.spread[VehicleParam::kGv] = v; }},
      {"spread_rho_x", "relative spread s of rho_x, in [0, 1)", false, nullptr,
       [](VehicleVariation& w, double v) { w.spread[VehicleParam::kRhoX] = v; }},
      {"spread_rho_v", "relative spread s of rho_v, in [0, 1)", false, nullptr,
       [](VehicleVariation& w, double v) { w.spread[VehicleParam::kRhoV] = v; }},
      {"spread_tau", "relative spread s of tau, in [0, 1)", false, nullptr,
       [](VehicleVariation& w, double v) { w.spread[VehicleParam::kTau] = v; }},
      {"seed",
       "seed of the spread draw, an integer in [0, 2^53] (with --spread or a swept spread_*: a "
       "Monte Carlo over the draw)",
       true, nullptr,
       [](VehicleVariation& w, double v) { w.seed = static_cast<std::uint64_t>(v); }},
  };
  return params;
}

SweepAxis ParseSweepAxis(std::string_view param, std::string_view spec,
                         std::string_view field_name) {
  SweepAxis axis;
  axis.param = std::string(param);
  std::replace(axis.param.begin(), axis.param.end(), '-', '_');
  if (!FindParam(axis.param)) {
    ThrowInvalid("param", fmt::format("\"{}\"", param), "must be one of " + ParamNames());
  }
  const std::string field =
      field_name.empty() ? fmt::format("values ({})", axis.param) : std::string(field_name);
  const std::string text(spec);
  const bool integer = FindParam(axis.param)->integer;
  const auto parse = [&](const std::string& item) {
    const double v = ParseNumber(field, item);
    RequireFinite(field, v);
    // From 2^53 on, doubles are 2 apart: "9007199254740993" reads as 2^53, and an integer
    // coordinate (a seed above all) would silently be another. Only 2^53 itself, in digits,
    // names its integer exactly.
    if (integer && std::fabs(v) >= 0x1.0p53 && !IsTwoToThe53(item)) {
      ThrowInvalid(field, fmt::format("\"{}\"", item),
                   fmt::format("{} must be an integer in {} (2^53 = 9007199254740992: beyond "
                               "it a double does not hold every integer)",
                               axis.param, axis.param == "n" ? "[1, 2^53]" : "[0, 2^53]"));
    }
    return v;
  };
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ':')) parts.push_back(part);
    if (parts.size() != 3)
      ThrowInvalid(field, fmt::format("\"{}\"", text), "must be start:stop:count or a list a,b,c");
    const double start = parse(parts[0]), stop = parse(parts[1]);
    const double count = parse(parts[2]);
    if (count < 1 || count != std::floor(count) || count > 1e7) {
      ThrowInvalid(field, fmt::format("\"{}\"", text),
                   "count must be an integer from 1 to 10000000 (values per axis)");
    }
    const auto k = static_cast<std::int64_t>(count);
    for (std::int64_t i = 0; i < k; ++i) {
      const double v =
          k == 1 ? start
                 : start + (stop - start) * static_cast<double>(i) / static_cast<double>(k - 1);
      // 1.4:2.8:8 should give 1.6, not 1.5999999999999999: keep 15 significant digits.
      axis.values.push_back(std::strtod(fmt::format("{:.15g}", v).c_str(), nullptr));
    }
  } else {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) axis.values.push_back(parse(item));
  }
  if (axis.values.empty()) ThrowInvalid(field, "\"\"", "must not be empty");
  for (double v : axis.values) {
    // 2^53: every integer up to it is a double, and the cast to the integer N stays defined.
    if (axis.param == "n" && (v < 1 || v != std::floor(v) || v > 0x1.0p53))
      ThrowInvalid(field, v, "n must be an integer in [1, 2^53]");
    if ((axis.param == "rho_v" || axis.param == "rho_x") && (v < 0 || v > 1)) {
      ThrowInvalid(field, v, "must be in [0, 1]");
    }
    if (axis.param.rfind("spread_", 0) == 0 && !(v >= 0 && v < 1)) {
      ThrowInvalid(field, v, "the relative spread s must be in [0, 1)");
    }
    if (axis.param == "seed" && (v < 0 || v != std::floor(v) || v > 0x1.0p53)) {
      ThrowInvalid(field, v, "a seed must be an integer in [0, 2^53]");
    }
  }
  return axis;
}

std::int64_t GridSize(const std::vector<SweepAxis>& axes) {
  std::int64_t total = 1;
  bool overflow = false;
  std::vector<std::string> lengths;
  for (const SweepAxis& a : axes) {
    const auto len = static_cast<std::int64_t>(a.values.size());
    lengths.push_back(fmt::format("{} {}", a.param, len));
    if (overflow) continue;
    if (len != 0 && total > std::numeric_limits<std::int64_t>::max() / len) {
      overflow = true;
    } else {
      total *= len;
    }
  }
  if (overflow || total > kMaxSweepPoints) {
    const std::string size =
        overflow ? fmt::format("more than {}", std::numeric_limits<std::int64_t>::max())
                 : fmt::format("{}", total);
    ThrowInvalid("grid size", size,
                 fmt::format("must be at most {} points (axes: {})", kMaxSweepPoints,
                             fmt::join(lengths, " x ")));
  }
  return total;
}

SweepPlan::SweepPlan(PlatoonParams base, std::vector<SweepAxis> axes, VehicleVariation variation)
    : base_(std::move(base)), variation_(std::move(variation)), axes_(std::move(axes)) {
  resolves_ = !variation_.empty();
  bool spread_axis = false, seed_axis = false;
  if (axes_.empty())
    ThrowInvalid("param", "(none)", "give at least one --param NAME --values SPEC pair");
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    const SweepableParam* param = FindParam(axes_[i].param);
    if (!param) {
      ThrowInvalid("param", fmt::format("\"{}\"", axes_[i].param),
                   "must be one of " + ParamNames());
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (axes_[i].param == axes_[j].param) ThrowInvalid("param", axes_[i].param, "is swept twice");
    }
    if (axes_[i].values.empty())
      ThrowInvalid(fmt::format("values ({})", axes_[i].param), "\"\"", "must not be empty");
    // A row is found again on --resume by its coordinates: a value listed twice would be two
    // points with one key, the second computed again on every resume. Refused, not merged, so
    // that the grid's size and order stay what was asked.
    std::vector<double> sorted = axes_[i].values;
    std::sort(sorted.begin(), sorted.end());
    if (const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
        twice != sorted.end()) {
      ThrowInvalid(fmt::format("values ({})", axes_[i].param), *twice,
                   "is listed twice; give each value of an axis once");
    }
    params_.push_back(param);
    if (param->vary) {
      resolves_ = true;
      (axes_[i].param == "seed" ? seed_axis : spread_axis) = true;
    }
  }
  if (seed_axis && !spread_axis && variation_.spread.empty()) {
    ThrowInvalid("param", "seed",
                 "a swept seed needs a spread to draw (--spread or a swept spread_*)");
  }
  size_ = GridSize(axes_);
  strides_.assign(axes_.size(), 1);
  for (std::size_t k = axes_.size() - 1; k-- > 0;) {
    strides_[k] = strides_[k + 1] * static_cast<std::int64_t>(axes_[k + 1].values.size());
  }
}

std::vector<std::int64_t> SweepPlan::Positions(std::int64_t index) const {
  if (index < 0 || index >= size_) {
    throw std::out_of_range(fmt::format("sweep point {} is not in [0, {})", index, size_));
  }
  std::vector<std::int64_t> positions(axes_.size());
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    positions[k] = index / strides_[k];
    index %= strides_[k];
  }
  return positions;
}

std::int64_t SweepPlan::Index(const std::vector<std::int64_t>& positions) const {
  if (positions.size() != axes_.size()) {
    throw std::out_of_range(
        fmt::format("{} axis positions for a grid of {} axes", positions.size(), axes_.size()));
  }
  std::int64_t index = 0;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    const auto len = static_cast<std::int64_t>(axes_[k].values.size());
    if (positions[k] < 0 || positions[k] >= len) {
      throw std::out_of_range(fmt::format("position {} on axis {} is not in [0, {})", positions[k],
                                          axes_[k].param, len));
    }
    index += positions[k] * strides_[k];
  }
  return index;
}

std::vector<double> SweepPlan::Coordinates(std::int64_t index) const {
  const std::vector<std::int64_t> positions = Positions(index);
  std::vector<double> coords(axes_.size());
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    coords[k] = axes_[k].values[static_cast<std::size_t>(positions[k])];
  }
  return coords;
}

void SweepPlan::Apply(std::int64_t index, PlatoonParams& params) const {
  const std::vector<double> coords = Coordinates(index);
  if (!resolves_) {
    for (std::size_t k = 0; k < axes_.size(); ++k) params_[k]->set(params, coords[k]);
    return;
  }
  // The nominal values are the base's: an earlier point's resolved arrays must not leak in.
  params.per_vehicle = base_.per_vehicle;
  VehicleVariation variation = variation_;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    if (params_[k]->set) {
      params_[k]->set(params, coords[k]);
    } else {
      params_[k]->vary(variation, coords[k]);
    }
  }
  params = ResolveVehicles(std::move(params), variation);
}

PlatoonParams SweepPlan::Params(std::int64_t index) const {
  PlatoonParams p = base_;
  Apply(index, p);
  return p;
}

SweepPoint SweepPlan::Point(std::int64_t index) const {
  SweepPoint point;
  point.index = index;
  point.coordinates = Coordinates(index);
  point.params = Params(index);
  return point;
}

std::string SweepPlan::CoordinateKey(std::int64_t index) const {
  const std::vector<double> coords = Coordinates(index);
  std::string key;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    if (k > 0) key += ',';
    key += params_[k]->integer ? fmt::format("{}", static_cast<std::int64_t>(coords[k]))
                               : FormatNumber(coords[k]);
  }
  return key;
}

std::string SweepPlan::Describe(std::int64_t index) const {
  const std::vector<double> coords = Coordinates(index);
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < axes_.size(); ++k)
    parts.push_back(fmt::format("{} = {}", axes_[k].param, FormatNumber(coords[k])));
  return fmt::format("{}", fmt::join(parts, ", "));
}

void SweepPlan::ValidatePoints() const {
  PlatoonParams p = base_;
  for (std::int64_t i = 0; i < size_; ++i) {
    try {
      Apply(i, p);
      p.Validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{} (at the grid point {})", e.what(), Describe(i)));
    }
  }
}

}  // namespace platoon
