#include "platoon/reproduction/figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/frequency.h"
#include "platoon/analysis/stability.h"
#include "platoon/analysis/unwrapped_phase.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/design/gain_optimizer.h"
#include "platoon/io/trajectory_csv.h"
#include "platoon/simulation/dense_output.h"
#include "platoon/study/statistics.h"
#include "platoon/study/sweep.h"

namespace platoon::reproduction {

std::vector<std::string> FigureDefinition::Outputs() const {
  std::vector<std::string> out = data_files;
  for (const Plot& plot : plots) {
    out.push_back(plot.stem + ".png");
    out.push_back(plot.stem + ".svg");
  }
  return out;
}

Sizes PaperSizes() { return Sizes{}; }

Sizes QuickSizes() {
  Sizes s;
  s.sig_vel_n = 60;
  s.response_n = 30;
  s.strategies_n = 20;
  s.sensitivity_n = 40;
  s.response_t_end = 300;
  s.strategies_t_end = 200;
  s.relative_n = "10,20,40";
  s.scaling_sym_n = "5,10,20";
  s.scaling_asym_n = "5,10,15";
  s.scaling_diff_n = "5,10,20,40";
  s.friction_values = "1.4:2.8:8";
  s.rho_values = "0.34:0.44:6";
  s.hinf_sym_n = "10,20,40,80";
  s.hinf_asym_n = "10,20,40,80";
  s.hinf_diff_n = "25,100,400";
  s.bode_n = 30;
  s.mc_n = 60;
  s.mc_seeds = 24;
  s.presets_n = 20;
  s.presets_t_end = 60;
  s.delay_critical_n = "10,20,50";
  s.headway_comm_delays = "0:0.3:4";
  return s;
}

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

PlatoonParams Paper() { return PlatoonParams{}; }  // a = 2, gx = 6.2, gv = 10, rho = (0.5, 0.4)

// The one-line parameter text drawn under the plots.
std::string ParamsText(const PlatoonParams& p) {
  return fmt::format("N = {}, a = {}, gx = {}, gv = {}, rho_x = {}, rho_v = {}", p.n,
                     FormatNumber(p.friction), FormatNumber(p.gx), FormatNumber(p.gv),
                     FormatNumber(p.rho_x), FormatNumber(p.rho_v));
}

// The model parameters as the report lists them (and the cache stamp compares them).
ordered_json ModelJson(const PlatoonParams& p) {
  return {{"N", p.n},   {"a", p.friction},  {"gx", p.gx},
          {"gv", p.gv}, {"rho_x", p.rho_x}, {"rho_v", p.rho_v}};
}

constexpr const char* kLeaderStep = "leader step x_0(t) = t from rest (eq. initCond)";

void WriteTrajectory(const fs::path& path, const PlatoonParams& p, const Scenario& s, double t_end,
                     double dt, Quantity q, std::int64_t first_vehicle) {
  OutputFile file(path.string());
  std::vector<std::int64_t> vehicles;
  for (std::int64_t i = first_vehicle; i <= p.n; ++i) vehicles.push_back(i);
  CsvTrajectoryWriter writer(file.stream(), vehicles, {q});
  writer.WriteHeader();
  Sampler sampler(p, s, SampleTimes(t_end, dt), [&](const StateView& st) { writer.WriteRow(st); });
  SolverOptions opt;
  opt.divergence_bound = 1e200;  // flock-unstable panels are meant to grow
  Simulate(p, s, t_end, opt, sampler);
  file.Commit();
}

// Runs a one-axis sweep into `file` and hands its table on; false when stopped early (the
// finished rows stay in the file for the next run to resume).
bool Sweep(const FigureContext& ctx, const std::string& file, PlatoonParams base,
           const std::string& param, const std::string& values,
           const std::vector<std::string>& metrics, FigureTables& tables,
           const VehicleVariation& variation = {}) {
  SweepSpec spec;
  spec.base = base;
  spec.variation = variation;
  spec.axes = {ParseSweepAxis(param, values)};
  spec.metrics = metrics;
  spec.threads = ctx.threads;
  const SweepOutcome outcome = RunSweep(spec, (ctx.dir / file).string(), ctx.resume, {}, ctx.stop);
  if (outcome.interrupted) return false;
  // A point whose evaluation failed leaves the journal incomplete: no check may read it.
  if (!outcome.complete()) {
    throw std::runtime_error(file + ": " + std::to_string(outcome.total - outcome.computed -
                                                          outcome.reused) +
                             " sweep points failed; run again to retry them");
  }
  tables[file] = ReadCsvTable((ctx.dir / file).string());
  return true;
}

const CsvTable& TableOf(const FigureTables& tables, const std::string& file) {
  const auto it = tables.find(file);
  if (it == tables.end()) throw std::logic_error("figure table " + file + " was not handed over");
  return it->second;
}

// Builds the checks of one figure. A check that needs the paper's sizes is judged only at them.
class Judge {
 public:
  Judge(std::string figure, bool quick) : figure_(std::move(figure)), quick_(quick) {}

  // `scale`: the tolerance's size (> 0) or 0 when the rule is a sign or an inequality.
  void Add(std::string what, std::string paper, double computed, std::string tolerance,
           double scale, bool pass) {
    checks_.push_back({figure_, std::move(what), std::move(paper), computed, std::move(tolerance),
                       scale, pass ? CheckStatus::kPass : CheckStatus::kFail, ""});
  }
  // Same, but under quick sizes only reported: `needs` says which of the paper's sizes.
  void AddAtPaperSizes(std::string what, std::string paper, double computed, std::string tolerance,
                       double scale, bool pass, const std::string& needs) {
    Add(std::move(what), std::move(paper), computed, std::move(tolerance), scale, pass);
    if (quick_) {
      checks_.back().status = CheckStatus::kNotChecked;
      checks_.back().reason = needs;
    }
  }
  // |computed - paper| <= tol.
  void Near(std::string what, const std::string& paper, double computed, double tol) {
    Add(std::move(what), paper, computed, "+-" + FormatNumber(tol), tol,
        std::abs(computed - std::stod(paper)) <= tol);
  }
  std::vector<Check> Take() { return std::move(checks_); }

