#include "platoon/model/system_matrix.h"

#include "platoon/model/coupling.h"
#include "platoon/model/family.h"

namespace platoon {

Eigen::MatrixXd Laplacian(std::int64_t n, double rho, Topology topology) {
  const Eigen::Index size = n + 1;
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(size, size);
  for (Eigen::Index i = 0; i < size; ++i) {
    const LaplacianWeights w = LaplacianRow(topology, n, i, rho);
    l(i, i) += w.diag;
    if (w.left != 0.0) l(i, (i + size - 1) % size) -= w.left;
    if (w.right != 0.0) l(i, (i + 1) % size) -= w.right;
  }
  return l;
}

namespace {

// The family's members other than the paper's, from FamilyModel::VisitLinear: the followers'
// entries moved into the blocks of N+1, the leader's inputs into its columns, and the leader's
// own rows z_0' = z_0', z_0'' = z_0'' (a leader of constant acceleration; the scenario drives
// it in a simulation).
Eigen::MatrixXd FamilySystemMatrix(const PlatoonParams& params) {
  const FamilyModel family(params);
  const std::int64_t n = params.n;
  const Eigen::Index m = params.vehicles();
  const Eigen::Index size = params.blocks() * m;
  Eigen::MatrixXd sys = Eigen::MatrixXd::Zero(size, size);
  const auto place = [n, m](std::int64_t k) {
    return static_cast<Eigen::Index>(k / n) * m + static_cast<Eigen::Index>(k % n) + 1;
  };
  family.VisitLinear([&](std::int64_t r, std::int64_t c, double v) { sys(place(r), place(c)) += v; },
                     [&](std::int64_t r, int which, double v) { sys(place(r), which * m) += v; });
  for (int b = 0; b + 1 < params.order; ++b) sys(b * m, (b + 1) * m) = 1.0;
  return sys;
}

}  // namespace

Eigen::MatrixXd SystemMatrix(const PlatoonParams& params) {
  if (!params.paper_member()) return FamilySystemMatrix(params);
  const Coupling coupling(params);
  const Eigen::Index m = params.vehicles();
  Eigen::MatrixXd sys = Eigen::MatrixXd::Zero(params.order * m, params.order * m);
  const Eigen::Index last = (params.order - 1) * m;  // the block row of the coupling
  for (Eigen::Index i = 0; i < m; ++i) {
    sys(i, m + i) = 1.0;
    if (params.order == 3) sys(m + i, 2 * m + i) = 1.0;
    const CouplingRow r = coupling.row(i);
    // Every vehicle, the path leader included, has its friction; the leader has no coupling.
    if (params.order == 3) sys(last + i, 2 * m + i) = -r.friction;
    if (r.x.diag == 0.0) continue;
    const Eigen::Index left = (i + m - 1) % m, right = (i + 1) % m;
    sys(last + i, i) -= r.gx * r.x.diag;
    sys(last + i, m + i) -= r.gv * r.v.diag;
    // -gx_i (Lx)_{i,i-1} = gx_i left_i; the ring's wrap-around indices come from the modulo.
    sys(last + i, left) += r.gx * r.x.left;
    sys(last + i, m + left) += r.gv * r.v.left;
    // The leader-coupling column: -gx_i (-W) z_0.
    sys(last + i, 0) += r.gx * r.x.leader;
    sys(last + i, m) += r.gv * r.v.leader;
    if (r.x.right != 0.0 || r.v.right != 0.0) {
      sys(last + i, right) += r.gx * r.x.right;
      sys(last + i, m + right) += r.gv * r.v.right;
    }
  }
  return sys;
}

}  // namespace platoon
