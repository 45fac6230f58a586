#include "platoon/commands/frequency.h"

#include "platoon/analysis/unwrapped_phase.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <sstream>

#include "frequency_internal.h"
#include "platoon/analysis/unwrapped_phase.h"
#include "platoon/common/output_file.h"
#include "platoon/common/sample_csv.h"
#include "platoon/common/validation.h"
#include "platoon/io/params_json.h"
#include "platoon/model/vehicle_params.h"
#include "platoon/study/sweep.h"

namespace platoon::commands {
namespace {

// "LO:HI:COUNT", log-spaced [rad/s].
FrequencyOptions ParseOmega(const std::string& text) {
  FrequencyOptions o;
  // A list (detail::ExplicitOmega) sets the Bode rows only: the norms keep the automatic grid.
  if (text.empty() || text.find(':') == std::string::npos) return o;
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  if (parts.size() != 3) {
    ThrowInvalid("omega", fmt::format("\"{}\"", text), "must be LO:HI:COUNT (rad/s, log-spaced)");
  }
  const double lo = ParseNumber("omega", parts[0]), hi = ParseNumber("omega", parts[1]);
  const double count = ParseNumber("omega", parts[2]);
  if (!(lo > 0) || !std::isfinite(lo) || !std::isfinite(hi)) {
    ThrowInvalid("omega", fmt::format("\"{}\"", text), "LO must be a finite number > 0");
  }
  if (!(lo < hi)) ThrowInvalid("omega", fmt::format("\"{}\"", text), "LO must be < HI");
  if (!(count >= 2 && count <= 1e7 && count == std::floor(count))) {
    ThrowInvalid("omega", fmt::format("\"{}\"", text), "COUNT must be a whole number in [2, 1e7]");
  }
  o.omega_min = lo;
  o.omega_max = hi;
  o.points = static_cast<std::int64_t>(count);
  return o;
}

StabilityMethod ParseStability(const std::string& text) {
  if (text == "auto") return StabilityMethod::kAuto;
  if (text == "argument") return StabilityMethod::kArgument;
  if (text == "dense") return StabilityMethod::kDense;
  ThrowInvalid("stability", fmt::format("\"{}\"", text), "must be auto, argument or dense");
}

// ln G_i(j omega) of the chosen vehicles on the grid: one banded solve per frequency when many
// vehicles are asked, the single-vehicle recurrences otherwise (and where |G| leaves the range
// of double). Returns false when stopped.
bool FillBode(const TransferFunction& tf, const std::vector<std::int64_t>& vehicles,
              std::vector<double> grid, const Stop& stop, BodeTable& table) {
  std::vector<std::complex<double>> all;
  const bool banded = vehicles.size() > 4;
  const bool filled = detail::FillBodeRows(
      vehicles, grid, stop,
      [&](std::size_t j, std::vector<std::complex<double>>& logs) {
        const bool ok = banded && tf.EvaluateAll({0.0, grid[j]}, all);
        for (std::size_t c = 0; c < vehicles.size(); ++c) {
          const std::int64_t v = vehicles[c];
          logs[c] = ok ? std::log(all[static_cast<std::size_t>(v - tf.first_vehicle())])
                       : tf.Log(grid[j], v);
        }
        return true;
      },
      table);
  if (!filled) return false;
  // The phase unwrapped along the grid (UnwrappedPhaseDegrees), as MATLAB's bode and
  // python-control report it: a platoon's phase falls by many turns across the grid.
  const std::size_t columns = vehicles.size();
  std::vector<double> principal(table.omega.size());
  for (std::size_t c = 0; c < columns; ++c) {
    if (stop && stop()) return false;
    for (std::size_t j = 0; j < principal.size(); ++j) principal[j] = table.phase[j * columns + c];
    const std::vector<double> phase =
        UnwrappedPhaseDegrees(tf, vehicles[c], table.omega, principal);
    for (std::size_t j = 0; j < phase.size(); ++j) table.phase[j * columns + c] = phase[j];
  }
  return true;
}

nlohmann::json NormJson(const VehicleNorm& v, bool present) {
  nlohmann::json j;
  j["vehicle"] = v.vehicle;
  j["hinf_norm"] = present ? detail::NumberOrNull(v.hinf_norm) : nlohmann::json(nullptr);
  j["log_hinf_norm"] =
      present && std::isfinite(v.log_hinf_norm) ? nlohmann::json(v.log_hinf_norm) : nullptr;
  j["peak_frequency"] =
      present && std::isfinite(v.peak_frequency) ? nlohmann::json(v.peak_frequency) : nullptr;
  if (present && std::isinf(v.peak_frequency)) j["peak_at_infinity"] = true;
  return j;
}

}  // namespace

namespace detail {

std::vector<std::int64_t> ParseVehicleList(const std::string& text, std::int64_t first,
                                           std::int64_t last) {
  if (text.empty()) return {last};
  std::vector<std::int64_t> list;
  if (text == "all") {
    for (std::int64_t i = first; i <= last; ++i) list.push_back(i);
    return list;
  }
  std::stringstream ss(text);
  // Vehicle indices are integers as written: "3.0" is refused, as a float where an integer is
  // meant.
  for (std::string item; std::getline(ss, item, ',');) {
    const std::size_t begin = std::min(item.find_first_not_of(" \t"), item.size());
    const std::size_t end = item.find_last_not_of(" \t") + 1;
    const std::string_view digits = std::string_view(item).substr(begin, end - begin);
    std::int64_t v = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() ||
        v < first || v > last) {
      ThrowInvalid("vehicles", fmt::format("\"{}\"", text),
                   fmt::format("every vehicle must be an integer in {}..{}", first, last));
    }
    list.push_back(v);
  }
  if (list.empty()) ThrowInvalid("vehicles", "\"\"", "must list at least one vehicle");
  return list;
}

std::vector<double> ExplicitOmega(const FrequencyRequest& request) {
  const bool list = !request.omega.empty() && request.omega.find(':') == std::string::npos;
  if (!request.omega_file.empty() && !request.omega.empty()) {
    ThrowInvalid("omega_file", fmt::format("\"{}\"", request.omega_file),
                 "does not combine with omega (give the frequencies one way)");
  }
  std::vector<double> w;
  if (!request.omega_file.empty()) {
    w = ReadValueCsv("omega_file", request.omega_file, "omega");
  } else if (list) {
    std::stringstream ss(request.omega);
    for (std::string item; std::getline(ss, item, ',');) w.push_back(ParseNumber("omega", item));
  } else {
    return w;
  }
  const std::string field = list ? "omega" : "omega_file";
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (!(std::isfinite(w[k]) && w[k] > 0)) {
      ThrowInvalid(fmt::format("{}[{}]", field, k), w[k],
                   "every frequency must be a finite number > 0 [rad/s]");
    }
  }
  if (w.size() > 10'000'000) {
    ThrowInvalid(field, fmt::format("{} frequencies", w.size()), "must hold at most 1e7");
  }
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  if (!request.n_list.empty()) {
    ThrowInvalid(field, list ? fmt::format("\"{}\"", request.omega) : request.omega_file,
                 "a list of frequencies sets the Bode rows, which n_list does not write (give "
                 "LO:HI:COUNT for the norms' search grid)");
  }
  if (request.min_headway) {
    ThrowInvalid(field, list ? fmt::format("\"{}\"", request.omega) : request.omega_file,
                 "a list of frequencies sets the Bode rows, which min_headway does not write");
  }
  return w;
}