 private:
  std::string figure_;
  bool quick_;
  std::vector<Check> checks_;
};

// A diverged run (empty cell) has unbounded E: above every measured E for the minimum.
std::vector<double> FiniteOrInf(std::vector<double> v) {
  for (double& x : v) x = std::isnan(x) ? INFINITY : x;
  return v;
}

// E at the first point of a sensitivity sweep over E at its minimum, as the report shows it:
// a finite ratio, a lower bound when the first run reached its horizon before E's tail
// criterion (converged = false), or not a number when that run diverged (its platoon is
// unstable for this N, analysis/transient.h: E is unbounded, which no number states).
struct GrowthRatio {
  double value = 0.0;  // NaN when unbounded
  bool unbounded = false;
  bool lower_bound = false;
  // Appended to the check's text: what the value is.
  std::string Qualifier() const {
    if (unbounded) return " (E diverged there: unstable for this N, E unbounded)";
    if (lower_bound) return " (a lower bound: E's run reached its horizon unconverged)";
    return "";
  }
};

GrowthRatio FirstOverMin(const CsvTable& t, const std::vector<double>& e, std::size_t imin) {
  GrowthRatio g;
  g.unbounded = !std::isfinite(e.front());
  g.value = g.unbounded ? NAN : e.front() / e[imin];
  const auto col = std::find(t.header.begin(), t.header.end(), "converged") - t.header.begin();
  const std::vector<std::string>& first = t.rows.front();
  g.lower_bound = !g.unbounded && static_cast<std::size_t>(col) < first.size() &&
                  first[static_cast<std::size_t>(col)] != "true";
  return g;
}

std::size_t ArgMin(const std::vector<double>& v) {
  return static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin());
}

// The log-log slope of E(N) between the two largest N.
double LastSlope(const CsvTable& t) {
  const auto n = t.Column("n"), e = t.Column("total_abs_error");
  if (n.size() < 2) return std::nan("");
  const std::size_t last = n.size() - 1;
  return std::log(e[last] / e[last - 1]) / std::log(n[last] / n[last - 1]);
}

std::string LastOf(const std::string& list) { return list.substr(list.rfind(',') + 1); }

FigureDefinition PathCircResp() {
  PlatoonParams p;
  p.n = 70;
  p.friction = 3;
  p.gx = 2;
  p.gv = 3;
  p.rho_x = p.rho_v = 0.33;
  Scenario s;
  s.kind = ScenarioKind::kInitial;
  s.vehicle = 35;
  s.delta = 2;
  const double t_end = 100, dt = 0.25;
  FigureDefinition f;
  f.name = "pathCircResp";
  f.number = "1";
  f.title = "signal propagation in the initial-condition response";
  f.caption =
      "Signal propagation in initial-condition response. a) response of an asymptotically "
      "unstable circular system, b) response of a flock unstable path system. In both cases "
      "N = 70, a = 3, g_x = 2, g_v = 3, ρ_v = ρ_x = 0.33.";
  f.params = ModelJson(p);
  f.params["topology"] = "(a) circular, (b) path";
  f.params["initial condition"] = "x_35(0) = 2, every other vehicle at rest with zero error";
  f.params["t_end [s]"] = t_end;
  f.params["sample step [s]"] = dt;
  f.data_files = {"pathCircResp_a.csv", "pathCircResp_b.csv"};
  for (const auto& [panel, topology] :
       {std::pair{"a", Topology::kCircular}, std::pair{"b", Topology::kPath}}) {
    const std::string stem = fmt::format("pathCircResp_{}", panel);
    f.plots.push_back({stem,
                       fmt::format("Fig. pathCircResp ({}): {} system, x_35(0) = 2, {}", panel,
                                   TopologyName(topology), ParamsText(p)),
                       fmt::format("set title '{} system: initial-condition response'\n"
                                   "set xlabel 'time t [s]'\nset ylabel 'position x_i [m]'\n"
                                   "plot for [i=2:{}] '{}.csv' using 1:i with lines notitle",
                                   topology == Topology::kCircular ? "(a) circular" : "(b) path",
                                   p.n + 2, stem)});
  }
  f.compute = [p, s, t_end, dt](const FigureContext& ctx) {
    for (const auto& [panel, topology] :
         {std::pair{"a", Topology::kCircular}, std::pair{"b", Topology::kPath}}) {
      PlatoonParams q = p;
      q.topology = topology;
      WriteTrajectory(ctx.dir / fmt::format("pathCircResp_{}.csv", panel), q, s, t_end, dt,
                      Quantity::kPosition, 0);
    }
    return FigureTables{};
  };
  f.checks = [](const FigureTables&) { return std::vector<Check>{}; };
  return f;
}

// Writes the three branches of the circular spectrum, each followed by continuity (the
// permutation nearest to the previous mode's roots) instead of the spectrum's per-mode sort,
// so that the curves do not jump.
void WriteBranches(const fs::path& path, const PlatoonParams& p) {
  OutputFile f(path.string());
  f.stream() << "phi,velocity_1,damping_1,velocity_2,damping_2,velocity_3,damping_3\n";
  std::array<std::complex<double>, 3> prev{};
  bool first = true;
  for (const CircularMode& mode : CircularSpectrum(p)) {
    if (mode.m == 0) continue;
    std::array<std::complex<double>, 3> nu = mode.nu;
    if (!first) {
      std::array<int, 3> perm = {0, 1, 2}, best = perm;
      double best_d = INFINITY;
      do {
        double d = 0;
        for (int b = 0; b < 3; ++b) d += std::abs(mode.nu[perm[b]] - prev[b]);
        if (d < best_d) best_d = d, best = perm;
      } while (std::next_permutation(perm.begin(), perm.end()));
      for (int b = 0; b < 3; ++b) nu[b] = mode.nu[best[b]];
    }
    first = false;
    prev = nu;
    if (mode.phi > M_PI + 1e-12) continue;  // modes m and N+1-m are mirror images
    f.stream() << FormatNumber(mode.phi);
    for (const auto& root : nu) {
      f.stream() << ',' << FormatNumber(-root.imag() / mode.phi) << ','
                 << FormatNumber(root.real());
    }
    f.stream() << '\n';
  }
  f.Commit();
}

