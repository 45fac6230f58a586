#include "platoon/commands/sweep.h"

#include <fmt/format.h>

#include <limits>

#include "platoon/commands/model_json.h"
#include "platoon/common/csv_table.h"
#include "platoon/common/validation.h"
#include "platoon/study/statistics.h"

namespace platoon::commands {
namespace {

bool IntegerAxis(const std::string& name) {
  for (const SweepableParam& p : SweepableParams()) {
    if (p.name == name) return p.integer;
  }
  return false;
}

SweepColumnData::Kind KindOf(const std::string& name, bool axis) {
  if (axis) return SweepColumnData::kNumber;
  const Metric* m = FindMetric(name);
  if (!m || m->kind == MetricKind::kNumber) return SweepColumnData::kNumber;
  return m->kind == MetricKind::kFlag ? SweepColumnData::kFlag : SweepColumnData::kText;
}

// The columns of the CSV the sweep wrote, in grid order (the file is complete).
std::vector<SweepColumnData> ReadColumns(const std::string& path, std::size_t axes) {
  const CsvTable table = ReadCsvTable(path);
  std::vector<SweepColumnData> columns;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    SweepColumnData column;
    column.name = table.header[c];
    column.kind = KindOf(column.name, c < axes);
    column.integer = c < axes && IntegerAxis(column.name);
    for (const std::vector<std::string>& row : table.rows) {
      const std::string cell = c < row.size() ? row[c] : std::string();
      if (column.kind == SweepColumnData::kNumber) {
        column.numbers.push_back(cell.empty() ? std::numeric_limits<double>::quiet_NaN()
                                              : ParseNumber(column.name, cell));
      } else {
        column.texts.push_back(cell);
      }
    }
    columns.push_back(std::move(column));
  }
  return columns;
}

std::vector<SweepColumnData> MemoryColumns(const MemorySink& sink) {
  std::vector<SweepColumnData> columns;
  for (const SweepColumn& c : sink.columns()) {
    SweepColumnData column;
    column.name = c.name;
    column.kind = c.axis || c.kind == MetricKind::kNumber ? SweepColumnData::kNumber
                  : c.kind == MetricKind::kFlag           ? SweepColumnData::kFlag
                                                          : SweepColumnData::kText;
    column.integer = c.axis && IntegerAxis(c.name);
    column.numbers = c.numbers;
    column.texts = c.texts;
    columns.push_back(std::move(column));
  }
  return columns;
}

// Hands every row to the CSV journal and to a table in memory.
class TeeSink final : public ResultSink {
 public:
  TeeSink(ResultSink& file, MemorySink& memory) : file_(file), memory_(memory) {}
  std::vector<bool> Open(const SweepLayout& layout) override {
    std::vector<bool> done = file_.Open(layout);
    memory_.Open(layout);
    return done;
  }
  void Add(const PointRow& row) override {
    file_.Add(row);
    memory_.Add(row);
  }
  void Close(bool complete) override {
    file_.Close(complete);
    memory_.Close(complete);
  }

 private:
  ResultSink& file_;
  MemorySink& memory_;
};

}  // namespace

const CommandHelp& SweepHelp() {
  static const CommandHelp help{
      "sweep",
      "Sweep model parameters over a grid and compute transient, stability, frequency and delay "
      "metrics at every point, in parallel; the CSV is appended point by point and --resume "
      "completes an interrupted sweep.",
      ""};
  return help;
}

