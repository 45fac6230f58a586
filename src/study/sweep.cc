#include "platoon/study/sweep.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "platoon/common/validation.h"
#include "platoon/io/params_json.h"
#include "platoon/io/simulation_json.h"
#include "platoon/simulation/run_limits.h"

namespace platoon {
namespace {

// Reasons are listed with at most this many values of their field.
constexpr std::size_t kListedValues = 4;

// The points ruled out for one metric by one field and rule, and the values that did it.
struct ReasonGroup {
  std::string field, rule;
  std::vector<std::string> values;  // distinct, in grid order; at most kListedValues + 1
};

std::string GroupText(const ReasonGroup& g) {
  std::vector<std::string> shown(
      g.values.begin(),
      g.values.begin() + static_cast<std::ptrdiff_t>(std::min(g.values.size(), kListedValues)));
  if (g.values.size() > kListedValues) shown.emplace_back("...");
  return fmt::format("{} = {}: {}", g.field, fmt::join(shown, ", "), g.rule);
}

// Everything RunSweep needs before its sink is opened, checked.
struct Prepared {
  SweepPlan plan;
  std::vector<const Metric*> metrics;
  std::map<std::string, std::string> not_applicable;
};

Prepared Prepare(const SweepSpec& spec) {
  spec.transient.Validate();
  Prepared prep{spec.plan(), SelectMetrics(spec.metrics), {}};
  if (spec.threads < 0) ThrowInvalid("threads", spec.threads, "must be >= 0 (0: all cores)");
  // The base's own value of a swept field is never used (sweeping n, its default 250 would be
  // named where a point's n is meant): the first point stands for the base, and ValidatePoints
  // names the point where another fails.
  prep.plan.Params(0).Validate();
  prep.plan.ValidatePoints();

  // Where each metric applies: one pass over the grid, parameters only (nothing is computed),
  // so the reasons do not depend on which points a resumed sweep still has to do.
  std::vector<const Metric*> distinct;
  for (const Metric* m : prep.metrics) {
    if (std::find(distinct.begin(), distinct.end(), m) == distinct.end()) distinct.push_back(m);
  }
  const auto transient_metric = std::find_if(distinct.begin(), distinct.end(),
                                             [](const Metric* m) { return m->needs.transient; });
  std::int64_t transient_points = 0;
  Applicability transient_reason;
  std::vector<std::vector<ReasonGroup>> groups(distinct.size());
  PlatoonParams p = prep.plan.base();
  for (std::int64_t i = 0; i < prep.plan.size(); ++i) {
    prep.plan.Apply(i, p);
    // A disturbance must name a vehicle of every point's platoon (a swept N included).
    for (const Disturbance& d : spec.transient.disturbances) d.Validate(p);
    if (transient_metric != distinct.end()) {
      try {
        RequireTractableRun(p, spec.transient.disturbances, spec.transient.solver);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(
            fmt::format("{} (at the grid point {})", e.what(), prep.plan.Describe(i)));
      }
    }
    if (transient_metric != distinct.end()) {
      if (Applicability a = TransientApplies(p)) {
        ++transient_points;
      } else if (transient_reason) {
        transient_reason = std::move(a);
      }
    }
    for (std::size_t k = 0; k < distinct.size(); ++k) {
      const Applicability a = MetricApplies(*distinct[k], p, spec.transient);
      if (a) continue;
      auto g = std::find_if(groups[k].begin(), groups[k].end(), [&](const ReasonGroup& r) {
        return r.field == a.field && r.rule == a.rule;
      });
      if (g == groups[k].end()) g = groups[k].insert(groups[k].end(), {a.field, a.rule, {}});
      // One value past those listed is enough to know that more exist.
      if (g->values.size() <= kListedValues &&
          std::find(g->values.begin(), g->values.end(), a.value) == g->values.end())
        g->values.push_back(a.value);
    }
  }
  if (transient_metric != distinct.end() && transient_points == 0) {
    RequireApplies(transient_reason,
                   fmt::format("metric {} (the leader-step transient)", (*transient_metric)->name));
  }
  for (std::size_t k = 0; k < distinct.size(); ++k) {
    if (groups[k].empty()) continue;
    const Metric& m = *distinct[k];
    std::vector<std::string> texts;
    for (const ReasonGroup& g : groups[k]) texts.push_back(GroupText(g));
    prep.not_applicable[std::string(m.name)] = fmt::format("{}", fmt::join(texts, "; "));
  }
  return prep;
}

}  // namespace

void SweepSpec::Validate() const { Prepare(*this); }

std::int64_t SweepSpec::size() const { return GridSize(axes); }

PlatoonParams SweepSpec::PointParams(std::int64_t index) const { return plan().Params(index); }

std::vector<double> SweepSpec::PointCoordinates(std::int64_t index) const {
  return plan().Coordinates(index);
}

std::string SweepStamp(const SweepSpec& spec) {
  nlohmann::json variation = {{"seed", spec.variation.seed},
                              {"spread", spec.variation.spread.s},
                              {"table_columns", nlohmann::json::array()},
                              {"table_rows", nlohmann::json::array()}};
  for (const VehicleParam p : spec.variation.table.columns)
    variation["table_columns"].push_back(std::string(VehicleParamName(p)));
  for (const VehicleTable::Row& row : spec.variation.table.rows) {
    nlohmann::json values = nlohmann::json::array();
    // A cell not given is NaN, which JSON has no number for.
    for (const double v : row.values)
      values.push_back(std::isnan(v) ? nlohmann::json() : nlohmann::json(v));
    variation["table_rows"].push_back({{"vehicle", row.vehicle}, {"values", values}});
  }
  const TransientOptions& t = spec.transient;
  const SolverOptions& solver = t.solver;
  const nlohmann::json stamp = {{"model", ToJson(spec.base)},
                                {"variation", variation},
                                {"transient",
                                 {{"amplitudes", t.amplitudes},
                                  {"error_rtol", t.error_rtol},
                                  {"horizon", t.horizon},
                                  {"disturbances", ToJson(t.disturbances)}}},
                                {"solver",
                                 {{"rtol", solver.rtol},
                                  {"atol", solver.atol},
                                  {"divergence_bound", solver.divergence_bound},
                                  {"max_steps", solver.max_steps},
                                  {"integrator", std::string(IntegratorName(solver.integrator))}}}};
  return stamp.dump();
}

std::vector<std::string> EvaluateMetrics(const PlatoonParams& params,
                                         const std::vector<std::string>& metrics,
                                         const TransientOptions& transient) {
  const std::vector<MetricCell> cells = EvaluatePoint(params, SelectMetrics(metrics), transient);
  std::vector<std::string> text;
  text.reserve(cells.size());
  for (const MetricCell& c : cells) text.push_back(FormatCell(c));
  return text;
}

SweepOutcome RunSweep(const SweepSpec& spec, SweepEvaluator& evaluator, ResultSink& sink,
                      const std::function<void(const SweepProgress&)>& progress,
                      const std::function<bool()>& stop) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const Prepared prep = Prepare(spec);
  const SweepPlan& plan = prep.plan;
  SweepOutcome outcome;
  outcome.total = plan.size();
  outcome.not_applicable = prep.not_applicable;

