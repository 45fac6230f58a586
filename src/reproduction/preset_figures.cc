// The extension figure of the model family (model/family.h): the three presets on one braking
// profile, and ||T_0N||_inf against N for each.

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "platoon/analysis/family_frequency.h"
#include "platoon/analysis/frequency.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/model/presets.h"
#include "platoon/reproduction/figures.h"
#include "platoon/simulation/trajectory.h"

namespace platoon::reproduction {
namespace {

constexpr Preset kPresets[] = {Preset::kPaper, Preset::kAcc, Preset::kPloegCacc};

PlatoonParams PresetPlatoon(Preset preset, std::int64_t n) {
  PlatoonParams p;
  ApplyPreset(preset, p);
  p.n = n;
  return p;
}

// 25 m/s, braking at 2 m/s^2 from t = 10 s to 15 m/s, then cruising.
Scenario Braking() {
  Scenario s;
  s.kind = ScenarioKind::kProfile;
  s.profile = {{0.0, 25.0}, {10.0, 25.0}, {15.0, 15.0}};
  return s;
}

// ||T_0N||_inf of the leader-to-last-position transfer function: the paper's analysis for its
// member, the family's for the others.
double LastNorm(const PlatoonParams& p) {
  if (p.paper_member()) {
    const HinfResult r = ComputeHinf(p, FrequencyInput{}, FrequencyOutput::kPosition, {p.n});
    return r.per_vehicle.empty() || !r.per_vehicle[0].hinf_norm ? std::nan("")
                                                                 : *r.per_vehicle[0].hinf_norm;
  }
  const FamilyFrequency f = ComputeFamilyFrequency(p);
  return f.hinf_norm ? *f.hinf_norm : std::nan("");
}

}  // namespace

FigureDefinition PresetComparison(const Sizes& sizes) {
  const std::int64_t n = sizes.presets_n;
  const std::vector<std::int64_t> watched = {1, n / 2, n};
  const std::vector<std::int64_t> ns = {5, 10, 20, 50, 100, 200};
  FigureDefinition f;
  f.name = "presetsBraking";
  f.number = "B4";
  f.beyond = true;
  f.title = "The model family's presets on one braking profile";
  f.caption = fmt::format(
      "Not in the paper: an extension to the model family. Gap errors g_i1 = x_(i-1) - x_i - d - "
      "h v_i of vehicles {}, {} and {} of the three presets at N = {} (paper: the optimized "
      "platoon; acc: lag plant tau = 0.1 s, kp = 0.2, kd = 0.7, h = 1.5 s, predecessor "
      "following; ploeg-cacc: the same with h = 0.5 s and feedforward, Ploeg et al. 2011) as the "
      "leader brakes from 25 to 15 m/s at 2 m/s^2 (t = 10..15 s); and ||T_0N||_inf against N: "
      "string-stable CACC stays at 1, ACC below its minimum headway (about 3.2 s) grows "
      "geometrically.",
      watched[0], watched[1], watched[2], n);
  f.params = {{"N", n},
              {"profile", "0:25,10:25,15:15 (m/s)"},
              {"t_end", sizes.presets_t_end},
              {"norm sizes", "5, 10, 20, 50, 100, 200"}};
  f.data_files = {"presetsBraking.csv", "presetsHinf.csv"};
  f.check_tables = {"presetsHinf.csv"};
  std::string gap = "plot ";
  int column = 2, dash = 1;
  for (const Preset preset : kPresets) {
    for (const std::int64_t i : watched) {
      gap += fmt::format(
          "{}'presetsBraking.csv' using 1:{} with lines lw 2 dt {} title '{} vehicle {}'",
          column == 2 ? "" : ", ", column, dash, PresetName(preset), i);
      ++column;
    }
    ++dash;  // one dash pattern per preset
  }
  f.plots.push_back({"presetsBraking",
                     fmt::format("gap errors of vehicles {}, {}, {}; N = {}", watched[0],
                                 watched[1], watched[2], n),
                     "set xlabel 't [s]'\nset ylabel 'gap error [m]'\nset key outside right\n" + gap,
                     1100, 600});
  f.plots.push_back(
      {"presetsHinf", "||T_0N||_inf of each preset against N",
       "set logscale xy\nset format y '10^{%T}'\nset xlabel 'N'\nset ylabel '||T_{0N}||_∞'\n"
       "set key top left\nset offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n"
       "plot 'presetsHinf.csv' using 1:2 with linespoints lw 2 title 'paper', "
       "'presetsHinf.csv' using 1:3 with linespoints lw 2 title 'acc', "
       "'presetsHinf.csv' using 1:4 with linespoints lw 2 title 'ploeg-cacc'"});
  f.compute = [n, watched, ns, t_end = sizes.presets_t_end](const FigureContext& ctx) {
    std::vector<Trajectory> runs;
    std::vector<PlatoonParams> platoons;
    for (const Preset preset : kPresets) {
      platoons.push_back(PresetPlatoon(preset, n));
      runs.push_back(SimulateTrajectory(platoons.back(), Braking(), SampleTimes(t_end, 0.5)));
    }
    {
      OutputFile file((ctx.dir / "presetsBraking.csv").string());
      file.stream() << "t";
      for (const Preset preset : kPresets) {
        for (const std::int64_t i : watched) file.stream() << fmt::format(",{}_g{}", PresetName(preset), i);
      }
      file.stream() << '\n';
      for (std::size_t k = 0; k < runs[0].t.size(); ++k) {
        file.stream() << FormatNumber(runs[0].t[k]);
        for (std::size_t r = 0; r < runs.size(); ++r) {
          for (const std::int64_t i : watched) {
            const double g = runs[r].position(k, i - 1) - runs[r].position(k, i) -
                             platoons[r].headway * runs[r].velocity(k, i);
            file.stream() << ',' << FormatNumber(g);
          }
        }
        file.stream() << '\n';
      }
      file.Commit();
    }
    OutputFile norms((ctx.dir / "presetsHinf.csv").string());
    norms.stream() << "n,paper,acc,ploeg_cacc\n";
    for (const std::int64_t size : ns) {
      norms.stream() << size;
      for (const Preset preset : kPresets) {
        norms.stream() << ',' << FormatNumber(LastNorm(PresetPlatoon(preset, size)));
      }
      norms.stream() << '\n';
    }
    norms.Commit();
    FigureTables tables;
    tables["presetsHinf.csv"] = ReadCsvTable((ctx.dir / "presetsHinf.csv").string());
    return tables;
  };
  f.checks = [](const FigureTables& tables) {
    const CsvTable& t = tables.at("presetsHinf.csv");
    const std::vector<double> acc = t.Column("acc"), cacc = t.Column("ploeg_cacc");
    double cacc_max = 0.0;
    for (double v : cacc) cacc_max = std::max(cacc_max, v);
    bool growing = acc.size() >= 2;
    for (std::size_t k = 1; k < acc.size(); ++k) growing = growing && acc[k] > acc[k - 1];
    const double ratio = acc.back() / acc.front();
    std::vector<Check> checks;
    checks.push_back({"presetsBraking", "max over N of ||T_0N||_inf, ploeg-cacc (string stable)",
                      "<= 1 (Ploeg et al. 2011)", cacc_max, "<= 1 + 1e-9", 0.0,
                      cacc_max <= 1.0 + 1e-9 ? CheckStatus::kPass : CheckStatus::kFail, ""});
    checks.push_back({"presetsBraking", "||T_0N||_inf of acc at N = 200 / at N = 5 (grows with N)",
                      "> 1, increasing", ratio, "increasing in N", 0.0,
                      growing && ratio > 1 ? CheckStatus::kPass : CheckStatus::kFail, ""});
    return checks;
  };
  return f;
}

}  // namespace platoon::reproduction
