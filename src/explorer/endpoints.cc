#include "endpoints.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "budget.h"
#include "platoon/commands/frequency.h"
#include "platoon/commands/simulate.h"
#include "platoon/commands/stability.h"
#include "platoon/commands/transient.h"
#include "platoon/commands/waves.h"
#include "platoon/common/validation.h"

namespace platoon::explorer {
namespace {

// The map's own options: its grid axes. `client` names the caller for cancellation (server.h).
constexpr std::string_view kClient = "client";

bool Own(std::string_view name, const std::vector<std::string_view>& own) {
  if (name == kClient) return true;
  std::string key(name);
  std::replace(key.begin(), key.end(), '-', '_');
  return std::find(own.begin(), own.end(), key) != own.end();
}

// As the command line applies its options: in table order (the preset before the options that
// override it), the last value of an option given twice, every item of a repeated option. An
// option of another command, or one misspelt, names the options there are.
template <typename Request>
Request BuildRequest(const OptionTable<Request>& table, const Parameters& parameters,
                     const std::vector<std::string_view>& own = {}) {
  for (const auto& [name, value] : parameters) {
    if (Own(name, own)) continue;
    const auto* entry = table.Find(name);
    if (!entry) throw std::invalid_argument(table.UnknownMessage(name));
    if (entry->info.kind == OptionKind::kPositional) {
      ThrowInvalid(entry->info.name, Quoted(value),
                   "the explorer reads and writes no files: run the command line for that");
    }
  }
  Request request;
  for (const auto& entry : table.entries()) {
    const std::string* last = nullptr;
    for (const auto& [name, value] : parameters) {
      if (Own(name, own) || table.Find(name) != &entry) continue;
      if (entry.info.kind == OptionKind::kRepeated) {
        entry.set(request, value);
      } else {
        last = &value;
      }
    }
    if (!last) continue;
    // A flag given without a value (?flock) is on, as --flock alone.
    entry.set(request, entry.info.kind == OptionKind::kFlag && last->empty() ? "true" : *last);
  }
  return request;
}

std::string OwnValue(const Parameters& parameters, std::string_view key, std::string fallback) {
  for (const auto& [name, value] : parameters) {
    std::string k(name);
    std::replace(k.begin(), k.end(), '-', '_');
    if (k == key) fallback = value;
  }
  return fallback;
}

void CheckStability(const commands::StabilityRequest& request, const Limits& limits) {
  CheckModel(request.spec, limits);
  if (static_cast<std::int64_t>(request.flock_n.size()) > limits.max_sizes) {
    ThrowInvalid("flock_n", fmt::format("({} sizes)", request.flock_n.size()),
                 fmt::format("the explorer computes at most {} sizes per request (its compute "
                             "budget)",
                             limits.max_sizes));
  }
  for (std::int64_t n : request.flock_n) {
    if (n > limits.max_n) {
      ThrowInvalid("flock_n", fmt::format("{}", n),
                   fmt::format("the explorer computes at most N = {} per request (its compute "
                               "budget)",
                               limits.max_n));
    }
  }
  if (request.dense_spectrum && !request.no_path && request.spec.model.n > limits.max_dense_n) {
    ThrowInvalid("dense_spectrum", "true",
                 fmt::format("the explorer computes the dense path spectrum (O(N^3)) up to N = "
                             "{} (its compute budget); the verdict needs it nowhere",
                             limits.max_dense_n));
  }
}

struct Axis {
  std::vector<double> values;
};

// "LO:HI:COUNT", both ends included, COUNT in [2, max].
Axis ParseAxis(std::string_view field, const std::string& text, std::int64_t max) {
  const auto first = text.find(':');
  const auto second = first == std::string::npos ? first : text.find(':', first + 1);
  if (second == std::string::npos || text.find(':', second + 1) != std::string::npos) {
    ThrowInvalid(field, Quoted(text), "must be LO:HI:COUNT");
  }
  const double lo = ParseNumber(field, text.substr(0, first));
  const double hi = ParseNumber(field, text.substr(first + 1, second - first - 1));
  const double count = ParseNumber(field, text.substr(second + 1));
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    ThrowInvalid(field, Quoted(text), "LO and HI must be finite with LO < HI");
  }
  if (!(count >= 2) || count > static_cast<double>(max) || count != std::floor(count)) {
    ThrowInvalid(field, Quoted(text),
                 fmt::format("COUNT must be a whole number in [2, {}] (the explorer's compute "
                             "budget)",
                             max));
  }
  Axis axis;
  const auto points = static_cast<std::int64_t>(count);
  for (std::int64_t i = 0; i < points; ++i) {
    axis.values.push_back(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(points - 1));
  }
  return axis;
}

template <typename Request>
nlohmann::json OptionList(const OptionTable<Request>& table) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& entry : table.entries()) {
    const OptionInfo& o = entry.info;
    if (o.kind == OptionKind::kPositional || NamesFile(o.name)) continue;
    const char* kind = o.kind == OptionKind::kFlag       ? "flag"
                       : o.kind == OptionKind::kRepeated ? "repeated"
                                                         : "value";
    list.push_back({{"name", o.name}, {"group", o.group}, {"help", o.help},
                    {"default", o.default_text}, {"kind", kind}});
  }
  return list;
}

}  // namespace

