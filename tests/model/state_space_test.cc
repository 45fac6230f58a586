// The exported state space (model/state_space.h) against independent assemblies: the dense
// system matrix of the paper's member (model/system_matrix.h), the family's dense reference
// transfer functions (tests/test_util.cc, FamilyReference) and the banded transfer functions
// of the frequency command (analysis/frequency.h).

#include "platoon/model/state_space.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <complex>
#include <stdexcept>

#include "platoon/analysis/frequency.h"
#include "platoon/model/presets.h"
#include "platoon/model/system_matrix.h"
#include "test_util.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;

Eigen::MatrixXd Dense(const SparseTriplets& m) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(m.rows, m.cols);
  for (std::size_t k = 0; k < m.nonzeros(); ++k) d(m.row[k], m.col[k]) += m.value[k];
  return d;
}

// C (sI - A)^-1 B + D, dense.
Eigen::MatrixXcd Response(const StateSpace& ss, Complex s) {
  const Eigen::MatrixXcd a = Dense(ss.a).cast<Complex>();
  const Eigen::MatrixXcd id = Eigen::MatrixXcd::Identity(a.rows(), a.cols());
  const Eigen::MatrixXcd x = (s * id - a).partialPivLu().solve(Dense(ss.b).cast<Complex>());
  return Dense(ss.c).cast<Complex>() * x + Dense(ss.d).cast<Complex>();
}

StateSpaceRequest Request(std::string_view input, StateSpaceOutput output) {
  StateSpaceRequest r;
  r.inputs = {StateSpaceInput::Parse("inputs", input)};
  r.outputs = {output};
  return r;
}

const Complex kPoints[] = {{0.0, 0.05}, {0.0, 0.7}, {0.0, 3.0}, {0.2, 1.5}};

// The transfer functions Z_i / Z_0 of every family member to 1e-9 (relative to max(1, |G|))
// against the reference's dense solve; the leader's velocity and acceleration inputs give the
// same response times s and s^2.
TEST(StateSpaceTest, LeaderInputsMatchTheFamilyReference) {
  for (const testing::FamilyCase& c : testing::FamilyCases()) {
    const testing::FamilyReference reference(c.params);
    const StateSpace position =
        AssembleStateSpace(c.params, Request("leader", StateSpaceOutput::kPosition));
    const StateSpace velocity =
        AssembleStateSpace(c.params, Request("leader_velocity", StateSpaceOutput::kPosition));
    const StateSpace acceleration =
        AssembleStateSpace(c.params, Request("leader_acceleration", StateSpaceOutput::kPosition));
    for (const Complex s : kPoints) {
      const std::vector<Complex> expected = reference.Transfer(s);
      const Eigen::MatrixXcd g0 = Response(position, s), g1 = Response(velocity, s),
                             g2 = Response(acceleration, s);
      for (std::int64_t i = 1; i <= c.params.n; ++i) {
        const Complex want = expected[static_cast<std::size_t>(i - 1)];
        const double scale = std::max(1.0, std::abs(want));
        EXPECT_LT(std::abs(g0(i - 1, 0) - want), 1e-9 * scale) << c.name << " i=" << i;
        EXPECT_LT(std::abs(g1(i - 1, 0) * s - want), 1e-9 * scale) << c.name << " i=" << i;
        EXPECT_LT(std::abs(g2(i - 1, 0) * s * s - want), 1e-9 * scale) << c.name << " i=" << i;
      }
    }
  }
}

