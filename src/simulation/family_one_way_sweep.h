#pragma once
// Internal to the simulation layer: the family stepper's solves (family_rational_stepper.cc)
// on a one-way path, as one forward sweep.
//
// Each solve (I - s A~) (y, C) = (r, C_r) eliminates every vehicle's chain to one unknown w_i
// (order 2: v; order 3: a; feedforward: U), each state affine in it: z_j = b_z,j + k_z,j w_j,
// likewise v and a, with the bases b from r_j alone and the k from s and the plant. On a one-way
// path (every row reads only the vehicles ahead, itself and the leader: rho_x = rho_v = 0, as
// ploeg-cacc and acc) the top rows
//   D_i w_i - g_i sum_terms c_j . (b_j + k_j w_j) - [ff, i >= 2] g_i w_{i-1}
//     = r_top,i + [ff, i = 1] g_i C_a
// (c_j = (c_z, c_v, c_a) the term's coefficients on vehicle j, j = 0 the leader's solved C)
// form a lower triangular matrix of bandwidth r (the look-ahead), so that
//   w_i = t_i r_top,i + e_i (c_i . b_i + sum_{k=1..r} c_{i-k} . b_{i-k} + c_0 . C)
//         + sum_{k=1..r} l_ik w_{i-k}
// with t_i = 1 / (D_i - g_i c_i . k_i) (the diagonal, the row's own term included), e_i = g_i t_i
// and l_ik = e_i c_{i-k} . k_{i-k} (+ e_i for k = 1 with feedforward, the term g_i w_{i-1};
// row 1 reads the leader's C_a instead). t_i, e_i and l_ik are formed once per step size; a
// solve is then one pass over the vehicles: the bases, the right-hand side, the recurrence
// (one multiply-add per look-ahead on the serial chain; the rest of the row's arithmetic is
// independent of it) and the states from w. No pivoting is needed: the sweep is exact forward
// substitution, whose rounding is that of the triangular factors themselves (backward stable
// for every triangular matrix); a zero or non-finite t_i fails Factor() as a zero pivot would.
// The general banded solve of the stepper, which pivots, computes the same values; the tests
// hold the two to each other and both to exp(A t).

#include <array>
#include <cstdint>
#include <vector>

#include "platoon/model/family.h"

namespace platoon::rational_detail {

// The leader's position, velocity and acceleration (the augmented states C).
struct Drive {
  double z = 0.0, v = 0.0, a = 0.0;
};

// True when every row of `model` reads only the vehicles ahead, itself and the leader (its
// terms on followers behind it are zero).
bool OneWayRows(const FamilyModel& model);

class OneWaySweep {
 public:
  // For a model with OneWayRows() true.
  explicit OneWaySweep(const FamilyModel& model);

  // The factors of rows 1..hi for s = gamma h. False on a zero or non-finite diagonal.
  bool Factor(double s, std::int64_t hi);

  // cur = the followers' part of (I - s A~)^{-1} (prev, C_r) on vehicles 1..hi (blocks of
  // N+1 as the user's state; entry 0 of each block and the vehicles beyond hi are left as they
  // are), given the leader's part `leader` of the solution (its chain, solved by the caller).
  void Solve(const double* prev, double* cur, Drive leader) const;

  // f = A y + B C on vehicles 1..hi (the dynamics of FamilyModel::Evaluate from the same rows),
  // C the leader's z_0, z_0', z_0''; the other entries of f are left as they are.
  void Apply(const double* y, double* f, Drive leader, std::int64_t hi) const;

 private:
  // Row i's coefficients on one vehicle's z, z', z'' (a stays 0 for order 2).
  struct Coefficients {
    double z = 0.0, v = 0.0, a = 0.0;
  };
  // Row i: its own term, its k-th predecessor's (k = 1..r; zero where i - k < 1) and the
  // leader's (the k-th predecessor for k = i and the leader coupling W, summed).
  struct Row {
    Coefficients self;
    std::array<Coefficients, 3> pred{};
    Coefficients leader;
    double p = 0.0, q = 1.0;  // the plant (FamilyRow)
  };
  // Row i's factors for the current s, scaled as they enter the sweep: e_i c, t_i, l_ik, and
  // the feedforward chain's 1 / (1 + s p_i) and k_a = s q_i / (1 + s p_i).
  struct Factors {
    Coefficients self;
    std::array<Coefficients, 3> pred{};
    Coefficients leader;
    double t = 0.0;
    std::array<double, 3> l{};
    double inv = 0.0, ka = 0.0;
    double e = 0.0;
  };
  enum class Kind { kOrder2, kOrder3, kFeedforward };

  template <Kind kKind, int kLook>
  void Sweep(const double* prev, double* cur, Drive leader) const;
  template <Kind kKind, int kLook>
  void ApplyRows(const double* y, double* f, Drive leader, std::int64_t hi) const;
  // Calls fn(std::integral_constant<Kind, kind_>, std::integral_constant<int, look_>).
  template <class Fn>
  void Dispatch(Fn&& fn) const;

  std::int64_t n_, m_;
  int look_;
  Kind kind_;
  double headway_;
  bool leader_terms_ = false;  // some row reads the leader beyond row 1's
  double s_ = 0.0;
  std::int64_t hi_ = 0;
  std::vector<Row> rows_;         // row i at i (entry 0 unused)
  std::vector<Factors> factors_;  // likewise
};

}  // namespace platoon::rational_detail