nlohmann::json StabilityEndpoint(const Parameters& parameters, const Limits& limits,
                                 const commands::Stop& stop) {
  const auto request = BuildRequest(commands::StabilityOptions(), parameters);
  CheckStability(request, limits);
  return commands::ToJson(commands::RunStability(request, /*cap_is_error=*/false, stop));
}

nlohmann::json WavesEndpoint(const Parameters& parameters, const Limits& limits) {
  const auto request = BuildRequest(commands::WavesOptions(), parameters);
  CheckModel(request.spec, limits);
  return commands::ToJson(request, commands::RunWaves(request, /*spectrum=*/false));
}

nlohmann::json SimulateEndpoint(const Parameters& parameters, const Limits& limits,
                                const commands::Stop& stop) {
  const auto request = BuildRequest(commands::SimulateOptions(), parameters);
  CheckSimulation(request.spec, limits);
  commands::SampledRun run = commands::RunSimulation(request.spec, commands::SimulateSinks{}, stop);
  commands::SampledTrajectories& s = run.samples;
  nlohmann::json out =
      commands::SimulateJson(request.spec, run.result, static_cast<std::int64_t>(s.t.size()));
  out["t"] = std::move(s.t);
  out["vehicles"] = std::move(s.vehicles);
  nlohmann::json values = nlohmann::json::object();
  for (std::size_t q = 0; q < s.quantities.size(); ++q) {
    // Single precision is what a plot shows, and it halves the page's download.
    std::vector<float> column(s.values[q].begin(), s.values[q].end());
    values[std::string(QuantityName(s.quantities[q]))] = std::move(column);
  }
  out["values"] = std::move(values);
  return out;
}

nlohmann::json TransientEndpoint(const Parameters& parameters, const Limits& limits,
                                 const commands::Stop& stop) {
  const auto request = BuildRequest(commands::TransientOptionsTable(), parameters);
  CheckModel(request.spec, limits);
  CheckSizeList("n_list", request.n_list, limits);
  const double horizon = request.options.horizon;
  if (horizon > limits.max_t_end) {
    ThrowInvalid("horizon", FormatNumber(horizon),
                 fmt::format("the explorer simulates at most {} s per request (its compute "
                             "budget)",
                             FormatNumber(limits.max_t_end)));
  }
  const commands::TransientRun run = commands::RunTransient(request, stop);
  return commands::ToJson(request, run);
}

nlohmann::json FrequencyEndpoint(const Parameters& parameters, const Limits& limits,
                                 const commands::Stop& stop) {
  const auto request = BuildRequest(commands::FrequencyOptionsTable(), parameters);
  CheckModel(request.spec, limits);
  CheckSizeList("n_list", request.n_list, limits);
  CheckGridCount("omega", request.omega, limits.max_frequencies);
  // `plot` is refused with the other files, so nothing is drawn.
  const commands::DrawBode no_plot = [](const std::string&, const std::string&,
                                        const commands::BodeTable&) {
    throw std::logic_error("the explorer draws no plot files");
  };
  commands::FrequencyRun run = commands::RunFrequency(request, /*bode=*/true, no_plot, stop);
  nlohmann::json out = commands::ToJson(request, run);
  if (run.growth_mode || run.headway) return out;
  commands::BodeTable& b = run.bode;
  out["vehicles"] = b.vehicles;
  out["omega"] = b.omega;
  // |G| beyond the double range is inf, which JSON cannot hold: ln|G| carries it.
  std::vector<double> mag(b.log_mag.size());
  std::transform(b.log_mag.begin(), b.log_mag.end(), mag.begin(),
                 [](double l) { return l / std::log(10.0) * 20.0; });
  out["mag_db"] = std::move(mag);
  out["phase"] = b.phase;
  return out;
}