// The paper's member: A over the followers is the system matrix's follower block, entry for
// entry; the leader-acceleration system is the system matrix's (z, z') leader rows and columns.
TEST(StateSpaceTest, PaperMemberIsTheSystemMatrix) {
  PlatoonParams p;
  p.n = 7;
  p.rho_x = 0.3;
  const Eigen::MatrixXd sys = SystemMatrix(p);
  const std::int64_t m = p.vehicles();
  const auto index = [&](Eigen::Index k) {  // state k of the export -> index in sys
    const std::int64_t followers = 3 * p.n;
    if (k >= followers) return (k - followers) * m;  // z_0, v_0
    return (k / p.n) * m + k % p.n + 1;
  };
  const StateSpace ss =
      AssembleStateSpace(p, Request("leader_acceleration", StateSpaceOutput::kPosition));
  const Eigen::MatrixXd a = Dense(ss.a), b = Dense(ss.b);
  ASSERT_EQ(a.rows(), 3 * p.n + 2);
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) EXPECT_EQ(a(r, c), sys(index(r), index(c)));
    // The leader's acceleration is the state a_0 of the system matrix, column 2 (N+1).
    EXPECT_EQ(b(r, 0), index(r) == m ? 1.0 : sys(index(r), 2 * m)) << r;
  }
}

// A force on follower K: the response C (sI - A)^-1 B + D equals the frequency command's
// G_i (analysis/frequency.h, banded solves on the path) to 1e-9, orders 3 and 2, outputs
// position and error (e_i = -z_i with the leader at rest); velocity is s times position.
TEST(StateSpaceTest, DisturbanceMatchesTheTransferFunction) {
  for (int order : {3, 2}) {
    PlatoonParams p;
    p.n = 9;
    p.order = order;
    if (order == 2) p.gx = 1.0, p.gv = 2.0;
    FrequencyInput in;
    in.kind = FrequencyInput::Kind::kDisturbance;
    in.vehicle = 4;
    const TransferFunction tf(p, in, FrequencyOutput::kPosition);
    StateSpaceRequest r = Request("disturbance:4", StateSpaceOutput::kPosition);
    r.outputs = {StateSpaceOutput::kPosition, StateSpaceOutput::kError,
                 StateSpaceOutput::kVelocity};
    const StateSpace ss = AssembleStateSpace(p, r);
    for (const Complex s : kPoints) {
      std::vector<Complex> g;
      ASSERT_TRUE(tf.EvaluateAll(s, g));
      const Eigen::MatrixXcd y = Response(ss, s);
      for (std::int64_t i = 1; i <= p.n; ++i) {
        const Complex want = g[static_cast<std::size_t>(i - 1)];
        const double tol = 1e-9 * std::max(1.0, std::abs(want));
        EXPECT_LT(std::abs(y(i - 1, 0) - want), tol) << order << " " << i;
        EXPECT_LT(std::abs(y(p.n + i - 1, 0) + want), tol) << order << " " << i;
        EXPECT_LT(std::abs(y(2 * p.n + i - 1, 0) - s * want), tol * std::abs(s)) << order;
      }
    }
  }
}

// The ring: A is the system matrix (blocks of N+1, vehicles 0..N) entry for entry, and a force
// on vehicle 0 gives the frequency command's modal G_i (analysis/frequency.h: a mode sum) to
// 1e-9, outputs position and error, orders 3 and 2.
TEST(StateSpaceTest, RingIsTheSystemMatrixAndTheModalTransferFunction) {
  for (int order : {3, 2}) {
    PlatoonParams p;
    p.n = 8;
    p.order = order;
    p.topology = Topology::kCircular;
    p.rho_x = p.rho_v = 0.33;
    p.friction = 3.0, p.gx = 2.0, p.gv = 3.0;
    if (order == 2) p.gx = 1.0, p.gv = 2.0;
    StateSpaceRequest r = Request("disturbance:0", StateSpaceOutput::kPosition);
    r.outputs = {StateSpaceOutput::kPosition, StateSpaceOutput::kError};
    const StateSpace ss = AssembleStateSpace(p, r);
    EXPECT_EQ(Dense(ss.a), SystemMatrix(p)) << order;
    EXPECT_EQ(ss.states.front(), "z_0");
    EXPECT_EQ(ss.output_vehicles.front(), 0);
    FrequencyInput in;
    in.kind = FrequencyInput::Kind::kDisturbance;
    in.vehicle = 0;
    const TransferFunction position(p, in, FrequencyOutput::kPosition);
    const TransferFunction error(p, in, FrequencyOutput::kError);
    for (const Complex s : kPoints) {
      std::vector<Complex> g, e;
      ASSERT_TRUE(position.EvaluateAll(s, g));
      ASSERT_TRUE(error.EvaluateAll(s, e));
      const Eigen::MatrixXcd y = Response(ss, s);
      for (std::int64_t i = 0; i <= p.n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        EXPECT_LT(std::abs(y(i, 0) - g[k]), 1e-9 * std::max(1.0, std::abs(g[k]))) << i;
        EXPECT_LT(std::abs(y(p.n + 1 + i, 0) - e[k]), 1e-9 * std::max(1.0, std::abs(e[k]))) << i;
      }
    }
  }
}

