#include "platoon/commands/transient.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>

#include "platoon/analysis/applicability.h"
#include "platoon/commands/model_json.h"
#include "platoon/common/output_file.h"
#include "platoon/io/simulation_json.h"
#include "platoon/io/transient_json.h"
#include "platoon/simulation/run_limits.h"
#include "platoon/study/sweep.h"

namespace platoon::commands {
namespace {

std::vector<std::int64_t> Sizes(const TransientRequest& request) {
  if (request.n_list.empty()) return {request.spec.model.n};
  std::vector<std::int64_t> ns;
  for (double n : ParseSweepAxis("n", request.n_list, "n_list").values) {
    ns.push_back(static_cast<std::int64_t>(n));
  }
  return ns;
}

}  // namespace

const CommandHelp& TransientHelp() {
  static const CommandHelp help{
      "transient",
      "Predicted (Theorem velocities-3rd-order, eq. totalErrEst) versus measured transient of "
      "the leader step of the path platoon: half period T, amplitudes A_k, total absolute "
      "error E.",
      ""};
  return help;
}

const OptionTable<TransientRequest>& TransientOptionsTable() {
  static const OptionTable<TransientRequest> table = [] {
    using R = TransientRequest;
    OptionTable<R> t;
    AddSimulationFields(t, &R::spec, {FieldGroup::kModel},
                        {"integrator", "active_window", "disturbance"});
    AddInteger(t, "amplitudes", "number K of amplitudes A_1..A_K",
               [](R& r) -> int& { return r.options.amplitudes; });
    AddReal(t, "error_rtol", "relative accuracy of E: stop once the estimated tail is below it",
            [](R& r) -> double& { return r.options.error_rtol; });
    AddReal(t, "horizon", "latest simulated time [s]; 0: 400 predicted half periods",
            [](R& r) -> double& { return r.options.horizon; });
    AddReal(t, "rtol", "relative tolerance of the integrator",
            [](R& r) -> double& { return r.options.solver.rtol; });
    AddReal(t, "atol", "absolute tolerance of the integrator [m]",
            [](R& r) -> double& { return r.options.solver.atol; });
    AddText(t, "n_list",
            "comma-separated N values (e.g. 25,50,100,200) or start:stop:count: the table of "
            "Fig. relative_erros_comp",
            [](R& r) -> std::string& { return r.n_list; });
    AddText(t, "out", "CSV table of predicted and measured values, one row per N",
            [](R& r) -> std::string& { return r.out; });
    return t;
  }();
  return table;
}

TransientRun RunTransient(const TransientRequest& request, const Stop& stop,
                          const TransientCallbacks& callbacks) {
  // The vehicles are resolved for each N (the table and the spread laid over that size), and
  // every N is checked before any run: a message names what was given and the N of the list,
  // never the arrays of the unused default n.
  const std::vector<std::int64_t> ns = Sizes(request);
  std::vector<PlatoonParams> platoons;
  for (std::int64_t n : ns) {
    SimulationSpec spec = request.spec;
    spec.model.n = n;
    platoons.push_back(spec.ResolvedModel());
    platoons.back().Validate();
    RequireApplies(TransientApplies(platoons.back()), "the leader-step transient");
  }
  TransientOptions options = request.options;
  options.solver.integrator = request.spec.solver.integrator;
  options.solver.active_window = request.spec.solver.active_window;
  options.disturbances = request.spec.scenario.disturbances;
  options.Validate();
  for (const PlatoonParams& params : platoons) {
    RequireTractableRun(params, options.disturbances, options.solver);
    Scenario disturbed;
    disturbed.disturbances = options.disturbances;
    disturbed.Validate(params);
  }
  std::optional<OutputFile> file;
  if (!request.out.empty()) file.emplace(request.out);
  TransientRun run;
  for (std::size_t k = 0; k < ns.size(); ++k) {
    const std::int64_t n = ns[k];
    const PlatoonParams& params = platoons[k];
    if (callbacks.start) callbacks.start(n, ns.size());
    TransientReport report = AnalyzeTransient(params, options, stop);
    if (stop && stop()) {
      run.stopped = true;
      return run;
    }
    run.points.push_back({n, std::move(report), params});
    if (callbacks.done) callbacks.done(run.points.back());
  }
  if (file) {
    file->stream() << TransientTableHeader();
    for (const TransientPoint& p : run.points) file->stream() << TransientTableRow(p);
    file->Commit();
  }
  return run;
}

nlohmann::json ToJson(const TransientPoint& point) {
  nlohmann::json j = ToJson(point.report);
  j["n"] = point.n;
  return j;
}

nlohmann::json ToJson(const TransientRequest& request, const TransientRun& run) {
  const bool single = request.n_list.empty() && run.points.size() == 1;
  const auto point = [&](const TransientPoint& p) {
    nlohmann::json j = ToJson(p);
    std::string csv;
    if (!request.out.empty()) {
      csv = single ? VehiclesCsvPath(request.out)
                   : fmt::format("{}.n{}.vehicles.csv", request.out, p.n);
    }
    j["parameters"] = ModelJson(p.params, request.spec.variation, csv);
    if (!request.spec.scenario.disturbances.empty()) {
      j["parameters"]["disturbances"] = ToJson(request.spec.scenario.disturbances);
    }
    return j;
  };
  if (single) return point(run.points[0]);
  nlohmann::json all = nlohmann::json::array();
  for (const TransientPoint& p : run.points) all.push_back(point(p));
  return all;
}

std::string TransientTableHeader() {
  return "n,first_amplitude_pred,first_amplitude_meas,amplitude_ratio_pred,amplitude_ratio_2_1,"
         "amplitude_ratio_3_2,half_period_pred,half_period_meas,total_abs_error_pred,"
         "total_abs_error_meas,theta_first_amplitude,theta_amplitude_ratio_2_1,"
         "theta_amplitude_ratio_3_2,theta_half_period,converged,status\n";
}

std::string TransientTableRow(const TransientPoint& point) {
  const TransientReport& r = point.report;
  const TransientMeasurement& m = r.measured;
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
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", point.n,
                     cell(p.first_amplitude), cell(at(m.amplitudes, 0)), cell(p.amplitude_ratio),
                     cell(at(m.amplitude_ratios, 0)), cell(at(m.amplitude_ratios, 1)),
                     cell(p.half_period), cell(m.half_period_found ? m.half_period : nan),
                     cell(p.total_abs_error), cell(m.total_abs_error), cell(e.first_amplitude),
                     cell(at(e.amplitude_ratios, 0)), cell(at(e.amplitude_ratios, 1)),
                     cell(e.half_period), m.converged ? "true" : "false",
                     StatusName(m.status));
}

}  // namespace platoon::commands
