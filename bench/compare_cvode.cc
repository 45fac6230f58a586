// Work-precision pairs against SUNDIALS: platoon's default integrator (what `platoon simulate`
// runs, Integrator::kAuto) and CVODE's BDF method with a banded direct solver, on the same
// model, the same jobs and the same tolerances.
//
// The model is the library's one description: CVODE's right-hand side is PlatoonRhs::Evaluate
// (the paper's kernels, or FamilyModel for the other members), the initial state is
// Scenario::InitialState and the leader comes from the scenario, as in Simulate(). CVODE's state
// is the followers' only (the leader is driven), interleaved by vehicle, u[B (i - 1) + b] =
// y[b (N + 1) + i] for B blocks, so that the coupling of neighbours is a band: row i reads the
// vehicles i - r .. i + 1 (r the look-ahead), lower bandwidth B r + B - 1, upper 2 B - 1. The
// band is checked on each job's Jacobian (a linear right-hand side: columns are differences
// of two evaluations) before any run. The Jacobian itself is CVODE's banded difference quotient
// (B r + 3 B - 1 evaluations each time CVODE forms it), the tolerances CVodeSStolerances' scalar
// rtol and atol on the state (z, z', z''[, U]), as for dopri5; the rational method applies them
// to the spacing errors (rational_integrator.h).
//
// Achieved error: max over the followers and the blocks of |y_i(t_end) - y_ref,i(t_end)|, y_ref
// from the library's dopri5 (Boost.Odeint, a different method from both) at rtol = atol = 1e-12
// without the active window. Its floor, the distance to dopri5 at 1e-13, is printed per job:
// errors below twice the floor are not resolved and count as equal in the work-precision
// match (each CVODE run against the fastest platoon run at least as accurate). Wall times are
// the best of `--repeat` runs (default: 3 for runs under 0.5 s, else 1), setup included on both
// sides. The large job runs to --large-t-end (default 100) to keep the whole run near 3 minutes
// on two cores, and only CVODE's default variant unless --large-sld.
//
//   build/bench/platoon_compare_cvode [--out results.csv] [--large-n 100000]
//       [--large-t-end 100] [--skip-large] [--large-sld] [--repeat K] [--only TEXT]
//       [--cvode-max-order Q] [--check-bands]

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/presets.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/platoon_rhs.h"
#include "platoon/simulation/rational_integrator.h"
#include "platoon/simulation/simulator.h"

namespace {

struct Job {
  std::string name;
  platoon::PlatoonParams params;
  double t_end = 0.0;
};

// One integration's outcome: the state at t_end (blocks of N+1), its cost and what ran.
struct Run {
  double wall = 0.0;
  std::int64_t steps = 0;
  std::int64_t rhs_evaluations = 0;
  std::string method;
  std::vector<double> state;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Keeps the full state at the end of the run, read from the last step's continuous extension
// (exact there: the step ends on t_end).
class FinalState : public platoon::StepObserver {
 public:
  explicit FinalState(double t_end) : t_end_(t_end) {}
  void OnStep(const platoon::DenseStep& step) override {
    if (step.t1() >= t_end_) step.StateAt(t_end_, state_);
  }
  std::vector<double>& state() { return state_; }

 private:
  double t_end_;
  std::vector<double> state_;
};

Run RunPlatoon(const Job& job, const platoon::SolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  FinalState final_state(job.t_end);
  const platoon::SimulationResult r =
      platoon::Simulate(job.params, platoon::Scenario{}, job.t_end, options, final_state);
  Run run;
  run.wall = Seconds(start);
  if (r.status != platoon::SimulationStatus::kCompleted || final_state.state().empty())
    throw std::runtime_error(job.name + ": platoon run ended " +
                             std::string(platoon::StatusName(r.status)));
  run.steps = r.stats.steps;
  run.rhs_evaluations = r.stats.rhs_evaluations;
  run.method = "platoon-" + std::string(platoon::IntegratorName(r.stats.integrator));
  run.state = std::move(final_state.state());
  return run;
}

// The library's right-hand side on CVODE's interleaved follower state (owns its scenario, to
// which PlatoonRhs keeps a pointer).
class InterleavedRhs {
 public:
  InterleavedRhs(const platoon::PlatoonParams& params, const platoon::Scenario& scenario)
      : scenario_(scenario),
        rhs_(params, scenario_),
        n_(params.n),
        blocks_(params.blocks()),
        y_(static_cast<std::size_t>(params.state_size()), 0.0),
        f_(y_.size(), 0.0) {}

