#pragma once
// The coupling of the platoon, written once: every other part of the library (the right-hand
// side, the implicit solves, the steady errors, the assembled matrices, the transfer
// functions) derives its rows from here.
//
// Follower i (every member of the ring) obeys, in the error coordinates of Section 3,
//   order 3:  z_i''' = -a_i z_i'' - gx_i (Lx z)_i - gv_i (Lv z')_i   (eq. overallSystemPath;
//             eq. overallSystemCircle on the ring)
//   order 2:  z_i''  =            - gx_i (Lx z)_i - gv_i (Lv z')_i   (double integrator)
// where row i of Lx (Lv) is the nearest-neighbour Laplacian row with vehicle i's asymmetry
// rho_x_i (rho_v_i):
//   (L z)_i = z_i - left_i z_{i-1} - right_i z_{i+1},   left_i = 1 - rho_i, right_i = rho_i,
// with the path's regular boundary row N = [-1, 1] (eqs. lx, lv), a zero row 0 (the leader
// listens to nobody), and wrap-around indices on the ring (eq. lxc). With leader coupling W
// (PlatoonParams::leader_coupling, path only) every follower row also holds W (z_i - z_0):
//   (L z)_i = (1 + W) z_i - left_i z_{i-1} - right_i z_{i+1} - W z_0.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

// One row of the platoon's Laplacian:
//   (L z)_i = diag z_i - left z_{i-1} - right z_{i+1} - leader z_0.
// The rows have zero row sums (diag = left + right + leader): diag is 1 + W on every row that
// has dynamics and 0 on the path leader's row. In the error coordinates e = z_0 - z of the
// path, e_0 = 0 and the leader term drops out, so the operator on the followers stays
// tridiagonal.
struct LaplacianWeights {
  double left = 0.0;
  double diag = 0.0;
  double right = 0.0;
  double leader = 0.0;
};

// Row i (0..n) of the Laplacian with asymmetry rho of eqs. lx, lv (path) or lxc (ring), with
// leader coupling `leader` (path only). This is the only place in the library that spells out a
// row of Lx or Lv.
LaplacianWeights LaplacianRow(Topology topology, std::int64_t n, std::int64_t i, double rho,
                              double leader = 0.0);

// Row i of the coupled dynamics: vehicle i's gains and friction and its rows of Lx and Lv.
struct CouplingRow {
  double gx = 0.0, gv = 0.0, friction = 0.0;
  LaplacianWeights x, v;
};

class Coupling {
 public:
  // Validates `params` (std::invalid_argument naming the field).
  explicit Coupling(const PlatoonParams& params);

  std::int64_t n() const { return n_; }
  std::int64_t vehicles() const { return n_ + 1; }
  bool ring() const { return ring_; }
  int order() const { return order_; }
  // Identical vehicles: all rows 1..N-1 (every ring row) are the same, so kernels hoist them.
  bool uniform() const { return uniform_; }
  // The leader coupling W: every follower row has the extra term -W z_0 (user coordinates).
  double leader_coupling() const { return leader_; }

  // Row i in 0..N (see the file comment).
  CouplingRow row(std::int64_t i) const;
  // Row i for an interior row 1 <= i <= N-1, without a call (the hot paths' form of row()).
  CouplingRow interior_row(std::int64_t i) const {
    return uniform_ ? interior_ : arrays_.Row(static_cast<std::size_t>(i));
  }

  // The rows with dynamics are 0..N on the ring and 1..N on the path. Of those, the rows
  // 1..N-1 have their neighbours at i - 1 and i + 1 (on the path row 1's left neighbour is the
  // leader, entry 0); the others, the boundary rows, have these neighbours (right = -1: none):
  struct Neighbours {
    std::int64_t i, left, right;
    CouplingRow row;  // row(i), kept so that kernels need no call per evaluation
  };
  // Path: {N, N-1, -1}. Ring: {0, N, 1} and {N, N-1, 0}.
  const std::vector<Neighbours>& BoundaryRows() const { return boundary_; }

  // Calls body(first, last, rows) once for the interior rows first..last (inclusive, within
  // 1..N-1), where rows(i) returns CouplingRow i. For identical vehicles rows(i) returns one
  // loop-invariant row, so the caller's loop is the same branch-free, vectorizable code that
  // a hand-written uniform kernel would be.
  // Always inlined, so that the caller's loop is compiled for the caller's target (the AVX2
  // clone of a kernel) and keeps its restrict-qualified pointers.
  // Per-vehicle rows come in three kinds, by what varies over rows 1..N-1: the gains alone,
  // the gains and the friction, or the asymmetries too. Every kind returns the same rows, with
  // the same roundings; the first two let a kernel read two or three numbers per vehicle
  // instead of five.
  enum class RowKind { kUniform, kGains, kGainsAndFriction, kArrays };
  RowKind row_kind() const { return kind_; }
  template <class Body>
  [[gnu::always_inline]] inline void ForInterior(std::int64_t first, std::int64_t last,
                                                 Body&& body) const {
    switch (kind_) {
      case RowKind::kUniform:
        body(first, last, UniformRows{interior_});
        break;
      case RowKind::kGains:
        body(first, last,
             GainRows<false>{interior_, arrays_.gx.data(), arrays_.gv.data(), nullptr});
        break;
      case RowKind::kGainsAndFriction:
        body(first, last,
             GainRows<true>{interior_, arrays_.gx.data(), arrays_.gv.data(),
                            arrays_.friction.data()});
        break;
      case RowKind::kArrays:
        body(first, last, ArrayRows{&arrays_});
        break;
    }
  }

