#include "platoon/analysis/transient.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "../src/analysis/step_polynomial.h"
#include "platoon/analysis/applicability.h"
#include "platoon/analysis/stability.h"
#include "test_util.h"

namespace platoon {
namespace {

using detail::StepPolynomial;

// Reference: quintic with known roots r1 = 0.3, r2 = 0.7 times (theta + 2)(theta^2 + 1)(...):
// compare the exact |p| integral with a 2e6-point midpoint rule (error ~1e-12).
TEST(StepPolynomialTest, AbsIntegralSplitsAtRoots) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int trial = 0; trial < 20; ++trial) {
    const double r1 = u(rng), r2 = u(rng), s = u(rng) - 0.5;
    const auto f = [&](double x) { return (x - r1) * (x - r2) * (x + 2) * (x * x + s); };
    std::array<double, 6> v;
    for (int k = 0; k < 6; ++k) v[k] = f(k / 5.0);
    const StepPolynomial p = StepPolynomial::FromNodeValues(v);
    for (double x : {0.0, 0.13, 0.5, 0.91}) EXPECT_NEAR(p(x), f(x), 1e-13);
    const int samples = 2'000'000;
    double ref = 0;
    for (int i = 0; i < samples; ++i) ref += std::abs(f((i + 0.5) / samples)) / samples;
    EXPECT_NEAR(p.AbsIntegral(0, 1), ref, 1e-10) << trial;
    EXPECT_FALSE(StepPolynomial::OneSignedFromNodeValues(v));
  }
  // One-signed polynomial: the Bernstein test accepts it and Newton-Cotes is exact.
  std::array<double, 6> w;
  for (int k = 0; k < 6; ++k) w[k] = std::pow(k / 5.0 + 0.5, 5);
  EXPECT_TRUE(StepPolynomial::OneSignedFromNodeValues(w));
  EXPECT_NEAR(StepPolynomial::IntegralFromNodeValues(w), (std::pow(1.5, 6) - std::pow(0.5, 6)) / 6,
              1e-14);
}

TEST(StepPolynomialTest, MaxAbsFindsInteriorExtremum) {
  std::array<double, 6> v;
  for (int k = 0; k < 6; ++k) v[k] = 1.0 - std::pow(k / 5.0 - 0.37, 2);  // max 1 at 0.37
  EXPECT_NEAR(StepPolynomial::FromNodeValues(v).MaxAbs(0, 1), 1.0, 1e-14);
  EXPECT_NEAR(StepPolynomial::FromNodeValues(v).MaxAbs(0.5, 1), 1.0 - 0.13 * 0.13, 1e-14);
}

struct FineReference {
  double total_abs_error = 0;
  double half_period = 0;
  std::vector<double> amplitudes;
};

// Independent measurement from samples of e_1..e_N every dt: the trapezoid rule on |e_i| with
// sign changes split at the linearly interpolated zero, the half period from the first sign
// change of e_N, and amplitudes as sampled maxima.
class FineQuadrature {
 public:
  explicit FineQuadrature(std::int64_t n) : n_(n), prev_(static_cast<std::size_t>(n + 1), 0.0) {}
  // e[i] = z_0 - z_i at t, i = 1..N (e[0] unused); the first call is t = 0.
  void Add(double t, const std::vector<double>& e) {
    for (std::int64_t i = 1; i <= n_; ++i) {
      const double a = prev_[i], b = e[i], h = t - prev_t_;
      if ((a < 0) != (b < 0) && a != 0 && b != 0) {
        const double frac = a / (a - b);
        ref_.total_abs_error += 0.5 * h * (std::abs(a) * frac + std::abs(b) * (1 - frac));
      } else {
        ref_.total_abs_error += 0.5 * h * (std::abs(a) + std::abs(b));
      }
      if (i == n_ && t > 0) {
        if (ref_.half_period == 0 && a > 0 && b <= 0) {
          ref_.half_period = prev_t_ + h * a / (a - b);
        }
        const double end = ref_.half_period * static_cast<double>(ref_.amplitudes.size() + 1);
        if (ref_.half_period > 0 && t > end) {
          // A window ends between the samples: its value there, interpolated, closes it and
          // opens the next (a maximum at the window's edge is then not missed).
          const double at_end = std::abs(a + (b - a) * (end - prev_t_) / h);
          ref_.amplitudes.push_back(std::max(running_max_, at_end));
          running_max_ = at_end;
        }
        running_max_ = std::max(running_max_, std::abs(b));
        if (ref_.half_period == 0 && b <= 0) running_max_ = 0;
      }
      prev_[i] = b;
    }
    prev_t_ = t;
  }
  const FineReference& result() const { return ref_; }

