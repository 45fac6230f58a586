// `platoon reproduce`: every figure and stated number of the paper, with a report.

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.h"
#include "commands.h"
#include "gnuplot.h"
#include "platoon/analysis/circular_spectrum.h"
#include "platoon/common/csv_table.h"
#include "platoon/simulation/csv_writer.h"
#include "platoon/design/gain_optimizer.h"
#include "platoon/common/output_file.h"
#include "platoon/analysis/stability.h"
#include "platoon/study/sweep.h"
#include "platoon/common/validation.h"
#include "platoon/analysis/wave_speeds.h"

namespace platoon::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ReproduceArgs {
  std::string out = "reproduce";
  bool quick = false;
  bool force = false;
  int threads = 0;
};

// Sizes of the paper (default) or small ones that exercise every figure quickly (--quick).
struct Sizes {
  std::int64_t sig_vel_n, response_n, strategies_n, sensitivity_n;
  double response_t_end, strategies_t_end;
  std::string relative_n, scaling_sym_n, scaling_asym_n, scaling_diff_n, friction_values,
      rho_values;
};

Sizes MakeSizes(bool quick) {
  if (quick)
    return {60,         30,        20,        40,           300,         200,
            "10,20,40", "5,10,20", "5,10,15", "5,10,20,40", "1.4:2.8:8", "0.34:0.44:6"};
  return {500,
          250,
          100,
          1200,
          2500,
          1000,
          "25,50,100,200,400,800,1200",
          "10,20,50,100,200",
          "10,20,30,50,70,100",
          "10,20,50,100,200,500,1000",
          "1.4:2.8:29",
          "0.34:0.44:11"};
}

using Table = CsvTable;

Table ReadTable(const fs::path& path) { return ReadCsvTable(path.string()); }

PlatoonParams Paper() { return PlatoonParams{}; }  // a = 2, gx = 6.2, gv = 10, rho = (0.5, 0.4)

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

void Sweep(const fs::path& path, PlatoonParams base, const std::string& param,
           const std::string& values, const std::vector<std::string>& metrics, int threads,
           bool resume) {
  SweepSpec spec;
  spec.base = base;
  spec.axes = {ParseSweepAxis(param, values)};
  spec.metrics = metrics;
  spec.threads = threads;
  RunSweep(spec, path.string(), resume, {}, [] { return Interrupted(); });
}

std::string Params(const PlatoonParams& p) {
  return fmt::format("N = {}, a = {}, gx = {}, gv = {}, rho_x = {}, rho_v = {}", p.n,
                     FormatNumber(p.friction), FormatNumber(p.gx), FormatNumber(p.gv),
                     FormatNumber(p.rho_x), FormatNumber(p.rho_v));
}

struct Check {
  std::string what, paper, computed, tolerance;
  bool pass;
};

class Reproduction {
 public:
  Reproduction(const ReproduceArgs& args)
      : args_(args), dir_(args.out), sizes_(MakeSizes(args.quick)) {}

