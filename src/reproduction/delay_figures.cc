// The extension figures of the delays (model/platoon_params.h, issue 24): the critical sensing
// delay of the paper's optimized platoon against N, and the minimum string-stable headway of
// Ploeg's CACC against the communication delay.

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "platoon/analysis/critical_delay.h"
#include "platoon/analysis/delay_spectrum.h"
#include "platoon/analysis/minimum_headway.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/model/presets.h"
#include "platoon/reproduction/figures.h"
#include "platoon/study/sweep_plan.h"

namespace platoon::reproduction {
namespace {

std::vector<double> Values(const std::string& spec, std::string_view param) {
  return ParseSweepAxis(param, spec).values;
}

Check Claim(std::string figure, std::string what, std::string paper, double computed,
            std::string rule, bool pass) {
  return {std::move(figure), std::move(what), std::move(paper), computed, std::move(rule), 0.0,
          pass ? CheckStatus::kPass : CheckStatus::kFail, ""};
}

}  // namespace

FigureDefinition CriticalDelayScaling(const Sizes& sizes) {
  FigureDefinition f;
  f.name = "delayCritical";
  f.number = "B5";
  f.beyond = true;
  f.title = "Critical sensing delay of the optimized platoon against N";
  f.caption =
      "Not in the paper: an extension to delays. The smallest sensing delay theta_s (every "
      "follower takes its neighbours' and the leader's quantities at t - theta_s, its own at t) "
      "at which the paper's optimized platoon (a = 2, g_x = 6.2, g_v = 10, rho_x = 0.5, rho_v = "
      "0.4) loses stability, and the frequency w_c of the root pair that crosses the imaginary "
      "axis there (platoon stability --critical-delay sensing: the argument principle's count of "
      "unstable roots bracketed and bisected, then Newton on det P(j w; theta) = 0). Checked: at "
      "the smallest N the Chebyshev collocation of the delay equation (Breda, Maset and "
      "Vermiglio 2005), an independent method, puts the rightmost root pair on the axis at "
      "theta_c with imaginary part w_c.";
  f.params = {{"a", 2.0}, {"gx", 6.2}, {"gv", 10.0}, {"rho_x", 0.5}, {"rho_v", 0.4},
              {"N", sizes.delay_critical_n}};
  f.data_files = {"delayCritical.csv", "delayCritical_collocation.csv"};
  f.check_tables = {"delayCritical.csv", "delayCritical_collocation.csv"};
  f.plots.push_back(
      {"delayCritical", "critical sensing delay theta_c of the optimized platoon against N",
       "set logscale x\nset xlabel 'N'\nset ylabel 'θ_c [s]'\nset y2label 'ω_c [rad/s]'\n"
       "set y2tics\nset ytics nomirror\nset key top right\n"
       "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n"
       "plot 'delayCritical.csv' using 1:2 with linespoints lw 2 title 'θ_c', "
       "'delayCritical.csv' using 1:3 axes x1y2 with linespoints lw 2 dt 2 title 'ω_c'"});
  f.compute = [ns = sizes.delay_critical_n](const FigureContext& ctx) {
    OutputFile file((ctx.dir / "delayCritical.csv").string());
    file.stream() << "n,critical_delay,crossing_frequency\n";
    std::string collocation;
    for (const double value : Values(ns, "n")) {
      if (ctx.stop && ctx.stop()) return FigureTables{};
      PlatoonParams p;  // the paper's optimized platoon
      p.n = static_cast<std::int64_t>(value);
      const CriticalDelay c = FindCriticalDelay(p, CriticalDelayOptions{});
      if (!c.delay || !c.frequency) {
        throw std::runtime_error(fmt::format("delayCritical, N = {}: {}", p.n, c.reason));
      }
      if (collocation.empty()) {
        // The independent check at the smallest N: the collocation's rightmost root at theta_c.
        const CollocationRoots roots =
            FamilyRightmostRoots(WithDelay(p, DelayKind::kSensing, *c.delay));
        if (roots.rightmost.empty()) {
          throw std::runtime_error("delayCritical: collocation: " + roots.reason);
        }
        collocation = fmt::format("{},{},{},{},{}\n", p.n, FormatNumber(*c.delay),
                                  FormatNumber(*c.frequency),
                                  FormatNumber(roots.rightmost[0].real()),
                                  FormatNumber(std::abs(roots.rightmost[0].imag())));
      }
      file.stream() << fmt::format("{},{},{}\n", p.n, FormatNumber(*c.delay),
                                   FormatNumber(*c.frequency));
    }
    file.Commit();
    OutputFile check((ctx.dir / "delayCritical_collocation.csv").string());
    check.stream() << "n,critical_delay,crossing_frequency,root_real,root_imag\n" << collocation;
    check.Commit();
    FigureTables tables;
    for (const char* t : {"delayCritical.csv", "delayCritical_collocation.csv"}) {
      tables[t] = ReadCsvTable((ctx.dir / t).string());
    }
    return tables;
  };
  f.checks = [name = f.name](const FigureTables& tables) {
    const CsvTable& t = tables.at("delayCritical.csv");
    const std::vector<double> tau = t.Column("critical_delay");
    const CsvTable& c = tables.at("delayCritical_collocation.csv");
    const std::vector<double> w = c.Column("crossing_frequency");
    const std::vector<double> re = c.Column("root_real"), im = c.Column("root_imag");
    std::vector<Check> checks;
    bool positive = !tau.empty();
    for (double x : tau) positive = positive && std::isfinite(x) && x > 0;
    checks.push_back(Claim(name, "critical sensing delay at every N: finite and > 0",
                           "a delay-free stable platoon loses stability at a finite delay",
                           tau.empty() ? std::nan("") : tau.back(), "finite, > 0", positive));
    const double gap = std::abs(re.at(0));
    checks.push_back({name, "collocation: Re of the rightmost root at theta_c, smallest N",
                      "0 (the root pair is on the axis)", gap, "|Re| <= 1e-6", 1e-6,
                      gap <= 1e-6 ? CheckStatus::kPass : CheckStatus::kFail, ""});
    const double dw = std::abs(im.at(0) - w.at(0)) / std::max(1.0, std::abs(w.at(0)));
    checks.push_back({name, "collocation: |Im - w_c| / w_c of that root, smallest N",
                      "0 (the crossing frequency)", dw, "<= 1e-6", 1e-6,
                      dw <= 1e-6 ? CheckStatus::kPass : CheckStatus::kFail, ""});
    return checks;
  };
  return f;
}

FigureDefinition MinimumHeadwayDelay(const Sizes& sizes) {
  FigureDefinition f;
  f.name = "delayHeadway";
  f.number = "B6";
  f.beyond = true;
  f.title = "Minimum string-stable headway of CACC against the communication delay";
  f.caption =
      "Not in the paper: an extension to delays. The smallest time headway h for which Ploeg's "
      "CACC (preset ploeg-cacc: lag plant tau = 0.1 s, kp = 0.2, kd = 0.7, predecessor "
      "following with feedforward, Ploeg et al. 2011) is string stable, sup_w |Gamma(j w)| <= 1, "
      "against the communication delay theta_c of the feedforward signal (platoon frequency "
      "--min-headway: a bracketing search on h). Without delay every h > 0 is string stable "
      "(Gamma = 1 / (1 + h s)); the delay makes the minimum positive and growing (Ploeg et al. "
      "2014).";
  f.params = {{"preset", "ploeg-cacc"}, {"comm_delay", sizes.headway_comm_delays}};
  f.data_files = {"delayHeadway.csv"};
  f.check_tables = {"delayHeadway.csv"};
  f.plots.push_back(
      {"delayHeadway", "minimum string-stable headway of ploeg-cacc against theta_c",
       "set xlabel 'θ_c [s]'\nset ylabel 'h_{min} [s]'\nset key top left\n"
       "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n"
       "plot 'delayHeadway.csv' using 1:2 with linespoints lw 2 title 'h_{min}'"});
  f.compute = [values = sizes.headway_comm_delays](const FigureContext& ctx) {
    OutputFile file((ctx.dir / "delayHeadway.csv").string());
    file.stream() << "comm_delay,min_headway\n";
    for (const double theta : Values(values, "comm_delay")) {
      if (ctx.stop && ctx.stop()) return FigureTables{};
      PlatoonParams p;
      ApplyPreset(Preset::kPloegCacc, p);
      p.n = 10;
      p.comm_delay = theta;
      const MinimumHeadway m = FindMinimumHeadway(p);
      if (!m.min_headway) {
        throw std::runtime_error(
            fmt::format("delayHeadway, comm_delay = {}: {}", FormatNumber(theta), m.reason));
      }
      file.stream() << fmt::format("{},{}\n", FormatNumber(theta), FormatNumber(*m.min_headway));
    }
    file.Commit();
    FigureTables tables;
    tables["delayHeadway.csv"] = ReadCsvTable((ctx.dir / "delayHeadway.csv").string());
    return tables;
  };
  f.checks = [name = f.name](const FigureTables& tables) {
    const CsvTable& t = tables.at("delayHeadway.csv");
    const std::vector<double> theta = t.Column("comm_delay"), h = t.Column("min_headway");
    std::vector<Check> checks;
    checks.push_back(Claim(name, "minimum headway at theta_c = 0", "0 (every h > 0 is string stable)",
                           h.at(0), "<= 1e-6 s", theta.at(0) == 0 && h.at(0) <= 1e-6));
    bool increasing = h.size() >= 2;
    for (std::size_t k = 1; k < h.size(); ++k) increasing = increasing && h[k] > h[k - 1];
    checks.push_back(Claim(name, "minimum headway at the largest theta_c (increasing in theta_c)",
                           "positive, increasing (Ploeg et al. 2014)", h.back(), "increasing",
                           increasing));
    return checks;
  };
  return f;
}

}  // namespace platoon::reproduction
