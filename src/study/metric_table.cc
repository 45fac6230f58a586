#include "platoon/study/metric_table.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <stdexcept>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

MetricCell Number(double x) {
  if (std::isnan(x)) return std::nullopt;
  return x;
}

MetricCell At(const std::vector<double>& values, std::size_t i) {
  if (i >= values.size()) return std::nullopt;
  return Number(values[i]);
}

const TransientMeasurement& Measured(const PointAnalyses& a) { return a.transient->measured; }
const TransientPrediction& Predicted(const PointAnalyses& a) { return *a.prediction; }
// Present whenever the prediction is: AnalyzeTransient fills both where SignalVelocitiesApply.
const TransientRelativeErrors& Relative(const PointAnalyses& a) {
  return *a.transient->relative_errors;
}

constexpr MetricNeeds kTransient{.transient = true};
constexpr MetricNeeds kPrediction{.prediction = true};
constexpr MetricNeeds kTransientAndPrediction{.transient = true, .prediction = true};
constexpr MetricNeeds kStability{.stability_theorem = true};
constexpr MetricNeeds kCircular{.circular_spectrum = true};
constexpr MetricNeeds kFamily{.family_frequency = true};
constexpr MetricNeeds kHeadway{.minimum_headway = true};
constexpr MetricNeeds CriticalNeeds(DelayKind kind) {
  MetricNeeds needs;
  needs.critical_delay[static_cast<std::size_t>(kind)] = true;
  return needs;
}

constexpr MetricScope kEveryN = MetricScope::kEveryN;

MetricCell PolesStable(const PointAnalyses& a) {
  if (!a.family->stability.stable) return std::nullopt;
  return *a.family->stability.stable;
}

MetricCell TheoremStable(const PointAnalyses& a) { return a.stability->stable; }

template <DelayKind kind>
MetricCell CriticalDelayOf(const PointAnalyses& a) {
  const std::optional<CriticalDelay>& c = a.critical_delay[static_cast<std::size_t>(kind)];
  if (!c->delay) return std::nullopt;
  return Number(*c->delay);
}

constexpr MetricKind kNumber = MetricKind::kNumber;
constexpr MetricKind kFlag = MetricKind::kFlag;
constexpr MetricKind kText = MetricKind::kText;

}  // namespace

std::string_view MetricScopeName(MetricScope scope) {
  return scope == MetricScope::kEveryN ? "every N" : "this N";
}

std::string NeedsText(const MetricNeeds& needs) {
  std::vector<std::string_view> parts;
  if (needs.transient) parts.push_back("transient run");
  if (needs.prediction) parts.push_back("prediction");
  if (needs.stability_theorem) parts.push_back("stability theorem");
  if (needs.circular_spectrum) parts.push_back("circular spectrum");
  if (needs.family_frequency) parts.push_back("family frequency");
  if (needs.minimum_headway) parts.push_back("minimum headway search");
  for (std::size_t k = 0; k < needs.critical_delay.size(); ++k) {
    if (!needs.critical_delay[k]) continue;
    parts.push_back(std::array<std::string_view, 3>{"critical delay search (sensing)",
                                                    "critical delay search (comm)",
                                                    "critical delay search (actuation)"}[k]);
  }
  return fmt::format("{}", fmt::join(parts, " + "));
}