  // Runs `compute` unless `<name>.params.json` shows the same parameters and every output
  // exists; then draws the figure. Progress goes to stderr.
  void Figure(const std::string& name, const json& params, const std::vector<std::string>& outputs,
              const std::function<void(bool resume)>& compute) {
    ++index_;
    fmt::print(stderr, "reproduce: [{}/8] {} ... ", index_, name);
    const auto start = std::chrono::steady_clock::now();
    const fs::path stamp = dir_ / (name + ".params.json");
    bool reuse = !args_.force && fs::exists(stamp);
    if (reuse) {
      std::ifstream in(stamp);
      json old;
      try {
        in >> old;
      } catch (const std::exception&) {
        old = nullptr;
      }
      reuse = old == params;
      for (const std::string& o : outputs) reuse = reuse && fs::exists(dir_ / o);
    }
    if (!reuse) {
      fs::remove(stamp);
      compute(!args_.force);
      if (Interrupted()) throw std::runtime_error("interrupted");
      std::ofstream(stamp) << params.dump(2) << '\n';
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    timings_[name] = {{"seconds", seconds}, {"reused", reuse}};
    fmt::print(stderr, "{} ({:.1f} s)\n", reuse ? "reused" : "done", seconds);
  }

  void Run() {
    fs::create_directories(dir_);
    InstallInterruptHandler();
    const auto start = std::chrono::steady_clock::now();
    PathCircResp();
    SigVel();
    ResponseOpt();
    RelativeErrors();
    Strategies();
    Scaling();
    Sensitivities();
    Numbers();
    total_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WriteReport();
  }

  int failed_checks() const {
    return static_cast<int>(
        std::count_if(checks_.begin(), checks_.end(), [](const Check& c) { return !c.pass; }));
  }
  std::size_t checks() const { return checks_.size(); }

 private:
  fs::path Path(const std::string& file) const { return dir_ / file; }

  void PathCircResp() {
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
    const double t_end = 100;
    Figure("pathCircResp", {{"params", Params(p)}, {"t_end", t_end}},
           {"pathCircResp_a.png", "pathCircResp_b.png", "pathCircResp_a.svg", "pathCircResp_b.svg"},
           [&](bool) {
             for (const auto& [panel, topology] :
                  {std::pair{"a", Topology::kCircular}, std::pair{"b", Topology::kPath}}) {
               PlatoonParams q = p;
               q.topology = topology;
               const std::string name = fmt::format("pathCircResp_{}", panel);
               WriteTrajectory(Path(name + ".csv"), q, s, t_end, 0.25, Quantity::kPosition, 0);
               RenderFigure(
                   dir_, name,
                   fmt::format("Fig. pathCircResp ({}): {} system, x_35(0) = 2, {}", panel,
                               TopologyName(topology), Params(p)),
                   fmt::format("set title '{} system: initial-condition response'\n"
                               "set xlabel 'time t [s]'\nset ylabel 'position x_i [m]'\n"
                               "plot for [i=2:{}] '{}.csv' using 1:i with lines notitle",
                               topology == Topology::kCircular ? "(a) circular" : "(b) path",
                               p.n + 2, name));
             }
           });
  }

  void SigVel() {
    PlatoonParams p = Paper();
    p.n = sizes_.sig_vel_n;
    Figure("sigVel", {{"params", Params(p)}}, {"sigVel.png", "sigVel.svg", "sigVel.csv"},
           [&](bool) {
             {
               OutputFile f(Path("sigVel.csv").string());
               f.stream() << "phi,velocity_1,damping_1,velocity_2,damping_2,velocity_3,damping_3\n";
               // Follow each branch by continuity (the permutation nearest to the previous mode's
               // roots) instead of the spectrum's per-mode sort, so curves do not jump.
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
                 for (const auto& nu : nu) {
                   f.stream() << ',' << FormatNumber(-nu.imag() / mode.phi) << ','
                              << FormatNumber(nu.real());
                 }
                 f.stream() << '\n';
               }
               f.Commit();
             }
             const WaveSpeeds w = SignalVelocities(p);
             {
               OutputFile f(Path("sigVel_signal.csv").string());
               f.stream() << "phi,c,alpha\n0," << FormatNumber(w.c_plus) << ",0\n0,"
                          << FormatNumber(w.c_minus) << ",0\n";
               f.Commit();
             }
             RenderFigure(
                 dir_, "sigVel",
                 fmt::format("Fig. sigVel: {}; crosses: c+ = {:.4f}, c- = {:.4f} (eq. velc)",
                             Params(p), w.c_plus, w.c_minus),
                 "set title 'Phase velocities (solid) and damping (dashed) of the three branches'\n"
                 "set xlabel 'phi = 2 pi m/(N+1) [rad]'\nset ylabel 'velocity [vehicles/s], "
                 "damping [1/s]'\n"
                 "set xrange [0:pi]\nset yrange [-3:3]\n"
                 "plot for [b=1:3] 'sigVel.csv' using 1:(column(2*b)) with lines lw 2 lc b title "
                 "sprintf('velocity %d', b), "
                 "for [b=1:3] 'sigVel.csv' using 1:(column(2*b+1)) with lines dt 2 lc b title "
                 "sprintf('damping %d', b), "
                 "'sigVel_signal.csv' using 1:2 with points pt 2 ps 3 lw 3 lc rgb 'black' title "
                 "'c+, c-'");
           });
  }