  // A matrix alpha_i I + bx_i Lx + dv_i Lv, one row per vehicle: terms(row) gives the row's
  // diagonal term and the multipliers of its Lx and Lv rows (for example 1 + s a_i, s^3 gx_i,
  // s^2 gv_i for the implicit integrator, or s^3 + a_i s^2, gx_i, s gv_i for a transfer
  // function).
  template <typename T>
  struct BasicRowTerms {
    T alpha, bx, dv;
  };
  using RowTerms = BasicRowTerms<double>;

  // Writes the rows with dynamics (path: 1..N to index i - 1; ring: 0..N to index i) of that
  // matrix as sub-diagonal, diagonal and super-diagonal, with the ring's corners A[0][N] in
  // sub[0] and A[N][0] in sup[N], as linalg's cyclic solver reads them.
  template <typename T, class Terms>
  void Assemble(const Terms& terms, T* sub, T* diag, T* sup) const {
    AssembleRows(ring_ ? 0 : 1, n_, terms, sub, diag, sup);
  }
  // Rows first..last alone (within the rows with dynamics), row i to index i - first: the
  // block of an active window (simulation/active_window.h), whose neighbours outside it are
  // cut off (sub[0] and sup[last - first] are then ignored by a plain tridiagonal solver).
  template <typename T, class Terms>
  void AssembleRows(std::int64_t first, std::int64_t last, const Terms& terms, T* sub, T* diag,
                    T* sup) const {
    const std::int64_t base = first;
    const auto put = [&](std::int64_t i, const CouplingRow& r) {
      const BasicRowTerms<T> t = terms(r);
      const auto k = static_cast<std::size_t>(i - base);
      diag[k] = t.alpha + t.bx * r.x.diag + t.dv * r.v.diag;
      sub[k] = -(t.bx * r.x.left + t.dv * r.v.left);
      sup[k] = -(t.bx * r.x.right + t.dv * r.v.right);
    };
    for (std::int64_t i = std::max<std::int64_t>(first, 1); i <= std::min(last, n_ - 1); ++i) {
      put(i, interior_row(i));
    }
    for (const Neighbours& b : boundary_) {
      if (b.i >= first && b.i <= last) put(b.i, b.row);
    }
  }

 private:
  struct Arrays {
    std::vector<double> gx, gv, friction, xl, xr, vl, vr;
    double diag = 1.0, leader = 0.0;  // 1 + W and W on the follower rows
    CouplingRow Row(std::size_t i) const {
      return {
          gx[i], gv[i], friction[i], {xl[i], diag, xr[i], leader}, {vl[i], diag, vr[i], leader}};
    }
  };

 public:
  // The two kinds of `rows` that ForInterior hands over: one row for every vehicle, or one per
  // vehicle. A kernel may test for UniformRows to hoist the row's products out of its loop.
  struct UniformRows {
    CouplingRow row;
    CouplingRow operator()(std::int64_t) const { return row; }
  };
  // Rows whose asymmetries (and, unless kFriction, friction) are `row`'s, with vehicle i's
  // gains gx[i], gv[i] (and friction[i]).
  template <bool kFriction>
  struct GainRows {
    CouplingRow row;
    const double *gx, *gv, *friction;
    CouplingRow operator()(std::int64_t i) const {
      const auto k = static_cast<std::size_t>(i);
      CouplingRow r = row;
      r.gx = gx[k];
      r.gv = gv[k];
      if constexpr (kFriction) r.friction = friction[k];
      return r;
    }
  };
  struct ArrayRows {
    const Arrays* arrays;
    CouplingRow operator()(std::int64_t i) const {
      return arrays->Row(static_cast<std::size_t>(i));
    }
    // Per vehicle i: gx_i, gv_i, rho_x_i, rho_v_i (right_i; left_i = 1 - right_i on rows
    // 1..N-1) and a_i; entry i belongs to vehicle i. diag is every follower row's 1 + W.
    struct Streams {
      const double *gx, *gv, *rho_x, *rho_v, *friction;
      double diag;
    };
    Streams streams() const {
      return {arrays->gx.data(), arrays->gv.data(),       arrays->xr.data(),
              arrays->vr.data(), arrays->friction.data(), arrays->diag};
    }
  };

 private:
  std::int64_t n_;
  bool ring_;
  int order_;
  bool uniform_;
  RowKind kind_ = RowKind::kUniform;
  Topology topology_;
  double leader_;
  VehicleParams scalars_;
  // Identical vehicles: the row of every interior vehicle. Otherwise the weights (and the
  // friction) that rows 1..N-1 share, where kind_ says they share them.
  CouplingRow interior_;
  Arrays arrays_;  // per-vehicle rows 0..N (empty for identical vehicles)
  std::vector<Neighbours> boundary_;

  void FillArrays(const PlatoonParams& params);
};

}  // namespace platoon