nlohmann::json MapEndpoint(const Parameters& parameters, const Limits& limits,
                           const commands::Stop& stop) {
  const std::vector<std::string_view> own = {"rho_x_grid", "rho_v_grid"};
  auto request = BuildRequest(commands::StabilityOptions(), parameters, own);
  CheckStability(request, limits);
  if (request.flock || !request.flock_n.empty() || request.critical_delay) {
    ThrowInvalid("flock", "true",
                 "the stability map decides each point by its poles; run stability for the "
                 "probe or the critical delay");
  }
  const Axis xs = ParseAxis("rho_x_grid", OwnValue(parameters, "rho_x_grid", "0:1:21"),
                            limits.max_grid);
  const Axis vs = ParseAxis("rho_v_grid", OwnValue(parameters, "rho_v_grid", "0:1:21"),
                            limits.max_grid);
  request.no_path = true;  // the verdict is the argument principle's, O(N) per point
  request.rightmost = false;  // one count per point, not the rightmost pole's bisection
  const auto optional = [](const std::optional<bool>& b) {
    return b ? nlohmann::json(*b) : nlohmann::json();
  };
  // One cell per (rho_v, rho_x), each decided alone: the rows are shared out over the cores
  // (the cells do not depend on the order, so the map is the same for any thread count).
  struct Cell {
    nlohmann::json stable, this_n, every_n;
    std::string basis;
  };
  const std::size_t nx = xs.values.size(), nv = vs.values.size();
  std::vector<Cell> cells(nx * nv);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stopped{false};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto work = [&] {
    try {
      for (std::size_t k; (k = next++) < cells.size();) {
        if (stop && stop()) {
          stopped = true;
          return;
        }
        commands::StabilityRequest point = request;
        SetField(point.spec, "rho_x", FormatNumber(xs.values[k % nx]));
        SetField(point.spec, "rho_v", FormatNumber(vs.values[k / nx]));
        const commands::StabilityReport report = commands::RunStability(point, false, stop);
        // The JSON's own fields, so that the map says what `platoon stability --json` says.
        const nlohmann::json json = commands::ToJson(report);
        cells[k] = {optional(report.stable), json.value("stable_this_n", nlohmann::json()),
                    json.value("stable_every_n", nlohmann::json()), report.stable_basis};
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = cells.size();
    }
  };
  const unsigned threads = std::max(1u, std::min(std::thread::hardware_concurrency(), 8u));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (stopped) return {};
  nlohmann::json rows = nlohmann::json::array(), this_n = rows, every_n = rows;
  for (std::size_t v = 0; v < nv; ++v) {
    nlohmann::json row = nlohmann::json::array(), row_this = row, row_every = row;
    for (std::size_t x = 0; x < nx; ++x) {
      Cell& c = cells[v * nx + x];
      row.push_back(std::move(c.stable));
      row_this.push_back(std::move(c.this_n));
      row_every.push_back(std::move(c.every_n));
    }
    rows.push_back(std::move(row));
    this_n.push_back(std::move(row_this));
    every_n.push_back(std::move(row_every));
  }
  const std::string basis = cells.empty() ? std::string() : cells.front().basis;
  return {{"rho_x", xs.values},         {"rho_v", vs.values},
          {"stable", std::move(rows)},  {"stable_this_n", std::move(this_n)},
          {"stable_every_n", std::move(every_n)}, {"basis", basis}};
}

nlohmann::json OptionsEndpoint() {
  return {{"stability", OptionList(commands::StabilityOptions())},
          {"waves", OptionList(commands::WavesOptions())},
          {"simulate", OptionList(commands::SimulateOptions())},
          {"transient", OptionList(commands::TransientOptionsTable())},
          {"frequency", OptionList(commands::FrequencyOptionsTable())},
          {"refused", {"out", "plot", "vehicle_params", "resume", "scenario_file"}}};
}

}  // namespace platoon::explorer
