#pragma once
// The platoon model of Sections 2-3: a leader (vehicle 0) and N followers on a line,
// nearest-neighbour coupling with position asymmetry rho_x and velocity asymmetry rho_v.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace platoon {

enum class Topology {
  // Path graph with the regular boundary condition: vehicle N has no follower and the
  // leader is driven independently (eqs. lx, lv; system matrix eq. overallSystemPath).
  kPath,
  // Ring of N+1 identical agents: circulant Laplacians (eq. lxc), system matrix
  // eq. overallSystemCircle. Vehicle 0 obeys the same law as every other vehicle.
  kCircular,
};

std::string_view TopologyName(Topology topology);

// The vehicle of the model family (model/family.h). Names: "paper", "lag".
enum class Plant {
  // x_i'' = -a_i v_i + c_i, c_i' = U_i (the paper's friction plus integral controller); with
  // order 2 the double integrator x_i'' = U_i.
  kPaper,
  // The CACC plant with actuator time constant tau_i: x_i'' = al_i, tau_i al_i' = -al_i + U_i
  // (Ploeg et al. 2011).
  kLag,
};
std::string_view PlantName(Plant plant);
Plant ParsePlant(std::string_view field, std::string_view text);
// Accepts "path" and "circular"; anything else throws std::invalid_argument naming `field`.
Topology ParseTopology(std::string_view field, std::string_view text);

// Per-vehicle values of the followers 1..N (entry k belongs to vehicle k + 1). An empty array
// means every follower takes the scalar of PlatoonParams; otherwise it holds exactly N values.
// On the ring, vehicle 0 is a member too and takes the scalars.
struct VehicleArrays {
  std::vector<double> friction, gx, gv, rho_x, rho_v, tau;
  std::vector<double> sensing_delay, comm_delay, actuation_delay;  // [s], PlatoonParams
  bool empty() const {
    return friction.empty() && gx.empty() && gv.empty() && rho_x.empty() && rho_v.empty() &&
           tau.empty() && sensing_delay.empty() && comm_delay.empty() && actuation_delay.empty();
  }
};

// The parameters of one vehicle.
struct VehicleParams {
  double friction = 0.0, gx = 0.0, gv = 0.0, rho_x = 0.0, rho_v = 0.0, tau = 0.0;
  double sensing_delay = 0.0, comm_delay = 0.0, actuation_delay = 0.0;
};

// Defaults are the paper's optimized platoon (Section 8): N = 250, a = 2, gx = 6.2, gv = 10,
// rho_x = 1/2, rho_v = 0.4, path topology, third-order vehicles.
struct PlatoonParams {
  std::int64_t n = 250;   // number of followers N (vehicles 1..N), >= 1
  double friction = 2.0;  // viscous friction a [1/s]; order 3 only
  double gx = 6.2;        // position gain g_x [1/s^3] (order 3) or [1/s^2] (order 2)
  double gv = 10.0;       // velocity gain g_v [1/s^2] (order 3) or [1/s] (order 2)
  double rho_x = 0.5;     // position asymmetry: weight on the follower's spacing, in [0, 1]
  double rho_v = 0.4;     // velocity asymmetry, in [0, 1]
  Topology topology = Topology::kPath;
  // 3: x'' = -a v + u with integral controller c' = eps, u = c (the paper's vehicle);
  // 2: the double integrator x'' = eps of the earlier work the paper extends.
  int order = 3;
  // Optional per-vehicle values; the scalars above then describe only the vehicles (and array
  // entries) not listed. Today's scalar options build a uniform platoon.
  VehicleArrays per_vehicle;
  // Leader coupling W >= 0 (path only): every follower also measures its error to the leader,
  // eps_i += W gx_i (z_0 - z_i) + W gv_i (z_0' - z_i') (the predecessor-leader and
  // bidirectional-leader topologies; e.g. Zheng et al., IEEE T-ITS 2016). 0: the paper's
  // nearest-neighbour platoon.
  double leader_coupling = 0.0;

  // The model family (model/family.h): plant, time headway, look-ahead and feedforward. The
  // defaults are the paper's member, on which every analysis of the paper applies.
  Plant plant = Plant::kPaper;
  double tau = 0.1;      // actuator time constant tau [s] of the lag plant, > 0
  double headway = 0.0;  // time headway h [s] >= 0: desired gap d + h v_i
  int look_ahead = 1;    // r: the predecessors each follower measures, 1..3
  // w_1..w_r >= 0 (not all 0); empty: all 1.
  std::vector<double> look_ahead_weights;
  // Ploeg's cooperative feedforward (CACC): h U_i' = -U_i + fb_i + F_{i-1}; needs plant lag
  // and h > 0.
  bool feedforward = false;

  // Delays [s], each >= 0 (scalars, or per follower through per_vehicle), added to the family's
  // equations (model/family.h):
  //   sensing theta_s: every quantity of another vehicle (and of the leader) that follower i
  //     uses is taken at t - theta_s; its own states are not delayed;
  //   communication theta_c: the feedforward signal arrives late, h U_i' = -U_i + fb_i +
  //     F_{i-1}(t - theta_c) (feedforward only);
  //   actuation phi: the plant receives U_i(t - phi): c_i' = U_i(t - phi) (paper) or
  //     tau_i al_i' = -al_i + U_i(t - phi) (lag); not defined for order 2.
  // Before t = 0 the platoon is in the scenario's initial equilibrium.
  double sensing_delay = 0.0;
  double comm_delay = 0.0;
  double actuation_delay = 0.0;
  static constexpr double kMaxDelay = 1e4;  // [s]

  // Throws std::invalid_argument "<field> = <value> is invalid: <rule>" on the first bad field,
  // and names n when kStateVectors copies of the state would not fit in physical memory.
  void Validate() const;
  void ValidateFamily() const;
  void ValidateDelays() const;
  static constexpr int kStateVectors = 32;

  std::int64_t vehicles() const { return n + 1; }
  // The parameters of vehicle i in 0..N: its per-vehicle entries where given, else the scalars.
  VehicleParams Vehicle(std::int64_t i) const;
  // True when every vehicle has the scalar values (no per-vehicle entry differs from them): the
  // analyses of the paper, which assume identical vehicles, apply.
  bool identical() const;
  // The paper's member of the family: plant paper, headway 0, look-ahead 1 with weight 1, no
  // feedforward, no delay. The paper's theorem, predictions and the rational method apply to it
  // alone.
  bool paper_member() const;
  // True when any delay (scalar or per-vehicle) is > 0.
  bool delayed() const;
  // The largest delay of any kind and vehicle [s] (0 without delays).
  double max_delay() const;
  // The first kind that is delayed ("sensing_delay", "comm_delay", "actuation_delay") and its
  // largest value, for messages; field empty when not delayed().
  struct DelayRef {
    std::string_view field;
    double value = 0.0;
  };
  DelayRef first_delay() const;
  // States per vehicle, each a block of N+1 in the state vector: z, z'[, z''] (the order) and,
  // with feedforward, U.
  int blocks() const { return order + (feedforward ? 1 : 0); }
  // Dimension of the state (z, z', z''[, U]) or (z, z') of all N+1 vehicles.
  std::int64_t state_size() const { return blocks() * vehicles(); }
};

}  // namespace platoon
