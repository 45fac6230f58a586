#pragma once
// The paper's figures as data: what each shows (the paper's caption), the parameters it was
// computed with, how to compute its CSV data, how to draw it (gnuplot text, rendered by the
// caller) and which of the paper's stated numbers it checks.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "platoon/common/csv_table.h"
#include "platoon/reproduction/check.h"

namespace platoon::reproduction {

// Sizes of the paper (default) or small ones that exercise every figure in seconds (quick).
struct Sizes {
  std::int64_t sig_vel_n = 500, response_n = 250, strategies_n = 100, sensitivity_n = 1200;
  double response_t_end = 2500, strategies_t_end = 1000;
  std::string relative_n = "25,50,100,200,400,800,1200";
  std::string scaling_sym_n = "10,20,50,100,200";
  std::string scaling_asym_n = "10,20,30,50,70,100";
  std::string scaling_diff_n = "10,20,50,100,200,500,1000";
  std::string friction_values = "1.4:2.8:29";
  std::string rho_values = "0.34:0.44:11";
  // Beyond the paper: ||T_0N||_inf against N (hinfScaling) and the Bode plot (bodeOpt).
  std::string hinf_sym_n = "50,100,200,400,800,1600";
  std::string hinf_asym_n = "25,50,100,200,400";
  std::string hinf_diff_n = "25,100,400,1600,6400,25600,100000";
  std::int64_t bode_n = 250;
  // The Monte Carlo over per-vehicle spread: platoon size and seeds 1..mc_seeds.
  std::int64_t mc_n = 250, mc_seeds = 200;
  // The model family's presets (presetsBraking): platoon size and simulated interval.
  std::int64_t presets_n = 100;
  double presets_t_end = 150;
  // The delays (delayCritical, delayHeadway): platoon sizes of the critical sensing delay, and
  // the communication delays (start:stop:count) of ploeg-cacc's minimum headway.
  std::string delay_critical_n = "10,20,50,100,200,500,1000";
  std::string headway_comm_delays = "0:0.3:13";
};
Sizes PaperSizes();
Sizes QuickSizes();

// One image of a figure: `<stem>.png` and `<stem>.svg` in the output directory.
struct Plot {
  std::string stem;
  std::string label;    // one line drawn under the plot (parameters, computed marks)
  std::string gnuplot;  // plot commands; data paths relative to the output directory
  int width = 900;
  int height = 600;
};

// Tables a figure hands to its checks, by CSV file name.
using FigureTables = std::map<std::string, CsvTable>;

struct FigureContext {
  std::filesystem::path dir;   // the output directory
  bool resume = true;          // sweeps keep the finished rows of an interrupted run
  int threads = 0;             // sweep workers (0: all hardware threads)
  std::function<bool()> stop;  // polled between sweep points; true ends the figure early
};

struct FigureDefinition {
  std::string name;     // the paper's label (fig:<name>); also the stem of <name>.params.json
  std::string number;   // the figure's number in the paper: "1", "7(a)"; extensions "B1", ...
  std::string title;    // a few words
  std::string caption;  // the paper's caption, restated in plain text
  // What the data depend on: a changed value invalidates the cached figure. Shown in the report.
  nlohmann::ordered_json params;
  std::vector<std::string> data_files;    // the CSV files `compute` writes
  std::vector<std::string> check_tables;  // of those, the ones `checks` reads
  std::vector<Plot> plots;
  // Writes data_files into context.dir and returns the check_tables (empty if stopped early).
  std::function<FigureTables(const FigureContext&)> compute;
  // The stated numbers this figure checks, from its tables; may compute more (design runs).
  std::function<std::vector<Check>(const FigureTables&)> checks;
  // An extension, not one of the paper's figures: reported under "Beyond the paper", its
  // checks against the literature it cites (the caption says which).
  bool beyond = false;

  // Every file a finished figure leaves: its CSV files, and a PNG and SVG per plot.
  std::vector<std::string> Outputs() const;
};

// The figure whose table gives the report's predicted-vs-measured section, and that table.
inline constexpr const char* kPredictionFigure = "relative_erros_comp";
inline constexpr const char* kPredictionTable = "relative_erros_comp.csv";

// The eight figures of the paper in its order. With `quick` the checks that need the paper's
// sizes are marked CheckStatus::kNotChecked (their values are still computed).
std::vector<FigureDefinition> PaperFigures(const Sizes& sizes, bool quick);

// The figures beyond the paper (FigureDefinition::beyond), run after the paper's:
//  - hinfScaling: ||T_0N||_inf of the leader-to-vehicle-N position transfer function against N
//    for the three architectures of Fig. scaling (analysis/frequency.h, ComputeHinfGrowth), with
//    the growth classes the introduction cites: linear for symmetric control [Veerman 2007],
//    exponential for asymmetric control [Tangerman 2012, Herman 2013], and the measured level of
//    the different asymmetries (0.5, 0.4);
//  - bodeOpt: the Bode plot of the optimized platoon of Fig. responseOpt;
//  - spreadMC: the optimized platoon with a 10% uniform spread in gx and gv over mc_seeds seeds
//    (a sweep over `seed`, study/sweep_plan.h): the distribution of E and of the half period
//    against the identical-vehicle values.
//  - presetsBraking: the model family's presets (model/presets.h) on one braking profile and
//    their ||T_0N||_inf against N (preset_figures.cc).
std::vector<FigureDefinition> ExtensionFigures(const Sizes& sizes, bool quick);

// The presetsBraking figure of ExtensionFigures.
FigureDefinition PresetComparison(const Sizes& sizes);
// delay_figures.cc: the critical sensing delay against N, the minimum headway against theta_c.
FigureDefinition CriticalDelayScaling(const Sizes& sizes);
FigureDefinition MinimumHeadwayDelay(const Sizes& sizes);

}  // namespace platoon::reproduction
