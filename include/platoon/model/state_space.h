#pragma once
// The platoon as a sparse linear state-space system
//   x' = A x + B u,   y = C x + D u,
// for chosen inputs and outputs, assembled from FamilyModel::VisitLinear (model/family.h), the
// one description of every member of the model family (orders 2 and 3, actuator lag, headway,
// look-ahead, leader coupling, Ploeg's CACC): no row of the coupling is spelled here.
//
// State. The followers' states of VisitLinear, block b (z, z'[, z''][, U]) and vehicle i at
// index b N + i - 1, then, for a leader input of derivative order m (position m = 0,
// velocity 1, acceleration 2), the leader's states z_0, ..., z_0^(m-1) (a chain of
// integrators, z_0^(m-1)' = u). The coordinates are the paper's z_i = x_i + i d (standstill gaps
// absorbed), so a state-space response is a deviation from the equilibrium z_i = z_0.
//
// Inputs whose derivatives enter the dynamics. The model reads z_0, z_0' and z_0'' (Ploeg's
// feedforward reads the leader's acceleration), and a force d_k on the paper's order-3 vehicle
// enters as d_k' (model/disturbance.h). A leader input below the highest derivative the model
// reads, or such a force, gives x' = A x + E_0 u + E_1 u' + E_2 u''. With
//   xi = x - (E_1 + A E_2) u - E_2 u'
// (the standard realization of a proper transfer function) that is
//   xi' = A xi + (E_0 + A E_1 + A^2 E_2) u,   x = xi + (E_1 + A E_2) u + E_2 u',
// so the state of the exported system is xi (equal to x wherever E_1, E_2 vanish), B's column is
// E_0 + A E_1 + A^2 E_2, and D gains C (E_1 + A E_2). E_2 is nonzero only in the feedforward
// states, which no output reads, so no u' reaches y. Each column of B and D has O(N) nonzeros
// (A has O(N r)), and the transfer function C (sI - A)^-1 B + D is the frequency command's G_i.
//
// The ring (topology circular, the paper's member alone): every vehicle 0..N has dynamics, the
// state is (z, z'[, z'']) of vehicles 0..N in blocks of N+1 (SystemMatrix's layout), its rows
// those of Coupling (model/coupling.h); it has no driven leader, so its inputs are forces
// d_K, K in 0..N, and e_i = z_0 - z_i reads vehicle 0's state.
//
// Delayed members have no finite state space (a delay is infinite-dimensional): refused.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

// One input of the exported system.
struct StateSpaceInput {
  enum class Kind { kLeaderPosition, kLeaderVelocity, kLeaderAcceleration, kDisturbance };
  Kind kind = Kind::kLeaderPosition;
  std::int64_t vehicle = 0;  // the disturbed vehicle k (kDisturbance): 1..N, on the ring 0..N

  // "leader" (z_0), "leader_velocity" (z_0'), "leader_acceleration" (z_0''), or
  // "disturbance:K" (the force d_K [m/s^2] on vehicle K's acceleration, eq. vehmod).
  static StateSpaceInput Parse(std::string_view field, std::string_view text);
  std::string Name() const;  // the text Parse reads
};

// One output quantity, for each chosen follower.
enum class StateSpaceOutput {
  kError,     // e_i = z_0 - z_i [m] (the paper's spacing error, simulate's e)
  kPosition,  // z_i [m]
  kVelocity,  // z_i' [m/s]
};
// "error", "position" or "velocity".
StateSpaceOutput ParseStateSpaceOutput(std::string_view field, std::string_view text);
std::string_view StateSpaceOutputName(StateSpaceOutput output);

struct StateSpaceRequest {
  // At most one leader input; disturbances on distinct followers. Without a leader input the
  // leader stays at z_0 = 0.
  std::vector<StateSpaceInput> inputs = {StateSpaceInput{}};
  std::vector<StateSpaceOutput> outputs = {StateSpaceOutput::kError};
  // The vehicles whose outputs y holds (path: followers 1..N; ring: 0..N); empty: all of them.
  std::vector<std::int64_t> vehicles;
};

// A sparse matrix as (row, column, value) triplets, no two at the same place, rows then
// columns ascending.
struct SparseTriplets {
  std::int64_t rows = 0, cols = 0;
  std::vector<std::int64_t> row, col;
  std::vector<double> value;
  std::size_t nonzeros() const { return value.size(); }
};

struct StateSpace {
  SparseTriplets a, b, c, d;
  // What each state, input and output is: "z_3", "v_3", "a_3", "U_3", "z_0", "v_0", the
  // inputs' Name(), "e_3", "z_3", "v_3" (the output quantity and the follower).
  std::vector<std::string> states, inputs, outputs;
  // The vehicle of each output row (the one vehicle indexing of the results: its index in the
  // platoon, leader 0, followers 1..N).
  std::vector<std::int64_t> output_vehicles;
};

// Validates `params` and `request` (std::invalid_argument "<field> = <value> is invalid:
// <rule>": the delays, a family member on the ring, a leader input on the ring, a second leader
// input, a disturbance on a member that takes none, a vehicle outside 1..N (ring: 0..N)) and
// assembles (A, B, C, D): O(N r) time and nonzeros.
StateSpace AssembleStateSpace(const PlatoonParams& params, const StateSpaceRequest& request);

}  // namespace platoon