  std::int64_t size() const { return blocks_ * n_; }
  std::int64_t lower() const {
    return blocks_ * std::max(rhs_.params().look_ahead, 1) + blocks_ - 1;
  }
  std::int64_t upper() const { return 2 * blocks_ - 1; }

  void Evaluate(double t, const double* u, double* dudt) {
    const std::int64_t m = n_ + 1;
    const platoon::LeaderState leader = scenario_.Leader(t);
    y_[0] = leader.z;
    y_[m] = leader.v;
    if (blocks_ > 2) y_[2 * m] = leader.a;
    for (std::int64_t i = 1; i <= n_; ++i)
      for (int b = 0; b < blocks_; ++b) y_[b * m + i] = u[blocks_ * (i - 1) + b];
    rhs_.Evaluate(y_.data(), f_.data(), t);
    for (std::int64_t i = 1; i <= n_; ++i)
      for (int b = 0; b < blocks_; ++b) dudt[blocks_ * (i - 1) + b] = f_[b * m + i];
  }

  // From and to the library's layout (blocks of N+1, leader entries from the scenario).
  std::vector<double> Interleave(const std::vector<double>& y) const {
    std::vector<double> u(static_cast<std::size_t>(size()));
    for (std::int64_t i = 1; i <= n_; ++i)
      for (int b = 0; b < blocks_; ++b) u[blocks_ * (i - 1) + b] = y[b * (n_ + 1) + i];
    return u;
  }
  std::vector<double> Deinterleave(const double* u, double t) const {
    std::vector<double> y(y_.size(), 0.0);
    const platoon::LeaderState leader = scenario_.Leader(t);
    y[0] = leader.z;
    y[n_ + 1] = leader.v;
    if (blocks_ > 2) y[2 * (n_ + 1)] = leader.a;
    for (std::int64_t i = 1; i <= n_; ++i)
      for (int b = 0; b < blocks_; ++b) y[b * (n_ + 1) + i] = u[blocks_ * (i - 1) + b];
    return y;
  }

  // The right-hand side is affine in u, so column j of the Jacobian is f(e_j) - f(0) exactly
  // (up to rounding). Checks a few columns against the band CVODE is told about; false names
  // the first entry outside it in `why`.
  bool BandHolds(std::string& why) {
    const std::int64_t size = this->size();
    std::vector<double> u(static_cast<std::size_t>(size), 0.0), f0(u.size()), f1(u.size());
    Evaluate(0.0, u.data(), f0.data());
    const std::int64_t middle = blocks_ * (n_ / 2);
    for (std::int64_t j :
         {std::int64_t{0}, middle, middle + blocks_ - 1, size - blocks_, size - 1}) {
      if (j < 0 || j >= size) continue;
      u[j] = 1.0;
      Evaluate(0.0, u.data(), f1.data());
      u[j] = 0.0;
      for (std::int64_t i = 0; i < size; ++i) {
        if (f1[i] == f0[i] || (i >= j - upper() && i <= j + lower())) continue;
        why = "d f_" + std::to_string(i) + " / d u_" + std::to_string(j) + " = " +
              std::to_string(f1[i] - f0[i]) + " lies outside the band (" + std::to_string(lower()) +
              " below, " + std::to_string(upper()) + " above)";
        return false;
      }
    }
    return true;
  }

