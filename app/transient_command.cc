#include <fmt/format.h>

#include <unistd.h>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/json.h"
#include "platoon/common/output_file.h"
#include "platoon/study/sweep.h"
#include "platoon/analysis/transient.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct TransientArgs {
  FieldOptions fields;
  TransientOptions options;
  std::string n_list;
  std::string out;
  bool json = false;
};

std::vector<std::int64_t> ParseNList(const std::string& text, const PlatoonParams& base) {
  if (text.empty()) return {base.n};
  std::vector<std::int64_t> ns;
  for (double n : ParseSweepAxis("n", text, "n_list").values)
    ns.push_back(static_cast<std::int64_t>(n));
  return ns;
}

int RunTransient(const TransientArgs& args) {
  SimulationSpec spec;
  args.fields.Apply(spec);
  spec.model.Validate();
  TransientOptions options = args.options;
  options.solver.integrator = spec.solver.integrator;
  options.Validate();
  const std::vector<std::int64_t> ns = ParseNList(args.n_list, spec.model);
  std::optional<OutputFile> file;
  if (!args.out.empty()) file.emplace(args.out);
  InstallInterruptHandler();

  nlohmann::json all = nlohmann::json::array();
  std::string table =
      "n,first_amplitude_pred,first_amplitude_meas,amplitude_ratio_pred,amplitude_ratio_2_1,"
      "amplitude_ratio_3_2,half_period_pred,half_period_meas,total_abs_error_pred,"
      "total_abs_error_meas,theta_first_amplitude,theta_amplitude_ratio_2_1,"
      "theta_amplitude_ratio_3_2,theta_half_period,converged\n";
  for (std::int64_t n : ns) {
    PlatoonParams params = spec.model;
    params.n = n;
    if (ns.size() > 1 && ::isatty(2)) fmt::print(stderr, "transient: N = {} ...\n", n);
    const TransientReport r = AnalyzeTransient(params, options);
    if (Interrupted()) {
      std::cerr << "platoon: interrupted; no output written\n";
      return kExitInterrupted;
    }
    nlohmann::json j = ToJson(r);
    j["n"] = n;
    all.push_back(j);
    const auto& m = r.measured;
    const auto at = [](const std::vector<double>& v, std::size_t k) {
      return k < v.size() ? v[k] : std::numeric_limits<double>::quiet_NaN();
    };
    table += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", n,
        FormatNumber(r.predicted.first_amplitude), FormatNumber(at(m.amplitudes, 0)),
        FormatNumber(r.predicted.amplitude_ratio), FormatNumber(at(m.amplitude_ratios, 0)),
        FormatNumber(at(m.amplitude_ratios, 1)), FormatNumber(r.predicted.half_period),
        FormatNumber(m.half_period), FormatNumber(r.predicted.total_abs_error),
        FormatNumber(m.total_abs_error), FormatNumber(r.relative_errors.first_amplitude),
        FormatNumber(at(r.relative_errors.amplitude_ratios, 0)),
        FormatNumber(at(r.relative_errors.amplitude_ratios, 1)),
        FormatNumber(r.relative_errors.half_period), m.converged ? "true" : "false");
    if (!args.json) {
      fmt::print(
          "N = {}: c+ = {:.6g}, c- = {:.6g} vehicles/s\n"
          "  half period T      predicted {:<14.8g} measured {:.8g}\n"
          "  first amplitude A1 predicted {:<14.8g} measured {:.8g}\n"
          "  ratio A2/A1        predicted {:<14.8g} measured {:.8g}\n"
          "  ratio A3/A2        predicted {:<14.8g} measured {:.8g}\n"
          "  total abs error E  predicted {:<14.8g} measured {:.10g} (tail {:.2g}, {})\n"
          "  simulated to t = {:.6g} s: {}, {} steps, {:.3f} s\n",
          n, r.predicted.c_plus, r.predicted.c_minus, r.predicted.half_period, m.half_period,
          r.predicted.first_amplitude, at(m.amplitudes, 0), r.predicted.amplitude_ratio,
          at(m.amplitude_ratios, 0), r.predicted.amplitude_ratio, at(m.amplitude_ratios, 1),
          r.predicted.total_abs_error, m.total_abs_error, m.tail_estimate,
          m.converged ? "converged" : "horizon reached", m.t_final, StatusName(m.status),
          m.stats.steps, m.stats.wall_seconds);
    }
  }
  if (file) {
    file->stream() << table;
    file->Commit();
  }
  if (args.json) {
    std::cout << (ns.size() == 1 && args.n_list.empty() ? all[0] : all).dump(2) << '\n';
  }
  return kExitOk;
}

}  // namespace

Runner AddTransientCommand(CLI::App& app) {
  auto args = std::make_shared<TransientArgs>();
  CLI::App* cmd = app.add_subcommand(
      "transient",
      "Predicted (Theorem velocities-3rd-order, eq. totalErrEst) versus measured transient of "
      "the leader step of the path platoon: half period T, amplitudes A_k, total absolute "
      "error E.");
  args->fields.Register(*cmd, {FieldGroup::kModel}, {"integrator"});
  cmd->add_option("--amplitudes", args->options.amplitudes, "number K of amplitudes A_1..A_K")
      ->capture_default_str();
  cmd->add_option("--error-rtol", args->options.error_rtol,
                  "relative accuracy of E: stop once the estimated tail is below it")
      ->capture_default_str();
  cmd->add_option("--horizon", args->options.horizon,
                  "latest simulated time [s]; 0: 400 predicted half periods")
      ->capture_default_str();
  cmd->add_option("--rtol", args->options.solver.rtol, "relative tolerance of the integrator")
      ->capture_default_str();
  cmd->add_option("--atol", args->options.solver.atol, "absolute tolerance of the integrator [m]")
      ->capture_default_str();
  cmd->add_option("--n-list", args->n_list,
                  "comma-separated N values (e.g. 25,50,100,200): the table of Fig. "
                  "relative_erros_comp");
  cmd->add_option("--out", args->out, "CSV table of predicted and measured values, one row per N");
  cmd->add_flag("--json", args->json,
                "JSON {predicted, measured, relative_errors} (an array with --n-list)");
  return [args]() { return RunTransient(*args); };
}

}  // namespace platoon::cli
