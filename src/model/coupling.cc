#include "platoon/model/coupling.h"

#include <algorithm>

#include "platoon/model/family.h"

namespace platoon {

LaplacianWeights LaplacianRow(Topology topology, std::int64_t n, std::int64_t i, double rho,
                              double leader) {
  if (topology == Topology::kCircular) return {1.0 - rho, 1.0, rho, 0.0};
  if (i == 0) return {0.0, 0.0, 0.0, 0.0};  // the leader listens to nobody
  // The family's stencil with one predecessor of weight 1 (model/family.h): left 1 - rho (1 on
  // row N, the regular boundary), diagonal 1 + W, right rho (0 on row N), leader W.
  const GapWeights g = StencilRow(n, i, rho, 1, {}, leader);
  return {g.pred[0], g.self, g.rear, g.leader};
}

Coupling::Coupling(const PlatoonParams& params)
    : n_(params.n),
      ring_(params.topology == Topology::kCircular),
      order_(params.order),
      uniform_(params.identical()),
      topology_(params.topology),
      leader_(params.leader_coupling),
      scalars_{params.friction, params.gx, params.gv, params.rho_x, params.rho_v} {
  params.Validate();
  // The weights of a row with neighbours on both sides (the ring's rows are the same, with
  // leader_ = 0), whatever N is.
  interior_ = {scalars_.gx, scalars_.gv, scalars_.friction,
               LaplacianRow(Topology::kPath, 2, 1, scalars_.rho_x, leader_),
               LaplacianRow(Topology::kPath, 2, 1, scalars_.rho_v, leader_)};
  arrays_.diag = 1.0 + leader_;
  arrays_.leader = leader_;
  if (!uniform_) FillArrays(params);
  boundary_ = ring_ ? std::vector<Neighbours>{{0, n_, 1, row(0)}, {n_, n_ - 1, 0, row(n_)}}
                    : std::vector<Neighbours>{{n_, n_ - 1, -1, row(n_)}};
}

void Coupling::FillArrays(const PlatoonParams& params) {
  const auto m = static_cast<std::size_t>(n_ + 1);
  for (auto* v : {&arrays_.gx, &arrays_.gv, &arrays_.friction, &arrays_.xl, &arrays_.xr,
                  &arrays_.vl, &arrays_.vr}) {
    v->resize(m);
  }
  for (std::int64_t i = 0; i <= n_; ++i) {
    const VehicleParams p = params.Vehicle(i);
    const LaplacianWeights x = LaplacianRow(topology_, n_, i, p.rho_x, leader_);
    const LaplacianWeights v = LaplacianRow(topology_, n_, i, p.rho_v, leader_);
    const auto k = static_cast<std::size_t>(i);
    arrays_.gx[k] = p.gx;
    arrays_.gv[k] = p.gv;
    arrays_.friction[k] = p.friction;
    arrays_.xl[k] = x.left;
    arrays_.xr[k] = x.right;
    arrays_.vl[k] = v.left;
    arrays_.vr[k] = v.right;
  }
  // What rows 1..N-1 share (compared exactly: a row kind must reproduce ArrayRows' rows).
  const auto shared = [&](const std::vector<double>& a) {
    const auto first = a.begin() + 1, last = a.begin() + n_;
    return first >= last || std::all_of(first, last, [&](double x) { return x == *first; });
  };
  if (!(shared(arrays_.xl) && shared(arrays_.xr) && shared(arrays_.vl) && shared(arrays_.vr))) {
    kind_ = RowKind::kArrays;
    return;
  }
  if (n_ >= 2) interior_ = arrays_.Row(1);
  kind_ = shared(arrays_.friction) ? RowKind::kGains : RowKind::kGainsAndFriction;
}

CouplingRow Coupling::row(std::int64_t i) const {
  if (!uniform_) {
    CouplingRow r = arrays_.Row(static_cast<std::size_t>(i));
    if (!ring_ && i == 0) r.x = r.v = LaplacianWeights{};
    return r;
  }
  return {scalars_.gx, scalars_.gv, scalars_.friction,
          LaplacianRow(topology_, n_, i, scalars_.rho_x, leader_),
          LaplacianRow(topology_, n_, i, scalars_.rho_v, leader_)};
}

}  // namespace platoon