 private:
  platoon::Scenario scenario_;
  platoon::PlatoonRhs rhs_;
  std::int64_t n_;
  int blocks_;
  std::vector<double> y_, f_;
};

int CvodeRhs(sunrealtype t, N_Vector u, N_Vector dudt, void* data) {
  static_cast<InterleavedRhs*>(data)->Evaluate(t, N_VGetArrayPointer(u), N_VGetArrayPointer(dudt));
  return 0;
}

void Check(int flag, const char* call) {
  if (flag < 0)
    throw std::runtime_error(std::string(call) + " failed with flag " + std::to_string(flag));
}

// CVODE's settings beyond its defaults. BDF of order 3..5 is not A-stable: on this problem's
// lightly damped oscillatory modes (close to the imaginary axis) CVODE at its defaults keeps
// h |lambda| small by failed error tests at any tolerance; its stability limit detection
// lowers the order instead, which pays at loose tolerances. Both are run.
struct CvodeSettings {
  int max_order = 5;      // CVodeSetMaxOrd: 1..5
  bool stab_lim = false;  // CVodeSetStabLimDet
};

Run RunCvode(const Job& job, double tol, const CvodeSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  const platoon::Scenario scenario;
  InterleavedRhs rhs(job.params, scenario);
  SUNContext ctx = nullptr;
  Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  const std::int64_t size = rhs.size();
  N_Vector u = N_VNew_Serial(size, ctx);
  const std::vector<double> u0 = rhs.Interleave(scenario.InitialState(job.params));
  std::copy(u0.begin(), u0.end(), N_VGetArrayPointer(u));
  void* mem = CVodeCreate(CV_BDF, ctx);
  Check(CVodeInit(mem, CvodeRhs, 0.0, u), "CVodeInit");
  Check(CVodeSetUserData(mem, &rhs), "CVodeSetUserData");
  Check(CVodeSStolerances(mem, tol, tol), "CVodeSStolerances");
  SUNMatrix a = SUNBandMatrix(size, rhs.upper(), rhs.lower(), ctx);
  SUNLinearSolver ls = SUNLinSol_Band(u, a, ctx);
  Check(CVodeSetLinearSolver(mem, ls, a), "CVodeSetLinearSolver");
  Check(CVodeSetMaxNumSteps(mem, 100'000'000), "CVodeSetMaxNumSteps");
  Check(CVodeSetStopTime(mem, job.t_end), "CVodeSetStopTime");
  Check(CVodeSetMaxOrd(mem, settings.max_order), "CVodeSetMaxOrd");
  Check(CVodeSetStabLimDet(mem, settings.stab_lim ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet");
  sunrealtype t = 0.0;
  const int flag = CVode(mem, job.t_end, u, &t, CV_NORMAL);
  long steps = 0, rhs_evals = 0, ls_rhs_evals = 0;
  CVodeGetNumSteps(mem, &steps);
  CVodeGetNumRhsEvals(mem, &rhs_evals);
  CVodeGetNumLinRhsEvals(mem, &ls_rhs_evals);
  Run run;
  run.state = rhs.Deinterleave(N_VGetArrayPointer(u), t);
  CVodeFree(&mem);
  SUNLinSolFree(ls);
  SUNMatDestroy(a);
  N_VDestroy(u);
  SUNContext_Free(&ctx);
  run.wall = Seconds(start);
  Check(flag, "CVode");
  run.steps = steps;
  run.rhs_evaluations = rhs_evals + ls_rhs_evals;
  run.method = settings.stab_lim ? "cvode-bdf-band-sld" : "cvode-bdf-band";
  return run;
}

// Best wall time of `repeat` runs (0: 3 for a first run under 0.5 s, else 1).
template <class F>
Run Best(int repeat, F&& once) {
  Run best = once();
  const int runs = repeat > 0 ? repeat : best.wall < 0.5 ? 3 : 1;
  for (int k = 1; k < runs; ++k) {
    Run r = once();
    if (r.wall < best.wall) best = std::move(r);
  }
  return best;
}

double MaxError(const platoon::PlatoonParams& params, const std::vector<double>& y,
                const std::vector<double>& ref) {
  const std::int64_t m = params.vehicles();
  double err = 0.0;
  for (int b = 0; b < params.blocks(); ++b)
    for (std::int64_t i = 1; i < m; ++i)
      err = std::max(err, std::abs(y[b * m + i] - ref[b * m + i]));
  return err;
}

// Followers with gx and gv spread by up to 10% of the paper's values (seed 11, as
// bench_heterogeneous's "spread10").
platoon::PlatoonParams Heterogeneous(std::int64_t n) {
  platoon::PlatoonParams p;
  p.n = n;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::int64_t i = 0; i < n; ++i) p.per_vehicle.gx.push_back(p.gx * (1.0 + 0.1 * u(rng)));
  for (std::int64_t i = 0; i < n; ++i) p.per_vehicle.gv.push_back(p.gv * (1.0 + 0.1 * u(rng)));
  return p;
}

struct Args {
  std::string out;
  std::int64_t large_n = 100'000;
  double large_t_end = 100.0;
  bool skip_large = false;
  bool large_sld = false;    // also run the stability-limit variant on the large job
  bool check_bands = false;  // only check each job's band (the smoke test) and stop
  int repeat = 0;
  std::string only;  // run only the jobs whose name contains this
  int max_order = 5;
};

[[noreturn]] void Usage(const std::string& message) {
  std::fprintf(stderr,
               "%s\nusage: platoon_compare_cvode [--out FILE.csv] [--large-n N] [--large-t-end T]"
               " [--skip-large] [--large-sld] [--repeat K] [--only TEXT] [--cvode-max-order Q]"
               " [--check-bands]\n",
               message.c_str());
  std::exit(2);
}

Args Parse(int argc, char** argv) {
  Args args;
  for (int k = 1; k < argc; ++k) {
    const std::string_view flag = argv[k];
    if (flag == "--skip-large" || flag == "--large-sld" || flag == "--check-bands") {
      (flag == "--skip-large"  ? args.skip_large
       : flag == "--large-sld" ? args.large_sld
                               : args.check_bands) = true;
      continue;
    }
    constexpr std::string_view kValued[] = {"--out",    "--large-n", "--large-t-end",
                                            "--repeat", "--only",    "--cvode-max-order"};
    if (std::find(std::begin(kValued), std::end(kValued), flag) == std::end(kValued))
      Usage("unknown option " + std::string(flag));
    if (k + 1 >= argc) Usage(std::string(flag) + " needs a value");
    const std::string value = argv[++k];
    char* end = nullptr;
    if (flag == "--out") {
      args.out = value;
    } else if (flag == "--large-n") {
      const long long n = std::strtoll(value.c_str(), &end, 10);
      if (*end != '\0' || n < 2) Usage("large_n = " + value + " is invalid: an integer >= 2");
      args.large_n = n;
    } else if (flag == "--large-t-end") {
      const double t = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !(t > 0.0) || !std::isfinite(t))
        Usage("large_t_end = " + value + " is invalid: a finite time > 0");
      args.large_t_end = t;
    } else if (flag == "--repeat") {
      const long r = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || r < 1 || r > 100) Usage("repeat = " + value + " is invalid: 1..100");
      args.repeat = static_cast<int>(r);
    } else if (flag == "--only") {
      args.only = value;
    } else if (flag == "--cvode-max-order") {
      const long q = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || q < 1 || q > 5) Usage("cvode_max_order = " + value + " is invalid: 1..5");
      args.max_order = static_cast<int>(q);
    } else {
      Usage("unknown option " + std::string(flag));
    }
  }
  return args;
}

