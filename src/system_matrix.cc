#include "platoon/system_matrix.h"

namespace platoon {

Eigen::MatrixXd Laplacian(std::int64_t n, double rho, Topology topology) {
  const Eigen::Index size = n + 1;
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(size, size);
  if (topology == Topology::kCircular) {
    for (Eigen::Index i = 0; i < size; ++i) {
      l(i, i) += 1.0;
      l(i, (i + size - 1) % size) -= 1.0 - rho;
      l(i, (i + 1) % size) -= rho;
    }
    return l;
  }
  for (Eigen::Index i = 1; i < n; ++i) {
    l(i, i - 1) = -(1.0 - rho);
    l(i, i) = 1.0;
    l(i, i + 1) = -rho;
  }
  l(n, n - 1) = -1.0;
  l(n, n) = 1.0;
  return l;
}

Eigen::MatrixXd SystemMatrix(const PlatoonParams& params) {
  params.Validate();
  const Eigen::Index m = params.vehicles();
  const Eigen::MatrixXd lx = Laplacian(params.n, params.rho_x, params.topology);
  const Eigen::MatrixXd lv = Laplacian(params.n, params.rho_v, params.topology);
  const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(m, m);
  Eigen::MatrixXd sys = Eigen::MatrixXd::Zero(params.order * m, params.order * m);
  sys.block(0, m, m, m) = id;
  const Eigen::Index last = (params.order - 1) * m;
  if (params.order == 3) {
    sys.block(m, 2 * m, m, m) = id;
    sys.block(last, 2 * m, m, m) = -params.friction * id;
  }
  sys.block(last, 0, m, m) = -params.gx * lx;
  sys.block(last, m, m, m) = -params.gv * lv;
  return sys;
}

}  // namespace platoon
