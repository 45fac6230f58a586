#pragma once
// The model family: one description of a vehicle and its controller, of which the paper's
// platoon is one member. Every layer derives the family's dynamics from here (the right-hand
// side, the system matrix, the transfer functions); the paper's member keeps its tuned kernels,
// whose Laplacian rows (model/coupling.h) come from the same stencil, GapWeights.
//
// Followers i = 1..N, leader 0, standstill gap d, time headway h, in the coordinates
// z_i = x_i + i d (the standstill gaps absorbed, as in Section 3):
//   gap to the k-th predecessor  g_ik = z_{i-k} - z_i - k h v_i,   rate r_ik = v_{i-k} - v_i - k h acc_i
//   rear gap (i < N)             g'_i = z_i - z_{i+1} - h v_{i+1},  rate r'_i = v_i - v_{i+1} - h acc_{i+1}
// and with look-ahead r and weights w_k the feedback
//   fb_i = sum_{k=1..min(r,i)} w_k [gx_i c_x g_ik + gv_i c_v r_ik]
//          - [i < N] (gx_i rho_x_i g'_i + gv_i rho_v_i r'_i) + W [gx_i g_ii + gv_i r_ii],
// c_x = 1 - rho_x_i for i < N and 1 for i = N (the paper's regular boundary), c_v likewise, W the
// leader coupling. The plants, with acc_i the vehicle's own acceleration:
//   paper: x_i'' = -a_i v_i + c_i, c_i' = U_i     (acc_i = -a_i v_i + c_i, so acc_i' = -a_i acc_i + U_i)
//   lag:   x_i'' = al_i, tau_i al_i' = -al_i + U_i (acc_i = al_i: acc_i' = (-acc_i + U_i) / tau_i)
//   order 2 (paper): x_i'' = U_i
// so in the state (z, z', z'' = acc) of every order-3 vehicle  z_i''' = -p_i z_i'' + q_i U_i with
// (p, q) = (a_i, 1) or (1/tau_i, 1/tau_i). Without feedforward U_i = fb_i; with Ploeg's
// feedforward U_i is a state, h U_i' = -U_i + fb_i + F_{i-1}, F_j = U_j (j >= 1), F_0 the
// leader's acceleration. With h = 0, r = 1 and the paper plant this is eq. overallSystemPath.
//
// Delays (model/platoon_params.h): with vehicle i's sensing delay theta_s, communication delay
// theta_c and actuation delay phi, fb_i(t) takes every other vehicle's (and the leader's) term
// at t - theta_s and its own at t; the feedforward row reads F_{i-1}(t - theta_c), and the plant
// U_i(t - phi). Without feedforward U_i = fb_i, so fb_i's terms enter z_i''' at t - phi
// [- theta_s]. In the Laplace form (Own, Feed) row i is then, multiplied through by e^{-s phi_i},
//   D_i Z_i - sum_terms e^{-s (phi_i + [j != i] theta_s_i)} (z + s v + s^2 a) Z_j
//           - [ff] e^{-s (theta_c_i + phi_i - phi_{i-1})} E_{i-1} Z_{i-1} = 0   (phi_0 = 0),
// an entire function of s with the zeros of the delay equation's characteristic function.

#include <array>
#include <cstdint>
#include <vector>

#include "platoon/common/validation.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

// The weights of one asymmetry's gap errors in row i of the stencil (position: rho_x; velocity:
// rho_v), with which
//   sum_k w_k c g_ik - [i < N] rho g'_i + W g_ii
//     = sum_k pred[k-1] z_{i-k} - self z_i + rear z_{i+1} + leader z_0
//       - h (self_moment v_i - rear v_{i+1})       (the headway terms; rates likewise)
// pred[k-1] = w_k c (0 beyond min(r, i)), rear = [i < N] rho, leader = W,
// self = sum pred + rear + W (zero row sums), self_moment = sum_k k pred[k-1] + W i.
// self is formed as (S - 1) c + (1 + W), S = sum of the weights in use, so that the paper's row
// (S = 1) has exactly the diagonal 1 + W of eqs. lx, lv.
struct GapWeights {
  std::array<double, 3> pred = {0, 0, 0};
  double self = 0.0, rear = 0.0, leader = 0.0, self_moment = 0.0;
};