std::vector<std::int64_t> Sizes(const FrequencyRequest& request) {
  std::vector<std::int64_t> ns;
  for (double n : ParseSweepAxis("n", request.n_list, "n_list").values) {
    ns.push_back(static_cast<std::int64_t>(n));
  }
  return ns;
}

PlatoonOfSize ModelOfSize(const FrequencyRequest& request) {
  return [&spec = request.spec](std::int64_t n) {
    PlatoonParams member = spec.model;
    member.n = n;
    return ResolveVehicles(member, spec.variation);
  };
}

PlatoonParams RunModel(const FrequencyRequest& request) {
  if (request.n_list.empty()) return request.spec.ResolvedModel();
  return ModelOfSize(request)(Sizes(request).front());
}

nlohmann::json NumberOrNull(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

void WriteGrowthCsv(std::ostream& os, const HinfGrowth& growth) {
  os << "n,hinf_norm,log_hinf_norm,peak_frequency\n";
  for (const GrowthPoint& p : growth.points) {
    const bool has = p.reason.empty();
    os << fmt::format("{},{},{},{}\n", p.n, has && p.hinf_norm ? FormatNumber(*p.hinf_norm) : "",
                      has ? FormatNumber(p.log_hinf_norm) : "",
                      has ? FormatNumber(p.peak_frequency) : "");
  }
}

nlohmann::json GrowthJson(const HinfGrowth& g) {
  nlohmann::json j;
  j["points"] = nlohmann::json::array();
  for (const GrowthPoint& p : g.points) {
    nlohmann::json point;
    point["n"] = p.n;
    const bool has = p.reason.empty();
    point["hinf_norm"] = has ? NumberOrNull(p.hinf_norm) : nlohmann::json(nullptr);
    point["log_hinf_norm"] = has ? nlohmann::json(p.log_hinf_norm) : nlohmann::json(nullptr);
    point["peak_frequency"] = has && std::isfinite(p.peak_frequency)
                                  ? nlohmann::json(p.peak_frequency)
                                  : nlohmann::json(nullptr);
    if (!has) point["reason"] = p.reason;
    j["points"].push_back(point);
  }
  if (g.growth) {
    j["growth"] = {{"class", std::string(GrowthClassName(g.growth->growth_class))},
                   {"exponent", g.growth->exponent},
                   {"rate", g.growth->rate}};
  } else {
    j["growth"] = nullptr;
    j["reason"] = g.reason;
  }
  return j;
}

bool FillBodeRows(const std::vector<std::int64_t>& vehicles, std::vector<double> grid,
                  const Stop& stop,
                  const std::function<bool(std::size_t j, std::vector<std::complex<double>>& logs)>&
                      logs_at,
                  BodeTable& table) {
  const std::size_t columns = vehicles.size();
  table.vehicles = vehicles;
  table.mag.resize(grid.size() * columns);
  table.phase.resize(grid.size() * columns);
  table.log_mag.resize(grid.size() * columns);
  std::vector<std::complex<double>> logs(columns);
  for (std::size_t j = 0; j < grid.size(); ++j) {
    if (stop && j % 64 == 0 && stop()) return false;
    if (!logs_at(j, logs)) return false;
    for (std::size_t c = 0; c < columns; ++c) {
      const std::size_t k = j * columns + c;
      table.log_mag[k] = logs[c].real();
      table.mag[k] = std::exp(logs[c].real());
      table.phase[k] = logs[c].imag() * 180.0 / std::numbers::pi;
    }
  }
  table.omega = std::move(grid);
  return true;
}

void AddGridAndFiles(const FrequencyRequest& request, double omega_min, double omega_max,
                     std::int64_t points, nlohmann::json& j) {
  j["omega_min"] = omega_min;
  j["omega_max"] = omega_max;
  j["points"] = points;
  j["out"] = request.out.empty() ? nlohmann::json(nullptr) : nlohmann::json(request.out);
  j["plot"] = request.plot.empty() ? nlohmann::json(nullptr) : nlohmann::json(request.plot);
}

bool FinishBode(const FrequencyRequest& request, bool bode, std::optional<OutputFile>& file,
                const DrawBode& draw, FrequencyRun& run,
                const std::function<bool(BodeTable& table)>& fill) {
  if (!bode && !file && request.plot.empty()) return true;
  if (!fill(run.bode)) return false;
  if (file) {
    WriteBodeCsv(file->stream(), run.bode);
    file->Commit();
  }
  if (!request.plot.empty() && draw) draw(request.plot, BodeTitle(run), run.bode);
  return true;
}

}  // namespace detail

