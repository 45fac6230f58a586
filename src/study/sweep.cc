#include "platoon/study/sweep.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/stability.h"
#include "platoon/common/csv_table.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

const std::vector<std::string_view>& SweepableParams() {
  static const std::vector<std::string_view> names = {"friction", "rho_v", "rho_x",
                                                      "gx",       "gv",    "n"};
  return names;
}

std::string Cell(double x) { return std::isnan(x) ? std::string() : FormatNumber(x); }

std::string CoordinateText(const std::string& param, double value) {
  return param == "n" ? fmt::format("{}", static_cast<std::int64_t>(value)) : FormatNumber(value);
}

}  // namespace

SweepAxis ParseSweepAxis(std::string_view param, std::string_view spec,
                         std::string_view field_name) {
  SweepAxis axis;
  axis.param = std::string(param);
  std::replace(axis.param.begin(), axis.param.end(), '-', '_');
  const auto& names = SweepableParams();
  if (std::find(names.begin(), names.end(), axis.param) == names.end()) {
    ThrowInvalid("param", fmt::format("\"{}\"", param),
                 fmt::format("must be one of {}", fmt::join(names, ", ")));
  }
  const std::string field =
      field_name.empty() ? fmt::format("values ({})", axis.param) : std::string(field_name);
  const std::string text(spec);
  const auto parse = [&](const std::string& item) {
    const double v = ParseNumber(field, item);
    RequireFinite(field, v);
    return v;
  };
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ':')) parts.push_back(part);
    if (parts.size() != 3)
      ThrowInvalid(field, fmt::format("\"{}\"", text), "must be start:stop:count or a list a,b,c");
    const double start = parse(parts[0]), stop = parse(parts[1]);
    const double count = parse(parts[2]);
    if (count < 1 || count != std::floor(count) || count > 1e7) {
      ThrowInvalid(field, fmt::format("\"{}\"", text), "count must be an integer >= 1");
    }
    const auto k = static_cast<std::int64_t>(count);
    for (std::int64_t i = 0; i < k; ++i) {
      const double v =
          k == 1 ? start
                 : start + (stop - start) * static_cast<double>(i) / static_cast<double>(k - 1);
      // 1.4:2.8:8 should give 1.6, not 1.5999999999999999: keep 15 significant digits.
      axis.values.push_back(std::strtod(fmt::format("{:.15g}", v).c_str(), nullptr));
    }
  } else {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) axis.values.push_back(parse(item));
  }
  if (axis.values.empty()) ThrowInvalid(field, "\"\"", "must not be empty");
  for (double v : axis.values) {
    if (axis.param == "n" && (v < 1 || v != std::floor(v)))
      ThrowInvalid(field, v, "n must be an integer >= 1");
    if ((axis.param == "rho_v" || axis.param == "rho_x") && (v < 0 || v > 1)) {
      ThrowInvalid(field, v, "must be in [0, 1]");
    }
  }
  return axis;
}

const std::vector<MetricInfo>& SweepMetrics() {
  static const std::vector<MetricInfo> metrics = {
      {"total_abs_error", "measured E = sum_i integral |e_i| dt (empty when the run diverged)"},
      {"half_period", "measured half period T [s]"},
      {"first_amplitude", "measured A_1 [m]"},
      {"amplitude_ratio", "measured A_2/A_1"},
      {"amplitude_ratio_3_2", "measured A_3/A_2"},
      {"converged", "E's tail criterion was met before the horizon"},
      {"status", "simulation status: completed, diverged, step_limit"},
      {"predicted_total_abs_error", "eq. totalErrEst"},
      {"predicted_half_period", "eq. period"},
      {"predicted_first_amplitude", "eq. time"},
      {"predicted_amplitude_ratio", "eq. amplDecay"},
      {"jhat", "eq. jhat"},
      {"c_plus", "signal velocity c+ (eq. velc) [vehicles/s]"},
      {"c_minus", "signal velocity c- (eq. velc) [vehicles/s]"},
      {"theta_first_amplitude", "ln |A1_pred/A1_meas - 1|"},
      {"theta_amplitude_ratio", "ln |(A2/A1)_pred/(A2/A1)_meas - 1|"},
      {"theta_amplitude_ratio_3_2", "ln |(A3/A2)_pred/(A3/A2)_meas - 1|"},
      {"theta_half_period", "ln |T_pred/T_meas - 1|"},
      {"stable", "conditions I-III of Theorem stability-3rd-order hold"},
      {"margin", "(a gv - gx)/sqrt(2 gv^3)"},
      {"critical_friction", "smallest a for which I-III hold"},
      {"circular_max_real", "largest real part of the non-trivial circular modes"},
  };
  return metrics;
}

