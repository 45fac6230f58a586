// `frequency` for the model family (analysis/family_frequency.h): any member but the paper's,
// or output gamma for any member. The input is the leader's position; the outputs are the
// positions, T_i = Z_i / Z_0, or the string-stability ratios, Gamma_i = Z_i / Z_{i-1}.

#include <fmt/format.h>

#include <complex>
#include <optional>
#include <stdexcept>

#include "frequency_internal.h"
#include "platoon/analysis/applicability.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/io/params_json.h"

namespace platoon::commands::detail {
namespace {

constexpr std::string_view kRoute = "the model family's frequency analysis";

[[noreturn]] void Refuse(std::string_view field, const std::string& value, std::string_view rule) {
  ThrowInvalid(field, fmt::format("\"{}\"", value), fmt::format("{} {}", kRoute, rule));
}

// The Bode table of T_i (or Gamma_i) for the chosen vehicles: one banded solve per frequency.
bool FamilyBode(const PlatoonParams& model, bool gamma, const std::vector<std::int64_t>& vehicles,
                const FamilyFrequencyOptions& options, const Stop& stop, BodeTable& table) {
  const FamilyTransfer tf(model);
  const std::vector<double> grid = FamilyFrequencyGrid(options);
  std::vector<std::complex<double>> t;
  return FillBodeRows(vehicles, grid, stop,
                      [&](std::size_t j, std::vector<std::complex<double>>& logs) {
                        if (!tf.EvaluateAll({0.0, grid[j]}, t)) {
                          throw std::runtime_error(fmt::format(
                              "{}: the transfer functions at omega = {} rad/s are not finite (a "
                              "pole on the axis, or |T_i| beyond the range of double): no Bode "
                              "table",
                              kRoute, FormatNumber(grid[j])));
                        }
                        for (std::size_t c = 0; c < vehicles.size(); ++c) {
                          const auto i = static_cast<std::size_t>(vehicles[c]);
                          const std::complex<double> ti = t[i - 1];
                          logs[c] = std::log(gamma && i >= 2 ? ti / t[i - 2] : ti);
                        }
                        return true;
                      },
                      table);
}

}  // namespace

FrequencyRun RunFamilyFrequency(const FrequencyRequest& request, const FrequencyOptions& grid,
                                bool bode, const DrawBode& draw, const Stop& stop) {
  FrequencyRun run;
  run.params = request.spec.ResolvedModel();
  const PlatoonParams& model = run.params;
  RequireApplies(FamilyFrequencyApplies(model), kRoute);
  if (request.input != "leader") {
    Refuse("input", request.input,
           "takes the leader's position as its input (input leader); a force on one vehicle is "
           "not an input of the model family");
  }
  run.input = FrequencyInput::Parse("input", request.input);
  run.gamma = request.output == "gamma";
  if (!run.gamma && request.output != "position") {
    Refuse("output", request.output,
           "has the outputs position (T_i = Z_i / Z_0) and gamma (Gamma_i = Z_i / Z_{i-1})");
  }
  if (request.stability != "auto") {
    Refuse("stability", request.stability,
           "decides stability its own way (vehicle blocks for predecessor following, else the "
           "argument principle on det P(j omega)): only auto");
  }
  FamilyFrequencyOptions options;
  options.omega_min = grid.omega_min;
  options.omega_max = grid.omega_max;
  options.points = grid.points;
  options.Validate();

  if (!request.n_list.empty()) {
    run.growth_mode = run.family_growth = true;
    if (!request.vehicles.empty()) {
      ThrowInvalid("vehicles", fmt::format("\"{}\"", request.vehicles),
                   "does not combine with n_list (each size reports ||T_{0,N}||_inf)");
    }
    if (!request.plot.empty()) {
      ThrowInvalid("plot", fmt::format("\"{}\"", request.plot), "does not combine with n_list");
    }
    if (run.gamma) Refuse("output", request.output, "reports ||T_{0,N}||_inf with n_list: output position");
    const std::vector<std::int64_t> ns = Sizes(request);
    for (const std::int64_t n : ns) {
      PlatoonParams p = model;
      p.n = n;
      p.Validate();
    }
    std::optional<OutputFile> file;
    if (!request.out.empty()) file.emplace(request.out);
    run.growth = ComputeFamilyHinfGrowth(model, ns, options, stop);
    if (run.growth.stopped) {
      run.stopped = true;
      return run;
    }
    if (file) {
      WriteGrowthCsv(file->stream(), run.growth);
      file->Commit();
    }
    return run;
  }

  const std::vector<std::int64_t> vehicles = ParseVehicleList(request.vehicles, 1, model.n);
  std::optional<OutputFile> file;
  if (!request.out.empty()) file.emplace(request.out);
  if (!request.plot.empty()) OutputFile probe(request.plot, "plot");
  run.family = ComputeFamilyFrequency(model, options);
  if (stop && stop()) {
    run.stopped = true;
    return run;
  }
  run.stopped = !FinishBode(request, bode, file, draw, run, [&](BodeTable& table) {
    return FamilyBode(model, run.gamma, vehicles, options, stop, table);
  });
  return run;
}

nlohmann::json FamilyJson(const FrequencyRequest& request, const FrequencyRun& run) {
  if (run.family_growth) {
    nlohmann::json j = GrowthJson(run.growth);
    j["model"] = ToJson(run.params);
    return j;
  }
  const FamilyFrequency& f = *run.family;
  nlohmann::json j;
  j["n"] = run.params.n;
  j["model"] = ToJson(run.params);
  j["input"] = "leader";
  j["output"] = run.gamma ? "gamma" : "position";
  j["stable"] = f.stability.stable ? nlohmann::json(*f.stability.stable) : nlohmann::json(nullptr);
  j["stability_method"] = std::string(StabilityBasisName(f.stability.method));
  j["unstable_poles"] = f.stability.unstable_poles >= 0 ? nlohmann::json(f.stability.unstable_poles)
                                                        : nlohmann::json(nullptr);
  j["max_real"] = NumberOrNull(f.stability.max_real);
  j["hinf_norm"] = NumberOrNull(f.hinf_norm);
  j["peak_frequency"] = f.hinf_norm ? nlohmann::json(f.peak_frequency) : nlohmann::json(nullptr);
  j["string_stable"] = f.string_stable ? nlohmann::json(*f.string_stable) : nlohmann::json(nullptr);
  if (f.string_stable) {
    nlohmann::json per = nlohmann::json::array();
    for (const GammaPeak& g : f.gamma) {
      per.push_back({{"vehicle", g.vehicle}, {"sup_gamma", g.value}, {"frequency", g.frequency}});
    }
    j["string_stability"] = {{"identical_predecessor_following", f.identical_following},
                             {"worst_vehicle", f.worst.vehicle},
                             {"worst_value", f.worst.value},
                             {"worst_frequency", f.worst.frequency},
                             {"per_vehicle", per}};
  }
  if (!f.reason.empty()) j["reason"] = f.reason;
  if (!f.string_stable && f.reason.empty()) j["reason"] = "N = 1: no ratio Gamma_i with i >= 2";
  j["evaluations"] = f.evaluations;
  AddGridAndFiles(request, f.omega_min, f.omega_max, f.points, j);
  return j;
}

}  // namespace platoon::commands::detail