 private:
  std::int64_t n_;
  std::vector<double> prev_;
  double prev_t_ = 0;
  double running_max_ = 0;
  FineReference ref_;
};

// The quadrature on a simulation at rtol = atol = 1e-12 (dopri5: independent of the default,
// rational, measurement).
FineReference Fine(const PlatoonParams& p, double t_end, double dt) {
  SolverOptions opt;
  opt.rtol = opt.atol = 1e-12;
  opt.integrator = Integrator::kDopri5;
  FineQuadrature quadrature(p.n);
  std::vector<double> e(static_cast<std::size_t>(p.n + 1));
  Scenario s;
  Sampler sampler(p, s, SampleTimes(t_end, dt), [&](const StateView& st) {
    for (std::int64_t i = 1; i <= p.n; ++i) e[i] = st.e(i);
    quadrature.Add(st.t(), e);
  });
  Simulate(p, s, t_end, opt, sampler);
  return quadrature.result();
}

// The quadrature on exact samples of the model family's leader step: y(t + dt) = exp(A dt) y(t)
// with A built by the test from the family's equations (testing::FamilyReference).
FineReference FineFamily(const PlatoonParams& p, double t_end, double dt) {
  const testing::FamilyReference ref(p);
  const Scenario s;
  const Eigen::MatrixXd step = testing::ExpOf(ref.a, dt);
  Eigen::VectorXd y = ref.InitialState(s);
  FineQuadrature quadrature(p.n);
  std::vector<double> e(static_cast<std::size_t>(p.n + 1));
  const auto count = static_cast<std::int64_t>(std::ceil(t_end / dt));
  for (std::int64_t k = 0; k <= count; ++k) {
    if (k > 0) y = step * y;
    for (std::int64_t i = 1; i <= p.n; ++i) e[i] = y(ref.index(0, 0)) - y(ref.index(i, 0));
    quadrature.Add(static_cast<double>(k) * dt, e);
  }
  return quadrature.result();
}

// E, T and A_k against the independent fine-sampled quadrature for small N. Tolerances:
// E to 1e-6 relative (the default error_rtol), T to 1e-7 relative (linear interpolation of
// the crossing at dt = 1e-3), A_k to 1e-6 relative (sampled maxima at dt = 1e-3).
TEST(TransientTest, MeasurementsMatchFineQuadrature) {
  for (std::int64_t n : {4, 12}) {
    PlatoonParams p;
    p.n = n;
    const TransientReport r = AnalyzeTransient(p, TransientOptions{});
    ASSERT_TRUE(r.measured.converged) << n;
    ASSERT_TRUE(r.measured.half_period_found);
    const FineReference ref = Fine(p, std::max(600.0, 2 * r.measured.t_final), 1e-3);
    EXPECT_NEAR(r.measured.total_abs_error / ref.total_abs_error, 1.0, 1e-6) << n;
    EXPECT_NEAR(r.measured.half_period / ref.half_period, 1.0, 1e-7) << n;
    ASSERT_GE(ref.amplitudes.size(), 3u);
    ASSERT_EQ(r.measured.amplitudes.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.measured.amplitudes[k] / ref.amplitudes[k], 1.0, 1e-6) << n << " A" << k + 1;
    }
    EXPECT_NEAR(r.measured.amplitude_ratios[0], r.measured.amplitudes[1] / r.measured.amplitudes[0],
                1e-15);
  }
}