void SweepSpec::Validate() const {
  base.Validate();
  transient.Validate();
  if (axes.empty())
    ThrowInvalid("param", "(none)", "give at least one --param NAME --values SPEC pair");
  for (std::size_t i = 0; i < axes.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (axes[i].param == axes[j].param) ThrowInvalid("param", axes[i].param, "is swept twice");
    }
    if (axes[i].values.empty())
      ThrowInvalid(fmt::format("values ({})", axes[i].param), "\"\"", "must not be empty");
  }
  if (metrics.empty()) ThrowInvalid("metrics", "\"\"", "must name at least one metric");
  for (const std::string& m : metrics) {
    const auto& known = SweepMetrics();
    if (std::none_of(known.begin(), known.end(),
                     [&](const MetricInfo& k) { return k.name == m; })) {
      std::vector<std::string_view> names;
      for (const auto& k : known) names.push_back(k.name);
      ThrowInvalid("metrics", fmt::format("\"{}\"", m),
                   fmt::format("must be among {}", fmt::join(names, ", ")));
    }
  }
  if (threads < 0)
    ThrowInvalid("threads", static_cast<double>(threads), "must be >= 0 (0: all cores)");
  for (std::int64_t i = 0; i < size(); i += std::max<std::int64_t>(1, size() / 64))
    PointParams(i).Validate();
}

std::int64_t SweepSpec::size() const {
  std::int64_t total = 1;
  for (const SweepAxis& a : axes) total *= static_cast<std::int64_t>(a.values.size());
  return total;
}

std::vector<double> SweepSpec::PointCoordinates(std::int64_t index) const {
  std::vector<double> coords(axes.size());
  for (std::size_t k = axes.size(); k-- > 0;) {
    const auto len = static_cast<std::int64_t>(axes[k].values.size());
    coords[k] = axes[k].values[static_cast<std::size_t>(index % len)];
    index /= len;
  }
  return coords;
}

PlatoonParams SweepSpec::PointParams(std::int64_t index) const {
  PlatoonParams p = base;
  const std::vector<double> coords = PointCoordinates(index);
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const std::string& name = axes[k].param;
    const double v = coords[k];
    if (name == "friction") p.friction = v;
    if (name == "rho_v") p.rho_v = v;
    if (name == "rho_x") p.rho_x = v;
    if (name == "gx") p.gx = v;
    if (name == "gv") p.gv = v;
    if (name == "n") p.n = static_cast<std::int64_t>(v);
  }
  return p;
}

