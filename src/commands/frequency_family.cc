// `frequency` for the model family (analysis/family_frequency.h): any member but the paper's,
// or output gamma for any member. The input is the leader's position; the outputs are the
// positions, T_i = Z_i / Z_0, or the string-stability ratios, Gamma_i = Z_i / Z_{i-1}.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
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
// The phase is continuous (unwrapped) rather than principal; a delayed member's falls without
// bound (e^{-j w tau} per vehicle): arg T_i = sum_{j <= i} arg Gamma_j (Gamma_1 = T_1), each
// arg Gamma_j followed along the grid from its principal value at the first frequency (where
// Gamma_j is near its steady state 1). Each interval between two grid points is first cut into
// pieces of at most pi / (8 tau) rad/s (tau = FamilyDelaySpan), in which the delays turn
// e^{-j w tau} by at most pi / 8, so that their turn cannot alias to a small principal
// difference; each piece is then halved (up to 30 times, one solve each for all vehicles)
// while some Gamma_j turns by more than pi / 4 in it. The automatic grid's steps are already
// at most pi / (8 tau) (family_frequency.h), so it needs neither in the common case.
bool FamilyBode(const PlatoonParams& model, bool gamma, const std::vector<std::int64_t>& vehicles,
                const FamilyFrequencyOptions& options, const std::vector<double>& explicit_omega,
                const Stop& stop, BodeTable& table) {
  const FamilyTransfer tf(model);
  const std::vector<double> grid =
      explicit_omega.empty() ? FamilyFrequencyGrid(options, model) : explicit_omega;
  std::vector<std::complex<double>> t;
  const auto solve = [&](double w, std::vector<std::complex<double>>& out) {
    if (!tf.EvaluateAll({0.0, w}, out)) {
      throw std::runtime_error(fmt::format(
          "{}: the transfer functions at omega = {} rad/s are not finite (a pole on the axis, or "
          "|T_i| beyond the range of double): no Bode table",
          kRoute, FormatNumber(w)));
    }
  };
  std::int64_t last = 0;
  for (const std::int64_t v : vehicles) last = std::max(last, v);
  const auto ratio_args = [&](const std::vector<std::complex<double>>& x, std::vector<double>& arg) {
    arg.resize(static_cast<std::size_t>(last));
    for (std::int64_t j = 1; j <= last; ++j) {
      arg[j - 1] = std::arg(j == 1 ? x[0] : x[j - 1] / x[j - 2]);
    }
  };
  std::vector<double> unwrapped;
  // The turn of every arg Gamma_j from w = a (principal args arg_a) to b (arg_b).
  std::vector<std::complex<double>> mid_t;
  const auto turn = [&](auto&& self, double a, const std::vector<double>& arg_a, double b,
                        const std::vector<double>& arg_b, int depth, std::vector<double>& total) -> void {
    bool fine = true;
    for (std::size_t j = 0; j < arg_a.size(); ++j) {
      if (std::abs(std::remainder(arg_b[j] - arg_a[j], 2.0 * M_PI)) > M_PI / 4) fine = false;
    }
    const double m = std::sqrt(a * b);
    if (fine || depth >= 30 || !(a < m && m < b)) {
      for (std::size_t j = 0; j < arg_a.size(); ++j) {
        total[j] += std::remainder(arg_b[j] - arg_a[j], 2.0 * M_PI);
      }
      return;
    }
    solve(m, mid_t);
    std::vector<double> arg_m;
    ratio_args(mid_t, arg_m);
    self(self, a, arg_a, m, arg_m, depth + 1, total);
    self(self, m, arg_m, b, arg_b, depth + 1, total);
  };
  const double span = FamilyDelaySpan(model);
  // The turn from grid[j - 1] to grid[j] in pieces of at most pi / (8 span).
  std::vector<double> piece_arg, next_arg;
  const auto advance = [&](double a, const std::vector<double>& arg_a, double b,
                           const std::vector<double>& arg_b) {
    const double pieces = std::ceil((b - a) * span / (M_PI / 8));
    const auto count = static_cast<std::int64_t>(std::max(1.0, pieces));
    piece_arg = arg_a;
    double from = a;
    for (std::int64_t k = 1; k <= count; ++k) {
      const double to = k == count ? b : a + (b - a) * static_cast<double>(k) / static_cast<double>(count);
      if (k == count) {
        next_arg = arg_b;
      } else {
        solve(to, mid_t);
        ratio_args(mid_t, next_arg);
      }
      turn(turn, from, piece_arg, to, next_arg, 0, unwrapped);
      piece_arg = next_arg;
      from = to;
    }
  };
  std::vector<double> arg_prev, arg_now;
  return FillBodeRows(vehicles, grid, stop,
                      [&](std::size_t j, std::vector<std::complex<double>>& logs) {
                        solve(grid[j], t);
                        ratio_args(t, arg_now);
                        if (j == 0) {
                          unwrapped = arg_now;
                        } else {
                          advance(grid[j - 1], arg_prev, grid[j], arg_now);
                        }
                        arg_prev = arg_now;
                        for (std::size_t c = 0; c < vehicles.size(); ++c) {
                          const auto i = static_cast<std::size_t>(vehicles[c]);
                          const std::complex<double> ti = t[i - 1];
                          const bool ratio = gamma && i >= 2;
                          logs[c] = std::log(ratio ? ti / t[i - 2] : ti);
                          double phase = unwrapped[i - 1];
                          if (!ratio) {
                            phase = 0.0;
                            for (std::size_t k = 0; k < i; ++k) phase += unwrapped[k];
                          }
                          logs[c] = {logs[c].real(), phase};
                        }
                        return true;
                      },
                      table);
}