  void ResponseOpt() {
    PlatoonParams p = Paper();
    p.n = sizes_.response_n;
    const double t_end = sizes_.response_t_end;
    Figure("responseOpt", {{"params", Params(p)}, {"t_end", t_end}},
           {"responseOpt.png", "responseOpt.svg", "responseOpt.csv"}, [&](bool) {
             WriteTrajectory(Path("responseOpt.csv"), p, Scenario{}, t_end, t_end / 1000,
                             Quantity::kSpacingError, 1);
             RenderFigure(
                 dir_, "responseOpt", fmt::format("Fig. responseOpt: leader step, {}", Params(p)),
                 fmt::format(
                     "set title 'Spacing errors z_0 - z_i of all vehicles (optimized controller)'\n"
                     "set xlabel 'time t [s]'\nset ylabel 'z_0 - z_i [m]'\n"
                     "plot for [i=2:{}] 'responseOpt.csv' using 1:i with lines notitle",
                     p.n + 1));
           });
  }

  void RelativeErrors() {
    PlatoonParams p = Paper();
    Figure(
        "relative_erros_comp", {{"params", Params(p)}, {"n", sizes_.relative_n}},
        {"relative_erros_comp.png", "relative_erros_comp.svg", "relative_erros_comp.csv"},
        [&](bool resume) {
          Sweep(Path("relative_erros_comp.csv"), p, "n", sizes_.relative_n,
                {"first_amplitude", "predicted_first_amplitude", "amplitude_ratio",
                 "amplitude_ratio_3_2", "predicted_amplitude_ratio", "half_period",
                 "predicted_half_period", "total_abs_error", "predicted_total_abs_error",
                 "theta_first_amplitude", "theta_amplitude_ratio", "theta_amplitude_ratio_3_2",
                 "theta_half_period"},
                args_.threads, resume);
          RenderFigure(
              dir_, "relative_erros_comp",
              fmt::format("Fig. relative_erros_comp: theta = ln|pred/meas - 1| for N = {}; "
                          "a = 2, gx = 6.2, gv = 10, rho_x = 0.5, rho_v = 0.4",
                          sizes_.relative_n),
              "set title 'Relative error of the predictions (eq. relative_error_verif)'\n"
              "set xlabel 'N'\nset ylabel 'theta = ln|chi_pred/chi_meas - 1|'\nset logscale x\n"
              "set autoscale xfix\nset offsets graph 0.05, graph 0.05, 0, 0\nset key bottom left\n"
              "plot 'relative_erros_comp.csv' using 1:11 with linespoints lw 2 title 'A_1', "
              "'' using 1:12 with linespoints lw 2 title 'A_2/A_1', "
              "'' using 1:13 with linespoints lw 2 title 'A_3/A_2', "
              "'' using 1:14 with linespoints lw 2 title 'T'");
        });
  }

  void Strategies() {
    PlatoonParams p = Paper();
    p.n = sizes_.strategies_n;
    const double t_end = sizes_.strategies_t_end;
    const std::vector<std::pair<double, double>> rhos = {{0.5, 0.5}, {0.4, 0.4}, {0.5, 0.4}};
    Figure("strategies_comp", {{"params", Params(p)}, {"t_end", t_end}},
           {"strategies_comp.png", "strategies_comp.svg"}, [&](bool) {
             std::string body =
                 "set multiplot layout 1,3\nset xlabel 'time t [s]'\nset ylabel 'z_0 - z_i [m]'\n";
             const char* titles[] = {"symmetric", "asymmetric", "different asymmetries"};
             for (std::size_t k = 0; k < rhos.size(); ++k) {
               PlatoonParams q = p;
               q.rho_x = rhos[k].first;
               q.rho_v = rhos[k].second;
               const std::string csv = fmt::format("strategies_comp_{}.csv", k + 1);
               WriteTrajectory(Path(csv), q, Scenario{}, t_end, t_end / 1000,
                               Quantity::kSpacingError, 1);
               body += fmt::format(
                   "set title '{} (rho_x = {}, rho_v = {})'\nplot for [i=2:{}] '{}' using 1:i with "
                   "lines notitle\n",
                   titles[k], rhos[k].first, rhos[k].second, p.n + 1, csv);
             }
             body += "unset multiplot";
             RenderFigure(
                 dir_, "strategies_comp",
                 fmt::format("Fig. strategies_comp: leader step, N = {}, a = 2, gx = 6.2, gv = 10",
                             p.n),
                 body, 1500, 500);
           });
  }