FigureDefinition SigVel(const Sizes& sizes) {
  PlatoonParams p = Paper();
  p.n = sizes.sig_vel_n;
  const WaveSpeeds w = SignalVelocities(p);
  FigureDefinition f;
  f.name = "sigVel";
  f.number = "2";
  f.title = "phase velocities and damping of the circular modes";
  f.caption =
      "Phase velocities calculated by (eq. wvgen) in vehicles/s (solid) and the corresponding "
      "damping (dashed) as a function of φ. There are three waves for each φ, two with negative "
      "velocity (blue and green) and one with positive (red). The phase velocities in green "
      "have all high damping, so they do not affect the signal velocity. The signal velocities "
      "from (eq. velc) are shown by red (c+) and blue (c-) crosses, the corresponding damping by "
      "a red circle. N = 500, a = 2, g_x = 6.2, g_v = 10, ρ_v = 0.4.";
  f.params = ModelJson(p);
  f.data_files = {"sigVel.csv", "sigVel_signal.csv"};
  f.plots.push_back(
      {"sigVel",
       fmt::format("Fig. sigVel: {}; crosses: c+ = {:.4f}, c- = {:.4f} (eq. velc)", ParamsText(p),
                   w.c_plus, w.c_minus),
       "set title 'Phase velocities (solid) and damping (dashed) of the three branches'\n"
       "set xlabel 'φ = 2π m/(N+1) [rad]'\nset ylabel 'velocity [vehicles/s], "
       "damping [1/s]'\n"
       "set xrange [-0.1:pi]\nset yrange [-3:3]\nset key outside right top\n"
       "plot for [b=1:3] 'sigVel.csv' using 1:(column(2*b)) with lines lw 2 lc b title "
       "sprintf('velocity %d', b), "
       "for [b=1:3] 'sigVel.csv' using 1:(column(2*b+1)) with lines dt 2 lc b title "
       "sprintf('damping %d', b), "
       "'sigVel_signal.csv' using 1:2 with points pt 2 ps 3 lw 3 lc rgb 'black' title "
       "'c_+, c_-'"});
  f.compute = [p, w](const FigureContext& ctx) {
    WriteBranches(ctx.dir / "sigVel.csv", p);
    OutputFile signal((ctx.dir / "sigVel_signal.csv").string());
    signal.stream() << "phi,c,alpha\n0," << FormatNumber(w.c_plus) << ",0\n0,"
                    << FormatNumber(w.c_minus) << ",0\n";
    signal.Commit();
    return FigureTables{};
  };
  f.checks = [](const FigureTables&) { return std::vector<Check>{}; };
  return f;
}

FigureDefinition ResponseOpt(const Sizes& sizes, bool quick) {
  PlatoonParams p = Paper();
  p.n = sizes.response_n;
  const double t_end = sizes.response_t_end;
  FigureDefinition f;
  f.name = "responseOpt";
  f.number = "3";
  f.title = "leader step with the optimized controller";
  f.caption =
      "Spacing error to the leader z_0 - z_i with optimized controller (see Sec. optimization "
      "and optimizationResults). N = 250, a = 2, g_x = 6.2, g_v = 10 and ρ_v = 0.4.";
  f.params = ModelJson(p);
  f.params["scenario"] = kLeaderStep;
  f.params["t_end [s]"] = t_end;
  f.params["sample step [s]"] = t_end / 1000;
  f.data_files = {"responseOpt.csv"};
  f.plots.push_back(
      {"responseOpt", fmt::format("Fig. responseOpt: leader step, {}", ParamsText(p)),
       fmt::format("set title 'Spacing errors z_0 - z_i of all vehicles (optimized controller)'\n"
                   "set xlabel 'time t [s]'\nset ylabel 'z_0 - z_i [m]'\n"
                   "plot for [i=2:{}] 'responseOpt.csv' using 1:i with lines notitle",
                   p.n + 1)});
  f.compute = [p, t_end](const FigureContext& ctx) {
    WriteTrajectory(ctx.dir / "responseOpt.csv", p, Scenario{}, t_end, t_end / 1000,
                    Quantity::kSpacingError, 1);
    return FigureTables{};
  };
  // The controller of this figure is the paper's design (Sec. optimizationResults).
  f.checks = [name = f.name, quick](const FigureTables&) {
    Judge judge(name, quick);
    const GainDesign d = OptimizeGains(GainDesignProblem{});
    judge.Near("optimized gx (a = 2, gains <= 10, epsilon = 0.1)", "6.2", d.gx, 0.05);
    judge.Near("optimized gv (same)", "10", d.gv, 0.05);
    judge.Near("optimized rho_v (same)", "0.40", d.rho_v, 0.005);
    return judge.Take();
  };
  return f;
}

FigureDefinition RelativeErrors(const Sizes& sizes, bool quick) {
  const PlatoonParams p = Paper();
  FigureDefinition f;
  f.name = kPredictionFigure;
  f.number = "4";
  f.title = "relative errors of the predictions of Theorem velocities-3rd-order";
  f.caption =
      "The numerical verification of (eq. time), (eq. amplDecay) and (eq. period). The relative "
      "errors are carried out with (eq. relative_error_verif) for g_x = 6.2, g_v = 10, a = 2, "
      "ρ_x = 0.5 and ρ_v = 0.4. The α_1 and α_2 are the attenuation coefficients from "
      "(eq. amplDecay) for A_2/A_1 and A_3/A_2, respectively.";
  f.params = ModelJson(p);
  f.params["N"] = sizes.relative_n;
  f.params["scenario"] = kLeaderStep;
  f.data_files = {kPredictionTable};
  f.check_tables = {kPredictionTable};
  f.plots.push_back(
      {kPredictionFigure,
       fmt::format("Fig. relative_erros_comp: theta = ln|pred/meas - 1| for N = {}; "
                   "a = 2, gx = 6.2, gv = 10, rho_x = 0.5, rho_v = 0.4",
                   sizes.relative_n),
       "set title 'Relative error of the predictions (eq. relative\\_error\\_verif)'\n"
       "set xlabel 'N'\nset ylabel 'θ = ln|χ_{pred}/χ_{meas} - 1|'\nset logscale x\n"
       "set autoscale xfix\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n"
       "set key bottom left\n"
       "plot 'relative_erros_comp.csv' using 1:11 with linespoints lw 2 title 'A_1', "
       "'' using 1:12 with linespoints lw 2 title 'A_2/A_1', "
       "'' using 1:13 with linespoints lw 2 title 'A_3/A_2', "
       "'' using 1:14 with linespoints lw 2 title 'T'"});
  f.compute = [p, ns = sizes.relative_n](const FigureContext& ctx) {
    FigureTables tables;
    Sweep(ctx, kPredictionTable, p, "n", ns,
          {"first_amplitude", "predicted_first_amplitude", "amplitude_ratio", "amplitude_ratio_3_2",
           "predicted_amplitude_ratio", "half_period", "predicted_half_period", "total_abs_error",
           "predicted_total_abs_error", "theta_first_amplitude", "theta_amplitude_ratio",
           "theta_amplitude_ratio_3_2", "theta_half_period"},
          tables);
    return tables;
  };
  f.checks = [name = f.name, quick](const FigureTables& tables) {
    Judge judge(name, quick);
    const CsvTable& rel = TableOf(tables, kPredictionTable);
    for (const auto& [col, label] :
         {std::pair{"theta_first_amplitude", "A_1"}, std::pair{"theta_half_period", "T"}}) {
      const auto th = rel.Column(col);
      judge.Add(fmt::format("theta of {} falls from the smallest to the largest N", label), "falls",
                th.back() - th.front(), "difference < 0", 0, th.back() < th.front());
    }
    return judge.Take();
  };
  return f;
}