// Every member of the model family without a headway (TransientApplies) is measured as the
// paper's platoon: E, T and A_k against the quadrature on exact exp(A dt) samples (dt = 1e-3)
// of the matrix the test builds from the family's equations, over the measurement's interval.
// The paper's predictions are absent, with the reason. Tolerances as
// MeasurementsMatchFineQuadrature: E, A_k to 1e-6 relative, T to 1e-7 relative.
TEST(TransientTest, FamilyMembersWithoutHeadwayMatchTheMatrixExponential) {
  std::vector<testing::FamilyCase> cases = testing::FamilyCases();
  PlatoonParams taus = cases.front().params;
  taus.plant = Plant::kLag;
  taus.headway = 0.0;
  taus.gx = 0.8;
  taus.gv = 1.4;
  taus.per_vehicle.tau = {0.1, 0.2, 0.3, 0.15, 0.25, 0.35, 0.12};
  cases.push_back({"lag_per_vehicle_tau", taus});
  int measured = 0;
  for (const testing::FamilyCase& c : cases) {
    if (c.params.headway != 0) {
      EXPECT_FALSE(TransientApplies(c.params)) << c.name;
      EXPECT_THROW(AnalyzeTransient(c.params, TransientOptions{}), std::invalid_argument)
          << c.name;
      continue;
    }
    ++measured;
    TransientOptions options;
    options.solver.rtol = options.solver.atol = 1e-10;
    const TransientReport r = AnalyzeTransient(c.params, options);
    EXPECT_FALSE(r.predicted.has_value()) << c.name;
    EXPECT_FALSE(r.prediction_reason.empty()) << c.name;
    ASSERT_TRUE(r.measured.converged) << c.name;
    const FineReference ref = FineFamily(c.params, r.measured.t_final, 1e-3);
    EXPECT_NEAR(r.measured.total_abs_error / ref.total_abs_error, 1.0, 1e-6) << c.name;
    ASSERT_EQ(r.measured.half_period_found, ref.half_period > 0) << c.name;
    if (ref.half_period > 0) {
      EXPECT_NEAR(r.measured.half_period / ref.half_period, 1.0, 1e-7) << c.name;
    }
    for (std::size_t k = 0; k < r.measured.amplitudes.size() && k < ref.amplitudes.size(); ++k) {
      EXPECT_NEAR(r.measured.amplitudes[k] / ref.amplitudes[k], 1.0, 1e-6) << c.name << " A" << k;
    }
  }
  EXPECT_GE(measured, 4);
}

// The default (rational, rtol = atol = 1e-8) and a tight reference (dopri5, 1e-11) measure the
// same transient over the same interval, for both model orders. Tolerances (relative): E to
// 1e-7 (E is asked to 1e-6), T to 1e-8 and A_k to 1e-6 (the integrator's rtol propagated
// through the slope of e_N at its root and at its maxima).
TEST(TransientTest, RationalAndDopri5IntegratorsAgree) {
  for (int order : {3, 2}) {
    PlatoonParams p;
    p.n = 60;
    p.order = order;
    if (order == 2) p.rho_v = 0.25;
    TransientOptions fast, reference;
    fast.horizon = reference.horizon = 1000.0;       // the same interval for both,
    fast.error_rtol = reference.error_rtol = 1e-15;  // without a tail stop
    reference.solver.integrator = Integrator::kDopri5;
    reference.solver.rtol = reference.solver.atol = 1e-11;
    const TransientMeasurement a = AnalyzeTransient(p, fast).measured;
    const TransientMeasurement b = AnalyzeTransient(p, reference).measured;
    EXPECT_EQ(a.stats.integrator, Integrator::kRational);
    EXPECT_EQ(b.stats.integrator, Integrator::kDopri5);
    ASSERT_EQ(a.status, SimulationStatus::kCompleted) << order;
    EXPECT_EQ(a.t_final, b.t_final) << order;
    EXPECT_NEAR(a.total_abs_error / b.total_abs_error, 1.0, 1e-7) << order;
    ASSERT_TRUE(a.half_period_found && b.half_period_found) << order;
    EXPECT_NEAR(a.half_period / b.half_period, 1.0, 1e-8) << order;
    ASSERT_EQ(a.amplitudes.size(), b.amplitudes.size()) << order;
    for (std::size_t k = 0; k < a.amplitudes.size(); ++k) {
      EXPECT_NEAR(a.amplitudes[k] / b.amplitudes[k], 1.0, 1e-6) << order << " A" << k + 1;
    }
    EXPECT_LT(a.stats.steps * 5, b.stats.steps) << order;
  }
}