const std::vector<Metric>& MetricTable() {
  static const std::vector<Metric> table = {
      {"total_abs_error",
       "measured E = sum_i integral |e_i| dt (eq. totalAbsError); empty when the run did not "
       "complete",
       "m s", kNumber, kTransient,
       [](const PointAnalyses& a) -> MetricCell {
         const TransientMeasurement& m = Measured(a);
         if (m.status != SimulationStatus::kCompleted) return std::nullopt;
         return Number(m.total_abs_error);
       }},
      {"half_period", "measured half period T, the first zero of z_N - z_0", "s", kNumber,
       kTransient,
       [](const PointAnalyses& a) -> MetricCell {
         const TransientMeasurement& m = Measured(a);
         if (!m.half_period_found) return std::nullopt;
         return Number(m.half_period);
       }},
      {"first_amplitude", "measured A_1", "m", kNumber, kTransient,
       [](const PointAnalyses& a) { return At(Measured(a).amplitudes, 0); }},
      {"amplitude_ratio", "measured A_2/A_1", "1", kNumber, kTransient,
       [](const PointAnalyses& a) { return At(Measured(a).amplitude_ratios, 0); }},
      {"amplitude_ratio_3_2", "measured A_3/A_2", "1", kNumber, kTransient,
       [](const PointAnalyses& a) { return At(Measured(a).amplitude_ratios, 1); }},
      {"converged", "E's tail criterion was met before the horizon", "-", kFlag, kTransient,
       [](const PointAnalyses& a) -> MetricCell { return Measured(a).converged; }},
      {"status", "simulation status: completed, diverged, step_limit, step_underflow", "-", kText,
       kTransient,
       [](const PointAnalyses& a) -> MetricCell {
         return std::string(StatusName(Measured(a).status));
       }},
      {"predicted_total_abs_error", "predicted E (eq. totalErrEst)", "m s", kNumber, kPrediction,
       [](const PointAnalyses& a) { return Number(Predicted(a).total_abs_error); }},
      {"predicted_half_period", "predicted T (eq. period)", "s", kNumber, kPrediction,
       [](const PointAnalyses& a) { return Number(Predicted(a).half_period); }},
      {"predicted_first_amplitude", "predicted A_1 (eq. time)", "m", kNumber, kPrediction,
       [](const PointAnalyses& a) { return Number(Predicted(a).first_amplitude); }},
      {"predicted_amplitude_ratio", "predicted A_{k+1}/A_k (eq. amplDecay)", "1", kNumber,
       kPrediction, [](const PointAnalyses& a) { return Number(Predicted(a).amplitude_ratio); }},
      {"jhat", "Jhat of eq. jhat, E per N (N+1) (4N-1)/12", "m s", kNumber, kPrediction,
       [](const PointAnalyses& a) { return Number(Predicted(a).jhat); }},
      {"c_plus", "signal velocity c+ (eq. velc)", "vehicles/s", kNumber, kPrediction,
       [](const PointAnalyses& a) { return Number(Predicted(a).c_plus); }, kEveryN},
      {"c_minus", "signal velocity c- (eq. velc)", "vehicles/s", kNumber, kPrediction,
       [](const PointAnalyses& a) { return Number(Predicted(a).c_minus); }, kEveryN},
      {"theta_first_amplitude", "ln |A1_pred/A1_meas - 1| (eq. relative_error_verif)", "1", kNumber,
       kTransientAndPrediction,
       [](const PointAnalyses& a) { return Number(Relative(a).first_amplitude); }},
      {"theta_amplitude_ratio", "ln |(A2/A1)_pred/(A2/A1)_meas - 1|", "1", kNumber,
       kTransientAndPrediction,
       [](const PointAnalyses& a) { return At(Relative(a).amplitude_ratios, 0); }},
      {"theta_amplitude_ratio_3_2", "ln |(A3/A2)_pred/(A3/A2)_meas - 1|", "1", kNumber,
       kTransientAndPrediction,
       [](const PointAnalyses& a) { return At(Relative(a).amplitude_ratios, 1); }},
      {"theta_half_period", "ln |T_pred/T_meas - 1|", "1", kNumber, kTransientAndPrediction,
       [](const PointAnalyses& a) { return Number(Relative(a).half_period); }},
      {"stable",
       "conditions I-III of Theorem stability-3rd-order hold: stable for every N, not a verdict "
       "on this platoon alone (kept for old scripts; the same as stable_every_n)",
       "-", kFlag, kStability, TheoremStable, kEveryN},
      {"stable_every_n",
       "conditions I-III of Theorem stability-3rd-order hold, so the platoon is stable whatever "
       "its size N",
       "-", kFlag, kStability, TheoremStable, kEveryN},
      {"margin", "(a gv - gx)/sqrt(2 gv^3), the bound of condition III", "1", kNumber, kStability,
       [](const PointAnalyses& a) { return Number(a.stability->margin); }, kEveryN},
      {"critical_friction", "smallest a for which I-III hold; empty when no a does", "1/s", kNumber,
       kStability,
       [](const PointAnalyses& a) -> MetricCell {
         if (!a.stability->critical_friction) return std::nullopt;
         return Number(*a.stability->critical_friction);
       },
       kEveryN},
      {"circular_max_real", "largest real part of the non-trivial circular modes", "1/s", kNumber,
       kCircular, [](const PointAnalyses& a) { return Number(*a.circular_max_real); }},
      {"poles_stable",
       "every pole of this path platoon in the open left half plane (any member of the model "
       "family: vehicle blocks or dense spectrum); empty when undecided",
       "-", kFlag, kFamily, PolesStable},
      {"stable_this_n",
       "this platoon of N vehicles is stable: every pole (delayed: every characteristic root) "
       "in the open left half plane, as platoon stability and frequency decide it; the same as "
       "poles_stable; empty when undecided",
       "-", kFlag, kFamily, PolesStable},
      {"hinf_norm", "||T_0N||_inf, leader to the last position (any member of the family)", "1",
       kNumber, kFamily,
       [](const PointAnalyses& a) -> MetricCell {
         if (!a.family->hinf_norm) return std::nullopt;
         return Number(*a.family->hinf_norm);
       }},
      {"peak_frequency", "the frequency where |T_0N(j w)| reaches ||T_0N||_inf", "rad/s", kNumber,
       kFamily,
       [](const PointAnalyses& a) -> MetricCell {
         if (!a.family->hinf_norm) return std::nullopt;
         return Number(a.family->peak_frequency);
       }},
      {"string_stable", "sup_w |Gamma_i(j w)| <= 1 for every i >= 2 (Gamma_i = X_i / X_{i-1})", "-",
       kFlag, kFamily,
       [](const PointAnalyses& a) -> MetricCell {
         if (!a.family->string_stable) return std::nullopt;
         return *a.family->string_stable;
       }},
      {"gamma_max", "max over i >= 2 of sup_w |Gamma_i(j w)|", "1", kNumber, kFamily,
       [](const PointAnalyses& a) -> MetricCell {
         if (!a.family->string_stable) return std::nullopt;
         return Number(a.family->worst.value);
       }},
      {"min_headway",
       "the smallest time headway h for which the platoon is stable and string stable, all else "
       "as given (platoon frequency --min-headway, headway cap 10 s); empty when none is",
       "s", kNumber, kHeadway,
       [](const PointAnalyses& a) -> MetricCell {
         if (!a.minimum_headway->min_headway) return std::nullopt;
         return Number(*a.minimum_headway->min_headway);
       }},
      {"critical_sensing_delay",
       "the smallest sensing delay, the same for every follower, at which the platoon loses "
       "stability (platoon stability --critical-delay sensing, cap 10 s); empty when none is",
       "s", kNumber, CriticalNeeds(DelayKind::kSensing), CriticalDelayOf<DelayKind::kSensing>},
      {"critical_comm_delay",
       "the same for the communication delay (--critical-delay comm; needs feedforward)", "s",
       kNumber, CriticalNeeds(DelayKind::kComm), CriticalDelayOf<DelayKind::kComm>},
      {"critical_actuation_delay",
       "the same for the actuation delay (--critical-delay actuation; order 3)", "s", kNumber,
       CriticalNeeds(DelayKind::kActuation), CriticalDelayOf<DelayKind::kActuation>},
  };
  return table;
}

