#include <fmt/format.h>

#include <unistd.h>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/json.h"
#include "platoon/analysis/transient.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/study/sweep.h"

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
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto at = [nan](const std::vector<double>& v, std::size_t k) {
      return k < v.size() ? v[k] : nan;
    };
    // Empty where a value does not exist (no prediction, a window not reached).
    const auto cell = [](double x) { return std::isfinite(x) ? FormatNumber(x) : std::string(); };
    const TransientPrediction p =
        r.predicted.value_or(TransientPrediction{nan, nan, nan, nan, nan, nan, nan});
    const TransientRelativeErrors e =
        r.relative_errors.value_or(TransientRelativeErrors{nan, {}, nan});
    table += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", n, cell(p.first_amplitude),
        cell(at(m.amplitudes, 0)), cell(p.amplitude_ratio), cell(at(m.amplitude_ratios, 0)),
        cell(at(m.amplitude_ratios, 1)), cell(p.half_period),
        cell(m.half_period_found ? m.half_period : nan), cell(p.total_abs_error),
        cell(m.total_abs_error), cell(e.first_amplitude), cell(at(e.amplitude_ratios, 0)),
        cell(at(e.amplitude_ratios, 1)), cell(e.half_period), m.converged ? "true" : "false");
    if (!args.json) {
      const auto num = [](double x, int digits) {
        return std::isfinite(x) ? fmt::format("{:.{}g}", x, digits) : std::string("-");
      };
      if (r.predicted) {
        fmt::print("N = {}: c+ = {:.6g}, c- = {:.6g} vehicles/s\n", n, p.c_plus, p.c_minus);
      } else {
        fmt::print("N = {}: predictions not applicable: {}\n", n, r.prediction_reason);
      }
      fmt::print(
          "  half period T      predicted {:<14} measured {}\n"
          "  first amplitude A1 predicted {:<14} measured {}\n"
          "  ratio A2/A1        predicted {:<14} measured {}\n"
          "  ratio A3/A2        predicted {:<14} measured {}\n"
          "  total abs error E  predicted {:<14} measured {:.10g} (tail {:.2g}, {})\n"
          "  simulated to t = {:.6g} s: {}, {} steps, {:.3f} s\n",
          num(p.half_period, 8), num(m.half_period_found ? m.half_period : nan, 8),
          num(p.first_amplitude, 8), num(at(m.amplitudes, 0), 8), num(p.amplitude_ratio, 8),
          num(at(m.amplitude_ratios, 0), 8), num(p.amplitude_ratio, 8),
          num(at(m.amplitude_ratios, 1), 8), num(p.total_abs_error, 8), m.total_abs_error,
          m.tail_estimate, m.converged ? "converged" : "horizon reached", m.t_final,
          StatusName(m.status), m.stats.steps, m.stats.wall_seconds);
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