FigureDefinition Strategies(const Sizes& sizes) {
  PlatoonParams p = Paper();
  p.n = sizes.strategies_n;
  const double t_end = sizes.strategies_t_end;
  const std::vector<std::pair<double, double>> rhos = {{0.5, 0.5}, {0.4, 0.4}, {0.5, 0.4}};
  FigureDefinition f;
  f.name = "strategies_comp";
  f.number = "5";
  f.title = "three control strategies";
  f.caption =
      "The numerical simulations comparing the responses of three different control strategies "
      "for N = 100, when the leader changes its velocity from 0 to 1. The figure shows the "
      "relative positions to the leader z_0(t) - z_i(t) of all the vehicles for three different "
      "combinations of ρ_x and ρ_v. For all three cases were g_x = 6.2, g_v = 10 and a = 2.";
  f.params = {{"N", p.n}, {"a", p.friction}, {"gx", p.gx}, {"gv", p.gv}};
  f.params["(rho_x, rho_v)"] = "(0.5, 0.5) symmetric, (0.4, 0.4) asymmetric, (0.5, 0.4) different";
  f.params["scenario"] = kLeaderStep;
  f.params["t_end [s]"] = t_end;
  f.params["sample step [s]"] = t_end / 1000;
  std::string body =
      "set multiplot layout 1,3\nset xlabel 'time t [s]'\nset ylabel 'z_0 - z_i [m]'\n";
  const char* titles[] = {"symmetric", "asymmetric", "different asymmetries"};
  for (std::size_t k = 0; k < rhos.size(); ++k) {
    const std::string csv = fmt::format("strategies_comp_{}.csv", k + 1);
    f.data_files.push_back(csv);
    body += fmt::format(
        "set title '{} (ρ_x = {}, ρ_v = {})'\nplot for [i=2:{}] '{}' using 1:i with "
        "lines notitle\n",
        titles[k], rhos[k].first, rhos[k].second, p.n + 1, csv);
  }
  body += "unset multiplot";
  f.plots.push_back(
      {"strategies_comp",
       fmt::format("Fig. strategies_comp: leader step, N = {}, a = 2, gx = 6.2, gv = 10", p.n),
       body, 1500, 500});
  f.compute = [p, t_end, rhos](const FigureContext& ctx) {
    for (std::size_t k = 0; k < rhos.size(); ++k) {
      PlatoonParams q = p;
      q.rho_x = rhos[k].first;
      q.rho_v = rhos[k].second;
      WriteTrajectory(ctx.dir / fmt::format("strategies_comp_{}.csv", k + 1), q, Scenario{}, t_end,
                      t_end / 1000, Quantity::kSpacingError, 1);
    }
    return FigureTables{};
  };
  f.checks = [](const FigureTables&) { return std::vector<Check>{}; };
  return f;
}

FigureDefinition Scaling(const Sizes& sizes, bool quick) {
  const std::vector<std::tuple<std::string, double, double, std::string>> arch = {
      {"scaling_symmetric.csv", 0.5, 0.5, sizes.scaling_sym_n},
      {"scaling_asymmetric.csv", 0.4, 0.4, sizes.scaling_asym_n},
      {"scaling_different.csv", 0.5, 0.4, sizes.scaling_diff_n}};
  const PlatoonParams paper = Paper();
  FigureDefinition f;
  f.name = "scaling";
  f.number = "6";
  f.title = "total absolute error E(N) of three architectures";
  f.caption =
      "Logarithm of E(N) for different architectures — symmetric with ρ_x = ρ_v = 0.5 (line 1), "
      "asymmetric with ρ_x = ρ_v = 0.4 (line 2) and asymmetric with ρ_x = 0.5, ρ_v = 0.4 "
      "(line 3). Line 4 shows estimate using (eq. totalErrEst). Other parameters were "
      "g_x = 6.2, g_v = 10, a = 2.";
  f.params = {{"a", paper.friction}, {"gx", paper.gx}, {"gv", paper.gv}};
  f.params["N (rho_x = rho_v = 0.5)"] = sizes.scaling_sym_n;
  f.params["N (rho_x = rho_v = 0.4)"] = sizes.scaling_asym_n;
  f.params["N (rho_x = 0.5, rho_v = 0.4)"] = sizes.scaling_diff_n;
  f.params["scenario"] = kLeaderStep;
  for (const auto& a : arch) f.data_files.push_back(std::get<0>(a));
  f.check_tables = {"scaling_asymmetric.csv", "scaling_different.csv"};
  f.plots.push_back(
      {"scaling",
       "Fig. scaling: E(N) of the leader step, gx = 6.2, gv = 10, a = 2; symmetric runs stop at "
       "400 half periods (converged = false in the CSV)",
       "set title 'Total absolute error E(N) (eq. totalAbsError)'\nset xlabel 'N'\n"
       "set ylabel 'E [m s]'\nset logscale y\nset logscale x\n"
       "plot 'scaling_symmetric.csv' using 1:2 with linespoints lw 2 title '1: ρ_x = ρ_v = "
       "0.5', "
       "'scaling_asymmetric.csv' using 1:2 with linespoints lw 2 title '2: ρ_x = ρ_v = "
       "0.4', "
       "'scaling_different.csv' using 1:2 with linespoints lw 2 title '3: ρ_x = 0.5, ρ_v = "
       "0.4', "
       "'scaling_different.csv' using 1:3 with lines dt 2 lw 2 title '4: estimate (eq. "
       "totalErrEst)'"});
  f.compute = [arch, tables = f.check_tables](const FigureContext& ctx) {
    FigureTables all;
    for (const auto& [csv, rx, rv, ns] : arch) {
      PlatoonParams p = Paper();
      p.rho_x = rx;
      p.rho_v = rv;
      if (!Sweep(ctx, csv, p, "n", ns,
                 {"total_abs_error", "predicted_total_abs_error", "converged", "status"}, all)) {
        return FigureTables{};
      }
    }
    FigureTables out;
    for (const std::string& t : tables) out[t] = std::move(all[t]);
    return out;
  };
  f.checks = [name = f.name, quick, asym_n = sizes.scaling_asym_n,
              paper_asym_n = PaperSizes().scaling_asym_n](const FigureTables& tables) {
    Judge judge(name, quick);
    const CsvTable& diff = TableOf(tables, "scaling_different.csv");
    const double slope = LastSlope(diff);
    judge.Add("log-log slope of E(N) for rho = (0.5, 0.4): cubic", "3", slope, "+-0.3", 0.3,
              std::abs(slope - 3) <= 0.3);
    const auto e = diff.Column("total_abs_error"), est = diff.Column("predicted_total_abs_error");
    const double ratio = e.back() / est.back();
    judge.Add("E / estimate (eq. totalErrEst) at the largest N, rho = (0.5, 0.4)", "1", ratio,
              "+-0.15", 0.15, std::abs(ratio - 1) <= 0.15);
    const double slope_a = LastSlope(TableOf(tables, "scaling_asymmetric.csv"));
    judge.AddAtPaperSizes(
        "log-log slope of E(N) for rho = (0.4, 0.4): exponential (far above cubic)", "exponential",
        slope_a, "> 6", 0, slope_a > 6,
        fmt::format("the exponential growth shows at the paper's N up to {} (this run: up to {})",
                    LastOf(paper_asym_n), LastOf(asym_n)));
    return judge.Take();
  };
  return f;
}