std::vector<Job> Jobs(const Args& args) {
  std::vector<Job> jobs;
  Job step{"leader-step N=1200", {}, 5000.0};
  step.params.n = 1200;
  jobs.push_back(step);
  if (!args.skip_large) {
    Job large{"leader-step N=" + std::to_string(args.large_n), {}, args.large_t_end};
    large.params.n = args.large_n;
    jobs.push_back(large);
  }
  Job ploeg{"ploeg-cacc N=1200", {}, 5000.0};
  platoon::ApplyPreset(platoon::Preset::kPloegCacc, ploeg.params);
  ploeg.params.n = 1200;
  jobs.push_back(ploeg);
  jobs.push_back({"heterogeneous N=1200", Heterogeneous(1200), 5000.0});
  std::erase_if(jobs, [&](const Job& j) { return j.name.find(args.only) == std::string::npos; });
  return jobs;
}

struct Row {
  double tol = 0.0;
  Run run;
  double error = 0.0;
};

// The reference's floor: its distance to the same method at a tenth of the tolerance. On
// positions of ~t_end metres the rounding of the state (~1e-16 |z| a step over ~10^4 steps)
// bounds it, not the tolerance; errors near it are not resolved.
constexpr double kRefTol = 1e-12;
constexpr double kFloorFactor = 2.0;
// platoon's default also runs at the tightest tolerance at which it keeps the rational method
// (kRationalRtolFloor), a work-precision point without a CVODE pair.
constexpr double kRationalTightest = platoon::kRationalRtolFloor;