// Row i (1..N) of the path stencil for asymmetry rho, look-ahead r (1..3) with weights w (empty:
// all 1) and leader coupling W. The only place that spells out a row of the family's coupling.
GapWeights StencilRow(std::int64_t n, std::int64_t i, double rho, int look_ahead,
                      const std::vector<double>& weights, double leader);

// fb_i's coefficients on one vehicle j's z_j, z_j', z_j''.
struct StencilTerm {
  std::int64_t j = 0;
  double z = 0.0, v = 0.0, a = 0.0;
};

// Everything about follower i's dynamics.
struct FamilyRow {
  // Order 3: z_i''' = -p z_i'' + q U_i. Order 2: z_i'' = U_i (p = 0, q = 1).
  double p = 0.0, q = 1.0;
  // fb_i = sum over terms; j = 0 is the leader (as the k-th predecessor for k = i, and through
  // W), which comes from the scenario. At most 3 predecessors, self, follower and leader.
  std::array<StencilTerm, 6> terms{};
  int count = 0;
  // Vehicle i's delays [s] (model/platoon_params.h).
  double sensing = 0.0, comm = 0.0, actuation = 0.0;
};

class FamilyModel {
 public:
  // Validates `params` (std::invalid_argument naming the field). Path topology only (the ring
  // takes the paper's member alone, with its circulant rows, model/coupling.h).
  explicit FamilyModel(const PlatoonParams& params);

  const PlatoonParams& params() const { return params_; }
  std::int64_t n() const { return params_.n; }
  int blocks() const { return params_.blocks(); }
  bool feedforward() const { return params_.feedforward; }
  double headway() const { return params_.headway; }
  bool delayed() const { return delayed_; }

  // Row i in 1..N, formed from vehicle i's parameters (O(r)).
  FamilyRow Row(std::int64_t i) const;
  // Forms rows 1..N once (about 220 bytes a vehicle) for the callers that read every row many
  // times (a right-hand side, a frequency sweep); rows() is empty until then.
  void CacheRows();
  const std::vector<FamilyRow>& rows() const { return rows_; }

  // The leader's position, velocity and acceleration, the inputs of row 1 (and of every row
  // under look-ahead or leader coupling).
  struct Leader {
    double z = 0.0, v = 0.0, a = 0.0;
  };

  // dy/dt of the followers (blocks of N+1: z, z'[, z''][, U]; entry 0 of each block, the
  // leader's, is left as it is): O(N r).
  void Evaluate(const double* y, double* dydt, const Leader& leader) const;

  // The follower block as a linear system x' = A x + Bz z_0 + Bv z_0' + Ba z_0'', with x the
  // followers' states (block b, vehicle i at index b N + i - 1): visit(row, col, value) for
  // every entry of A, input(row, which, value) (which 0, 1, 2: z_0, z_0', z_0'') for the inputs.
  // Delay-free members only (std::invalid_argument naming the delay otherwise).
  template <class Entry, class Input>
  void VisitLinear(Entry&& entry, Input&& input) const;
  // The same system as a linear delay equation
  //   x'(t) = sum_k A_k x(t - tau_k) + sum_k B_k (z_0, z_0', z_0'')(t - tau_k):
  // entry(row, col, value, tau) for every entry of every A_k, input(row, which, value, tau).
  // Several entries may share (row, col) with different tau. Delay 0 is A_0.
  template <class Entry, class Input>
  void VisitDelayed(Entry&& entry, Input&& input) const;

  // The delay at which fb_i's term `t` enters the row that receives fb_i (time domain):
  // [j != i] theta_s_i, plus phi_i without feedforward (U_i = fb_i reaches the plant late).
  double TermDelay(const FamilyRow& row, std::int64_t i, const StencilTerm& t) const {
    return (t.j != i ? row.sensing : 0.0) + (params_.feedforward ? 0.0 : row.actuation);
  }
  // The same term's delay in the Laplace form of row i (see the top): phi_i + [j != i] theta_s_i.
  static double LaplaceTermDelay(const FamilyRow& row, std::int64_t i, const StencilTerm& t) {
    return row.actuation + (t.j != i ? row.sensing : 0.0);
  }
  // The feedforward term's delay in row i's Laplace form: theta_c_i + phi_i - phi_{i-1}, with
  // `previous_actuation` = phi_{i-1} (0 for the leader, i = 1).
  static double LaplaceFeedDelay(const FamilyRow& row, double previous_actuation) {
    return row.comm + row.actuation - previous_actuation;
  }