FigureDefinition SensitivityToFriction(const Sizes& sizes, bool quick) {
  PlatoonParams p = Paper();
  p.n = sizes.sensitivity_n;
  FigureDefinition f;
  f.name = "sensitivityToFric";
  f.number = "7(a)";
  f.title = "sensitivity of E to the friction a";
  f.caption =
      "Sensitivities to different parameters. The plots show value of E of (eq. totalAbsError) "
      "calculated from simulations. (a) Sens. to change in a.";
  f.params = ModelJson(p);
  f.params["a"] = sizes.friction_values + " (start:stop:count)";
  f.params["scenario"] = kLeaderStep;
  f.data_files = {"sensitivityToFric.csv"};
  f.check_tables = f.data_files;
  f.plots.push_back(
      {"sensitivityToFric",
       fmt::format("Fig. sensitivityToFric: {}; circular stability lost for a <= 1.514",
                   ParamsText(p)),
       "set title 'Sensitivity of E to the friction a'\nset xlabel 'friction a [1/s]'\n"
       "set ylabel 'E [m s]'\nset logscale y\nset offsets graph 0.03, graph 0.03, 0, 0\n"
       "set arrow from 1.5144, graph 0 to 1.5144, graph 1 nohead dt 2\n"
       "plot 'sensitivityToFric.csv' using 1:2 with linespoints lw 2 title 'E(a)'"});
  f.compute = [p, values = sizes.friction_values](const FigureContext& ctx) {
    FigureTables tables;
    Sweep(ctx, "sensitivityToFric.csv", p, "friction", values,
          {"total_abs_error", "stable", "converged"}, tables);
    return tables;
  };
  f.checks = [name = f.name, quick, n = p.n](const FigureTables& tables) {
    Judge judge(name, quick);
    PlatoonParams q = Paper();
    const StabilityConditions st = CheckStability(q);
    judge.Near("critical friction (gx = 6.2, gv = 10, rho_v = 0.4)", "1.514",
               st.critical_friction.value_or(NAN), 0.0005);
    q.n = 5000;
    q.friction = 1.50;
    const double below = CircularMaxReal(q);
    judge.Add("circular max Re(nu) at a = 1.50 (N = 5000): unstable", "> 0", below, "sign", 0,
              below > 0);
    q.friction = 1.53;
    const double above = CircularMaxReal(q);
    judge.Add("circular max Re(nu) at a = 1.53 (N = 5000): stable", "< 0", above, "sign", 0,
              above < 0);
    const CsvTable& fric = TableOf(tables, "sensitivityToFric.csv");
    const auto a = fric.Column("friction");
    const auto ea = FiniteOrInf(fric.Column("total_abs_error"));
    const std::size_t amin = ArgMin(ea);
    const std::string needs =
        fmt::format("the turn-up below a = 1.514 shows at the paper's N = {} (this run: N = {})",
                    PaperSizes().sensitivity_n, n);
    judge.AddAtPaperSizes(
        "friction of min E(a): E turns up at low friction (a < 1.514 flock unstable)", "< 1.514",
        a[amin], "min above the smallest a, below 1.514", 0, amin > 0 && a[amin] < 1.5144, needs);
    const GrowthRatio growth = FirstOverMin(fric, ea, amin);
    judge.AddAtPaperSizes(
        "E(a = 1.4) / min E(a): growth below the critical friction" + growth.Qualifier(), "> 1",
        growth.value, "ratio > 1", 0, growth.unbounded || growth.value > 1, needs);
    return judge.Take();
  };
  return f;
}

FigureDefinition SensitivityToRho(const Sizes& sizes, bool quick) {
  PlatoonParams q = Paper();
  q.n = sizes.sensitivity_n;
  q.gx = 8.3;
  FigureDefinition f;
  f.name = "sensToRho";
  f.number = "7(b)";
  f.title = "sensitivity of E to the velocity asymmetry ρ_v";
  f.caption =
      "Sensitivities to different parameters. The plots show value of E of (eq. totalAbsError) "
      "calculated from simulations. (b) Sens. to change in ρ_v.";
  f.params = ModelJson(q);
  f.params["rho_v"] = sizes.rho_values + " (start:stop:count)";
  f.params["scenario"] = kLeaderStep;
  f.data_files = {"sensToRho.csv"};
  f.check_tables = f.data_files;
  f.plots.push_back(
      {"sensToRho", fmt::format("Fig. sensToRho: {} (rho_v swept); rho_v* = 0.37", ParamsText(q)),
       "set title 'Sensitivity of E to the velocity asymmetry ρ_v'\nset xlabel 'ρ_v'\n"
       "set ylabel 'E [m s]'\nset logscale y\nset offsets graph 0.03, graph 0.03, 0, 0\n"
       "set arrow from 0.37, graph 0 to 0.37, graph 1 nohead dt 2\n"
       "plot 'sensToRho.csv' using 1:2 with linespoints lw 2 title 'E(ρ_v)'"});
  f.compute = [q, values = sizes.rho_values](const FigureContext& ctx) {
    FigureTables tables;
    Sweep(ctx, "sensToRho.csv", q, "rho_v", values, {"total_abs_error", "stable", "converged"},
          tables);
    return tables;
  };
  // gx = 8.3 and rho_v* = 0.37 are the paper's design without margin (epsilon = 0).
  f.checks = [name = f.name, quick, n = q.n](const FigureTables& tables) {
    Judge judge(name, quick);
    GainDesignProblem prob;
    prob.epsilon = 0;
    const GainDesign d = OptimizeGains(prob);
    judge.Near("optimized gx (epsilon = 0)", "8.3", d.gx, 0.05);
    judge.Near("optimized gv (epsilon = 0)", "10", d.gv, 0.05);
    judge.Near("optimized rho_v* (epsilon = 0)", "0.37", d.rho_v, 0.005);
    const CsvTable& rho = TableOf(tables, "sensToRho.csv");
    const auto rv = rho.Column("rho_v");
    const auto er = FiniteOrInf(rho.Column("total_abs_error"));
    const std::size_t imin = ArgMin(er);
    const std::string needs =
        fmt::format("the minimum near rho_v* shows at the paper's N = {} (this run: N = {})",
                    PaperSizes().sensitivity_n, n);
    judge.AddAtPaperSizes("argmin of E(rho_v) (gx = 8.3): near rho_v* = 0.37", "0.37", rv[imin],
                          "+-0.015", 0.015, std::abs(rv[imin] - 0.37) <= 0.015, needs);
    const GrowthRatio growth = FirstOverMin(rho, er, imin);
    judge.AddAtPaperSizes("E(rho_v = 0.34) / min E: sharp growth below 0.36" + growth.Qualifier(),
                          "> 1", growth.value, "ratio > 1.05", 0,
                          growth.unbounded || growth.value > 1.05, needs);
    return judge.Take();
  };
  return f;
}

