// Randomized differential test of the simulator against the matrix exponential: random models
// (both topologies, both orders, rho_x and rho_v in [0.2, 0.8], identical or per-vehicle
// parameters, leader coupling) and every scenario, with each integrator; and random members of
// the model family (plants, headway, look-ahead and weights, leader coupling, feedforward,
// per-vehicle tau) against the reference built from the family's equations.
//
// CI runs the fixed draws 0..kDraws-1. For more, shift them and raise the count:
//   bash bench/differential.sh build 2000 1000
// (2000 draws from seed 1000, through PLATOON_DIFFERENTIAL_DRAWS and PLATOON_TEST_SEED_OFFSET).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "platoon/simulation/rational_integrator.h"
#include "platoon/simulation/simulator.h"
#include "test_util.h"

namespace platoon {
namespace {

constexpr int kDraws = 40;
// At rtol = atol = 1e-10 the global error stays below this fraction of the state's size (worst
// of 3000 draws: 8e-7, an unstable N = 4 platoon growing for 60 s; of 3000 from seed 10000:
// 4.7e-6); the matrix exponential itself is good to about 1e-13 of it, except on strongly
// non-normal paths (below).
constexpr double kTolerance = 1e-5;

int Draws() {
  const char* count = std::getenv("PLATOON_DIFFERENTIAL_DRAWS");
  return count ? std::max(1, std::atoi(count)) : kDraws;
}

struct ModelDraw {
  PlatoonParams params;
  Scenario scenario;
  double t_end = 0.0;
  std::string text;  // the draw, to repeat a failure
};

ModelDraw MakeModelDraw(unsigned seed) {
  std::mt19937_64 rng(seed);
  const auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const auto pick = [&](int count) {
    return static_cast<int>(rng() % static_cast<unsigned>(count));
  };
  ModelDraw d;
  PlatoonParams& p = d.params;
  p.topology = pick(4) == 0 ? Topology::kCircular : Topology::kPath;
  p.order = pick(2) == 0 ? 2 : 3;
  p.n = 3 + pick(58);
  p.rho_x = uniform(0.2, 0.8);
  p.rho_v = uniform(0.2, 0.8);
  p.gx = uniform(0.3, 3.0);
  p.gv = uniform(0.3, 3.0);
  p.friction = uniform(0.5, 3.0);
  if (p.topology == Topology::kPath && pick(4) == 0) p.leader_coupling = uniform(0.0, 1.0);
  const bool heterogeneous = pick(2) == 0;
  // The kind of per-vehicle rows from the seed, so the draws that follow stay as they were.
  if (heterogeneous) {
    p = testing::Heterogeneous(p, seed, 0.2, static_cast<testing::Spread>(seed % 3));
  }

  Scenario& s = d.scenario;
  const int kinds = p.topology == Topology::kPath ? 3 : 2;
  s.kind = static_cast<ScenarioKind>(pick(kinds));
  s.leader_velocity = uniform(-2.0, 2.0);
  s.vehicle = 1 + pick(static_cast<int>(p.n));
  s.delta = uniform(-2.0, 2.0);
  if (s.kind == ScenarioKind::kProfile) {
    double t = 0.0;
    const int points = 2 + pick(3);
    for (int k = 0; k < points; ++k) {
      s.profile.push_back({t, uniform(-2.0, 2.0)});
      t += uniform(1.0, 8.0);
    }
  }
  d.t_end = uniform(3.0, 100.0);
  std::ostringstream text;
  text << "seed " << seed << ": " << (p.topology == Topology::kPath ? "path" : "ring") << " order "
       << p.order << " n " << p.n << " rho_x " << p.rho_x << " rho_v " << p.rho_v << " gx " << p.gx
       << " gv " << p.gv << " friction " << p.friction << " W " << p.leader_coupling
       << (heterogeneous ? " heterogeneous" : "") << " scenario " << static_cast<int>(s.kind)
       << " t_end " << d.t_end;
  d.text = text.str();
  return d;
}

// Largest |simulated - reference| over z and z' of every vehicle at four times, relative to
// the largest reference value (at least 1); `extended`: the reference in long double.
double RelativeError(const ModelDraw& d, Integrator integrator, SimulationResult* result,
                     bool extended = false) {
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-10;
  opt.integrator = integrator;
  const std::vector<double> times = {0.0, 0.25 * d.t_end, 0.6 * d.t_end, d.t_end};
  const testing::Samples samples = testing::Sample(d.params, d.scenario, times, opt);
  *result = samples.result;
  const std::int64_t m = d.params.vehicles();
  double error = 0.0, scale = 1.0;
  for (std::size_t k = 0; k < times.size() && k < samples.t.size(); ++k) {
    const Eigen::VectorXd y = testing::ReferenceState(d.params, d.scenario, times[k], extended);
    for (std::int64_t i = 0; i < m; ++i) {
      scale = std::max({scale, std::abs(y[i]), std::abs(y[m + i])});
      error = std::max({error, std::abs(samples.z[k][static_cast<std::size_t>(i)] - y[i]),
                        std::abs(samples.v[k][static_cast<std::size_t>(i)] - y[m + i])});
    }
  }
  if (samples.t.size() != times.size()) return std::numeric_limits<double>::infinity();
  return error / scale;
}

// auto and dopri5 always answer and agree with the reference; the rational method either
// agrees or refuses the model with a reason (never a wrong answer).
TEST(DifferentialTest, EveryScenarioAgreesWithTheMatrixExponential) {
  const unsigned offset = testing::SeedOffset();
  const int draws = Draws();
  int refused = 0, extended = 0;
  double worst = 0.0;
  for (int k = 0; k < draws; ++k) {
    const ModelDraw d = MakeModelDraw(offset + static_cast<unsigned>(k));
    for (Integrator integrator : {Integrator::kAuto, Integrator::kDopri5, Integrator::kRational}) {
      SCOPED_TRACE(d.text + " integrator " + std::string(IntegratorName(integrator)));
      SimulationResult result;
      double error = 0.0;
      try {
        error = RelativeError(d, integrator, &result);
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(integrator, Integrator::kRational) << e.what();
        EXPECT_NE(std::string(e.what()).find("rational"), std::string::npos) << e.what();
        ++refused;
        continue;
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        continue;
      }
      if (result.status == SimulationStatus::kDiverged) {
        // Only an unstable model may diverge: its spacing errors really leave the bound.
        const Eigen::VectorXd y = testing::ReferenceState(d.params, d.scenario, d.t_end);
        double spread = 0.0;
        for (std::int64_t i = 1; i <= d.params.n; ++i)
          spread = std::max(spread, std::abs(y[0] - y[i]));
        EXPECT_GT(spread, 0.1 * SolverOptions{}.EffectiveBound(d.params));
        continue;
      }
      EXPECT_EQ(result.status, SimulationStatus::kCompleted);
      if (error > kTolerance) {
        // A strongly non-normal path (seed 7565: rho_x = 0.78, N = 49, unstable) can cost the
        // exponential in double 1e-4 of the state; the truth is then the long double one.
        error = RelativeError(d, integrator, &result, true);
        ++extended;
      }
      EXPECT_LE(error, kTolerance) << "symbol abscissa " << RationalSymbolAbscissa(d.params);
      worst = std::max(worst, error);
    }
  }
  RecordProperty("rational_refused", refused);
  RecordProperty("reference_in_long_double", extended);
  std::ostringstream worst_text;
  worst_text << std::scientific << worst;
  RecordProperty("worst_relative_error", worst_text.str());
}

// Members of the model family (model/family.h), drawn from seeds 100000 + k so that the draws
// above stay as they were.
ModelDraw MakeFamilyDraw(unsigned seed) {
  std::mt19937_64 rng(100000u + seed);
  const auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const auto pick = [&](int count) {
    return static_cast<int>(rng() % static_cast<unsigned>(count));
  };
  ModelDraw d;
  PlatoonParams& p = d.params;
  p.n = 3 + pick(13);
  p.plant = pick(2) == 0 ? Plant::kPaper : Plant::kLag;
  p.order = p.plant == Plant::kPaper && pick(4) == 0 ? 2 : 3;
  p.rho_x = pick(3) == 0 ? 0.0 : uniform(0.0, 0.6);
  p.rho_v = pick(3) == 0 ? 0.0 : uniform(0.0, 0.6);
  const bool lag = p.plant == Plant::kLag;
  p.gx = lag ? uniform(0.1, 1.0) : uniform(0.3, 3.0);
  p.gv = lag ? uniform(0.3, 2.0) : uniform(0.3, 3.0);
  p.friction = uniform(0.5, 3.0);
  p.tau = uniform(0.05, 0.5);
  if (p.order == 3) p.headway = pick(3) == 0 ? 0.0 : uniform(0.1, 1.5);
  p.look_ahead = 1 + pick(3);
  if (pick(2) == 0) {
    for (int k = 0; k < p.look_ahead; ++k) p.look_ahead_weights.push_back(uniform(0.2, 1.0));
  }
  if (pick(4) == 0) p.leader_coupling = uniform(0.0, 0.5);
  p.feedforward = lag && p.headway > 0 && pick(2) == 0;
  if (lag && pick(3) == 0) {
    for (std::int64_t i = 0; i < p.n; ++i) p.per_vehicle.tau.push_back(uniform(0.05, 0.5));
  }
  // A member other than the paper's: order 2 by look-ahead, order 3 by a headway.
  if (p.paper_member() && p.order == 2) p.look_ahead = 2;
  if (p.paper_member()) p.headway = 0.3;
  Scenario& s = d.scenario;
  s.kind = pick(2) == 0 ? ScenarioKind::kLeaderStep : ScenarioKind::kProfile;
  s.leader_velocity = uniform(-2.0, 2.0);
  s.spacing = uniform(0.0, 5.0);
  if (s.kind == ScenarioKind::kProfile) {
    double t = 0.0;
    for (int k = 0; k < 2 + pick(3); ++k) {
      s.profile.push_back({t, uniform(-2.0, 2.0)});
      t += uniform(1.0, 8.0);
    }
  }
  d.t_end = uniform(3.0, 40.0);
  std::ostringstream text;
  text << "family seed " << seed << ": " << PlantName(p.plant) << " order " << p.order << " n "
       << p.n << " rho_x " << p.rho_x << " rho_v " << p.rho_v << " gx " << p.gx << " gv " << p.gv
       << " a " << p.friction << " tau " << p.tau << (p.per_vehicle.tau.empty() ? "" : " (per vehicle)")
       << " h " << p.headway << " r " << p.look_ahead << " weights " << p.look_ahead_weights.size()
       << " W " << p.leader_coupling << " ff " << p.feedforward << " scenario "
       << ScenarioName(s.kind) << " t_end " << d.t_end;
  d.text = text.str();
  return d;
}

// auto (the rational method where it is accurate, dopri5 elsewhere) agrees with the reference's
// positions to kTolerance of the state's size, and so does the rational method asked for on the
// members it covers; it refuses the others with its reason.
TEST(DifferentialTest, FamilyMembersAgreeWithTheMatrixExponential) {
  const unsigned offset = testing::SeedOffset();
  for (int k = 0; k < Draws(); ++k) {
    const ModelDraw d = MakeFamilyDraw(offset + static_cast<unsigned>(k));
    SCOPED_TRACE(d.text);
    ASSERT_FALSE(d.params.paper_member());
    SolverOptions opt;
    opt.rtol = opt.atol = 1e-10;
    const std::vector<double> times = {0.25 * d.t_end, 0.6 * d.t_end, d.t_end};
    testing::FullStateRecorder rec(times);
    const SimulationResult r = Simulate(d.params, d.scenario, d.t_end, opt, rec);
    const testing::FamilyReference ref(d.params, d.scenario.spacing);
    if (r.status == SimulationStatus::kDiverged) continue;  // an unstable draw left the bound
    ASSERT_EQ(r.status, SimulationStatus::kCompleted);
    // auto takes the rational method where it applies and is accurate, dopri5 elsewhere.
    EXPECT_EQ(r.stats.integrator, RationalIntegratorAccurate(d.params, d.scenario, opt)
                                      ? Integrator::kRational
                                      : Integrator::kDopri5);
    ASSERT_EQ(rec.states.size(), times.size());
    double error = 0.0, scale = 1.0;
    for (std::size_t t = 0; t < times.size(); ++t) {
      const std::vector<double> z = ref.Positions(d.scenario, times[t]);
      for (std::int64_t i = 0; i <= d.params.n; ++i) {
        scale = std::max(scale, std::abs(z[i]));
        error = std::max(error, std::abs(rec.states[t][static_cast<std::size_t>(i)] - z[i]));
      }
    }
    EXPECT_LE(error / scale, kTolerance);
    // The rational method, asked for, agrees alike where it is accurate and refuses the rest
    // (strongly non-normal paths, or one- and two-way rows mixed) with its reason.
    opt.integrator = Integrator::kRational;
    testing::FullStateRecorder rational(times);
    if (!RationalIntegratorAccurate(d.params, d.scenario, opt)) {
      EXPECT_NE(testing::ErrorOf([&] { Simulate(d.params, d.scenario, d.t_end, opt, rational); })
                    .find("is not accurate on this path"),
                std::string::npos);
      continue;
    }
    const SimulationResult q = Simulate(d.params, d.scenario, d.t_end, opt, rational);
    ASSERT_EQ(q.status, SimulationStatus::kCompleted);
    EXPECT_EQ(q.stats.integrator, Integrator::kRational);
    ASSERT_EQ(rational.states.size(), times.size());
    double rational_error = 0.0;
    for (std::size_t t = 0; t < times.size(); ++t) {
      const std::vector<double> z = ref.Positions(d.scenario, times[t]);
      for (std::int64_t i = 0; i <= d.params.n; ++i) {
        rational_error = std::max(
            rational_error, std::abs(rational.states[t][static_cast<std::size_t>(i)] - z[i]));
      }
    }
    EXPECT_LE(rational_error / scale, kTolerance);
  }
}

}  // namespace
}  // namespace platoon