  // The Laplace form of row i: with leader position Z_0(s) as the input,
  //   D_i(s) Z_i - sum_terms (z + s v + s^2 a) Z_j - [ff] E_{i-1}(s) Z_{i-1} = 0,
  // D_i = s^2 (s + p_i) / q_i (1 + h s [ff]) (order 3) or s^2 (order 2), E_j = s^2 (s + p_j) / q_j
  // (the feedforward U_j = E_j Z_j) and, for i = 1, E_0 = s^2 (F_0 = s^2 Z_0).
  // Own(s, i) = D_i(s); Feed(s, j) = E_j(s).
  template <class T>
  T Own(T s, std::int64_t i) const;
  template <class T>
  T Feed(T s, std::int64_t j) const;

 private:
  PlatoonParams params_;
  bool delayed_ = false;
  std::vector<FamilyRow> rows_;  // CacheRows(): row i at i - 1
};

template <class T>
T FamilyModel::Own(T s, std::int64_t i) const {
  if (params_.order == 2) return s * s;
  // The cached row where there is one (CacheRows): Own and Feed are read at every frequency.
  const FamilyRow r = rows_.empty() ? Row(i) : rows_[static_cast<std::size_t>(i - 1)];
  T d = s * s * (s + r.p) / r.q;
  if (params_.feedforward) d *= T(1) + params_.headway * s;
  return d;
}

template <class T>
T FamilyModel::Feed(T s, std::int64_t j) const {
  if (j == 0) return s * s;
  const FamilyRow r = rows_.empty() ? Row(j) : rows_[static_cast<std::size_t>(j - 1)];
  return s * s * (s + r.p) / r.q;
}

template <class Entry, class Input>
void FamilyModel::VisitLinear(Entry&& entry, Input&& input) const {
  if (delayed_) {
    ThrowInvalid("delays", params_.max_delay(),
                 "the delay-free system x' = A x holds no delay: the delayed platoon is a delay "
                 "equation (FamilyModel::VisitDelayed)");
  }
  VisitDelayed([&](std::int64_t r, std::int64_t c, double v, double) { entry(r, c, v); },
               [&](std::int64_t r, int which, double v, double) { input(r, which, v); });
}

template <class Entry, class Input>
void FamilyModel::VisitDelayed(Entry&& entry, Input&& input) const {
  const std::int64_t n = params_.n;
  const int order = params_.order;
  const auto at = [n](int block, std::int64_t i) { return block * n + i - 1; };
  for (std::int64_t i = 1; i <= n; ++i) {
    for (int b = 0; b + 1 < order; ++b) entry(at(b, i), at(b + 1, i), 1.0, 0.0);
    const FamilyRow r = Row(i);
    const int top = order - 1;  // the block that receives U: z'' (order 2) or z''' (order 3)
    // U_i's coefficient in the top row, and where fb_i enters.
    const double q = order == 3 ? r.q : 1.0;
    if (order == 3) entry(at(2, i), at(2, i), -r.p, 0.0);
    // fb_i enters z''' (or z'') directly, or the feedforward state's row U' = (-U + fb + F) / h.
    const bool ff = params_.feedforward;
    const std::int64_t fb_row = ff ? at(3, i) : at(top, i);
    const double fb_scale = ff ? 1.0 / params_.headway : q;
    if (ff) {
      entry(at(top, i), at(3, i), q, r.actuation);
      entry(at(3, i), at(3, i), -1.0 / params_.headway, 0.0);
      if (i >= 2) {
        entry(at(3, i), at(3, i - 1), 1.0 / params_.headway, r.comm);
      } else {
        input(at(3, i), 2, 1.0 / params_.headway, r.comm);
      }
    }
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& term = r.terms[static_cast<std::size_t>(t)];
      const double c[3] = {term.z, term.v, term.a};
      const double delay = TermDelay(r, i, term);
      for (int b = 0; b < order; ++b) {
        if (c[b] == 0.0) continue;
        if (term.j == 0) {
          input(fb_row, b, fb_scale * c[b], delay);
        } else {
          entry(fb_row, at(b, term.j), fb_scale * c[b], delay);
        }
      }
    }
  }
}

}  // namespace platoon
