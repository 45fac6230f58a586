#pragma once
// Assembled (dense) matrices of the model. The simulator never builds these: they are the
// reference for small N and the input of the dense spectral analysis.

#include <Eigen/Dense>

#include "platoon/model/platoon_params.h"

namespace platoon {

// Laplacian of the nearest-neighbour graph with asymmetry rho, (N+1) x (N+1).
// Path (eqs. lx, lv): row 0 is zero (the leader listens to nobody), row i in 1..N-1 is
// [-(1-rho), 1, -rho] around the diagonal, row N is [-1, 1] (regular boundary condition).
// Circular (eq. lxc): the circulant with 1 on the diagonal, -(1-rho) on the sub-diagonal and
// -rho on the super-diagonal, both wrapping around.
Eigen::MatrixXd Laplacian(std::int64_t n, double rho, Topology topology);

// System matrix, assembled from the rows of Coupling (per-vehicle parameters included), acting on (z, z', z'') (order 3) or (z, z') (order 2), each block N+1 long:
//   order 3: M = [[0, I, 0], [0, 0, I], [-Gx Lx, -Gv Lv, -A]]  (G, A: diagonal gains, frictions)   (eq. overallSystemPath,
//            eq. overallSystemCircle for the circular topology),
//   order 2: M = [[0, I], [-Gx Lx, -Gv Lv]]                     (double integrator).
// The path leader's row of the coupling block is zero (it is driven independently).
Eigen::MatrixXd SystemMatrix(const PlatoonParams& params);

}  // namespace platoon