const CommandHelp& FrequencyHelp() {
  static const CommandHelp help{
      "frequency",
      "Transfer functions G_i(s) of the platoon from the leader's position or a force on one "
      "vehicle to each vehicle's position, spacing error or gap: Bode data (out), Bode plot "
      "(plot), H-infinity norms with their peak frequencies, local string stability (output "
      "gap) and the growth of the norm with N (n_list).",
      "Laplace domain of eq. vehmod: (s^3 + a s^2) Z_i + gx (Lx Z)_i + s gv (Lv Z)_i = s D_i "
      "(order 3; order 2: s^2 Z_i + ... = D_i); with leader coupling W every follower row also "
      "holds W (Z_i - Z_0) (path only). ||G||_inf = sup over omega >= 0 of |G(j omega)|, from "
      "the grid, omega = 0 and omega -> inf, every local maximum refined by Brent's method; it "
      "exists only when every pole is in the open left half plane. The ring's position output "
      "keeps the mean motion's pole at s = 0 (no norm); use error or gap. Phases are unwrapped "
      "(continuous along the grid, as MATLAB's bode and python-control give them): the principal "
      "value in (-180, 180] at the first omega, then every turn between grid points counted, "
      "followed by bisection where it exceeds 45 degrees (docs/delays.md for the delays)."};
  return help;
}