platoon::SolverOptions ReferenceOptions(double tol) {
  platoon::SolverOptions options;
  options.rtol = options.atol = tol;
  options.integrator = platoon::Integrator::kDopri5;
  options.active_window = false;
  return options;
}

void PrintRow(const Job& job, const char* tol, const Run& r, const std::string& error,
              const std::string& ratio) {
  std::printf("%-22s %6g %6s %-19s %9.3f %8lld %10lld %11s %9s\n", job.name.c_str(), job.t_end, tol,
              r.method.c_str(), r.wall, static_cast<long long>(r.steps),
              static_cast<long long>(r.rhs_evaluations), error.c_str(), ratio.c_str());
}

std::string Format(const char* format, double value) {
  char text[48];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = Parse(argc, argv);
  std::ofstream csv;
  if (!args.out.empty()) {
    csv.open(args.out);
    if (!csv) Usage("out = " + args.out + " is invalid: cannot be written");
    csv << "job,n,t_end,tol,method,wall_s,steps,rhs_evaluations,max_abs_error,reference_floor,"
           "time_over_platoon_same_tol,time_over_platoon_equal_accuracy\n";
  }
  if (!args.check_bands) {
    std::printf(
        "rtol = atol = tol; error = max over followers and states (z, z', z''[, U]) of "
        "|y(t_end) - y_ref(t_end)|, y_ref: platoon dopri5 at rtol = atol = 1e-12 without "
        "the active window (ref); floor: |y_ref - dopri5 at 1e-13|; ratio: CVODE wall / "
        "platoon wall at the same tol; equal-acc: CVODE wall / wall of the fastest platoon "
        "run at least as accurate (errors under 2 floor equal; ref counted with the floor "
        "as its error)\n");
    std::printf("%-22s %6s %6s %-19s %9s %8s %10s %11s %9s\n", "job", "t_end", "tol", "method",
                "wall[s]", "steps", "rhs_evals", "max_err", "ratio");
  }
  try {
    for (const Job& job : Jobs(args)) {
      std::string why;
      InterleavedRhs probe(job.params, platoon::Scenario{});
      if (!probe.BandHolds(why)) throw std::runtime_error(job.name + ": " + why);
      if (args.check_bands) {
        std::printf("%s: the band holds (%lld below, %lld above)\n", job.name.c_str(),
                    static_cast<long long>(probe.lower()), static_cast<long long>(probe.upper()));
        continue;
      }
      const bool large = job.params.n > 10'000;
      const Run ref = RunPlatoon(job, ReferenceOptions(kRefTol));
      PrintRow(job, "1e-12", ref, "-", "ref");
      // The large job's positions stay below t_end = 100 m, where the floor is ~1e-12 (measured
      // 4.4e-12 at N = 10^5): its check (16 s) is skipped.
      double floor = 0.0;
      if (!large) {
        const Run fine = RunPlatoon(job, ReferenceOptions(kRefTol / 10));
        floor = MaxError(job.params, fine.state, ref.state);
        PrintRow(job, "1e-13", fine, Format("%.3e", floor), "floor");
      }
      std::vector<Row> platoon_rows, cvode_rows;
      for (double tol : {1e-6, 1e-8, 1e-10, kRationalTightest}) {
        platoon::SolverOptions options;  // what `platoon simulate` runs: Integrator::kAuto
        options.rtol = options.atol = tol;
        Row pl{tol, Best(args.repeat, [&] { return RunPlatoon(job, options); }), 0.0};
        pl.error = MaxError(job.params, pl.run.state, ref.state);
        PrintRow(job, Format("%.0e", tol).c_str(), pl.run, Format("%.3e", pl.error), "");
        platoon_rows.push_back(pl);
        if (tol == kRationalTightest) continue;
        for (bool sld : {false, true}) {
          if (sld && large && !args.large_sld) continue;
          const CvodeSettings settings{args.max_order, sld};
          Row cv{tol, Best(args.repeat, [&] { return RunCvode(job, tol, settings); }), 0.0};
          cv.error = MaxError(job.params, cv.run.state, ref.state);
          PrintRow(job, Format("%.0e", tol).c_str(), cv.run, Format("%.3e", cv.error),
                   Format("%.1fx", cv.run.wall / pl.run.wall));
          cvode_rows.push_back(cv);
        }
        std::fflush(stdout);
      }
      // Work-precision: each CVODE run against the fastest platoon run at least as accurate,
      // errors under kFloorFactor times the reference's floor counted as equal (unresolved).
      const auto resolved = [&](double error) { return std::max(error, kFloorFactor * floor); };
      // The reference is a platoon run too (dopri5, --integrator dopri5); its error is the floor.
      std::vector<Row> candidates = platoon_rows;
      candidates.push_back({kRefTol, ref, floor});
      for (const Row& cv : cvode_rows) {
        const Row* match = nullptr;
        for (const Row& pl : candidates)
          if (resolved(pl.error) <= resolved(cv.error) &&
              (match == nullptr || pl.run.wall < match->run.wall))
            match = &pl;
        const double same =
            cv.run.wall /
            std::find_if(platoon_rows.begin(), platoon_rows.end(), [&](const Row& pl) {
              return pl.tol == cv.tol;
            })->run.wall;
        const double equal = match ? cv.run.wall / match->run.wall : NAN;
        std::printf(
            "  equal-acc %-19s tol %.0e err %.2e: %s\n", cv.run.method.c_str(), cv.tol, cv.error,
            match ? (Format("%.1fx", equal) + " " + match->run.method + " at tol " +
                     Format("%.0e", match->tol) + " (err " + Format("%.2e", match->error) + ")")
                        .c_str()
                  : "no platoon run as accurate");
        if (csv)
          csv << '"' << job.name << "\"," << job.params.n << ',' << job.t_end << ',' << cv.tol
              << ',' << cv.run.method << ',' << cv.run.wall << ',' << cv.run.steps << ','
              << cv.run.rhs_evaluations << ',' << cv.error << ',' << floor << ',' << same << ','
              << equal << '\n';
      }
      if (csv)
        for (const Row& pl : platoon_rows)
          csv << '"' << job.name << "\"," << job.params.n << ',' << job.t_end << ',' << pl.tol
              << ',' << pl.run.method << ',' << pl.run.wall << ',' << pl.run.steps << ','
              << pl.run.rhs_evaluations << ',' << pl.error << ',' << floor << ",1,1\n";
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "platoon_compare_cvode: %s\n", e.what());
    return 1;
  }
  return 0;
}