const OptionTable<SweepRequest>& SweepOptions() {
  static const OptionTable<SweepRequest> table = [] {
    using R = SweepRequest;
    OptionTable<R> t;
    std::string param_help = "parameter to sweep (repeat with --values for a grid):";
    for (const SweepableParam& p : SweepableParams()) {
      param_help += fmt::format("\n  {}: {}", p.name, p.help);
    }
    t.Add({"param", "", param_help, OptionKind::kRepeated, ""},
          [](R& r, std::string_view text) { r.params.emplace_back(text); });
    t.Add({"values", "",
           "values of the matching --param: start:stop:count (e.g. 1.4:2.8:29) or a list "
           "(0.34,0.36,0.38)",
           OptionKind::kRepeated, ""},
          [](R& r, std::string_view text) { r.values.emplace_back(text); });
    std::string metric_help =
        "comma-separated metrics per point (a metric that does not apply to a point leaves its "
        "cell empty); [unit; scope]: \"this N\" speaks of the platoon of the point's N, "
        "\"every N\" of every platoon size at once (the theorem):";
    for (const Metric& m : MetricTable()) {
      metric_help += fmt::format("\n  {} [{}; {}]: {} ({})", m.name, m.unit,
                                 MetricScopeName(m.scope), m.help, NeedsText(m.needs));
    }
    AddText(t, "metrics", metric_help, [](R& r) -> std::string& { return r.metrics; });
    AddInteger(t, "threads",
               fmt::format("worker threads (0: all cores; at most the number of points and {})",
                           ThreadPoolEvaluator::kMaxThreads),
               [](R& r) -> int& { return r.threads; });
    AddText(t, "out", "CSV file: header = swept parameters, then the metrics",
            [](R& r) -> std::string& { return r.out; });
    AddFlag(t, "resume", "keep the finished rows of --out and compute the rest",
            [](R& r) -> bool& { return r.resume; });
    AddReal(t, "error_rtol", "relative accuracy of E",
            [](R& r) -> double& { return r.transient.error_rtol; });
    AddSimulationFields(t, &R::spec, {FieldGroup::kModel}, {"integrator", "disturbance"});
    return t;
  }();
  return table;
}

SweepSpec MakeSweepSpec(const SweepRequest& request, bool require_out) {
  SweepSpec spec;
  spec.base = request.spec.model;
  spec.variation = request.spec.variation;
  spec.threads = request.threads;
  spec.transient = request.transient;
  spec.transient.solver.integrator = request.spec.solver.integrator;
  spec.transient.disturbances = request.spec.scenario.disturbances;
  if (request.params.size() != request.values.size()) {
    ThrowInvalid("param", fmt::format("{} times", request.params.size()),
                 fmt::format("each --param needs one --values (got {})", request.values.size()));
  }
  request.spec.RequireFrictionApplies();
  for (std::size_t i = 0; i < request.params.size(); ++i) {
    spec.axes.push_back(ParseSweepAxis(request.params[i], request.values[i]));
    // Every point would be the same double integrator, under different friction labels.
    if (spec.base.order == 2 &&
        (request.params[i] == "friction" || request.params[i] == "spread_friction")) {
      ThrowInvalid("param", fmt::format("\"{}\"", request.params[i]),
                   "sweeps the viscous friction a of the order-3 vehicle; the double integrator "
                   "of order 2 has no friction term: give order 3, or sweep another parameter");
    }
  }
  spec.metrics = SplitCsvLine(request.metrics);
  if (require_out && request.out.empty()) {
    ThrowInvalid("out", "\"\"", "a sweep needs --out FILE.csv");
  }
  spec.Validate();
  return spec;
}

SweepRun RunSweepRequest(const SweepRequest& request, const SweepRunOptions& options,
                         const Stop& stop) {
  SweepRun run;
  run.spec = MakeSweepSpec(request, options.require_out);
  if (request.resume && request.out.empty()) {
    ThrowInvalid("resume", "true", "needs out, the CSV file to resume");
  }
  ThreadPoolEvaluator evaluator(run.spec.threads);
  MemorySink memory;
  if (request.out.empty()) {
    run.outcome = RunSweep(run.spec, evaluator, memory, options.progress, stop);
    run.columns = MemoryColumns(memory);
    return run;
  }
  CsvJournalSink file(request.out, request.resume);
  if (!options.keep_columns) {
    run.outcome = RunSweep(run.spec, evaluator, file, options.progress, stop);
    return run;
  }
  TeeSink both(file, memory);
  run.outcome = RunSweep(run.spec, evaluator, both, options.progress, stop);
  // A complete file holds the rows a resume reused too, in grid order; otherwise the rows of
  // this run are what there is.
  run.columns = run.outcome.complete() ? ReadColumns(request.out, run.spec.axes.size())
                                       : MemoryColumns(memory);
  return run;
}