  void Scaling() {
    const std::vector<std::tuple<std::string, double, double, std::string>> arch = {
        {"scaling_symmetric.csv", 0.5, 0.5, sizes_.scaling_sym_n},
        {"scaling_asymmetric.csv", 0.4, 0.4, sizes_.scaling_asym_n},
        {"scaling_different.csv", 0.5, 0.4, sizes_.scaling_diff_n}};
    json params = {{"sym", sizes_.scaling_sym_n},
                   {"asym", sizes_.scaling_asym_n},
                   {"diff", sizes_.scaling_diff_n}};
    Figure("scaling", params, {"scaling.png", "scaling.svg"}, [&](bool resume) {
      for (const auto& [csv, rx, rv, ns] : arch) {
        PlatoonParams p = Paper();
        p.rho_x = rx;
        p.rho_v = rv;
        Sweep(Path(csv), p, "n", ns,
              {"total_abs_error", "predicted_total_abs_error", "converged", "status"},
              args_.threads, resume);
      }
      RenderFigure(
          dir_, "scaling",
          "Fig. scaling: E(N) of the leader step, gx = 6.2, gv = 10, a = 2; symmetric runs stop at "
          "400 half periods (converged = false in the CSV)",
          "set title 'Total absolute error E(N) (eq. totalAbsError)'\nset xlabel 'N'\n"
          "set ylabel 'E [m s]'\nset logscale y\nset logscale x\n"
          "plot 'scaling_symmetric.csv' using 1:2 with linespoints lw 2 title '1: rho_x = rho_v = "
          "0.5', "
          "'scaling_asymmetric.csv' using 1:2 with linespoints lw 2 title '2: rho_x = rho_v = "
          "0.4', "
          "'scaling_different.csv' using 1:2 with linespoints lw 2 title '3: rho_x = 0.5, rho_v = "
          "0.4', "
          "'scaling_different.csv' using 1:3 with lines dt 2 lw 2 title '4: estimate (eq. "
          "totalErrEst)'");
    });
  }

  void Sensitivities() {
    PlatoonParams p = Paper();
    p.n = sizes_.sensitivity_n;
    Figure("sensitivityToFric", {{"params", Params(p)}, {"values", sizes_.friction_values}},
           {"sensitivityToFric.png", "sensitivityToFric.svg", "sensitivityToFric.csv"},
           [&](bool resume) {
             Sweep(Path("sensitivityToFric.csv"), p, "friction", sizes_.friction_values,
                   {"total_abs_error", "stable", "converged"}, args_.threads, resume);
             RenderFigure(
                 dir_, "sensitivityToFric",
                 fmt::format("Fig. sensitivityToFric: {}; circular stability lost for a <= 1.514",
                             Params(p)),
                 "set title 'Sensitivity of E to the friction a'\nset xlabel 'friction a [1/s]'\n"
                 "set ylabel 'E [m s]'\nset arrow from 1.5144, graph 0 to 1.5144, graph 1 nohead "
                 "dt 2\n"
                 "plot 'sensitivityToFric.csv' using 1:2 with linespoints lw 2 title 'E(a)'");
           });
    PlatoonParams q = Paper();
    q.n = sizes_.sensitivity_n;
    q.gx = 8.3;
    Figure(
        "sensToRho", {{"params", Params(q)}, {"values", sizes_.rho_values}},
        {"sensToRho.png", "sensToRho.svg", "sensToRho.csv"}, [&](bool resume) {
          Sweep(Path("sensToRho.csv"), q, "rho_v", sizes_.rho_values,
                {"total_abs_error", "stable", "converged"}, args_.threads, resume);
          RenderFigure(
              dir_, "sensToRho",
              fmt::format("Fig. sensToRho: {} (rho_v swept); rho_v* = 0.37", Params(q)),
              "set title 'Sensitivity of E to the velocity asymmetry rho_v'\nset xlabel 'rho_v'\n"
              "set ylabel 'E [m s]'\nset arrow from 0.37, graph 0 to 0.37, graph 1 nohead dt 2\n"
              "plot 'sensToRho.csv' using 1:2 with linespoints lw 2 title 'E(rho_v)'");
        });
  }