TEST(TransientTest, PredictionsAreThePapersFormulas) {
  const TransientPrediction t = PredictTransient(PlatoonParams{});  // N = 250
  const double root = std::sqrt(4.0 + 2 * 2 * 6.2);
  EXPECT_NEAR(t.c_plus, (2.0 + root) / 4, 1e-14);
  EXPECT_NEAR(t.c_minus, (2.0 - root) / 4, 1e-14);
  EXPECT_NEAR(t.first_amplitude, 250 / t.c_plus, 1e-12);
  EXPECT_NEAR(t.half_period, 250 * (1 / t.c_plus - 1 / t.c_minus), 1e-10);
  const double jhat = 4 * std::sqrt(1 / (6.2 * 6.2) + 4 / (4.0 * 6.2));
  EXPECT_NEAR(t.jhat, jhat, 1e-14);
  EXPECT_NEAR(t.total_abs_error, jhat / 12 * 250 * 251 * 999, 1e-6);
}

// The paper's statement (Fig. relative_erros_comp): the prediction errors fall as N grows.
TEST(TransientTest, RelativeErrorsFallAsNGrows) {
  double last_a1 = 1e9, last_t = 1e9;
  for (std::int64_t n : {25, 50, 100, 200}) {
    PlatoonParams p;
    p.n = n;
    const TransientReport r = AnalyzeTransient(p, TransientOptions{});
    ASSERT_TRUE(r.relative_errors.has_value());
    EXPECT_LT(r.relative_errors->first_amplitude, last_a1) << n;
    EXPECT_LT(r.relative_errors->half_period, last_t) << n;
    last_a1 = r.relative_errors->first_amplitude;
    last_t = r.relative_errors->half_period;
  }
  EXPECT_LT(last_a1, std::log(0.05));  // A_1 within 5% at N = 200
}

// A platoon that is stable for its N can exceed the heuristic divergence bound, 1e6 N, in its
// transient: rho_x = rho_v = 0.4 amplifies the leader's step like e^{0.137 N}, beyond
// 1.5e8 m at N = 150. Its E is finite and is measured to its tail criterion, as with the
// bound near the double range set by the caller; a bound the caller sets is kept.
TEST(TransientTest, StablePlatoonIsMeasuredPastTheHeuristicDivergenceBound) {
  PlatoonParams p;
  p.n = 150;
  p.rho_x = p.rho_v = 0.4;
  ASSERT_LT(ComputePathSpectrum(p).max_real, 0);  // stable for N = 150: the dense eigenvalues
  TransientOptions heuristic;
  heuristic.solver.divergence_bound = 1e6 * 150;
  const TransientMeasurement stopped = AnalyzeTransient(p, heuristic).measured;
  ASSERT_EQ(stopped.status, SimulationStatus::kDiverged);
  const TransientMeasurement m = AnalyzeTransient(p, TransientOptions{}).measured;
  EXPECT_EQ(m.status, SimulationStatus::kCompleted);
  EXPECT_TRUE(m.converged);
  EXPECT_TRUE(std::isfinite(m.total_abs_error));
  TransientOptions wide;
  wide.solver.divergence_bound = kStableDivergenceBound;
  EXPECT_EQ(m.total_abs_error, AnalyzeTransient(p, wide).measured.total_abs_error);
}

// A platoon unstable for its N (a = 0.5, N = 8: 12 of its 24 poles in the right half plane)
// stops at the heuristic bound.
TEST(TransientTest, PlatoonUnstableForItsNStopsAtTheHeuristicBound) {
  PlatoonParams p;
  p.n = 8;
  p.friction = 0.5;
  ASSERT_GT(ComputePathSpectrum(p).max_real, 0);
  const TransientMeasurement m = AnalyzeTransient(p, TransientOptions{}).measured;
  EXPECT_EQ(m.status, SimulationStatus::kDiverged);
  EXPECT_FALSE(m.converged);
}

TEST(TransientTest, RejectsCircularTopologyAndBadOptions) {
  PlatoonParams p;
  p.topology = Topology::kCircular;
  EXPECT_THROW(AnalyzeTransient(p, TransientOptions{}), std::invalid_argument);
  TransientOptions o;
  o.error_rtol = 0;
  EXPECT_THROW(AnalyzeTransient(PlatoonParams{}, o), std::invalid_argument);
}

