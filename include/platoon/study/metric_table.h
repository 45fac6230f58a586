#pragma once
// The metrics a sweep can compute at a grid point, as one typed table: name, help, unit, what
// each is computed from and how its value is taken from those results. The CLI's help, the
// validation of a metric list and the evaluation all read this table.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "platoon/analysis/applicability.h"
#include "platoon/analysis/critical_delay.h"
#include "platoon/analysis/family_frequency.h"
#include "platoon/analysis/minimum_headway.h"
#include "platoon/analysis/stability.h"
#include "platoon/analysis/transient.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/model/platoon_params.h"

namespace platoon {

// The analyses a metric is computed from. Each is done at most once per point, for all
// requested metrics together, and only where it applies (analysis/applicability.h).
struct MetricNeeds {
  bool transient = false;          // the simulated leader step, AnalyzeTransient (TransientApplies)
  bool stability_theorem = false;  // Theorem stability-3rd-order, CheckStability
  bool circular_spectrum = false;  // eq. chareqNoPlug mode by mode, CircularMaxReal
  bool prediction = false;         // the closed forms of eq. velc, PredictTransient
  // The model family's poles, ||T_0N||_inf and string stability, ComputeFamilyFrequency
  // (FamilyFrequencyApplies): every member of the family.
  bool family_frequency = false;
  // The smallest string-stable time headway, FindMinimumHeadway with its default options
  // (MinimumHeadwayApplies).
  bool minimum_headway = false;
  // The critical delay of each kind (DelayKind order: sensing, comm, actuation),
  // FindCriticalDelay with its default options (CriticalDelayApplies).
  std::array<bool, 3> critical_delay = {false, false, false};
};

// "transient run", "stability theorem", "circular spectrum", "prediction", joined by " + ".
std::string NeedsText(const MetricNeeds& needs);

enum class MetricKind {
  kNumber,  // a double, written as the shortest text that parses back to it
  kFlag,    // "true" / "false"
  kText,    // a word (the simulation status)
};

using MetricValue = std::variant<double, bool, std::string>;
// One metric at one point; empty where the metric is undefined or does not apply there
// (an empty CSV cell).
using MetricCell = std::optional<MetricValue>;

// The analyses done at one point: each present where a requested metric needs it and it
// applies.
struct PointAnalyses {
  std::optional<TransientReport> transient;
  std::optional<TransientPrediction> prediction;
  std::optional<StabilityConditions> stability;
  std::optional<double> circular_max_real;
  std::optional<FamilyFrequency> family;
  std::optional<MinimumHeadway> minimum_headway;
  std::array<std::optional<CriticalDelay>, 3> critical_delay;  // DelayKind order
};

// Whom a metric speaks of. Users read "stable" as "this platoon is stable", while the theorem
// behind it holds for every N at once: the help, the docs and the sweep's JSON say which.
enum class MetricScope {
  kThisN,   // the platoon of the point's N (a simulation, its poles, its transfer functions)
  kEveryN,  // every platoon size at once (the theorem's conditions, the signal velocities)
};
// "this N", "every N".
std::string_view MetricScopeName(MetricScope scope);

struct Metric {
  std::string_view name;  // as in --metrics and the CSV header
  std::string_view help;
  std::string_view unit;  // "1": dimensionless number; "-": a flag or a word
  MetricKind kind = MetricKind::kNumber;
  MetricNeeds needs;
  // The value at a point where every need applies (its analyses are then present in the
  // argument); empty where the metric is undefined there: no E for a diverged run, no half
  // period before the horizon, fewer amplitude windows than asked.
  MetricCell (*extract)(const PointAnalyses& analyses) = nullptr;
  MetricScope scope = MetricScope::kThisN;
};

// Every metric, in the order of the CLI's help; names are unique.
const std::vector<Metric>& MetricTable();
// nullptr when `name` is not in the table.
const Metric* FindMetric(std::string_view name);
// The metrics named in `names` (repeats allowed), in that order. Throws std::invalid_argument
// naming `metrics` for an empty list or an unknown name (listing the known ones).
std::vector<const Metric*> SelectMetrics(const std::vector<std::string>& names);

// Whether `metric` applies to a model measured with `transient`: every need applies (the
// predictions also need an undisturbed step); otherwise the first need that does not, with its
// reason.
Applicability MetricApplies(const Metric& metric, const PlatoonParams& params,
                            const TransientOptions& transient = {});

// The metrics at one parameter set: each needed analysis once, and only where it applies;
// a metric that does not apply gives an empty cell. Analyses throw std::invalid_argument for
// invalid parameters or options. Deterministic: the same inputs give the same cells whatever
// thread computes them.
std::vector<MetricCell> EvaluatePoint(const PlatoonParams& params,
                                      const std::vector<const Metric*>& metrics,
                                      const TransientOptions& transient);

// The CSV text of a cell: shortest round-trip number ("" for NaN), "true"/"false", the word,
// and "" for an empty cell.
std::string FormatCell(const MetricCell& cell);
// The inverse of FormatCell for a metric of `kind` (a row sent as text, e.g. between
// processes, comes back unchanged). Throws std::invalid_argument for text that FormatCell does
// not write.
MetricCell ParseCell(MetricKind kind, const std::string& text);

}  // namespace platoon