SweepRun RunSweepRequest(const SweepRequest& request, const Stop& stop) {
  return RunSweepRequest(request, SweepRunOptions{}, stop);
}

nlohmann::json SweepStatistics(const SweepRequest& request, const SweepOutcome& o,
                               const std::vector<SweepColumnData>* columns) {
  std::vector<SweepColumnData> read;
  if (!columns) {
    if (!o.complete() || request.out.empty()) return nullptr;
    read = ReadColumns(request.out, request.params.size());
    columns = &read;
  }
  nlohmann::json stats = nlohmann::json::object();
  for (std::size_t c = request.params.size(); c < columns->size(); ++c) {
    const SweepColumnData& column = (*columns)[c];
    if (column.kind != SweepColumnData::kNumber) continue;
    const Distribution d = Summarize(column.numbers);
    const auto value = [&](double x) {
      return d.count > 0 ? nlohmann::json(x) : nlohmann::json(nullptr);
    };
    stats[column.name] = {{"count", d.count},
                          {"min", value(d.min)},
                          {"median", value(d.median)},
                          {"p95", value(d.p95)},
                          {"max", value(d.max)}};
  }
  return stats;
}

nlohmann::json SweepJson(const SweepRequest& request, const SweepOutcome& o,
                         const std::vector<SweepColumnData>* columns) {
  nlohmann::json failed = nlohmann::json::array();
  // Whom each metric speaks of (MetricScope): "stable" is the theorem for every N.
  nlohmann::json scopes = nlohmann::json::object();
  for (const std::string& name : SplitCsvLine(request.metrics)) {
    if (const Metric* m = FindMetric(name)) scopes[name] = std::string(MetricScopeName(m->scope));
  }
  for (const PointFailure& f : o.failed) {
    failed.push_back({{"index", f.index}, {"point", f.point}, {"error", f.message}});
  }
  return {{"total", o.total},
          {"computed", o.computed},
          {"reused", o.reused},
          {"interrupted", o.interrupted},
          {"wall_seconds", o.wall_seconds},
          {"out", request.out.empty() ? nlohmann::json(nullptr) : nlohmann::json(request.out)},
          {"threads", request.threads},
          {"workers", o.workers},
          {"ranks", o.ranks},
          {"seconds_per_point",
           o.computed > 0 ? nlohmann::json(o.wall_seconds / static_cast<double>(o.computed))
                          : nlohmann::json(nullptr)},
          {"not_applicable", o.not_applicable},
          {"metric_scopes", scopes},
          {"failed", failed},
          {"statistics", SweepStatistics(request, o, columns)},
          {"parameters", ModelJson(request.spec.model, request.spec.variation)}};
}

std::vector<std::string> SweepMessages(const SweepRequest& request, const SweepOutcome& o,
                                       bool json) {
  std::vector<std::string> lines;
  for (const auto& [metric, reason] : o.not_applicable)
    lines.push_back(
        fmt::format("sweep: {} left empty where it does not apply: {}", metric, reason));
  for (const PointFailure& f : o.failed)
    lines.push_back(fmt::format("sweep: point {} failed: {}", f.point, f.message));
  if (!json) {
    lines.push_back(fmt::format("sweep: {} of {} points in {} ({} computed, {} reused), {:.2f} s",
                                o.computed + o.reused, o.total, request.out, o.computed, o.reused,
                                o.wall_seconds));
  }
  if (o.interrupted) {
    lines.push_back("sweep: interrupted; run again with --resume to finish");
  } else if (!o.failed.empty()) {
    lines.push_back(fmt::format("sweep: {} points failed; run again with --resume to retry them",
                                o.failed.size()));
  }
  return lines;
}

}  // namespace platoon::commands
