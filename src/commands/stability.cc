#include "platoon/commands/stability.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/family_frequency.h"
#include "platoon/analysis/ring_stability.h"
#include "platoon/commands/model_json.h"
#include "platoon/model/vehicle_params.h"

namespace platoon::commands {
namespace {

nlohmann::json Nullable(const std::optional<double>& x) {
  return x ? nlohmann::json(*x) : nlohmann::json(nullptr);
}

}  // namespace

const CommandHelp& StabilityHelp() {
  static const CommandHelp help{
      "stability",
      "Check Theorem stability-3rd-order (conditions I-III, margin, critical friction), the "
      "circular and path spectra and optionally probe flock stability by simulation.",
      "The theorem and circular spectrum are for the ring, the path's poles, path spectrum "
      "and flock probe for the path. The verdict `stable` follows the topology: with --topology "
      "circular it is this ring's poles (ring_stable; per-vehicle rings by the argument "
      "principle), on the path the theorem where it applies, else this path platoon's poles. "
      "The rightmost path pole (path_rightmost_root, path_spectral_abscissa) comes in O(N) "
      "from the argument principle on shifted lines Re s = sigma, bisected, and Newton's "
      "method on det P, certified by a count just right of it (per-vehicle parameters up to "
      "order N^2 = 1.2e5); the dense spectrum is the reference, ill-conditioned where the "
      "Laplacians are asymmetric. "
      "The dense path spectrum (path_max_real) is computed up to N = 250 by default, and up to "
      "--path-cap with --dense-spectrum; above --path-cap, without --no-path, text mode exits "
      "2 and --json reports path_max_real = null with a path_skipped reason.",
      "The theorem and circular spectrum are for the ring, the path's poles, path spectrum "
      "and flock probe for the path. The verdict `stable` follows the topology: with topology "
      "circular it is this ring's poles (ring_stable; per-vehicle rings by the argument "
      "principle), on the path the theorem where it applies, else this path platoon's poles. "
      "The rightmost path pole (path_rightmost_root, path_spectral_abscissa) comes in O(N) "
      "from the argument principle on shifted lines Re s = sigma, bisected, and Newton's "
      "method on det P, certified by a count just right of it (per-vehicle parameters up to "
      "order N^2 = 1.2e5); the dense spectrum is the reference, ill-conditioned where the "
      "Laplacians are asymmetric. "
      "The dense path spectrum (path_max_real) is computed up to N = 250 by default, and up to "
      "path_cap with dense_spectrum=True; otherwise path_max_real is None with a path_skipped "
      "reason."};
  return help;
}

const OptionTable<StabilityRequest>& StabilityOptions() {
  static const OptionTable<StabilityRequest> table = [] {
    OptionTable<StabilityRequest> t;
    AddSimulationFields(t, &StabilityRequest::spec, {FieldGroup::kModel});
    AddFlag(t, "flock",
            "simulate the leader step for a ladder of N and classify the growth of "
            "max_t |z_0 - z_N| as exponential or sub-exponential",
            [](StabilityRequest& r) -> bool& { return r.flock; });
    t.Add({"flock_n", "",
           "platoon sizes of the flock probe, comma separated and increasing (implies --flock)",
           OptionKind::kValue, fmt::format("{}", fmt::join(DefaultFlockLadder(), ",")),
           ValueType::kInteger},
          [](StabilityRequest& r, std::string_view text) {
            r.flock_n.clear();
            std::size_t start = 0;
            while (true) {
              const std::size_t comma = text.find(',', start);
              r.flock_n.push_back(ParseInteger("flock_n", text.substr(start, comma - start)));
              if (comma == std::string_view::npos) break;
              start = comma + 1;
            }
          });
    AddInteger(t, "path_cap",
               "largest N for the dense path spectrum; its cost grows like (3N)^3: about 1 s at "
               "N = 250, 10 s at N = 500, many minutes at N = 2000",
               [](StabilityRequest& r) -> std::int64_t& { return r.path_cap; });
    AddFlag(t, "no_path", "skip the dense path spectrum",
            [](StabilityRequest& r) -> bool& { return r.no_path; });
    AddFlag(t, "dense_spectrum",
            fmt::format("the dense path spectrum (path_max_real) at every N up to --path-cap; "
                        "without it, up to N = {} (about 1 s; about 10 s at N = 500 and a "
                        "minute at N = 1000); the verdict is the argument principle's at every N",
                        StabilityRequest::kAutoDense),
            [](StabilityRequest& r) -> bool& { return r.dense_spectrum; });
    t.Add({"critical_delay", "",
           "sensing, comm or actuation: the smallest delay of that kind (one value for every "
           "follower, the other delays as given) at which the platoon loses stability, and the "
           "crossing frequency (argument principle, bisection and Newton's method)",
           OptionKind::kValue, "none", ValueType::kText},
          [](StabilityRequest& r, std::string_view text) {
            r.critical_delay = ParseDelayKind("critical_delay", text);
          });
    AddReal(t, "delay_cap", "the largest delay [s] searched by --critical-delay, in (0, 1e4]",
            [](StabilityRequest& r) -> double& { return r.delay_cap; });
    return t;
  }();
  return table;
}

namespace {

// A member of the model family other than the paper's (model/family.h): its poles
// (DecideFamilyStability); the paper's theorem, circular modes and flock probe are the paper
// member's and are absent with the reason.
StabilityReport FamilyStabilityReport(const StabilityRequest& request, StabilityReport report) {
  const std::string paper_only =
      "it covers the paper's member of the model family only (plant paper, headway 0, "
      "look-ahead 1, no feedforward)";
  report.theorem_reason = paper_only;
  report.circular_reason = paper_only;
  if (request.flock || !request.flock_n.empty()) report.flock_reason = paper_only;
  const FamilyStability f = DecideFamilyStability(report.params);
  if (report.params.delayed()) {
    StabilityReport::Delayed d;
    d.stable = f.stable;
    d.unstable_roots = f.unstable_poles;
    d.reason = f.reason;
    d.rightmost = FamilyRightmostRoots(report.params);
    report.delayed = std::move(d);
  }
  report.path_verdict.stable = f.stable;
  report.path_verdict.method = f.method;
  report.path_verdict.unstable_poles = f.unstable_poles;
  report.path_verdict.max_real = f.max_real;
  report.path_verdict.reason = f.reason;
  report.path_skipped =
      "the family's poles are the verdict's (vehicle blocks: exact; dense: the follower block)";
  report.stable = f.stable;
  report.stable_basis = fmt::format("the poles of this path platoon ({})",
                                    StabilityBasisName(report.path_verdict.method));
  return report;
}

}  // namespace

namespace {

StabilityReport RunAnalyses(const StabilityRequest& request, bool cap_is_error, const Stop& stop,
                            const PlatoonOfSize& platoon_of_size);

}  // namespace

StabilityReport RunStability(const StabilityRequest& request, bool cap_is_error, const Stop& stop,
                             const PlatoonOfSize& platoon_of_size) {
  CriticalDelayOptions critical;
  critical.cap = request.delay_cap;
  critical.Validate();
  if (request.critical_delay) {
    // Refused before any analysis runs: per-vehicle values of the kind, or a kind the model
    // does not define.
    critical.kind = *request.critical_delay;
    const PlatoonParams p = request.spec.ResolvedModel();
    p.Validate();
    FindCriticalDelayApplies(p, critical);
  }
  StabilityReport report = RunAnalyses(request, cap_is_error, stop, platoon_of_size);
  if (request.critical_delay && !(stop && stop())) {
    report.critical_kind = critical.kind;
    report.critical = FindCriticalDelay(report.params, critical);
  }
  return report;
}

namespace {

StabilityReport RunAnalyses(const StabilityRequest& request, bool cap_is_error, const Stop& stop,
                            const PlatoonOfSize& platoon_of_size) {
  StabilityReport report;
  report.params = request.spec.ResolvedModel();
  report.variation = request.spec.variation;
  const PlatoonParams& p = report.params;
  p.Validate();
  RequireAtLeast("path_cap", request.path_cap, 1);
  if (!p.paper_member()) return FamilyStabilityReport(request, std::move(report));
  const std::vector<std::int64_t> ladder =
      request.flock_n.empty() ? DefaultFlockLadder() : request.flock_n;
  const bool flock = request.flock || !request.flock_n.empty();

  if (const Applicability theorem = StabilityTheoremApplies(p)) {
    report.conditions = CheckStability(p);
  } else {
    report.theorem_reason = theorem.reason();
  }
  // Above the cap the dense solve would take minutes: either refused (the message names the
  // way out) or reported as skipped, so that a script still gets the rest.
  if (request.no_path) {
    report.path_skipped = "--no-path";
  } else if (p.n > request.path_cap) {
    if (cap_is_error) ComputePathSpectrum(p, request.path_cap);  // throws the cap's error
    report.path_skipped = fmt::format("n = {} exceeds --path-cap {}", p.n, request.path_cap);
  } else if (!request.dense_spectrum && p.n > StabilityRequest::kAutoDense) {
    report.path_skipped = fmt::format(
        "n = {} is above {}, the largest N of the dense path spectrum by default (its cost "
        "grows like (3N)^3); --dense-spectrum computes it up to --path-cap {}",
        p.n, StabilityRequest::kAutoDense, request.path_cap);
  }
  // The probe checks its ladder before simulating, so a bad flock_n fails before the dense
  // path solve.
  if (flock) {
    const Applicability probe = FlockProbeApplies(p);
    PlatoonOfSize family = platoon_of_size;
    // Vehicles drawn by --spread alone exist for every N (the seed's streams give vehicles
    // 1..N of any size alike): the probe's family is the same draw at each size.
    const SimulationSpec& spec = request.spec;
    if (!family && spec.variation.table.empty() && spec.model.per_vehicle.empty() &&
        !spec.variation.spread.empty()) {
      family = [&spec](std::int64_t n) {
        PlatoonParams member = spec.model;
        member.n = n;
        return ResolveVehicles(member, spec.variation);
      };
    }
    if (probe || family) {
      report.flock = ProbeFlockStability(p, ladder, stop, family);
    } else {
      report.flock_reason = probe.reason();
    }
  }
  if (stop && stop()) return report;
  if (const Applicability circular = CircularSpectrumApplies(p)) {
    report.circular_max_real = CircularMaxReal(p);
  } else {
    report.circular_reason = circular.reason();
  }
  PlatoonParams path = p;
  path.topology = Topology::kPath;
  report.path_verdict = DecideFrequencyStability(path, FrequencyInput{}, FrequencyOutput::kError);
  if (request.rightmost) report.path_rightmost = EstimateRightmostRoot(path);
  if (!report.path_skipped) report.path = ComputePathSpectrum(p, request.path_cap);
  if (p.topology == Topology::kCircular) {
    // The ring asked for: its own poles decide, for this N (the path's say nothing about it).
    report.ring_verdict = DecideRingStability(p);
    report.stable = report.ring_verdict->stable;
    report.stable_basis = fmt::format("the poles of this ring ({})",
                                      StabilityBasisName(report.ring_verdict->method));
  } else if (report.conditions) {
    report.stable = report.conditions->stable;
    report.stable_basis = "Theorem stability-3rd-order (every N)";
  } else {
    report.stable = report.path_verdict.stable;
    report.stable_basis = fmt::format("the poles of this path platoon ({})",
                                      StabilityBasisName(report.path_verdict.method));
  }
  return report;
}

}  // namespace

nlohmann::json ToJson(const StabilityReport& r) {
  nlohmann::json j;
  j["stable"] = r.stable ? nlohmann::json(*r.stable) : nlohmann::json(nullptr);
  j["stable_basis"] = r.stable_basis;
  // The two questions under their own names: every N (the Theorem, where it applies) and this
  // N (the poles of this platoon: the ring's on the ring, else the path's).
  j["stable_every_n"] = r.conditions ? nlohmann::json(r.conditions->stable) : nlohmann::json(nullptr);
  const StabilityVerdict& here = r.ring_verdict ? *r.ring_verdict : r.path_verdict;
  j["stable_this_n"] = here.stable ? nlohmann::json(*here.stable) : nlohmann::json(nullptr);
  if (r.conditions) {
    const StabilityConditions& c = *r.conditions;
    j["conditions"] = {{"I", c.condition_i}, {"II", c.condition_ii}, {"III", c.condition_iii}};
    j["margin"] = c.margin;  // NaN (gv <= 0) is written as null
    j["critical_friction"] = Nullable(c.critical_friction);
    j["rho_v_range"] = c.rho_v_range
                           ? nlohmann::json::array({c.rho_v_range->first, c.rho_v_range->second})
                           : nlohmann::json(nullptr);
  } else {
    for (const char* key : {"conditions", "margin", "critical_friction", "rho_v_range"})
      j[key] = nullptr;
    j["theorem_reason"] = r.theorem_reason;
  }
  j["circular_max_real"] = Nullable(r.circular_max_real);
  if (!r.circular_max_real) j["circular_reason"] = r.circular_reason;
  const StabilityVerdict& v = r.path_verdict;
  j["path_stable"] = v.stable ? nlohmann::json(*v.stable) : nlohmann::json(nullptr);
  j["path_unstable_poles"] =
      v.unstable_poles >= 0 ? nlohmann::json(v.unstable_poles) : nlohmann::json(nullptr);
  j["path_stability_method"] = std::string(StabilityBasisName(v.method));
  if (!v.reason.empty()) j["path_stability_reason"] = v.reason;
  if (r.path_rightmost) {
    const RightmostRoot& m = *r.path_rightmost;
    j["path_rightmost_root"] = m.root ? nlohmann::json::array({m.root->real(), m.root->imag()})
                                      : nlohmann::json(nullptr);
    j["path_spectral_abscissa"] = Nullable(m.real_part);
    j["path_spectral_abscissa_bracket"] =
        m.lower ? nlohmann::json::array({*m.lower, *m.upper}) : nlohmann::json(nullptr);
    j["path_rightmost_method"] = fmt::format(
        "argument principle on the lines Re s = sigma ({} counts), Newton's method on det P",
        m.counts);
    if (!m.reason.empty()) j["path_rightmost_reason"] = m.reason;
  }
  j["path_max_real"] = r.path ? nlohmann::json(r.path->max_real) : nlohmann::json(nullptr);
  if (r.ring_verdict) {
    const StabilityVerdict& ring = *r.ring_verdict;
    j["ring_stable"] = ring.stable ? nlohmann::json(*ring.stable) : nlohmann::json(nullptr);
    j["ring_unstable_poles"] =
        ring.unstable_poles >= 0 ? nlohmann::json(ring.unstable_poles) : nlohmann::json(nullptr);
    j["ring_stability_method"] = std::string(StabilityBasisName(ring.method));
    if (!ring.reason.empty()) j["ring_stability_reason"] = ring.reason;
  }
  if (r.path_skipped) j["path_skipped"] = *r.path_skipped;
  if (r.flock) {
    const FlockProbe& f = *r.flock;
    j["flock"] = {{"n", f.n},
                  {"max_error", f.max_error},
                  {"growth", std::string(FlockGrowthName(f.growth))},
                  {"exponential_rate", f.exponential_rate},
                  {"power_exponent", f.power_exponent},
                  {"horizon", f.horizon},
                  {"wall_seconds", f.wall_seconds}};
  } else if (!r.flock_reason.empty()) {
    j["flock"] = nullptr;
    j["flock_reason"] = r.flock_reason;
  }
  if (r.delayed) {
    const StabilityReport::Delayed& d = *r.delayed;
    j["delay_stable"] = d.stable ? nlohmann::json(*d.stable) : nlohmann::json(nullptr);
    j["unstable_roots"] =
        d.unstable_roots >= 0 ? nlohmann::json(d.unstable_roots) : nlohmann::json(nullptr);
    j["unstable_roots_method"] = std::string(StabilityBasisName(StabilityBasis::kArgument));
    if (!d.reason.empty()) j["unstable_roots_reason"] = d.reason;
    if (d.rightmost.rightmost.empty()) {
      j["rightmost_roots"] = nullptr;
      j["rightmost_roots_method"] = nullptr;
      j["rightmost_roots_reason"] = d.rightmost.reason;
    } else {
      nlohmann::json roots = nlohmann::json::array();
      for (const std::complex<double>& z : d.rightmost.rightmost) {
        roots.push_back(nlohmann::json::array({z.real(), z.imag()}));
      }
      j["rightmost_roots"] = roots;
      j["rightmost_roots_method"] =
          d.rightmost.nodes > 0
              ? fmt::format("Chebyshev collocation ({} nodes)", d.rightmost.nodes)
              : std::string("dense eigenvalues (no delay)");
    }
  }
  if (r.critical) {
    const CriticalDelay& c = *r.critical;
    j["critical_delay"] = Nullable(c.delay);
    j["crossing_frequency"] = Nullable(c.frequency);
    j["critical_delay_kind"] = std::string(DelayKindName(r.critical_kind));
    if (!c.delay) j["critical_delay_reason"] = c.reason;
    j["critical_delay_counts"] = {{"below", c.unstable_below}, {"above", c.unstable_above}};
    if (c.delay) {
      // Refined: the crossing to `tolerance`; else the bracket's middle, tau_c within it.
      j["critical_delay_refined"] = c.refined;
      j["critical_delay_bracket"] = {c.bracket_low, c.bracket_high};
    }
  }
  j["parameters"] = ModelJson(r.params, r.variation);
  return j;
}

}  // namespace platoon::commands