  void Add(std::string what, std::string paper, double computed, std::string tolerance, bool pass) {
    checks_.push_back(
        {std::move(what), std::move(paper), FormatNumber(computed), std::move(tolerance), pass});
  }

  void Numbers() {
    GainDesignProblem prob;
    const GainDesign d1 = OptimizeGains(prob);
    Add("optimized gx (a = 2, gains <= 10, epsilon = 0.1)", "6.2", d1.gx, "+-0.05",
        std::abs(d1.gx - 6.2) <= 0.05);
    Add("optimized gv (same)", "10", d1.gv, "+-0.05", std::abs(d1.gv - 10) <= 0.05);
    Add("optimized rho_v (same)", "0.40", d1.rho_v, "+-0.005", std::abs(d1.rho_v - 0.40) <= 0.005);
    prob.epsilon = 0;
    const GainDesign d0 = OptimizeGains(prob);
    Add("optimized gx (epsilon = 0)", "8.3", d0.gx, "+-0.05", std::abs(d0.gx - 8.3) <= 0.05);
    Add("optimized gv (epsilon = 0)", "10", d0.gv, "+-0.05", std::abs(d0.gv - 10) <= 0.05);
    Add("optimized rho_v* (epsilon = 0)", "0.37", d0.rho_v, "+-0.005",
        std::abs(d0.rho_v - 0.37) <= 0.005);
    PlatoonParams p = Paper();
    const StabilityConditions st = CheckStability(p);
    const double crit = st.critical_friction.value_or(NAN);
    Add("critical friction (gx = 6.2, gv = 10, rho_v = 0.4)", "1.514", crit, "+-0.0005",
        std::abs(crit - 1.514) <= 0.0005);
    p.n = 5000;
    p.friction = 1.50;
    const double below = CircularMaxReal(p);
    Add("circular max Re(nu) at a = 1.50 (N = 5000): unstable", "> 0", below, "sign", below > 0);
    p.friction = 1.53;
    const double above = CircularMaxReal(p);
    Add("circular max Re(nu) at a = 1.53 (N = 5000): stable", "< 0", above, "sign", above < 0);

    // A diverged run (empty cell) has unbounded E.
    const auto finite_or_inf = [](std::vector<double> v) {
      for (double& x : v) x = std::isnan(x) ? INFINITY : x;
      return v;
    };
    const Table fric = ReadTable(Path("sensitivityToFric.csv"));
    const auto a = fric.Column("friction");
    const auto ea = finite_or_inf(fric.Column("total_abs_error"));
    const std::size_t amin =
        static_cast<std::size_t>(std::min_element(ea.begin(), ea.end()) - ea.begin());
    Add("friction of min E(a): E turns up at low friction (a < 1.514 flock unstable)", "< 1.514",
        a[amin], "min above the smallest a, below 1.514", amin > 0 && a[amin] < 1.5144);
    Add("E(a = 1.4) / min E(a): growth below the critical friction", "> 1", ea.front() / ea[amin],
        "ratio > 1", ea.front() / ea[amin] > 1);
    const Table rho = ReadTable(Path("sensToRho.csv"));
    const auto rv = rho.Column("rho_v");
    const auto er = finite_or_inf(rho.Column("total_abs_error"));
    const std::size_t imin =
        static_cast<std::size_t>(std::min_element(er.begin(), er.end()) - er.begin());
    Add("argmin of E(rho_v) (gx = 8.3): near rho_v* = 0.37", "0.37", rv[imin], "+-0.015",
        std::abs(rv[imin] - 0.37) <= 0.015);
    Add("E(rho_v = 0.34) / min E: sharp growth below 0.36", "> 1", er.front() / er[imin],
        "ratio > 1.05", er.front() / er[imin] > 1.05);

    const Table rel = ReadTable(Path("relative_erros_comp.csv"));
    for (const auto& [col, label] :
         {std::pair{"theta_first_amplitude", "A_1"}, std::pair{"theta_half_period", "T"}}) {
      const auto th = rel.Column(col);
      Add(fmt::format("theta of {} falls from the smallest to the largest N", label), "falls",
          th.back() - th.front(), "difference < 0", th.back() < th.front());
    }
    const Table diff = ReadTable(Path("scaling_different.csv"));
    const auto n = diff.Column("n"), e = diff.Column("total_abs_error"),
               est = diff.Column("predicted_total_abs_error");
    const std::size_t last = n.size() - 1;
    const double slope = std::log(e[last] / e[last - 1]) / std::log(n[last] / n[last - 1]);
    Add("log-log slope of E(N) for rho = (0.5, 0.4): cubic", "3", slope, "+-0.3",
        std::abs(slope - 3) <= 0.3);
    Add("E / estimate (eq. totalErrEst) at the largest N, rho = (0.5, 0.4)", "1",
        e[last] / est[last], "+-0.15", std::abs(e[last] / est[last] - 1) <= 0.15);
    const Table asym = ReadTable(Path("scaling_asymmetric.csv"));
    const auto na = asym.Column("n"), eas = asym.Column("total_abs_error");
    const std::size_t la = na.size() - 1;
    const double slope_a = std::log(eas[la] / eas[la - 1]) / std::log(na[la] / na[la - 1]);
    Add("log-log slope of E(N) for rho = (0.4, 0.4): exponential (far above cubic)", "exponential",
        slope_a, "> 6", slope_a > 6);

    // Table of predicted vs measured for the N of Fig. relative_erros_comp.
    table_ = rel;
  }