std::vector<std::string> EvaluateMetrics(const PlatoonParams& params,
                                         const std::vector<std::string>& metrics,
                                         const TransientOptions& transient) {
  const auto needs = [&](std::initializer_list<std::string_view> keys) {
    return std::any_of(metrics.begin(), metrics.end(), [&](const std::string& m) {
      return std::find(keys.begin(), keys.end(), m) != keys.end();
    });
  };
  TransientReport report;
  if (needs({"total_abs_error", "half_period", "first_amplitude", "amplitude_ratio",
             "amplitude_ratio_3_2", "converged", "status", "theta_first_amplitude",
             "theta_amplitude_ratio", "theta_amplitude_ratio_3_2", "theta_half_period"})) {
    report = AnalyzeTransient(params, transient);
  } else if (SignalVelocitiesApply(params)) {
    report.predicted = PredictTransient(params);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const TransientPrediction predicted =
      report.predicted.value_or(TransientPrediction{nan, nan, nan, nan, nan, nan, nan});
  const TransientRelativeErrors relative =
      report.relative_errors.value_or(TransientRelativeErrors{nan, {}, nan});
  StabilityConditions stability;
  if (needs({"stable", "margin", "critical_friction"}) && StabilityTheoremApplies(params)) {
    stability = CheckStability(params);
  }
  const TransientMeasurement& m = report.measured;
  const bool completed = m.status == SimulationStatus::kCompleted;
  std::vector<std::string> cells;
  for (const std::string& key : metrics) {
    const auto at = [](const std::vector<double>& v, std::size_t i) {
      return i < v.size() ? v[i] : NAN;
    };
    if (key == "total_abs_error") cells.push_back(completed ? Cell(m.total_abs_error) : "");
    if (key == "half_period") cells.push_back(m.half_period_found ? Cell(m.half_period) : "");
    if (key == "first_amplitude") cells.push_back(Cell(at(m.amplitudes, 0)));
    if (key == "amplitude_ratio") cells.push_back(Cell(at(m.amplitude_ratios, 0)));
    if (key == "amplitude_ratio_3_2") cells.push_back(Cell(at(m.amplitude_ratios, 1)));
    if (key == "theta_amplitude_ratio") {
      cells.push_back(Cell(at(relative.amplitude_ratios, 0)));
    }
    if (key == "theta_amplitude_ratio_3_2") {
      cells.push_back(Cell(at(relative.amplitude_ratios, 1)));
    }
    if (key == "converged") cells.push_back(m.converged ? "true" : "false");
    if (key == "status") cells.push_back(std::string(StatusName(m.status)));
    if (key == "predicted_total_abs_error") cells.push_back(Cell(predicted.total_abs_error));
    if (key == "predicted_half_period") cells.push_back(Cell(predicted.half_period));
    if (key == "predicted_first_amplitude") cells.push_back(Cell(predicted.first_amplitude));
    if (key == "predicted_amplitude_ratio") cells.push_back(Cell(predicted.amplitude_ratio));
    if (key == "jhat") cells.push_back(Cell(predicted.jhat));
    if (key == "c_plus") cells.push_back(Cell(predicted.c_plus));
    if (key == "c_minus") cells.push_back(Cell(predicted.c_minus));
    if (key == "theta_first_amplitude") cells.push_back(Cell(relative.first_amplitude));
    if (key == "theta_half_period") cells.push_back(Cell(relative.half_period));
    if (key == "stable") {
      cells.push_back(!StabilityTheoremApplies(params) ? "" : stability.stable ? "true" : "false");
    }
    if (key == "margin") {
      cells.push_back(StabilityTheoremApplies(params) ? Cell(stability.margin) : "");
    }
    if (key == "critical_friction") {
      cells.push_back(stability.critical_friction ? Cell(*stability.critical_friction) : "");
    }
    if (key == "circular_max_real") {
      cells.push_back(CircularSpectrumApplies(params) ? Cell(CircularMaxReal(params)) : "");
    }
  }
  return cells;
}

SweepOutcome RunSweep(const SweepSpec& spec, const std::string& csv_path, bool resume,
                      const std::function<void(const SweepProgress&)>& progress,
                      const std::function<bool()>& stop) {
  spec.Validate();
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t total = spec.size();
  std::vector<std::string> header;
  for (const SweepAxis& a : spec.axes) header.push_back(a.param);
  for (const std::string& m : spec.metrics) header.push_back(m);
  const std::string header_line = fmt::format("{}", fmt::join(header, ","));

  std::map<std::string, std::int64_t> index_of;  // coordinates text -> point index
  std::vector<std::string> key_of(static_cast<std::size_t>(total));
  for (std::int64_t i = 0; i < total; ++i) {
    const std::vector<double> c = spec.PointCoordinates(i);
    std::vector<std::string> cells;
    for (std::size_t k = 0; k < c.size(); ++k)
      cells.push_back(CoordinateText(spec.axes[k].param, c[k]));
    key_of[i] = fmt::format("{}", fmt::join(cells, ","));
    index_of[key_of[i]] = i;
  }

  std::vector<std::string> rows(static_cast<std::size_t>(total));  // finished lines, no '\n'
  std::vector<char> done(static_cast<std::size_t>(total), 0);
  SweepOutcome outcome;
  outcome.total = total;
  if (resume) {
    std::ifstream in(csv_path, std::ios::binary);
    if (in) {
      std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::size_t pos = 0;
      bool first = true;
      while (pos < content.size()) {
        const auto nl = content.find('\n', pos);
        if (nl == std::string::npos) break;  // a torn last line: recomputed
        const std::string line = content.substr(pos, nl - pos);
        pos = nl + 1;
        if (first) {
          if (line != header_line) {
            throw std::invalid_argument(fmt::format(
                "resume = \"{}\" is invalid: its header \"{}\" is not this sweep's \"{}\"",
                csv_path, line, header_line));
          }
          first = false;
          continue;
        }
        const std::vector<std::string> cells = SplitCsvLine(line);
        if (cells.size() != header.size()) continue;
        std::vector<std::string> key_cells(
            cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(spec.axes.size()));
        const auto it = index_of.find(fmt::format("{}", fmt::join(key_cells, ",")));
        if (it == index_of.end()) {
          throw std::invalid_argument(
              fmt::format("resume = \"{}\" is invalid: row \"{}\" is not a point of this sweep",
                          csv_path, line));
        }
        if (!done[it->second]) ++outcome.reused;
        done[it->second] = 1;
        rows[it->second] = line;
      }
    }
  }

  // The journal: the header and the reused rows, then every new row appended and flushed.
  {
    OutputFile fresh(csv_path, "out");
    fresh.stream() << header_line << '\n';
    for (std::int64_t i = 0; i < total; ++i) {
      if (done[i]) fresh.stream() << rows[i] << '\n';
    }
    fresh.Commit();
  }
  std::FILE* journal = std::fopen(csv_path.c_str(), "ab");
  if (!journal) throw std::runtime_error(fmt::format("cannot append to \"{}\"", csv_path));

  std::vector<std::int64_t> pending;
  for (std::int64_t i = 0; i < total; ++i) {
    if (!done[i]) pending.push_back(i);
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stopped{false};
  std::mutex mutex;
  std::int64_t finished = outcome.reused;
  std::exception_ptr failure;
  const auto worker = [&] {
    while (true) {
      if (stopped || (stop && stop())) {
        stopped = true;
        return;
      }
      const std::size_t k = next.fetch_add(1);
      if (k >= pending.size()) return;
      const std::int64_t i = pending[k];
      std::string line;
      try {
        const std::vector<std::string> cells =
            EvaluateMetrics(spec.PointParams(i), spec.metrics, spec.transient);
        line = fmt::format("{},{}", key_of[i], fmt::join(cells, ","));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        stopped = true;
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      rows[i] = line;
      done[i] = 1;
      std::fputs((line + "\n").c_str(), journal);
      std::fflush(journal);
      ++finished;
      ++outcome.computed;
      if (progress) {
        SweepProgress p;
        p.done = finished;
        p.total = total;
        p.elapsed_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        p.eta_seconds = p.elapsed_seconds / static_cast<double>(outcome.computed) *
                        static_cast<double>(total - finished);
        progress(p);
      }
    }
  };
  unsigned threads = spec.threads > 0 ? static_cast<unsigned>(spec.threads)
                                      : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(
      std::min<std::size_t>(threads, std::max<std::size_t>(1, pending.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  std::fclose(journal);
  if (failure) std::rethrow_exception(failure);

  outcome.interrupted = finished < total;
  if (!outcome.interrupted) {
    OutputFile sorted(csv_path, "out");
    sorted.stream() << header_line << '\n';
    for (const std::string& row : rows) sorted.stream() << row << '\n';
    sorted.Commit();
  }
  outcome.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace platoon