const OptionTable<FrequencyRequest>& FrequencyOptionsTable() {
  static const OptionTable<FrequencyRequest> table = [] {
    using R = FrequencyRequest;
    OptionTable<R> t;
    AddSimulationFields(t, &R::spec, {FieldGroup::kModel});
    AddText(t, "input",
            "leader (the leader's position Z_0; path only) or disturbance:J (the force d_J on "
            "vehicle J: path 1..N, ring 0..N)",
            [](R& r) -> std::string& { return r.input; });
    AddText(t, "output",
            "position (Z_i), error (Z_0 - Z_i, the spacing error e_i), gap (Z_{i-1} - Z_i) or "
            "gamma (Z_i / Z_{i-1}, the string-stability ratio Gamma_i of the model family's "
            "analysis; leader input)",
            [](R& r) -> std::string& { return r.output; });
    AddText(t, "vehicles",
            "vehicles i whose G_i is reported: a list such as 1,125,250 or all (default: N)",
            [](R& r) -> std::string& { return r.vehicles; });
    AddText(t, "omega",
            "frequency grid LO:HI:COUNT [rad/s], log-spaced, COUNT in [2, 1e7]; also the search "
            "grid of the norm (default: from 0.01 of the lowest mode ~ 1/N to 4 times the pole "
            "bound, 250 points per decade); or a list such as 0.1,0.2,0.5 [rad/s] (each finite, "
            "> 0): the Bode rows exactly, sorted ascending, repeats dropped, while the norm "
            "searches the automatic grid",
            [](R& r) -> std::string& { return r.omega; });
    AddText(t, "omega_file",
            "CSV of the Bode rows' frequencies [rad/s]: a header omega, then one value per line; "
            "as an omega list",
            [](R& r) -> std::string& { return r.omega_file; });
    AddText(t, "out",
            "CSV: omega, then mag_<i> and phase_<i> [deg] per vehicle (with n_list: n, "
            "hinf_norm, log_hinf_norm, peak_frequency), written atomically",
            [](R& r) -> std::string& { return r.out; });
    AddText(t, "plot", "Bode plot (gnuplot), FILE.png or FILE.svg",
            [](R& r) -> std::string& { return r.plot; });
    AddText(t, "n_list",
            "sizes N as a list 50,100,200 or start:stop:count: ||G_N||_inf for each and the "
            "growth class",
            [](R& r) -> std::string& { return r.n_list; });
    AddText(t, "stability",
            "how the path's stability is decided: auto, argument (argument principle on "
            "det P(j omega)) or dense (dense eigenvalues, N <= 400)",
            [](R& r) -> std::string& { return r.stability; });
    AddFlag(t, "min_headway",
            "the smallest time headway h [s] for which the platoon is stable and string stable "
            "(sup |Gamma_i| <= 1 + 1e-9 for every i >= 2), all else as given, by growing h "
            "geometrically from 0.01 s (first h = 0 without feedforward) and bisecting to 1e-6 "
            "relative; JSON min_headway (null with the reason when no h up to headway_cap is)",
            [](R& r) -> bool& { return r.min_headway; });
    AddReal(t, "headway_cap", "the largest h [s] that min_headway tries, in (0, 1e4]",
            [](R& r) -> double& { return r.headway_cap; });
    AddInteger(t, "threads",
               "threads for the norm search (0: all cores); the result is the same for any count",
               [](R& r) -> int& { return r.threads; });
    return t;
  }();
  return table;
}