  void WriteReport() {
    std::string md = "# platoon: reproduction of Herman, Martinec, Veerman (2016)\n\n";
    md += fmt::format("Mode: {}. Total wall time {:.1f} s. Generated by `platoon reproduce{}`.\n\n",
                      args_.quick ? "quick (small sizes)" : "paper sizes", total_seconds_,
                      args_.quick ? " --quick" : "");
    md +=
        "## Stated numbers\n\n| quantity | paper | this run | tolerance | result "
        "|\n|---|---|---|---|---|\n";
    json jchecks = json::array();
    for (const Check& c : checks_) {
      md += fmt::format("| {} | {} | {} | {} | {} |\n", c.what, c.paper, c.computed, c.tolerance,
                        c.pass ? "pass" : "FAIL");
      jchecks.push_back({{"what", c.what},
                         {"paper", c.paper},
                         {"computed", c.computed},
                         {"tolerance", c.tolerance},
                         {"pass", c.pass}});
    }
    md +=
        "\n## Predicted vs measured (Fig. relative_erros_comp)\n\n"
        "| N | A_1 pred | A_1 meas | A_2/A_1 pred | A_2/A_1 meas | T pred | T meas | E pred | E "
        "meas |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
    const auto col = [&](const char* name) { return table_.Column(name); };
    const auto n = col("n"), a1p = col("predicted_first_amplitude"), a1 = col("first_amplitude"),
               rp = col("predicted_amplitude_ratio"), r = col("amplitude_ratio"),
               tp = col("predicted_half_period"), t = col("half_period"),
               ep = col("predicted_total_abs_error"), e = col("total_abs_error");
    for (std::size_t i = 0; i < n.size(); ++i) {
      md += fmt::format(
          "| {} | {:.6g} | {:.6g} | {:.4f} | {:.4f} | {:.6g} | {:.6g} | {:.6g} | {:.6g} |\n", n[i],
          a1p[i], a1[i], rp[i], r[i], tp[i], t[i], ep[i], e[i]);
    }
    md += "\n## Figures\n\n| figure | wall time [s] | reused |\n|---|---|---|\n";
    for (const auto& [name, info] : timings_.items()) {
      md += fmt::format("| {} | {:.1f} | {} |\n", name, info["seconds"].get<double>(),
                        info["reused"].get<bool>() ? "yes" : "no");
    }
    const std::vector<std::string> images = {
        "pathCircResp_a", "pathCircResp_b",      "sigVel",
        "responseOpt",    "relative_erros_comp", "strategies_comp",
        "scaling",        "sensitivityToFric",   "sensToRho"};
    md += "\n";
    for (const std::string& img : images) md += fmt::format("![{0}]({0}.png)\n\n", img);
    {
      OutputFile f(Path("report.md").string());
      f.stream() << md;
      f.Commit();
    }
    std::string html =
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>platoon reproduction</title>"
        "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:"
        "collapse}"
        "td,th{border:1px solid #999;padding:3px 6px}img{max-width:100%}</style></head><body>\n";
    html +=
        "<pre style='white-space:pre-wrap'>" + HtmlEscape(md.substr(0, md.find("!["))) + "</pre>\n";
    for (const std::string& img : images) {
      html += fmt::format("<h3>{}</h3><img alt='{}' src='data:image/png;base64,{}'>\n", img, img,
                          Base64(Slurp(Path(img + ".png"))));
    }
    html += "</body></html>\n";
    {
      OutputFile f(Path("report.html").string());
      f.stream() << html;
      f.Commit();
    }
    {
      OutputFile f(Path("report.json").string());
      f.stream() << json{{"checks", jchecks},
                         {"figures", timings_},
                         {"total_seconds", total_seconds_},
                         {"quick", args_.quick}}
                        .dump(2)
                 << '\n';
      f.Commit();
    }
  }