// --min-headway: the search of analysis/minimum_headway.h, nothing else.
FrequencyRun RunMinimumHeadway(const FrequencyRequest& request, const FamilyFrequencyOptions& grid,
                               FrequencyRun run) {
  const auto refuse = [](std::string_view field, const std::string& value) {
    ThrowInvalid(field, fmt::format("\"{}\"", value),
                 "does not combine with min_headway (which reports the smallest string-stable h)");
  };
  if (!request.n_list.empty()) refuse("n_list", request.n_list);
  if (!request.vehicles.empty()) refuse("vehicles", request.vehicles);
  if (!request.out.empty()) refuse("out", request.out);
  if (!request.plot.empty()) refuse("plot", request.plot);
  if (request.output != "position") refuse("output", request.output);
  MinimumHeadwayOptions options;
  options.cap = request.headway_cap;
  options.frequency = grid;
  run.headway = FindMinimumHeadway(run.params, options);
  return run;
}

}  // namespace

FrequencyRun RunFamilyFrequency(const FrequencyRequest& request, const FrequencyOptions& grid,
                                bool bode, const DrawBode& draw, const Stop& stop) {
  FrequencyRun run;
  run.params = RunModel(request);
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
  const std::vector<double> explicit_omega = ExplicitOmega(request);
  if (request.min_headway) return RunMinimumHeadway(request, options, std::move(run));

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
    const PlatoonOfSize of_size = ModelOfSize(request);
    for (const std::int64_t n : ns) of_size(n).Validate();
    std::optional<OutputFile> file;
    if (!request.out.empty()) file.emplace(request.out);
    run.growth = ComputeFamilyHinfGrowth(model, ns, options, stop, of_size);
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
    return FamilyBode(model, run.gamma, vehicles, options, explicit_omega, stop, table);
  });
  return run;
}

nlohmann::json FamilyJson(const FrequencyRequest& request, const FrequencyRun& run) {
  if (run.headway) {
    const MinimumHeadway& m = *run.headway;
    nlohmann::json j;
    j["n"] = run.params.n;
    j["model"] = ToJson(run.params);
    j["min_headway"] = m.min_headway ? nlohmann::json(*m.min_headway) : nlohmann::json(nullptr);
    j["min_headway_attained"] = m.min_headway ? nlohmann::json(m.attained) : nlohmann::json(nullptr);
    j["headway_lower"] = m.min_headway ? nlohmann::json(m.lower) : nlohmann::json(nullptr);
    j["headway_cap"] = m.cap;
    j["headway_tolerance"] = m.rtol;
    j["string_stable_tolerance"] = 1e-9;
    if (m.at_minimum && m.at_minimum->string_stable) {
      const FamilyFrequency& f = *m.at_minimum;
      j["at_min_headway"] = {{"worst_vehicle", f.worst.vehicle},
                             {"sup_gamma", f.worst.value},
                             {"frequency", f.worst.frequency},
                             {"points", f.points}};
    }
    if (!m.reason.empty()) j["reason"] = m.reason;
    j["analyses"] = m.analyses;
    return j;
  }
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
