#include "platoon/simulation/platoon_rhs.h"

#include <gtest/gtest.h>

#include <random>

#include "platoon/model/system_matrix.h"
#include "test_util.h"

namespace platoon {
namespace {

// The O(N) kernel against the assembled matrix of the paper (built independently in the
// test utilities) on random states; exact up to rounding (1e-12 relative).
TEST(PlatoonRhsTest, MatchesAssembledSystemMatrix) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::int64_t n : {1, 2, 3, 17}) {
    for (Topology topology : {Topology::kPath, Topology::kCircular}) {
      for (int order : {2, 3}) {
        PlatoonParams p;
        p.n = n;
        p.topology = topology;
        p.order = order;
        p.rho_x = 0.3;
        p.rho_v = 0.15;
        Scenario s;  // leader-step, v = 1
        const std::int64_t m = p.vehicles();
        std::vector<double> y(p.state_size());
        for (double& value : y) value = u(rng);
        const double t = 0.75;
        if (topology == Topology::kPath) {  // the leader's slots hold its prescribed motion
          y[0] = s.Leader(t).z;
          y[m] = s.Leader(t).v;
          if (order == 3) y[2 * m] = 0.0;
        }
        std::vector<double> f(y.size());
        PlatoonRhs(p, s).Evaluate(y.data(), f.data(), t);
        const Eigen::VectorXd ref =
            testing::ReferenceSystemMatrix(p) * Eigen::Map<Eigen::VectorXd>(y.data(), y.size());
        for (std::size_t i = 0; i < y.size(); ++i) {
          EXPECT_NEAR(f[i], ref[i], 1e-12 * (1 + std::abs(ref[i])))
              << TopologyName(topology) << " order " << order << " n " << n << " row " << i;
        }
      }
    }
  }
}

TEST(SystemMatrixTest, AgreesWithReferenceAssembly) {
  for (Topology topology : {Topology::kPath, Topology::kCircular}) {
    for (int order : {2, 3}) {
      PlatoonParams p;
      p.n = 6;
      p.topology = topology;
      p.order = order;
      EXPECT_EQ(SystemMatrix(p), testing::ReferenceSystemMatrix(p));
    }
  }
}

TEST(SystemMatrixTest, LaplacianRowsSumToZero) {
  for (Topology topology : {Topology::kPath, Topology::kCircular}) {
    const Eigen::MatrixXd l = Laplacian(9, 0.37, topology);
    EXPECT_LT(l.rowwise().sum().cwiseAbs().maxCoeff(), 1e-15);
  }
  EXPECT_EQ(Laplacian(4, 0.3, Topology::kPath).row(0).cwiseAbs().sum(), 0.0);
}

}  // namespace
}  // namespace platoon