TEST(TransientTest, ADivergedRunMeasuresNothing) {
  // Issue 28: a friction below gx / gv diverges; E, T and A_k were reported from the part of
  // the run before the stop. Unmeasured means absent, in the report and every output.
  PlatoonParams p;
  p.n = 8;
  p.friction = 0.5;
  const TransientReport r = AnalyzeTransient(p, TransientOptions{});
  const TransientMeasurement& m = r.measured;
  ASSERT_EQ(m.status, SimulationStatus::kDiverged);
  EXPECT_FALSE(m.half_period_found);
  EXPECT_TRUE(std::isnan(m.half_period));
  EXPECT_TRUE(m.amplitudes.empty());
  EXPECT_TRUE(m.amplitude_ratios.empty());
  EXPECT_TRUE(std::isnan(m.total_abs_error));
  EXPECT_TRUE(std::isnan(m.tail_estimate));
  EXPECT_FALSE(m.converged);
  ASSERT_TRUE(r.relative_errors.has_value());
  EXPECT_TRUE(std::isnan(r.relative_errors->first_amplitude));
  EXPECT_TRUE(std::isnan(r.relative_errors->half_period));

  const auto json = testing::RunCli({"transient", "--n", "8", "--friction", "0.5", "--json"});
  EXPECT_EQ(json.exit_code, 3);
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["measured"]["status"], "diverged");
  for (const char* k : {"half_period", "total_abs_error", "tail_estimate"}) {
    EXPECT_TRUE(j["measured"][k].is_null()) << k;
  }
  EXPECT_TRUE(j["measured"]["amplitudes"].empty());
  EXPECT_TRUE(j["relative_errors"]["half_period"].is_null());
  const auto text = testing::RunCli({"transient", "--n", "8", "--friction", "0.5"});
  EXPECT_EQ(text.exit_code, 3);
  EXPECT_THAT(text.out, ::testing::HasSubstr("measured - (not measured: the run ended diverged)"));
  EXPECT_THAT(text.out, ::testing::Not(::testing::HasSubstr("horizon reached")));
  testing::TempDir dir;
  const std::string out = dir.file("t.csv");
  const auto table = testing::RunCli(
      {"transient", "--n-list", "8,12", "--friction", "0.5", "--out", out});
  EXPECT_EQ(table.exit_code, 3);
  const testing::Csv csv = testing::ReadCsv(out);
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.header.back(), "status");
  EXPECT_THAT(testing::Slurp(out), ::testing::HasSubstr(",false,diverged\n"));
  for (const char* column : {"first_amplitude_meas", "amplitude_ratio_2_1", "half_period_meas",
                             "total_abs_error_meas", "theta_first_amplitude",
                             "theta_half_period"}) {
    const auto at = std::find(csv.header.begin(), csv.header.end(), column) - csv.header.begin();
    ASSERT_LT(static_cast<std::size_t>(at), csv.header.size()) << column;
    for (const auto& row : csv.rows) {
      EXPECT_TRUE(std::isnan(row[static_cast<std::size_t>(at)])) << column;
    }
  }
}

TEST(TransientTest, CliPrintsTheDocumentedJsonKeys) {
  const auto run = testing::RunCli({"transient", "--n", "30", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* k : {"first_amplitude", "amplitude_ratio", "half_period", "jhat",
                        "total_abs_error", "c_plus", "c_minus"}) {
    EXPECT_TRUE(j["predicted"].contains(k)) << k;
  }
  for (const char* k : {"half_period", "amplitudes", "amplitude_ratios", "total_abs_error"}) {
    EXPECT_TRUE(j["measured"].contains(k)) << k;
  }
  for (const char* k : {"first_amplitude", "amplitude_ratios", "half_period"}) {
    EXPECT_TRUE(j["relative_errors"].contains(k)) << k;
  }
  const auto table = testing::RunCli({"transient", "--n-list", "10,20", "--json"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_EQ(nlohmann::json::parse(table.out).size(), 2u);
  const auto bad = testing::RunCli({"transient", "--n-list", "10,0"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(j["measured"]["solver"]["integrator"], "rational");  // the default
  const auto ref = testing::RunCli({"transient", "--n", "30", "--json", "--integrator", "dopri5"});
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const auto k = nlohmann::json::parse(ref.out);
  EXPECT_EQ(k["measured"]["solver"]["integrator"], "dopri5");
  EXPECT_NEAR(k["measured"]["total_abs_error"].get<double>() /
                  j["measured"]["total_abs_error"].get<double>(),
              1.0, 1e-6);
}

}  // namespace
}  // namespace platoon