// ---------------------------------------------------------------------------------------------
// Beyond the paper

std::vector<std::int64_t> SizeList(const std::string& list) {
  std::vector<std::int64_t> ns;
  for (double n : ParseSweepAxis("n", list).values) ns.push_back(static_cast<std::int64_t>(n));
  return ns;
}

FigureDefinition HinfScaling(const Sizes& sizes, bool quick) {
  struct Arch {
    std::string csv, label;
    double rx, rv;
    std::string ns;
  };
  const std::vector<Arch> arch = {
      {"hinfScaling_symmetric.csv", "symmetric", 0.5, 0.5, sizes.hinf_sym_n},
      {"hinfScaling_asymmetric.csv", "asymmetric", 0.4, 0.4, sizes.hinf_asym_n},
      {"hinfScaling_different.csv", "different", 0.5, 0.4, sizes.hinf_diff_n}};
  const PlatoonParams paper = Paper();
  FigureDefinition f;
  f.name = "hinfScaling";
  f.number = "B1";
  f.beyond = true;
  f.title = "H-infinity norm of the leader-to-last-vehicle transfer function against N";
  f.caption =
      "Not in the paper; the frequency-domain facts its introduction cites. ||T_0N||_inf = sup "
      "over omega of |Z_N(j omega) / Z_0(j omega)| (leader position to vehicle N's position, "
      "eq. vehmod in the Laplace domain, platoon frequency) for the architectures of Fig. "
      "scaling: symmetric ρ_x = ρ_v = 0.5 (grows linearly in N, Veerman 2007), asymmetric "
      "ρ_x = ρ_v = 0.4 (exponentially, Tangerman 2012, Herman 2013) and the paper's different "
      "asymmetries ρ_x = 0.5, ρ_v = 0.4 (measured: bounded, levelling off at about 2.683). "
      "g_x = 6.2, g_v = 10, a = 2.";
  f.params = {{"a", paper.friction}, {"gx", paper.gx}, {"gv", paper.gv}};
  f.params["N (rho_x = rho_v = 0.5)"] = sizes.hinf_sym_n;
  f.params["N (rho_x = rho_v = 0.4)"] = sizes.hinf_asym_n;
  f.params["N (rho_x = 0.5, rho_v = 0.4)"] = sizes.hinf_diff_n;
  f.params["transfer function"] = "input leader, output position of vehicle N";
  for (const Arch& a : arch) f.data_files.push_back(a.csv);
  f.data_files.push_back("hinfScaling_growth.csv");
  f.check_tables = {"hinfScaling_growth.csv", "hinfScaling_different.csv"};
  f.plots.push_back(
      {"hinfScaling",
       "||T_0N||_inf, leader position to vehicle N position, gx = 6.2, gv = 10, a = 2 (growth "
       "classes in hinfScaling_growth.csv)",
       "set title 'H_∞ norm of T_{0,N} against N'\nset xlabel 'N'\n"
       "set ylabel '||T_{0,N}||_∞'\nset logscale y\nset logscale x\nset format y '10^{%T}'\n"
       "set offsets graph 0.03, graph 0.03, 0, 0\n"
       "plot 'hinfScaling_symmetric.csv' using 1:2 with linespoints lw 2 title 'ρ_x = ρ_v = "
       "0.5', 'hinfScaling_asymmetric.csv' using 1:2 with linespoints lw 2 title 'ρ_x = ρ_v "
       "= 0.4', 'hinfScaling_different.csv' using 1:2 with linespoints lw 2 title 'ρ_x = 0.5, "
       "ρ_v = 0.4'"});
  f.compute = [arch](const FigureContext& ctx) {
    FigureTables out;
    OutputFile growth_file((ctx.dir / "hinfScaling_growth.csv").string());
    growth_file.stream() << "rho_x,rho_v,exponent,rate,class\n";
    for (const Arch& a : arch) {
      if (ctx.stop && ctx.stop()) return FigureTables{};
      PlatoonParams p = Paper();
      p.rho_x = a.rx;
      p.rho_v = a.rv;
      const HinfGrowth g =
          ComputeHinfGrowth(p, {}, FrequencyOutput::kPosition, SizeList(a.ns), {}, ctx.stop);
      if (g.stopped) return FigureTables{};
      if (!g.growth) throw std::runtime_error("hinfScaling, " + a.label + ": " + g.reason);
      OutputFile file((ctx.dir / a.csv).string());
      file.stream() << "n,hinf_norm,log_hinf_norm,peak_frequency\n";
      for (const GrowthPoint& point : g.points) {
        file.stream() << fmt::format(
            "{},{},{},{}\n", point.n, point.hinf_norm ? FormatNumber(*point.hinf_norm) : "",
            FormatNumber(point.log_hinf_norm), FormatNumber(point.peak_frequency));
      }
      file.Commit();
      growth_file.stream() << fmt::format("{},{},{},{},{}\n", FormatNumber(a.rx),
                                          FormatNumber(a.rv), FormatNumber(g.growth->exponent),
                                          FormatNumber(g.growth->rate),
                                          GrowthClassName(g.growth->growth_class));
    }
    growth_file.Commit();
    for (const char* t : {"hinfScaling_growth.csv", "hinfScaling_different.csv"}) {
      out[t] = ReadCsvTable((ctx.dir / t).string());
    }
    return out;
  };
  f.checks = [name = f.name, quick, diff_n = sizes.hinf_diff_n,
              paper_diff_n = PaperSizes().hinf_diff_n](const FigureTables& tables) {
    Judge judge(name, quick);
    const CsvTable& growth = TableOf(tables, "hinfScaling_growth.csv");
    const auto exponent = growth.Column("exponent"), rate = growth.Column("rate");
    const auto klass = [&](std::size_t row) { return growth.rows.at(row).back(); };
    judge.Near("ln-ln slope of ||T_0N||_inf for rho = (0.5, 0.5): linear (Veerman 2007)", "1",
               exponent.at(0), 0.1);
    judge.Add(
        "growth of ||T_0N||_inf for rho = (0.4, 0.4): exponential (Tangerman 2012, Herman 2013); "
        "computed: ln growth per vehicle",
        "exponential", rate.at(1), "class exponential", 0,
        klass(1) == GrowthClassName(GrowthClass::kExponential));
    judge.Add(
        "growth of ||T_0N||_inf for rho = (0.5, 0.4): bounded (measured); computed: ln-ln "
        "slope",
        "bounded", exponent.at(2), "class bounded (slope < 0.1)", 0,
        klass(2) == GrowthClassName(GrowthClass::kBounded));
    const double level = TableOf(tables, "hinfScaling_different.csv").Column("hinf_norm").back();
    judge.AddAtPaperSizes(
        "||T_0N||_inf for rho = (0.5, 0.4) at the largest N: levels off (measured 2.683 at N = "
        "10^5)",
        "2.683", level, "+-0.001", 0.001, std::abs(level - 2.683) <= 0.001,
        fmt::format("the level shows at the N up to {} of the run at the paper's sizes (this "
                    "run: up to {})",
                    LastOf(paper_diff_n), LastOf(diff_n)));
    return judge.Take();
  };
  return f;
}