std::string PlotExtension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".png" || ext == ".svg") return ext;
  ThrowInvalid("plot", fmt::format("\"{}\"", path), "must end in .png or .svg");
}

std::string BodeTitle(const FrequencyRun& run) {
  return fmt::format("input {}, output {}, N = {}", run.input.Name(),
                     run.gamma ? "gamma" : FrequencyOutputName(run.output), run.params.n);
}

FrequencyRun RunFrequency(const FrequencyRequest& request, bool bode, const DrawBode& draw,
                          const Stop& stop) {
  FrequencyRun run;
  run.params = detail::RunModel(request);
  const PlatoonParams& model = run.params;
  model.Validate();
  FrequencyOptions options = ParseOmega(request.omega);
  const std::vector<double> explicit_omega = detail::ExplicitOmega(request);
  options.stability = ParseStability(request.stability);
  options.threads = request.threads;
  options.Validate();
  if (!request.plot.empty()) PlotExtension(request.plot);
  if (!model.paper_member() || request.output == "gamma" || request.min_headway) {
    return detail::RunFamilyFrequency(request, options, bode, draw, stop);
  }
  // The dense spectrum is refused up front above its cap, rather than leaving the verdict and
  // the norms undecided with exit 0.
  if (options.stability == StabilityMethod::kDense) {
    std::int64_t largest = request.n_list.empty() ? model.n : 0;
    if (!request.n_list.empty()) {
      for (const std::int64_t n : detail::Sizes(request)) largest = std::max(largest, n);
    }
    if (largest > options.dense_cap) {
      ThrowInvalid("stability", "\"dense\"",
                   fmt::format("the dense spectrum is computed for N <= {} (here N = {}); use "
                               "auto or argument",
                               options.dense_cap, largest));
    }
  }
  run.input = FrequencyInput::Parse("input", request.input);
  run.output = ParseFrequencyOutput("output", request.output);
  if (!request.n_list.empty()) {
    run.growth_mode = true;
    const std::vector<std::int64_t> ns = detail::Sizes(request);
    if (!request.vehicles.empty()) {
      ThrowInvalid("vehicles", fmt::format("\"{}\"", request.vehicles),
                   "does not combine with n_list (each size reports its last vehicle N)");
    }
    if (!request.plot.empty()) {
      ThrowInvalid("plot", fmt::format("\"{}\"", request.plot), "does not combine with n_list");
    }
    // Valid for every N: what depends on N (per-vehicle arrays of one length, a disturbance
    // vehicle J <= N) holds for all sizes when it holds for the smallest and the largest.
    const PlatoonOfSize of_size = detail::ModelOfSize(request);
    for (const std::int64_t n :
         {*std::min_element(ns.begin(), ns.end()), *std::max_element(ns.begin(), ns.end())}) {
      const TransferFunction check(of_size(n), run.input, run.output);
      (void)check;
    }
    std::optional<OutputFile> file;
    if (!request.out.empty()) file.emplace(request.out);
    run.growth = ComputeHinfGrowth(model, run.input, run.output, ns, options, stop, of_size);
    if (run.growth.stopped) {
      run.stopped = true;
      return run;
    }
    if (file) {
      detail::WriteGrowthCsv(file->stream(), run.growth);
      file->Commit();
    }
    return run;
  }

  const TransferFunction tf(model, run.input, run.output);
  const std::vector<std::int64_t> vehicles =
      detail::ParseVehicleList(request.vehicles, tf.first_vehicle(), tf.last_vehicle());
  std::optional<OutputFile> file;
  if (!request.out.empty()) file.emplace(request.out);
  if (!request.plot.empty()) {
    // The directory must be writable before any work is done.
    OutputFile probe(request.plot, "plot");
  }
  run.norms = ComputeHinf(model, run.input, run.output, vehicles, options, stop);
  if (stop && stop()) {
    run.stopped = true;
    return run;
  }
  run.stopped = !detail::FinishBode(request, bode, file, draw, run, [&](BodeTable& table) {
    return FillBode(tf, vehicles,
                    explicit_omega.empty() ? FrequencyGrid(tf, options) : explicit_omega, stop,
                    table);
  });
  return run;
}

