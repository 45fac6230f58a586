#include "platoon/commands/reproduce.h"

#include "platoon/reproduction/report.h"

namespace platoon::commands {

const CommandHelp& ReproduceHelp() {
  static const CommandHelp help{
      "reproduce",
      "Reproduce every figure (PNG, SVG, CSV, gnuplot script) and stated number of the paper, "
      "with a report (report.md, self-contained report.html, report.json) of paper vs computed "
      "values and pass/fail marks.",
      ""};
  return help;
}

const OptionTable<reproduction::ReproductionOptions>& ReproduceOptions() {
  static const OptionTable<reproduction::ReproductionOptions> table = [] {
    using R = reproduction::ReproductionOptions;
    OptionTable<R> t;
    AddText(t, "out", "output directory (created if missing)",
            [](R& r) -> std::string& { return r.out; });
    AddFlag(t, "quick",
            "small sizes: every figure in seconds; the checks that need the paper's sizes are "
            "reported as not checked",
            [](R& r) -> bool& { return r.quick; });
    AddFlag(t, "force", "recompute figures even when their parameters are unchanged",
            [](R& r) -> bool& { return r.force; });
    AddInteger(t, "threads", "threads for the sweeps (0: all cores)",
               [](R& r) -> int& { return r.threads; });
    return t;
  }();
  return table;
}

ReproduceRun RunReproduce(const reproduction::ReproductionOptions& options, const DrawPlot& draw,
                          const Stop& stop) {
  const auto figures = reproduction::ReproductionFigures(options);
  reproduction::ReproductionHooks hooks;
  hooks.draw = draw;
  hooks.stop = stop;
  ReproduceRun run;
  run.result = reproduction::Reproduce(options, figures, hooks);
  if (run.result.interrupted) return run;
  reproduction::WriteReport(options, figures, run.result);
  run.report = reproduction::ReportJson(options, run.result);
  return run;
}

}  // namespace platoon::commands
