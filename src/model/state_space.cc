#include "platoon/model/state_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <numeric>
#include <set>
#include <tuple>

#include "platoon/common/validation.h"
#include "platoon/model/coupling.h"
#include "platoon/model/family.h"

namespace platoon {

StateSpaceInput StateSpaceInput::Parse(std::string_view field, std::string_view text) {
  StateSpaceInput in;
  if (text == "leader" || text == "leader_position") return in;
  if (text == "leader_velocity") {
    in.kind = Kind::kLeaderVelocity;
    return in;
  }
  if (text == "leader_acceleration") {
    in.kind = Kind::kLeaderAcceleration;
    return in;
  }
  constexpr std::string_view prefix = "disturbance:";
  if (text.starts_with(prefix)) {
    const std::string_view k = text.substr(prefix.size());
    std::int64_t vehicle = 0;
    const auto [end, error] = std::from_chars(k.data(), k.data() + k.size(), vehicle);
    if (error == std::errc{} && end == k.data() + k.size() && !k.empty()) {
      in.kind = Kind::kDisturbance;
      in.vehicle = vehicle;
      return in;
    }
  }
  ThrowInvalid(field, fmt::format("\"{}\"", text),
               "must be leader, leader_velocity, leader_acceleration or disturbance:K (K an "
               "integer, a follower)");
}

std::string StateSpaceInput::Name() const {
  switch (kind) {
    case Kind::kLeaderPosition:
      return "leader";
    case Kind::kLeaderVelocity:
      return "leader_velocity";
    case Kind::kLeaderAcceleration:
      return "leader_acceleration";
    case Kind::kDisturbance:
      break;
  }
  return fmt::format("disturbance:{}", vehicle);
}

StateSpaceOutput ParseStateSpaceOutput(std::string_view field, std::string_view text) {
  if (text == "error") return StateSpaceOutput::kError;
  if (text == "position") return StateSpaceOutput::kPosition;
  if (text == "velocity") return StateSpaceOutput::kVelocity;
  ThrowInvalid(field, fmt::format("\"{}\"", text), "must be error, position or velocity");
}

std::string_view StateSpaceOutputName(StateSpaceOutput output) {
  switch (output) {
    case StateSpaceOutput::kError:
      return "error";
    case StateSpaceOutput::kPosition:
      return "position";
    case StateSpaceOutput::kVelocity:
      break;
  }
  return "velocity";
}

namespace {

// Triplets collected in any order, duplicates summed: sorted and merged by Finish().
struct TripletBuilder {
  std::int64_t rows, cols;
  std::vector<std::tuple<std::int64_t, std::int64_t, double>> entries;