void WriteBodeCsv(std::ostream& os, const BodeTable& table) {
  os << "omega";
  for (const std::int64_t v : table.vehicles) os << fmt::format(",mag_{0},phase_{0}", v);
  os << '\n';
  const std::size_t columns = table.vehicles.size();
  for (std::size_t j = 0; j < table.omega.size(); ++j) {
    os << FormatNumber(table.omega[j]);
    for (std::size_t c = 0; c < columns; ++c) {
      os << ',' << FormatNumber(table.mag[j * columns + c]) << ','
         << FormatNumber(table.phase[j * columns + c]);
    }
    os << '\n';
  }
}

nlohmann::json ToJson(const FrequencyRequest& request, const FrequencyRun& run) {
  if (run.family || run.family_growth || run.headway) return detail::FamilyJson(request, run);
  nlohmann::json j;
  if (run.growth_mode) return detail::GrowthJson(run.growth);
  const HinfResult& r = run.norms;
  const bool norms = r.reason.empty();
  j["n"] = run.params.n;
  j["input"] = run.input.Name();
  j["output"] = std::string(FrequencyOutputName(run.output));
  j["stable"] = r.stability.stable ? nlohmann::json(*r.stability.stable) : nullptr;
  j["stability_method"] = std::string(StabilityBasisName(r.stability.method));
  j["unstable_poles"] = r.stability.unstable_poles >= 0 ? nlohmann::json(r.stability.unstable_poles)
                                                        : nlohmann::json(nullptr);
  const nlohmann::json last = NormJson(r.per_vehicle.back(), norms);
  j["hinf_norm"] = last["hinf_norm"];
  j["peak_frequency"] = last["peak_frequency"];
  if (last.contains("peak_at_infinity")) j["peak_at_infinity"] = true;
  j["per_vehicle"] = nlohmann::json::array();
  for (const VehicleNorm& v : r.per_vehicle) j["per_vehicle"].push_back(NormJson(v, norms));
  if (!norms) j["reason"] = r.reason;
  if (run.output == FrequencyOutput::kGap) {
    if (r.local_string_stability) {
      const StringStability& s = *r.local_string_stability;
      j["local_string_stable"] = {{"stable", s.stable},
                                  {"worst_vehicle", s.worst_vehicle},
                                  {"worst_value", s.worst_value},
                                  {"worst_frequency", s.worst_frequency}};
    } else {
      j["local_string_stable"] = nullptr;
      j["local_string_stable_reason"] = r.string_stability_reason;
    }
  }
  detail::AddGridAndFiles(request, r.omega_min, r.omega_max, r.points, j);
  return j;
}

}  // namespace platoon::commands