const Metric* FindMetric(std::string_view name) {
  for (const Metric& m : MetricTable()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::vector<const Metric*> SelectMetrics(const std::vector<std::string>& names) {
  if (names.empty()) ThrowInvalid("metrics", "\"\"", "must name at least one metric");
  std::vector<const Metric*> selected;
  for (const std::string& name : names) {
    const Metric* m = FindMetric(name);
    if (!m) {
      std::vector<std::string_view> known;
      for (const Metric& k : MetricTable()) known.push_back(k.name);
      ThrowInvalid("metrics", fmt::format("\"{}\"", name),
                   fmt::format("must be among {}", fmt::join(known, ", ")));
    }
    selected.push_back(m);
  }
  return selected;
}

Applicability MetricApplies(const Metric& metric, const PlatoonParams& params,
                            const TransientOptions& transient) {
  const MetricNeeds& n = metric.needs;
  if (n.transient) {
    if (Applicability a = TransientApplies(params); !a) return a;
  }
  if (n.prediction) {
    if (Applicability a = SignalVelocitiesApply(params); !a) return a;
    if (!transient.disturbances.empty()) {
      return Applicability::No("disturbance", transient.disturbances.front().Text(),
                               "the predictions are for the undisturbed leader step");
    }
  }
  if (n.stability_theorem) {
    if (Applicability a = StabilityTheoremApplies(params); !a) return a;
  }
  if (n.circular_spectrum) {
    if (Applicability a = CircularSpectrumApplies(params); !a) return a;
  }
  if (n.family_frequency) {
    if (Applicability a = FamilyFrequencyApplies(params); !a) return a;
  }
  if (n.minimum_headway) {
    if (Applicability a = MinimumHeadwayApplies(params); !a) return a;
  }
  for (std::size_t k = 0; k < n.critical_delay.size(); ++k) {
    if (!n.critical_delay[k]) continue;
    if (Applicability a = CriticalDelayApplies(params, static_cast<DelayKind>(k)); !a) return a;
  }
  return Applicability::Yes();
}

std::vector<MetricCell> EvaluatePoint(const PlatoonParams& params,
                                      const std::vector<const Metric*>& metrics,
                                      const TransientOptions& transient) {
  MetricNeeds wanted;
  for (const Metric* m : metrics) {
    wanted.transient |= m->needs.transient;
    wanted.prediction |= m->needs.prediction;
    wanted.stability_theorem |= m->needs.stability_theorem;
    wanted.circular_spectrum |= m->needs.circular_spectrum;
    wanted.family_frequency |= m->needs.family_frequency;
    wanted.minimum_headway |= m->needs.minimum_headway;
    for (std::size_t k = 0; k < wanted.critical_delay.size(); ++k)
      wanted.critical_delay[k] = wanted.critical_delay[k] || m->needs.critical_delay[k];
  }
  PointAnalyses analyses;
  // The transient report carries the prediction (and the relative errors built on it) where
  // the signal velocities apply, so the theta metrics need it from there.
  if (wanted.transient && TransientApplies(params)) {
    analyses.transient = AnalyzeTransient(params, transient);
    analyses.prediction = analyses.transient->predicted;
  } else if (wanted.prediction && SignalVelocitiesApply(params) && transient.disturbances.empty()) {
    analyses.prediction = PredictTransient(params);
  }
  if (wanted.stability_theorem && StabilityTheoremApplies(params)) {
    analyses.stability = CheckStability(params);
  }
  if (wanted.circular_spectrum && CircularSpectrumApplies(params)) {
    analyses.circular_max_real = CircularMaxReal(params);
  }
  if (wanted.family_frequency && FamilyFrequencyApplies(params)) {
    analyses.family = ComputeFamilyFrequency(params);
  }
  if (wanted.minimum_headway && MinimumHeadwayApplies(params)) {
    analyses.minimum_headway = FindMinimumHeadway(params);
  }
  for (std::size_t k = 0; k < wanted.critical_delay.size(); ++k) {
    const auto kind = static_cast<DelayKind>(k);
    if (!wanted.critical_delay[k] || !CriticalDelayApplies(params, kind)) continue;
    CriticalDelayOptions options;
    options.kind = kind;
    analyses.critical_delay[k] = FindCriticalDelay(params, options);
  }
  std::vector<MetricCell> cells;
  cells.reserve(metrics.size());
  for (const Metric* m : metrics) {
    cells.push_back(MetricApplies(*m, params, transient) ? m->extract(analyses) : std::nullopt);
  }
  return cells;
}

std::string FormatCell(const MetricCell& cell) {
  if (!cell) return {};
  if (const double* x = std::get_if<double>(&*cell)) {
    return std::isnan(*x) ? std::string() : FormatNumber(*x);
  }
  if (const bool* b = std::get_if<bool>(&*cell)) return *b ? "true" : "false";
  return std::get<std::string>(*cell);
}

MetricCell ParseCell(MetricKind kind, const std::string& text) {
  if (text.empty()) return std::nullopt;
  switch (kind) {
    case MetricKind::kNumber:
      return ParseNumber("cell", text);
    case MetricKind::kFlag:
      if (text == "true") return true;
      if (text == "false") return false;
      ThrowInvalid("cell", fmt::format("\"{}\"", text), "must be true, false or empty");
    case MetricKind::kText:
      break;
  }
  return text;
}

}  // namespace platoon