  void Add(std::int64_t r, std::int64_t c, double v) {
    if (v != 0.0) entries.emplace_back(r, c, v);
  }
  SparseTriplets Finish() {
    std::sort(entries.begin(), entries.end(), [](const auto& x, const auto& y) {
      return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
    });
    SparseTriplets t;
    t.rows = rows;
    t.cols = cols;
    for (const auto& [r, c, v] : entries) {
      if (!t.row.empty() && t.row.back() == r && t.col.back() == c) {
        t.value.back() += v;
      } else {
        t.row.push_back(r);
        t.col.push_back(c);
        t.value.push_back(v);
      }
    }
    return t;
  }
};

// y = A x for sorted triplets (O(nonzeros)).
std::vector<double> Multiply(const SparseTriplets& a, const std::vector<double>& x) {
  std::vector<double> y(static_cast<std::size_t>(a.rows), 0.0);
  for (std::size_t k = 0; k < a.nonzeros(); ++k) {
    y[static_cast<std::size_t>(a.row[k])] += a.value[k] * x[static_cast<std::size_t>(a.col[k])];
  }
  return y;
}

int LeaderOrder(StateSpaceInput::Kind kind) {
  switch (kind) {
    case StateSpaceInput::Kind::kLeaderVelocity:
      return 1;
    case StateSpaceInput::Kind::kLeaderAcceleration:
      return 2;
    default:
      return 0;
  }
}

void ValidateRequest(const PlatoonParams& params, const StateSpaceRequest& request) {
  if (params.delayed()) {
    ThrowInvalid("delays", params.max_delay(),
                 "a delayed platoon has no finite state space (a delay is infinite-dimensional): "
                 "set the delays to 0, or use the frequency command, which takes delays exactly");
  }
  if (request.inputs.empty()) ThrowInvalid("inputs", "\"\"", "must list at least one input");
  if (request.outputs.empty()) ThrowInvalid("outputs", "\"\"", "must list at least one output");
  // The vehicles with dynamics: the followers 1..N on the path, every member 0..N on the ring.
  const bool ring = params.topology == Topology::kCircular;
  const std::int64_t first = ring ? 0 : 1;
  if (ring && !params.paper_member()) {
    ThrowInvalid("topology", "\"circular\"",
                 "the ring takes the paper's member of the model family alone (model/family.h)");
  }
  int leaders = 0;
  std::set<std::string> seen;
  for (const StateSpaceInput& in : request.inputs) {
    const std::string name = in.Name();
    if (!seen.insert(name).second) {
      ThrowInvalid("inputs", fmt::format("\"{}\"", name), "lists the same input twice");
    }
    if (in.kind != StateSpaceInput::Kind::kDisturbance) {
      if (ring) {
        ThrowInvalid("inputs", fmt::format("\"{}\"", name),
                     "the ring has no driven leader: its inputs are disturbance:K, K in 0..N");
      }
      if (++leaders > 1) {
        ThrowInvalid("inputs", fmt::format("\"{}\"", name),
                     "takes one leader input (position, velocity or acceleration): each is the "
                     "other's derivative");
      }
      continue;
    }
    if (in.vehicle < first || in.vehicle > params.n) {
      ThrowInvalid("inputs", fmt::format("\"{}\"", name),
                   fmt::format("the disturbed vehicle must be {} {}..N = {}..{}",
                               ring ? "a member" : "a follower", first, first, params.n));
    }
    if (!params.paper_member()) {
      ThrowInvalid("inputs", fmt::format("\"{}\"", name),
                   "disturbance forces are modelled on the paper's vehicle only "
                   "(model/disturbance.h), not on this member of the model family");
    }
  }
  for (std::int64_t i : request.vehicles) {
    if (i < first || i > params.n) {
      ThrowInvalid("vehicles", static_cast<double>(i),
                   fmt::format("must be {} {}..N = {}..{}", ring ? "a member" : "a follower", first,
                               first, params.n));
    }
  }
}

// The ring (the paper's member alone, model/coupling.h): every vehicle 0..N has dynamics, its
// rows those of Coupling, wrapping around, in the blocks (z, z'[, z'']) of N+1 (SystemMatrix's
// layout and entries).
void AddRingRows(const PlatoonParams& params, TripletBuilder& a) {
  const Coupling coupling(params);
  const std::int64_t m = params.vehicles();
  const std::int64_t last = (params.order - 1) * m;  // the block row of the coupling
  for (std::int64_t i = 0; i < m; ++i) {
    a.Add(i, m + i, 1.0);
    if (params.order == 3) a.Add(m + i, 2 * m + i, 1.0);
    const CouplingRow r = coupling.row(i);
    if (params.order == 3) a.Add(last + i, 2 * m + i, -r.friction);
    const std::int64_t left = (i + m - 1) % m, right = (i + 1) % m;
    a.Add(last + i, i, -r.gx * r.x.diag);
    a.Add(last + i, m + i, -r.gv * r.v.diag);
    a.Add(last + i, left, r.gx * r.x.left);
    a.Add(last + i, m + left, r.gv * r.v.left);
    a.Add(last + i, right, r.gx * r.x.right);
    a.Add(last + i, m + right, r.gv * r.v.right);
  }
}

}  // namespace

StateSpace AssembleStateSpace(const PlatoonParams& params, const StateSpaceRequest& request) {
  params.Validate();
  ValidateRequest(params, request);
  const std::int64_t n = params.n;
  const int order = params.order;
  const bool ring = params.topology == Topology::kCircular;
  const std::int64_t first = ring ? 0 : 1;
  const std::int64_t members = n + 1 - first;                // the vehicles with dynamics
  const std::int64_t followers = params.blocks() * members;  // their states

  // The leader input, if any, and its derivative order m: z_0 .. z_0^(m-1) become states.
  const StateSpaceInput* leader = nullptr;
  for (const StateSpaceInput& in : request.inputs) {
    if (in.kind != StateSpaceInput::Kind::kDisturbance) leader = &in;
  }
  const int m = leader ? LeaderOrder(leader->kind) : 0;
  const std::int64_t size = followers + m;
  const auto inputs = static_cast<std::int64_t>(request.inputs.size());
  // Block b of vehicle i (VisitLinear's order on the path).
  const auto at = [members, first](int block, std::int64_t i) {
    return block * members + i - first;
  };

  // E_j of every input (see the header), dense over the state: E[input][j][state].
  std::vector<std::array<std::vector<double>, 3>> e(request.inputs.size());
  for (auto& per : e) {
    for (auto& column : per) column.assign(static_cast<std::size_t>(size), 0.0);
  }
  const auto leader_column =
      static_cast<std::size_t>(leader ? std::distance(request.inputs.data(), leader) : 0);

  TripletBuilder a{size, size, {}};
  if (ring) {
    AddRingRows(params, a);
  } else {
    FamilyModel(params).VisitLinear(
        [&](std::int64_t r, std::int64_t c, double v) { a.Add(r, c, v); },
        [&](std::int64_t r, int which, double v) {
          if (!leader) return;  // the leader rests at z_0 = 0
          if (which < m) {
            a.Add(r, followers + which, v);
          } else {
            e[leader_column][static_cast<std::size_t>(which - m)][static_cast<std::size_t>(r)] += v;
          }
        });
  }
  for (int k = 0; k + 1 < m; ++k) a.Add(followers + k, followers + k + 1, 1.0);
  if (m > 0) e[leader_column][0][static_cast<std::size_t>(followers + m - 1)] = 1.0;
  for (std::size_t q = 0; q < request.inputs.size(); ++q) {
    const StateSpaceInput& in = request.inputs[q];
    if (in.kind != StateSpaceInput::Kind::kDisturbance) continue;
    // eq. vehmod: d_k is added to the acceleration; in the state (z, z', z'') of order 3 the
    // integral controller makes it z''' += d_k' (model/disturbance.h), at order 2 z'' += d_k.
    const int derivative = order == 3 ? 1 : 0;
    e[q][static_cast<std::size_t>(derivative)]
     [static_cast<std::size_t>(at(order - 1, in.vehicle))] = 1.0;
  }

  StateSpace ss;
  ss.a = a.Finish();

  // Outputs: one row per (quantity, follower); C on x and the direct part of D.
  std::vector<std::int64_t> vehicles = request.vehicles;
  if (vehicles.empty()) {
    vehicles.resize(static_cast<std::size_t>(members));
    std::iota(vehicles.begin(), vehicles.end(), first);
  }
  const auto outputs = static_cast<std::int64_t>(request.outputs.size() * vehicles.size());
  TripletBuilder c{outputs, size, {}}, b{size, inputs, {}}, d{outputs, inputs, {}};
  std::int64_t row = 0;
  for (StateSpaceOutput out : request.outputs) {
    for (std::int64_t i : vehicles) {
      const char* symbol = out == StateSpaceOutput::kError      ? "e"
                           : out == StateSpaceOutput::kPosition ? "z"
                                                                : "v";
      ss.outputs.push_back(fmt::format("{}_{}", symbol, i));
      ss.output_vehicles.push_back(i);
      if (out == StateSpaceOutput::kVelocity) {
        c.Add(row, at(1, i), 1.0);
      } else {
        const double sign = out == StateSpaceOutput::kError ? -1.0 : 1.0;
        c.Add(row, at(0, i), sign);
        if (out == StateSpaceOutput::kError && ring) {
          c.Add(row, at(0, 0), 1.0);  // e_i = z_0 - z_i with vehicle 0 a member of the ring
        } else if (out == StateSpaceOutput::kError && leader) {
          // e_i = z_0 - z_i: z_0 is the input itself (m = 0) or the leader's first state.
          if (m == 0) {
            d.Add(row, static_cast<std::int64_t>(leader_column), 1.0);
          } else {
            c.Add(row, followers, 1.0);
          }
        }
      }
      ++row;
    }
  }
  ss.c = c.Finish();

  // B = E_0 + A E_1 + A^2 E_2 and D += C (E_1 + A E_2), per input (see the header).
  for (std::size_t q = 0; q < request.inputs.size(); ++q) {
    const auto& [e0, e1, e2] = e[q];
    std::vector<double> f = Multiply(ss.a, e2);  // A E_2
    for (std::size_t k = 0; k < f.size(); ++k) f[k] += e1[k];
    std::vector<double> column = Multiply(ss.a, f);  // A E_1 + A^2 E_2
    for (std::size_t k = 0; k < column.size(); ++k) {
      b.Add(static_cast<std::int64_t>(k), static_cast<std::int64_t>(q), e0[k] + column[k]);
    }
    const std::vector<double> direct = Multiply(ss.c, f);
    const std::vector<double> derivative = Multiply(ss.c, e2);
    for (std::size_t k = 0; k < direct.size(); ++k) {
      d.Add(static_cast<std::int64_t>(k), static_cast<std::int64_t>(q), direct[k]);
      // The header's argument: E_2 lives in the feedforward states, which no output reads.
      if (derivative[k] != 0.0) {
        ThrowInvalid("outputs", fmt::format("\"{}\"", ss.outputs[k]),
                     "reads the derivative of the input: no proper state space");
      }
    }
  }
  ss.b = b.Finish();
  ss.d = d.Finish();

  const char* blocks[] = {"z", "v", "a", "U"};
  for (int block = 0; block < params.blocks(); ++block) {
    const char* symbol = block < order ? blocks[block] : blocks[3];
    for (std::int64_t i = first; i <= n; ++i) {
      ss.states.push_back(fmt::format("{}_{}", symbol, i));
    }
  }
  for (int k = 0; k < m; ++k) ss.states.push_back(k == 0 ? "z_0" : "v_0");
  for (const StateSpaceInput& in : request.inputs) ss.inputs.push_back(in.Name());
  return ss;
}

}  // namespace platoon