FigureDefinition BodeOpt(const Sizes& sizes) {
  PlatoonParams p = Paper();
  p.n = sizes.bode_n;
  const std::vector<std::int64_t> vehicles = {1, p.n / 2, p.n};
  FigureDefinition f;
  f.name = "bodeOpt";
  f.number = "B2";
  f.beyond = true;
  f.title = "Bode plot of the optimized platoon";
  f.caption =
      "Not in the paper. Magnitude and phase of the transfer functions T_0i(j omega) from the "
      "leader's position to the positions of vehicles 1, N/2 and N of the optimized platoon "
      "of Fig. responseOpt (a = 2, g_x = 6.2, g_v = 10, ρ_x = 0.5, ρ_v = 0.4), on the "
      "automatic grid of platoon frequency.";
  f.params = ModelJson(p);
  f.params["vehicles"] = fmt::format("{}, {}, {}", vehicles[0], vehicles[1], vehicles[2]);
  f.params["transfer function"] = "input leader, output position";
  // bodeOpt.csv is the CSV of `platoon frequency --out` (the phase unwrapped, as there);
  // bodeOpt_phase.csv holds that phase alone, which the figure draws.
  f.data_files = {"bodeOpt.csv", "bodeOpt_phase.csv"};
  std::string mag = "plot ", phase = "plot ";
  for (std::size_t k = 0; k < vehicles.size(); ++k) {
    const std::string sep = k == 0 ? "" : ", ";
    mag += fmt::format("{}'bodeOpt.csv' using 1:(20*log10(${})) with lines lw 2 title 'vehicle {}'",
                       sep, 2 + 2 * k, vehicles[k]);
    phase += fmt::format("{}'bodeOpt_phase.csv' using 1:{} with lines lw 2 title 'vehicle {}'",
                         sep, 2 + k, vehicles[k]);
  }
  f.plots.push_back(
      {"bodeOpt", fmt::format("Bode plot, leader position to vehicle positions, {}", ParamsText(p)),
       "set multiplot layout 2,1 title 'Bode plot of the optimized platoon'\nset logscale x\n"
       "set lmargin 12\nset key outside right\nset ylabel 'magnitude [dB]'\nset format x ''\n"
       "set yrange [-80:20]\n"
       "set bmargin 1\n" +
           mag +
           "\nset format x '%g'\nset xlabel 'ω [rad/s]'\nset ylabel 'phase (unwrapped) [deg]'\n"
           "set autoscale y\nset ytics autofreq\nset tmargin 1\nset bmargin 6\n" +
           phase + "\nunset multiplot",
       900, 700});
  f.compute = [p, vehicles](const FigureContext& ctx) {
    const TransferFunction tf(p, {}, FrequencyOutput::kPosition);
    OutputFile file((ctx.dir / "bodeOpt.csv").string());
    file.stream() << "omega";
    for (const std::int64_t v : vehicles) file.stream() << fmt::format(",mag_{0},phase_{0}", v);
    file.stream() << '\n';
    const std::vector<double> grid = FrequencyGrid(tf, {});
    // The phases as `platoon frequency` gives them: principal, then unwrapped along the grid.
    std::vector<std::vector<double>> mags, phases;
    for (const std::int64_t v : vehicles) {
      std::vector<double> mag, principal;
      for (const double omega : grid) {
        const std::complex<double> l = tf.Log(omega, v);
        mag.push_back(std::exp(l.real()));
        principal.push_back(l.imag() * 180.0 / std::numbers::pi);
      }
      mags.push_back(std::move(mag));
      phases.push_back(UnwrappedPhaseDegrees(tf, v, grid, principal));
    }
    for (std::size_t j = 0; j < grid.size(); ++j) {
      file.stream() << FormatNumber(grid[j]);
      for (std::size_t c = 0; c < vehicles.size(); ++c) {
        file.stream() << ',' << FormatNumber(mags[c][j]) << ',' << FormatNumber(phases[c][j]);
      }
      file.stream() << '\n';
    }
    file.Commit();
    OutputFile unwrapped((ctx.dir / "bodeOpt_phase.csv").string());
    unwrapped.stream() << "omega";
    for (const std::int64_t v : vehicles) unwrapped.stream() << fmt::format(",phase_{}", v);
    unwrapped.stream() << '\n';
    for (std::size_t j = 0; j < grid.size(); ++j) {
      unwrapped.stream() << FormatNumber(grid[j]);
      for (const auto& phase : phases) unwrapped.stream() << ',' << FormatNumber(phase[j]);
      unwrapped.stream() << '\n';
    }
    unwrapped.Commit();
    return FigureTables{};
  };
  f.checks = [](const FigureTables&) { return std::vector<Check>{}; };
  return f;
}