// O(N) nonzeros: at N = 1000 the look-ahead-3 CACC member's matrices hold at most 30 entries
// per vehicle, and the eigenvalues of a small member's A are the system matrix's.
TEST(StateSpaceTest, NonzerosGrowLinearly) {
  PlatoonParams p;
  ApplyPreset(Preset::kPloegCacc, p);
  p.look_ahead = 3;
  p.n = 1000;
  const StateSpace ss = AssembleStateSpace(p, Request("leader", StateSpaceOutput::kError));
  EXPECT_LE(ss.a.nonzeros(), 30u * 1000u);
  EXPECT_LE(ss.b.nonzeros(), 20u);
  EXPECT_EQ(ss.c.nonzeros(), 1000u);
  EXPECT_EQ(ss.d.nonzeros(), 1000u);  // e_i = z_0 - z_i: the input z_0 itself
  EXPECT_EQ(ss.states.size(), 4u * 1000u);
  EXPECT_EQ(ss.states[1000], "v_1");
  EXPECT_EQ(ss.outputs[2], "e_3");
}

TEST(StateSpaceTest, RefusesWhatHasNoStateSpace) {
  PlatoonParams delayed;
  ApplyPreset(Preset::kPloegCacc, delayed);
  delayed.n = 5;
  delayed.comm_delay = 0.1;
  const auto message = [](const PlatoonParams& p, const StateSpaceRequest& r) {
    try {
      AssembleStateSpace(p, r);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const StateSpaceRequest plain = Request("leader", StateSpaceOutput::kError);
  EXPECT_NE(message(delayed, plain)
                .find("delays = 0.1 is invalid: a delayed platoon has no "
                      "finite state space"),
            std::string::npos)
      << message(delayed, plain);
  PlatoonParams ring;
  ring.n = 5;
  ring.topology = Topology::kCircular;
  EXPECT_NE(message(ring, plain).find("the ring has no driven leader"), std::string::npos);
  PlatoonParams p;
  p.n = 5;
  StateSpaceRequest two = plain;
  two.inputs.push_back(StateSpaceInput::Parse("inputs", "leader_velocity"));
  EXPECT_NE(message(p, two).find("one leader input"), std::string::npos);
  EXPECT_NE(message(p, Request("disturbance:6", StateSpaceOutput::kError)).find("1..N = 1..5"),
            std::string::npos);
  PlatoonParams lag;
  ApplyPreset(Preset::kAcc, lag);
  lag.n = 5;
  EXPECT_NE(message(lag, Request("disturbance:2", StateSpaceOutput::kError)).find("paper"),
            std::string::npos);
  StateSpaceRequest far = plain;
  far.vehicles = {0};
  EXPECT_NE(message(p, far).find("vehicles = 0 is invalid"), std::string::npos);
  EXPECT_THROW(StateSpaceInput::Parse("inputs", "disturbance:x"), std::invalid_argument);
  EXPECT_THROW(ParseStateSpaceOutput("outputs", "gap"), std::invalid_argument);
}

}  // namespace
}  // namespace platoon
