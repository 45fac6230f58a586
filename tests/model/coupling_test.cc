// The model's one description of the coupling against the paper's rows and an independent
// dense assembly (tests/test_util.cc), for identical and per-vehicle parameters.

#include "platoon/model/coupling.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "platoon/model/system_matrix.h"
#include "platoon/simulation/platoon_rhs.h"
#include "test_util.h"

namespace platoon {
namespace {

TEST(CouplingTest, LaplacianRowsAreThePapers) {
  // eqs. lx, lv: leader row zero, interior [-(1 - rho), 1, -rho], tail [-1, 1]; eq. lxc.
  const LaplacianWeights leader = LaplacianRow(Topology::kPath, 5, 0, 0.3);
  EXPECT_EQ(leader.diag, 0.0);
  EXPECT_EQ(leader.left + leader.right, 0.0);
  const LaplacianWeights inner = LaplacianRow(Topology::kPath, 5, 2, 0.3);
  EXPECT_EQ(inner.left, 0.7);
  EXPECT_EQ(inner.diag, 1.0);
  EXPECT_EQ(inner.right, 0.3);
  const LaplacianWeights tail = LaplacianRow(Topology::kPath, 5, 5, 0.3);
  EXPECT_EQ(tail.left, 1.0);
  EXPECT_EQ(tail.right, 0.0);
  const LaplacianWeights ring = LaplacianRow(Topology::kCircular, 5, 0, 0.3);
  EXPECT_EQ(ring.left, 0.7);
  EXPECT_EQ(ring.right, 0.3);
}

TEST(CouplingTest, PerVehicleSystemMatrixMatchesReferenceAssembly) {
  for (Topology topology : {Topology::kPath, Topology::kCircular}) {
    for (int order : {2, 3}) {
      PlatoonParams p;
      p.n = 9;
      p.topology = topology;
      p.order = order;
      p = testing::Heterogeneous(p, 17);
      if (topology == Topology::kPath) p.leader_coupling = 0.4;
      const Coupling coupling(p);
      EXPECT_FALSE(coupling.uniform());
      const Eigen::MatrixXd diff = SystemMatrix(p) - testing::ReferenceSystemMatrix(p);
      EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-14) << TopologyName(topology) << order;
    }
  }
}

// The O(N) right-hand side equals the assembled matrix times the state to rounding, for
// per-vehicle parameters (the path leader's rows come from the scenario, here at rest).
TEST(CouplingTest, PerVehicleRightHandSideMatchesMatrix) {
  for (Topology topology : {Topology::kPath, Topology::kCircular}) {
    for (int order : {2, 3}) {
      for (std::int64_t n : {1, 2, 3, 12}) {
        PlatoonParams p;
        p.n = n;
        p.topology = topology;
        p.order = order;
        p = testing::Heterogeneous(p, 5 + static_cast<unsigned>(n));
        if (topology == Topology::kPath && n != 2) p.leader_coupling = 0.25;
        // The leader at a nonzero position and velocity, so its coupling terms count.
        Scenario rest;
        rest.kind = ScenarioKind::kInitial;
        rest.vehicle = 0;
        rest.delta = 0.8;
        const PlatoonRhs rhs(p, rest);
        std::vector<double> y(static_cast<std::size_t>(p.state_size()));
        for (std::size_t k = 0; k < y.size(); ++k) y[k] = std::sin(1.0 + 0.7 * k);
        const std::int64_t m = p.vehicles();
        if (topology == Topology::kPath) {  // the driven leader: z_0 = 0.8, at rest
          for (int b = 0; b < order; ++b) y[static_cast<std::size_t>(b * m)] = 0.0;
          y[0] = 0.8;
        }
        std::vector<double> f(y.size());
        rhs.Evaluate(y.data(), f.data(), 0.0);
        const Eigen::VectorXd expected = testing::ReferenceSystemMatrix(p) *
                                         Eigen::Map<const Eigen::VectorXd>(y.data(), y.size());
        for (std::size_t k = 0; k < y.size(); ++k) {
          EXPECT_NEAR(f[k], expected[static_cast<Eigen::Index>(k)], 1e-13)
              << TopologyName(topology) << " order " << order << " n " << n << " k " << k;
        }
      }
    }
  }
}

// Per-vehicle arrays whose entries all equal one value give bitwise the right-hand side of
// the scalar platoon with that value (the per-row kernel rounds like the uniform one).
TEST(CouplingTest, EqualArraysReproduceScalarsBitwise) {
  for (int order : {2, 3}) {
    PlatoonParams scalar;
    scalar.n = 40;
    scalar.order = order;
    scalar.friction = 1.7;
    scalar.gx = 5.3;
    scalar.gv = 8.9;
    scalar.rho_x = 0.45;
    scalar.rho_v = 0.38;
    PlatoonParams arrays;  // scalars of the paper, every follower given the values above
    arrays.n = scalar.n;
    arrays.order = order;
    const std::vector<double> ones(static_cast<std::size_t>(scalar.n), 1.0);
    const auto fill = [&](double v) {
      std::vector<double> out = ones;
      for (double& x : out) x = v;
      return out;
    };
    arrays.per_vehicle = {fill(1.7), fill(5.3), fill(8.9), fill(0.45), fill(0.38), {}, {}, {}, {}};
    ASSERT_FALSE(Coupling(arrays).uniform());
    Scenario s;
    const PlatoonRhs a(scalar, s), b(arrays, s);
    std::vector<double> y(static_cast<std::size_t>(scalar.state_size()));
    for (std::size_t k = 0; k < y.size(); ++k) y[k] = std::cos(0.3 + 1.1 * k);
    std::vector<double> fa(y.size()), fb(y.size());
    a.Evaluate(y.data(), fa.data(), 2.5);
    b.Evaluate(y.data(), fb.data(), 2.5);
    EXPECT_EQ(fa, fb) << order;
  }
}

// Each kind of per-vehicle rows (gains; gains and friction; every field) is the kind the
// coupling picks, and the kernel's specialised loop for it rounds exactly as the row's own
// products do: bitwise the value formed from Coupling::row(i) in the kernel's order. Order 3
// and 2, path (with leader coupling) and ring.
TEST(CouplingTest, RowKindsRoundAsTheirRows) {
  using Kind = Coupling::RowKind;
  const std::vector<std::pair<testing::Spread, Kind>> kinds = {
      {testing::Spread::kGains, Kind::kGains},
      {testing::Spread::kGainsAndFriction, Kind::kGainsAndFriction},
      {testing::Spread::kAll, Kind::kArrays}};
  for (const auto& [fields, kind] : kinds) {
    for (Topology topology : {Topology::kPath, Topology::kCircular}) {
      for (int order : {2, 3}) {
        PlatoonParams p;
        p.n = 23;
        p.topology = topology;
        p.order = order;
        p = testing::Heterogeneous(p, 29, 0.3, fields);
        if (topology == Topology::kPath) p.leader_coupling = 0.3;
        const Coupling c(p);
        ASSERT_EQ(c.row_kind(), kind);
        Scenario s;
        const PlatoonRhs rhs(p, s);
        std::vector<double> y(static_cast<std::size_t>(p.state_size()));
        for (std::size_t k = 0; k < y.size(); ++k) y[k] = std::sin(0.4 + 1.3 * k);
        std::vector<double> f(y.size());
        const double t = 1.5;
        rhs.Evaluate(y.data(), f.data(), t);
        const std::int64_t m = p.vehicles();
        const double* z = y.data();
        const double* v = z + m;
        const double* w = v + m;
        const double z0 = topology == Topology::kPath ? s.Leader(t).z : z[0];
        const double v0 = topology == Topology::kPath ? s.Leader(t).v : v[0];
        for (std::int64_t i = 2; i < p.n; ++i) {
          const CouplingRow r = c.row(i);
          double expected = (r.gx * r.x.left) * z[i - 1] - (r.gx * r.x.diag) * z[i] +
                            (r.gx * r.x.right) * z[i + 1] + (r.gv * r.v.left) * v[i - 1] -
                            (r.gv * r.v.diag) * v[i] + (r.gv * r.v.right) * v[i + 1];
          if (order == 3) expected -= r.friction * w[i];
          expected += (r.gx * r.x.leader) * z0 + (r.gv * r.v.leader) * v0;
          EXPECT_EQ(f[static_cast<std::size_t>((order - 1) * m + i)], expected)
              << TopologyName(topology) << " order " << order << " row " << i;
        }
      }
    }
  }
}

TEST(CouplingTest, LeaderCouplingAddsTheLeaderToEveryFollowerRow) {
  PlatoonParams p;
  p.n = 6;
  p.leader_coupling = 0.5;
  const Coupling c(p);
  for (std::int64_t i = 1; i <= p.n; ++i) {
    const CouplingRow r = c.row(i);
    EXPECT_EQ(r.x.diag, 1.5) << i;
    EXPECT_EQ(r.x.leader, 0.5) << i;
    EXPECT_EQ(r.x.diag, r.x.left + r.x.right + r.x.leader) << i;  // zero row sum
  }
  EXPECT_EQ(c.row(0).x.diag, 0.0);
  p.topology = Topology::kCircular;
  EXPECT_THROW(Coupling{p}, std::invalid_argument);
  p.topology = Topology::kPath;
  p.leader_coupling = -0.1;
  EXPECT_THROW(Coupling{p}, std::invalid_argument);
}

TEST(CouplingTest, RejectsBadPerVehicleArrays) {
  PlatoonParams p;
  p.n = 3;
  p.per_vehicle.gx = {1.0, 2.0};
  EXPECT_THROW(Coupling{p}, std::invalid_argument);
  p.per_vehicle.gx = {1.0, 2.0, std::nan("")};
  EXPECT_THROW(Coupling{p}, std::invalid_argument);
  p.per_vehicle.gx.clear();
  p.per_vehicle.rho_v = {0.1, 1.5, 0.2};
  try {
    Coupling{p};
    FAIL() << "rho_v = 1.5 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rho_v[vehicle 2] = 1.5 is invalid"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace platoon
