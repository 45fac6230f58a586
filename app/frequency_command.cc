// `platoon frequency`: transfer functions of the platoon (Bode data and plot), their
// H-infinity norms, local string stability, and the growth of the norm with N.

#include <fmt/format.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/frequency.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/study/sweep.h"

namespace platoon::cli {
namespace {

constexpr double kHuge = 1e300;

struct FrequencyArgs {
  FieldOptions fields;
  std::string input = "leader";
  std::string output = "position";
  std::string vehicles;
  std::string omega;
  std::string out;
  std::string plot;
  std::string n_list;
  std::string stability = "auto";
  int threads = 0;
  bool json = false;
};

// "LO:HI:COUNT", log-spaced [rad/s].
FrequencyOptions ParseOmega(const std::string& text) {
  FrequencyOptions o;
  if (text.empty()) return o;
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

std::vector<std::int64_t> ParseVehicles(const std::string& text, const TransferFunction& tf) {
  if (text.empty()) return {tf.last_vehicle()};
  std::vector<std::int64_t> list;
  if (text == "all") {
    for (std::int64_t i = tf.first_vehicle(); i <= tf.last_vehicle(); ++i) list.push_back(i);
    return list;
  }
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    const double v = ParseNumber("vehicles", item);
    if (!(v == std::floor(v)) || v < static_cast<double>(tf.first_vehicle()) ||
        v > static_cast<double>(tf.last_vehicle())) {
      ThrowInvalid("vehicles", fmt::format("\"{}\"", text),
                   fmt::format("every vehicle must be a whole number in {}..{}", tf.first_vehicle(),
                               tf.last_vehicle()));
    }
    list.push_back(static_cast<std::int64_t>(v));
  }
  if (list.empty()) ThrowInvalid("vehicles", "\"\"", "must list at least one vehicle");
  return list;
}

std::string PlotTerminal(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".png") return "pngcairo size 900,700 noenhanced";
  if (ext == ".svg") return "svg size 900,700 dynamic noenhanced";
  ThrowInvalid("plot", fmt::format("\"{}\"", path), "must end in .png or .svg");
}

nlohmann::json NumberOrNull(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// ln G_i(j omega) of the chosen vehicles on the grid: one banded solve per frequency when many
// vehicles are asked, the single-vehicle recurrences otherwise (and where |G| leaves the range of
// double).
std::vector<std::vector<std::complex<double>>> LogTable(const TransferFunction& tf,
                                                        const std::vector<std::int64_t>& vehicles,
                                                        const std::vector<double>& grid) {
  std::vector<std::vector<std::complex<double>>> table(grid.size());
  std::vector<std::complex<double>> all;
  const bool banded = vehicles.size() > 4;
  for (std::size_t j = 0; j < grid.size(); ++j) {
    const bool ok = banded && tf.EvaluateAll({0.0, grid[j]}, all);
    for (const std::int64_t v : vehicles) {
      table[j].push_back(ok ? std::log(all[static_cast<std::size_t>(v - tf.first_vehicle())])
                            : tf.Log(grid[j], v));
    }
  }
  return table;
}

void WriteCsv(std::ostream& os, const std::vector<std::int64_t>& vehicles,
              const std::vector<double>& grid,
              const std::vector<std::vector<std::complex<double>>>& table) {
  os << "omega";
  for (const std::int64_t v : vehicles) os << fmt::format(",mag_{0},phase_{0}", v);
  os << '\n';
  for (std::size_t j = 0; j < grid.size(); ++j) {
    os << FormatNumber(grid[j]);
    for (const std::complex<double>& l : table[j]) {
      os << ',' << FormatNumber(std::exp(l.real())) << ','
         << FormatNumber(l.imag() * 180.0 / std::numbers::pi);
    }
    os << '\n';
  }
}

// Bode magnitude [dB] (from ln |G|, so any magnitude can be drawn) and phase [deg] through
// gnuplot; the data go inline in the script. The image appears only when complete.
void RenderBode(const std::string& path, const std::string& title,
                const std::vector<std::int64_t>& vehicles, const std::vector<double>& grid,
                const std::vector<std::vector<std::complex<double>>>& table) {
  const std::string terminal = PlotTerminal(path);
  const std::string temp_image = fmt::format("{}.tmp-{}", path, ::getpid());
  const std::string script_path = temp_image + ".gp";
  {
    std::ofstream gp(script_path);
    if (!gp) throw std::runtime_error("cannot write the gnuplot script " + script_path);
    gp << "$data << EOD\n";
    for (std::size_t j = 0; j < grid.size(); ++j) {
      gp << FormatNumber(grid[j]);
      for (const std::complex<double>& l : table[j]) {
        const double db = 20.0 * l.real() / std::log(10.0);
        gp << ' ' << (std::isfinite(db) ? FormatNumber(db) : std::string("NaN")) << ' '
           << FormatNumber(l.imag() * 180.0 / std::numbers::pi);
      }
      gp << '\n';
    }
    gp << "EOD\n";
    gp << fmt::format("set terminal {}\nset output '{}'\n", terminal, temp_image);
    gp << "set datafile missing 'NaN'\nset logscale x\nset grid\nset key outside right\n";
    gp << "set multiplot layout 2,1 title '" << title << "'\n";
    // The upper 160 dB: the magnitude falls by thousands of dB beyond the pole bound.
    double top = -kHuge;
    for (const auto& row : table) {
      for (const std::complex<double>& l : row) {
        if (std::isfinite(l.real())) top = std::max(top, 20.0 * l.real() / std::log(10.0));
      }
    }
    if (top > -kHuge) {
      gp << fmt::format("set yrange [{}:{}]\n", std::floor(top / 10.0) * 10.0 - 160.0,
                        std::ceil(top / 10.0) * 10.0 + 10.0);
    }
    gp << "set ylabel 'magnitude [dB]'\nset format x ''\n";
    std::string mag = "plot ", phase = "plot ";
    for (std::size_t k = 0; k < vehicles.size(); ++k) {
      const std::string sep = k == 0 ? "" : ", ";
      mag += fmt::format("{}$data using 1:{} with lines title 'vehicle {}'", sep, 2 + 2 * k,
                         vehicles[k]);
      phase += fmt::format("{}$data using 1:{} with lines title 'vehicle {}'", sep, 3 + 2 * k,
                           vehicles[k]);
    }
    gp << mag << '\n';
    gp << "set format x '%g'\nset xlabel 'omega [rad/s]'\nset ylabel 'phase [deg]'\n"
       << "set yrange [-180:180]\nset ytics 90\n";
    gp << phase << "\nunset multiplot\nunset output\n";
  }
  const std::string log_path = temp_image + ".log";
  const std::string command = fmt::format("gnuplot '{}' > '{}' 2>&1", script_path, log_path);
  const int status = std::system(command.c_str());
  std::string log;
  {
    std::ifstream in(log_path);
    std::getline(in, log, '\0');
  }
  std::filesystem::remove(script_path);
  std::filesystem::remove(log_path);
  if (status != 0) {
    std::filesystem::remove(temp_image);
    throw std::runtime_error(
        fmt::format("gnuplot failed on the Bode plot (is gnuplot-nox installed?): {}", log));
  }
  std::filesystem::rename(temp_image, path);
}

nlohmann::json NormJson(const VehicleNorm& v, bool present) {
  nlohmann::json j;
  j["vehicle"] = v.vehicle;
  j["hinf_norm"] = present ? NumberOrNull(v.hinf_norm) : nlohmann::json(nullptr);
  j["log_hinf_norm"] =
      present && std::isfinite(v.log_hinf_norm) ? nlohmann::json(v.log_hinf_norm) : nullptr;
  j["peak_frequency"] =
      present && std::isfinite(v.peak_frequency) ? nlohmann::json(v.peak_frequency) : nullptr;
  if (present && std::isinf(v.peak_frequency)) j["peak_at_infinity"] = true;
  return j;
}

std::string NormText(const VehicleNorm& v) {
  const std::string norm = v.hinf_norm
                               ? FormatNumber(*v.hinf_norm)
                               : fmt::format("e^{:.6g} (beyond the double range)", v.log_hinf_norm);
  const std::string at = std::isinf(v.peak_frequency)
                             ? "the limit omega -> inf"
                             : fmt::format("omega = {} rad/s", FormatNumber(v.peak_frequency));
  return fmt::format("vehicle {}: ||G||_inf = {} at {}", v.vehicle, norm, at);
}

int RunGrowth(const FrequencyArgs& args, const PlatoonParams& model, const FrequencyInput& input,
              FrequencyOutput output, const FrequencyOptions& options) {
  std::vector<std::int64_t> ns;
  for (double n : ParseSweepAxis("n", args.n_list, "n_list").values) {
    ns.push_back(static_cast<std::int64_t>(n));
  }
  if (!args.vehicles.empty()) {
    ThrowInvalid("vehicles", fmt::format("\"{}\"", args.vehicles),
                 "does not combine with --n-list (each size reports its last vehicle N)");
  }
  if (!args.plot.empty()) {
    ThrowInvalid("plot", fmt::format("\"{}\"", args.plot), "does not combine with --n-list");
  }
  for (std::int64_t n : ns) {
    PlatoonParams p = model;
    p.n = n;
    const TransferFunction check(p, input, output);  // input and model valid for every N
    (void)check;
  }
  std::optional<OutputFile> file;
  if (!args.out.empty()) file.emplace(args.out);
  const HinfGrowth g = ComputeHinfGrowth(model, input, output, ns, options);
  if (file) {
    file->stream() << "n,hinf_norm,log_hinf_norm,peak_frequency\n";
    for (const GrowthPoint& p : g.points) {
      const bool has = p.reason.empty();
      file->stream() << fmt::format(
          "{},{},{},{}\n", p.n, has && p.hinf_norm ? FormatNumber(*p.hinf_norm) : "",
          has ? FormatNumber(p.log_hinf_norm) : "", has ? FormatNumber(p.peak_frequency) : "");
    }
    file->Commit();
  }
  if (args.json) {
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
      j["growth"] = {{"class", g.growth->growth_class},
                     {"exponent", g.growth->exponent},
                     {"rate", g.growth->rate}};
    } else {
      j["growth"] = nullptr;
      j["reason"] = g.reason;
    }
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::cout << fmt::format("||G_N||_inf, input {}, output {}:\n", input.Name(),
                           FrequencyOutputName(output));
  for (const GrowthPoint& p : g.points) {
    if (!p.reason.empty()) {
      std::cout << fmt::format("  N = {}: no norm: {}\n", p.n, p.reason);
      continue;
    }
    std::cout << fmt::format(
        "  N = {}: {} (omega = {} rad/s)\n", p.n,
        p.hinf_norm ? FormatNumber(*p.hinf_norm) : fmt::format("e^{:.6g}", p.log_hinf_norm),
        FormatNumber(p.peak_frequency));
  }
  if (g.growth) {
    std::cout << fmt::format(
        "growth: {} (ln-ln slope p = {:.4g}, ln growth per vehicle r = {:.4g})\n",
        g.growth->growth_class, g.growth->exponent, g.growth->rate);
  } else {
    std::cout << "growth: not classified: " << g.reason << '\n';
  }
  if (file) std::cout << "wrote " << args.out << '\n';
  return kExitOk;
}

int RunFrequency(const FrequencyArgs& args) {
  SimulationSpec spec;
  args.fields.Apply(spec);
  const PlatoonParams& model = spec.model;
  model.Validate();
  const FrequencyInput input = FrequencyInput::Parse(args.input, "input");
  const FrequencyOutput output = ParseFrequencyOutput(args.output, "output");
  FrequencyOptions options = ParseOmega(args.omega);
  options.stability = ParseStability(args.stability);
  options.threads = args.threads;
  options.Validate();
  if (!args.plot.empty()) PlotTerminal(args.plot);
  if (!args.n_list.empty()) return RunGrowth(args, model, input, output, options);

  const TransferFunction tf(model, input, output);
  const std::vector<std::int64_t> vehicles = ParseVehicles(args.vehicles, tf);
  std::optional<OutputFile> file;
  if (!args.out.empty()) file.emplace(args.out);
  if (!args.plot.empty()) {
    // The directory must be writable before any work is done.
    OutputFile probe(args.plot, "plot");
  }
  const HinfResult r = ComputeHinf(model, input, output, vehicles, options);
  const bool norms = r.reason.empty();
  if (file || !args.plot.empty()) {
    const std::vector<double> grid = FrequencyGrid(tf, options);
    const auto table = LogTable(tf, vehicles, grid);
    if (file) {
      WriteCsv(file->stream(), vehicles, grid, table);
      file->Commit();
    }
    if (!args.plot.empty()) {
      RenderBode(args.plot,
                 fmt::format("input {}, output {}, N = {}", input.Name(),
                             FrequencyOutputName(output), model.n),
                 vehicles, grid, table);
    }
  }
  if (args.json) {
    nlohmann::json j;
    j["n"] = model.n;
    j["input"] = input.Name();
    j["output"] = std::string(FrequencyOutputName(output));
    j["stable"] = r.stability.stable ? nlohmann::json(*r.stability.stable) : nullptr;
    j["stability_method"] = r.stability.method;
    j["unstable_poles"] = r.stability.unstable_poles >= 0
                              ? nlohmann::json(r.stability.unstable_poles)
                              : nlohmann::json(nullptr);
    const VehicleNorm& last = r.per_vehicle.back();
    const nlohmann::json last_json = NormJson(last, norms);
    j["hinf_norm"] = last_json["hinf_norm"];
    j["peak_frequency"] = last_json["peak_frequency"];
    if (last_json.contains("peak_at_infinity")) j["peak_at_infinity"] = true;
    j["per_vehicle"] = nlohmann::json::array();
    for (const VehicleNorm& v : r.per_vehicle) j["per_vehicle"].push_back(NormJson(v, norms));
    if (!norms) j["reason"] = r.reason;
    if (output == FrequencyOutput::kGap) {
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
    j["omega_min"] = r.omega_min;
    j["omega_max"] = r.omega_max;
    j["points"] = r.points;
    j["out"] = file ? nlohmann::json(args.out) : nlohmann::json(nullptr);
    j["plot"] = args.plot.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.plot);
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::cout << fmt::format("input {}, output {}, N = {}\n", input.Name(),
                           FrequencyOutputName(output), model.n);
  if (r.stability.stable) {
    std::cout << fmt::format("stability ({}): {}\n", r.stability.method,
                             *r.stability.stable ? "stable" : "not stable: " + r.stability.reason);
  } else {
    std::cout << fmt::format("stability ({}): undecided: {}\n", r.stability.method,
                             r.stability.reason);
  }
  if (norms) {
    for (const VehicleNorm& v : r.per_vehicle) std::cout << NormText(v) << '\n';
  } else {
    std::cout << "H-infinity norm: none: " << r.reason << '\n';
  }
  if (output == FrequencyOutput::kGap) {
    if (r.local_string_stability) {
      const StringStability& s = *r.local_string_stability;
      std::cout << fmt::format(
          "local string stability: {} (worst ||G_i / G_(i-1)||_inf = {} at vehicle {}, omega = {} "
          "rad/s)\n",
          s.stable ? "yes" : "no", FormatNumber(s.worst_value), s.worst_vehicle,
          FormatNumber(s.worst_frequency));
    } else {
      std::cout << "local string stability: not evaluated: " << r.string_stability_reason << '\n';
    }
  }
  std::cout << fmt::format("search grid: {} points in [{}, {}] rad/s\n", r.points,
                           FormatNumber(r.omega_min), FormatNumber(r.omega_max));
  if (file) std::cout << "wrote " << args.out << '\n';
  if (!args.plot.empty()) std::cout << "wrote " << args.plot << '\n';
  return kExitOk;
}

}  // namespace

Runner AddFrequencyCommand(CLI::App& app) {
  auto args = std::make_shared<FrequencyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "frequency",
      "Transfer functions G_i(s) of the platoon from the leader's position or a force on one "
      "vehicle to each vehicle's position, spacing error or gap: Bode data (--out), Bode plot "
      "(--plot), H-infinity norms with their peak frequencies, local string stability (output "
      "gap) and the growth of the norm with N (--n-list).\nExit status: 0 done (also when the "
      "platoon is unstable: the norm is then absent with the reason), 2 bad input.");
  args->fields.Register(*cmd, {FieldGroup::kModel});
  cmd->add_option("--input", args->input,
                  "leader (the leader's position Z_0; path only) or disturbance:J (the force d_J "
                  "on vehicle J: path 1..N, ring 0..N)")
      ->default_str("leader");
  cmd->add_option("--output", args->output,
                  "position (Z_i), error (Z_0 - Z_i, the spacing error e_i) or gap (Z_{i-1} - "
                  "Z_i)")
      ->default_str("position");
  cmd->add_option("--vehicles", args->vehicles,
                  "vehicles i whose G_i is reported: a list such as 1,125,250 or all")
      ->default_str("N");
  cmd->add_option("--omega", args->omega,
                  "frequency grid LO:HI:COUNT [rad/s], log-spaced, COUNT in [2, 1e7]; also the "
                  "search grid of the norm (default: from 0.01 of the lowest mode ~ 1/N to 4 "
                  "times the pole bound, 250 points per decade)");
  cmd->add_option("--out", args->out,
                  "CSV: omega, then mag_<i> and phase_<i> [deg] per vehicle (written atomically)");
  cmd->add_option("--plot", args->plot, "Bode plot (gnuplot), FILE.png or FILE.svg");
  cmd->add_option("--n-list", args->n_list,
                  "sizes N as a list 50,100,200 or start:stop:count: ||G_N||_inf for each and the "
                  "growth class");
  cmd->add_option("--stability", args->stability,
                  "how the path's stability is decided: auto, argument (argument principle on "
                  "det P(j omega)) or dense (dense eigenvalues, N <= 400)")
      ->default_str("auto");
  cmd->add_option("--threads", args->threads,
                  "threads for the norm search (0: all cores); the result is the same for any "
                  "count")
      ->default_str("0");
  cmd->add_flag("--json", args->json,
                "print JSON: hinf_norm, peak_frequency (last listed vehicle), per_vehicle, "
                "local_string_stable (output gap), stable (reason when no norm); with --n-list "
                "{points, growth}");
  cmd->footer(
      "Laplace domain of eq. vehmod: (s^3 + a s^2) Z_i + gx (Lx Z)_i + s gv (Lv Z)_i = s D_i "
      "(order 3; order 2: s^2 Z_i + ... = D_i). ||G||_inf = sup over omega >= 0 of |G(j omega)|, "
      "from the grid, omega = 0 and omega -> inf, every local maximum refined by Brent's method; "
      "it exists only when every pole is in the open left half plane. The ring's position output "
      "keeps the mean motion's pole at s = 0 (no norm); use error or gap. Phases are principal "
      "values in (-180, 180].");
  return [args]() { return RunFrequency(*args); };
}

}  // namespace platoon::cli