FigureDefinition SpreadMonteCarlo(const Sizes& sizes, bool quick) {
  PlatoonParams p = Paper();
  p.n = sizes.mc_n;
  const std::int64_t seeds = sizes.mc_seeds;
  VehicleVariation variation;
  variation.spread[VehicleParam::kGx] = 0.1;
  variation.spread[VehicleParam::kGv] = 0.1;
  FigureDefinition f;
  f.name = "spreadMC";
  f.number = "B3";
  f.beyond = true;
  f.title = "The optimized platoon with 10% spread in g_x and g_v";
  f.caption = fmt::format(
      "Not in the paper, whose vehicles are identical: an extension. Each of the {} seeds draws "
      "every follower's g_x and g_v uniformly in nominal x [0.9, 1.1] (platoon sweep --param "
      "seed --spread gx=0.1,gv=0.1; SplitMix64, the same draw on every machine). The "
      "empirical distribution of the measured total absolute error E and half period T, each "
      "divided by its value for identical vehicles (the line at 1).",
      seeds);
  f.params = ModelJson(p);
  f.params["spread"] = "gx = 0.1, gv = 0.1 (relative, uniform)";
  f.params["seeds"] = fmt::format("1..{}", seeds);
  f.data_files = {"spreadMC.csv", "spreadMC_identical.csv", "spreadMC_distribution.csv"};
  f.check_tables = {"spreadMC.csv", "spreadMC_identical.csv"};
  f.plots.push_back(
      {"spreadMC",
       fmt::format("{} seeds, 10% spread in gx and gv, {}", seeds, ParamsText(p)),
       "set title 'E and T over the seeds, relative to identical vehicles'\n"
       "set xlabel 'value / value for identical vehicles'\nset ylabel 'fraction of seeds'\n"
       "set key left top\nset yrange [0:1.05]\nset offsets graph 0.03, graph 0.03, 0, 0\n"
       "set arrow from 1, graph 0 to 1, graph 1 nohead dt 2\n"
       "plot 'spreadMC_distribution.csv' using 2:1 with steps lw 2 title 'E / E_{identical}', "
       "'spreadMC_distribution.csv' using 3:1 with steps lw 2 title 'T / T_{identical}'"});
  const std::vector<std::string> metrics = {"total_abs_error", "half_period"};
  f.compute = [p, seeds, variation, metrics](const FigureContext& ctx) {
    FigureTables out;
    if (!Sweep(ctx, "spreadMC.csv", p, "seed", fmt::format("1:{}:{}", seeds, seeds), metrics, out,
               variation) ||
        !Sweep(ctx, "spreadMC_identical.csv", p, "n", std::to_string(p.n), metrics, out)) {
      return FigureTables{};
    }
    const CsvTable& mc = out.at("spreadMC.csv");
    const CsvTable& one = out.at("spreadMC_identical.csv");
    std::vector<double> e = mc.Column("total_abs_error"), t = mc.Column("half_period");
    const double e0 = one.Column("total_abs_error").at(0), t0 = one.Column("half_period").at(0);
    std::sort(e.begin(), e.end());
    std::sort(t.begin(), t.end());
    OutputFile file((ctx.dir / "spreadMC_distribution.csv").string());
    file.stream() << "fraction,e_ratio,t_ratio\n";
    for (std::size_t k = 0; k < e.size(); ++k) {
      file.stream() << fmt::format("{},{},{}\n",
                                   FormatNumber(static_cast<double>(k + 1) / e.size()),
                                   FormatNumber(e[k] / e0), FormatNumber(t[k] / t0));
    }
    file.Commit();
    return out;
  };
  f.checks = [name = f.name, quick, seeds, n = sizes.mc_n](const FigureTables& tables) {
    Judge judge(name, quick);
    const CsvTable& mc = TableOf(tables, "spreadMC.csv");
    const CsvTable& one = TableOf(tables, "spreadMC_identical.csv");
    const Distribution e = platoon::Summarize(mc.Column("total_abs_error"));
    const Distribution t = platoon::Summarize(mc.Column("half_period"));
    const double e0 = one.Column("total_abs_error").at(0), t0 = one.Column("half_period").at(0);
    judge.Add("seeds whose E and T were measured (none diverged)", std::to_string(seeds),
              static_cast<double>(std::min(e.count, t.count)), "all", 0,
              e.count == seeds && t.count == seeds);
    // The values measured at the paper's sizes, beside this run's sizes.
    const auto label = [&](std::string_view what, std::string_view measured) {
      return fmt::format("{} (this run: N = {}, {} seeds; at N = 250, 200 seeds: {})", what, n,
                         seeds, measured);
    };
    judge.Add(label("median E over the seeds / E for identical vehicles", "1.0015"), "1",
              e.median / e0, "+-0.02", 0.02, std::abs(e.median / e0 - 1) <= 0.02);
    const double e_worst = std::max(e.max / e0 - 1, 1 - e.min / e0);
    judge.Add(label("largest |E / E_identical - 1| over the seeds", "0.012"), "0", e_worst,
              "< 0.05", 0.05, e_worst < 0.05);
    const double t_worst = std::max(t.max / t0 - 1, 1 - t.min / t0);
    judge.Add(label("largest |T / T_identical - 1| over the seeds", "0.009"), "0", t_worst,
              "< 0.03", 0.03, t_worst < 0.03);
    return judge.Take();
  };
  return f;
}

}  // namespace

std::vector<FigureDefinition> ExtensionFigures(const Sizes& sizes, bool quick) {
  std::vector<FigureDefinition> figures;
  figures.push_back(HinfScaling(sizes, quick));
  figures.push_back(BodeOpt(sizes));
  figures.push_back(SpreadMonteCarlo(sizes, quick));
  figures.push_back(PresetComparison(sizes));
  figures.push_back(CriticalDelayScaling(sizes));
  figures.push_back(MinimumHeadwayDelay(sizes));
  return figures;
}

std::vector<FigureDefinition> PaperFigures(const Sizes& sizes, bool quick) {
  std::vector<FigureDefinition> figures;
  figures.push_back(PathCircResp());
  figures.push_back(SigVel(sizes));
  figures.push_back(ResponseOpt(sizes, quick));
  figures.push_back(RelativeErrors(sizes, quick));
  figures.push_back(Strategies(sizes));
  figures.push_back(Scaling(sizes, quick));
  figures.push_back(SensitivityToFriction(sizes, quick));
  figures.push_back(SensitivityToRho(sizes, quick));
  return figures;
}

}  // namespace platoon::reproduction