  static std::string Slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  static std::string HtmlEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '<')
        out += "&lt;";
      else if (c == '>')
        out += "&gt;";
      else if (c == '&')
        out += "&amp;";
      else
        out += c;
    }
    return out;
  }
  static std::string Base64(const std::string& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < data.size(); i += 3) {
      const unsigned v = (static_cast<unsigned char>(data[i]) << 16) |
                         (static_cast<unsigned char>(data[i + 1]) << 8) |
                         static_cast<unsigned char>(data[i + 2]);
      for (int s = 18; s >= 0; s -= 6) out += table[(v >> s) & 63];
    }
    if (i < data.size()) {
      unsigned v = static_cast<unsigned char>(data[i]) << 16;
      if (i + 1 < data.size()) v |= static_cast<unsigned char>(data[i + 1]) << 8;
      out += table[(v >> 18) & 63];
      out += table[(v >> 12) & 63];
      out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
      out += '=';
    }
    return out;
  }

  const ReproduceArgs& args_;
  fs::path dir_;
  Sizes sizes_;
  int index_ = 0;
  json timings_ = json::object();
  std::vector<Check> checks_;
  Table table_;
  double total_seconds_ = 0;
};

int RunReproduce(const ReproduceArgs& args) {
  if (args.threads < 0) ThrowInvalid("threads", static_cast<double>(args.threads), "must be >= 0");
  if (args.out.empty()) ThrowInvalid("out", "\"\"", "must name a directory");
  Reproduction r(args);
  try {
    r.Run();
  } catch (const std::runtime_error& e) {
    if (Interrupted()) {
      std::cerr << "\nplatoon: interrupted; finished figures are kept, run again to continue\n";
      return kExitInterrupted;
    }
    throw;
  }
  fmt::print("reproduce: wrote {}/report.md, report.html and the figures; {} of {} checks pass\n",
             args.out, r.checks() - r.failed_checks(), r.checks());
  return kExitOk;
}

}  // namespace

Runner AddReproduceCommand(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Reproduce every figure (PNG, SVG, CSV, gnuplot script) and stated number of the paper, "
      "with a report (report.md, self-contained report.html, report.json) of paper vs computed "
      "values and pass/fail marks.");
  cmd->add_option("--out", args->out, "output directory")->capture_default_str();
  cmd->add_flag("--quick", args->quick,
                "small sizes: every figure and check in well under a minute");
  cmd->add_flag("--force", args->force,
                "recompute figures even when their parameters are unchanged");
  cmd->add_option("--threads", args->threads, "threads for the sweeps (0: all cores)")
      ->capture_default_str();
  return [args]() { return RunReproduce(*args); };
}

}  // namespace platoon::cli