  const std::vector<bool> done = sink.Open(SweepLayout{plan, prep.metrics, SweepStamp(spec)});
  std::vector<std::int64_t> pending;
  for (std::int64_t i = 0; i < outcome.total; ++i) {
    if (!done[static_cast<std::size_t>(i)]) pending.push_back(i);
  }
  outcome.reused = outcome.total - static_cast<std::int64_t>(pending.size());

  std::atomic<bool> stop_requested{false};
  const StopRequest poll = [&] {
    if (!stop || !stop()) return false;
    stop_requested = true;
    return true;
  };
  const PointTask task = [&](std::int64_t index) {
    return EvaluatePoint(plan.Params(index), prep.metrics, spec.transient);
  };
  std::int64_t attempted = 0;
  const RowHandler deliver = [&](PointRow&& row) {
    ++attempted;
    if (row.failed()) {
      outcome.failed.push_back({row.index, plan.Describe(row.index), row.error});
    } else {
      sink.Add(row);
      ++outcome.computed;
    }
    if (progress) {
      SweepProgress p;
      p.done = outcome.reused + outcome.computed;
      p.reused = outcome.reused;
      p.total = outcome.total;
      p.elapsed_seconds = elapsed();
      const auto left = static_cast<double>(static_cast<std::int64_t>(pending.size()) - attempted);
      p.eta_seconds = p.elapsed_seconds / static_cast<double>(attempted) * left;
      progress(p);
    }
  };
  evaluator.Evaluate(pending, task, deliver, poll);
  outcome.workers = evaluator.workers();
  outcome.ranks = evaluator.ranks();
  std::sort(outcome.failed.begin(), outcome.failed.end(),
            [](const PointFailure& a, const PointFailure& b) { return a.index < b.index; });
  outcome.interrupted = stop_requested && !outcome.complete();
  sink.Close(outcome.complete());
  outcome.wall_seconds = elapsed();
  return outcome;
}

SweepOutcome RunSweep(const SweepSpec& spec, const std::string& csv_path, bool resume,
                      const std::function<void(const SweepProgress&)>& progress,
                      const std::function<bool()>& stop) {
  ThreadPoolEvaluator evaluator(spec.threads < 0 ? 0 : spec.threads);
  CsvJournalSink sink(csv_path, resume);
  return RunSweep(spec, evaluator, sink, progress, stop);
}

}  // namespace platoon
