// platoon._core: every command of the CLI as a Python function. Keyword arguments are the
// command's options (platoon/commands: the same option tables as the CLI, with '_' for '-'),
// each call returns the dict that the command's --json prints, plus numpy arrays of the
// computed data. The library runs without the GIL; Ctrl-C stops it within ~50 ms.

#include <Python.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <future>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "gnuplot.h"
#include "platoon/commands/export.h"
#include "platoon/commands/frequency.h"
#include "platoon/commands/optimize.h"
#include "platoon/commands/reproduce.h"
#include "platoon/commands/simulate.h"
#include "platoon/commands/stability.h"
#include "platoon/commands/sweep.h"
#include "platoon/commands/transient.h"
#include "platoon/commands/waves.h"
#include "platoon/common/input_file.h"
#include "platoon/common/validation.h"
#include "platoon/common/version.h"

namespace py = pybind11;

namespace platoon::python {
namespace {

using commands::Stop;

// ---------------------------------------------------------------------------------------------
// Results: the --json tree as Python objects, arrays as numpy arrays owning their C++ buffer.

// Non-finite numbers become None, as the CLI's JSON writes them (null).
py::object ToPython(const nlohmann::json& j) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::boolean:
      return py::bool_(j.get<bool>());
    case T::number_integer:
      return py::int_(j.get<std::int64_t>());
    case T::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case T::number_float: {
      const double x = j.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case T::string:
      return py::str(j.get_ref<const std::string&>());
    case T::array: {
      py::list list;
      for (const nlohmann::json& item : j) list.append(ToPython(item));
      return list;
    }
    case T::object: {
      py::dict dict;
      for (auto it = j.begin(); it != j.end(); ++it) dict[py::str(it.key())] = ToPython(*it);
      return dict;
    }
    default:
      return py::none();
  }
}

py::dict ToDict(const nlohmann::json& j) { return ToPython(j).cast<py::dict>(); }

// A numpy array of `shape` over the vector's own buffer: the vector moves into a capsule that
// the array keeps alive, so the data is never copied.
template <typename T>
py::array_t<T> OwnedArray(std::vector<T>&& data, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(data));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), owned->data(), owner);
}

// ---------------------------------------------------------------------------------------------
// Keyword arguments: Python values to the text the option tables parse.

// numpy.generic, looked up once at module init (ImportNumpy). No function-local static may
// import it: a static's initialization guard is held while the import runs Python code, which
// lets another thread take the GIL and then block on the guard while the first waits for the
// GIL (two threads' first calls deadlocked that way).
PyObject* numpy_generic = nullptr;

// Imports numpy, and fills pybind11's own numpy table (npy_api::get(), a function-local static
// that imports numpy too), while the module is imported: Python's import lock keeps other
// threads out until both are done.
void ImportNumpy() {
  numpy_generic = py::object(py::module_::import("numpy").attr("generic")).release().ptr();
  (void)py::detail::npy_api::get();
}

bool IsNumpyScalar(const py::handle& value) {
  return PyObject_IsInstance(value.ptr(), numpy_generic) == 1;
}

std::string ScalarText(const py::handle& value);

// The items of a 1-D or 2-D array as T, each through `format`, joined by ',' (the columns of a
// row by ':').
template <typename T, typename Format>
std::string ArrayItemsText(const py::array& array, const Format& format) {
  const auto values = py::array_t<T, py::array::c_style | py::array::forcecast>(array);
  const py::ssize_t rows = values.shape(0), columns = values.ndim() == 2 ? values.shape(1) : 1;
  const T* data = values.data();
  std::string text;
  for (py::ssize_t r = 0; r < rows; ++r) {
    if (r > 0) text += ',';
    for (py::ssize_t c = 0; c < columns; ++c) {
      if (c > 0) text += ':';
      text += format(data[r * columns + c]);
    }
  }
  return text;
}

// A numeric numpy array: its values joined by ',' (rows of a 2-D array, profile points, by
// ':' within a row), without a Python object per element.
std::string NumericArrayText(const py::array& array) {
  const char kind = array.dtype().kind();
  if (array.ndim() < 1 || array.ndim() > 2) {
    throw py::value_error("an option takes a 1-D array (or a 2-D array of pairs)");
  }
  // Integers are written from their own type: through a double, 2^53 + 1 would become 2^53
  // and a uint64 from 2^63 on a negative int64.
  if (kind == 'u')
    return ArrayItemsText<std::uint64_t>(array,
                                         [](std::uint64_t v) { return fmt::format("{}", v); });
  if (kind == 'i')
    return ArrayItemsText<std::int64_t>(array, [](std::int64_t v) { return fmt::format("{}", v); });
  return ArrayItemsText<double>(array, [](double v) { return FormatNumber(v); });
}

// A list, tuple, range or numpy array of at least one dimension: the sequences an option takes.
bool IsSequence(const py::handle& value) {
  return py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) ||
         PyRange_Check(value.ptr()) ||
         (py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() > 0);
}

// A list, tuple, range or array: items joined by ',' (an item that is itself a pair, a profile
// point, by ':').
std::string SequenceText(const py::handle& value) {
  if (py::isinstance<py::array>(value)) {
    const auto array = py::reinterpret_borrow<py::array>(value);
    const char kind = array.dtype().kind();
    if (kind == 'f' || kind == 'i' || kind == 'u') return NumericArrayText(array);
  }
  std::string text;
  for (const py::handle item : value) {
    if (!text.empty()) text += ',';
    const bool nested = !py::isinstance<py::str>(item) &&
                        (py::isinstance<py::list>(item) || py::isinstance<py::tuple>(item) ||
                         py::isinstance<py::array>(item));
    if (nested) {
      std::string pair;
      for (const py::handle part : item) {
        if (!pair.empty()) pair += ':';
        pair += ScalarText(part);
      }
      text += pair;
    } else {
      text += ScalarText(item);
    }
  }
  return text;
}

std::string ScalarText(const py::handle& raw) {
  py::object value = py::reinterpret_borrow<py::object>(raw);
  // A numpy scalar, or a 0-d array (np.array(5.5)), is the Python number it holds.
  const bool zero_d = py::isinstance<py::array>(value) &&
                      py::reinterpret_borrow<py::array>(value).ndim() == 0;
  if (IsNumpyScalar(value) || zero_d) value = value.attr("item")();
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (py::isinstance<py::float_>(value)) return FormatNumber(value.cast<double>());
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) {
    return py::module_::import("os").attr("fspath")(value).cast<std::string>();
  }
  if (IsSequence(value) || py::isinstance<py::array>(value)) return SequenceText(value);
  throw py::type_error(
      fmt::format("cannot use a value of type {} as an option",
                  py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>()));
}

// The items of a repeated option: a string or a flat list of numbers is one item, a list of
// strings or of lists is one item per element.
std::vector<std::string> RepeatedTexts(const py::handle& value) {
  // A 1-D numpy array of strings is a list of them (a numeric array is one item, as a list).
  const bool text_array = py::isinstance<py::array>(value) &&
                          py::reinterpret_borrow<py::array>(value).ndim() == 1 &&
                          std::string("UO").find(
                              py::reinterpret_borrow<py::array>(value).dtype().kind()) !=
                              std::string::npos;
  const bool sequence = !py::isinstance<py::str>(value) &&
                        (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) ||
                         PyRange_Check(value.ptr()) || text_array);
  if (sequence) {
    bool each = true;
    for (const py::handle item : value) {
      each = each && (py::isinstance<py::str>(item) || py::isinstance<py::list>(item) ||
                      py::isinstance<py::tuple>(item) || py::isinstance<py::array>(item));
    }
    if (each && py::len(value) > 0) {
      std::vector<std::string> items;
      for (const py::handle item : value) items.push_back(ScalarText(item));
      return items;
    }
  }
  return {ScalarText(value)};
}

// A pair (t, y) of equal-length 1-D sequences of numbers, such as two numpy arrays: the
// samples "t:y,t:y,..." of a sampled leader; nullopt for any other value.
std::optional<std::string> SamplePairsText(const std::string& name, const py::handle& value) {
  const bool pair = (py::isinstance<py::tuple>(value) || py::isinstance<py::list>(value)) &&
                    py::len(value) == 2;
  if (!pair) return std::nullopt;
  const py::sequence items = py::reinterpret_borrow<py::sequence>(value);
  for (const py::handle item : items) {
    if (py::isinstance<py::str>(item) || !IsSequence(item)) return std::nullopt;
  }
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles t = Doubles::ensure(items[0]), y = Doubles::ensure(items[1]);
  if (!t || !y || t.ndim() != 1 || y.ndim() != 1) {
    PyErr_Clear();
    throw py::value_error(fmt::format(
        "{} = (t, y) is invalid: t and y must be 1-D sequences of numbers", name));
  }
  if (t.shape(0) != y.shape(0)) {
    throw py::value_error(fmt::format(
        "{} = (t, y) is invalid: t and y must have the same length (here {} and {})", name,
        t.shape(0), y.shape(0)));
  }
  std::string text;
  for (py::ssize_t k = 0; k < t.shape(0); ++k) {
    if (k > 0) text += ',';
    text += FormatNumber(t.data()[k]) + ":" + FormatNumber(y.data()[k]);
  }
  return text;
}

// The files a call reads are its inputs (common/input_file.h), which no output may overwrite;
// they are forgotten when a call starts while no other call runs. One per call, first.
class CallScope {
 public:
  CallScope() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (calls_++ == 0) ForgetInputs();
  }
  ~CallScope() {
    const std::lock_guard<std::mutex> lock(mutex_);
    --calls_;
  }
  CallScope(const CallScope&) = delete;
  CallScope& operator=(const CallScope&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int calls_ = 0;
};

// Builds a request from keyword arguments: None means "not given"; the positional option (a
// scenario file) is applied first, so that the others override it. An unknown keyword raises
// TypeError naming it.
template <typename Request>
Request BuildRequest(const char* command, const OptionTable<Request>& table,
                     const py::kwargs& kwargs) {
  Request request;
  using Entry = typename OptionTable<Request>::Entry;
  std::vector<std::pair<const Entry*, py::handle>> given;
  // Sampled leaders, set before the other options: leader_velocity=(t, v) is scenario
  // "profile" through the points (t_k, v_k), leader=(t, x) scenario "positions".
  std::vector<std::pair<const Entry*, std::string>> samples;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::cast<std::string>(key);
    if ((name == "leader_velocity" || name == "leader") && table.Find("leader_positions")) {
      if (const auto text = SamplePairsText(name, value)) {
        const bool velocity = name == "leader_velocity";
        samples.emplace_back(table.Find("scenario"), velocity ? "profile" : "positions");
        samples.emplace_back(table.Find(velocity ? "profile" : "leader_positions"), *text);
        continue;
      }
      if (name == "leader") {
        throw py::value_error(
            "leader = ... is invalid: must be a pair (t, x) of equal-length sequences of sample "
            "times [s] and leader positions [m]");
      }
    }
    const Entry* entry = name.find('-') == std::string::npos ? table.Find(name) : nullptr;
    if (!entry) {
      std::vector<std::string> names;
      for (const Entry& e : table.entries()) names.push_back(e.info.name);
      throw py::type_error(
          fmt::format("{}() got an unexpected keyword argument '{}'; its options are {}", command,
                      name, fmt::join(names, ", ")));
    }
    if (!value.is_none()) given.emplace_back(entry, value);
  }
  for (bool positional : {true, false}) {
    if (!positional) {
      for (const auto& [entry, text] : samples) entry->set(request, text);
    }
    for (const auto& [entry, value] : given) {
      if ((entry->info.kind == OptionKind::kPositional) != positional) continue;
      // An empty list would read as "not given", silently the default.
      const bool sequence = IsSequence(value);
      if (sequence && py::len(value) == 0) {
        throw py::value_error(fmt::format("{} = [] is invalid: must list at least one value",
                                          entry->info.name));
      }
      // One integer or number is meant (n, seed, t_end): n=[5] read as "5" would hide a slip.
      if (sequence && entry->info.kind == OptionKind::kValue && entry->info.single) {
        throw py::value_error(
            fmt::format("{} = {} is invalid: must be one {}, not a list", entry->info.name,
                        EscapeControl(py::str(py::repr(value)).template cast<std::string>()),
                        entry->info.type == ValueType::kInteger ? "integer" : "number"));
      }
      if (entry->info.kind == OptionKind::kRepeated) {
        for (const std::string& item : RepeatedTexts(value)) entry->set(request, item);
      } else {
        entry->set(request, ScalarText(value));
      }
    }
  }
  return request;
}

// ---------------------------------------------------------------------------------------------
// Running without the GIL, interruptible by Ctrl-C.

// The `stop` of a library call: on the main thread it re-acquires the GIL at most every 50 ms
// and runs the signal handlers (PyErr_CheckSignals); a handler that raises (KeyboardInterrupt)
// stops the run and leaves its exception set for the caller to raise. Other threads, where
// Python runs no signal handlers, only read the flag.
class InterruptPoll {
 public:
  InterruptPoll() {
    const py::object main = py::module_::import("threading").attr("main_thread")();
    on_main_ = main.attr("ident").cast<unsigned long>() == PyThread_get_thread_ident();
    owner_ = std::this_thread::get_id();
  }

  bool operator()() {
    if (interrupted_.load(std::memory_order_relaxed)) return true;
    if (!on_main_ || std::this_thread::get_id() != owner_) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return false;
    next_ = now + std::chrono::milliseconds(50);
    return CheckNow();
  }

  // Runs the signal handlers now (main thread only).
  bool CheckNow() {
    // Once a handler raised, its exception is pending: no handler runs again.
    if (!on_main_ || interrupted_) return interrupted_;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) interrupted_ = true;
    return interrupted_;
  }

  bool interrupted() const { return interrupted_; }
  bool on_main() const { return on_main_; }

 private:
  bool on_main_ = false;
  std::thread::id owner_;
  std::chrono::steady_clock::time_point next_{};
  std::atomic<bool> interrupted_{false};
};

[[noreturn]] void RaiseInterrupt() {
  if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

// Progress from the library to a Python callable `progress(done, total, message)`. The library
// posts its latest state from whatever thread it runs on, never waiting on Python; the calling
// thread, which watches the run, calls back with the GIL held when a new state was posted, at
// most every 50 ms (and once more at the end), so the callable runs where the user called and
// an exception from it stops the run and propagates to the caller.
class ProgressRelay {
 public:
  ProgressRelay() = default;
  // `progress`: a callable, or None / False for none; anything else is a TypeError.
  explicit ProgressRelay(py::handle progress) {
    if (progress.is_none() || (PyBool_Check(progress.ptr()) && !progress.cast<bool>())) return;
    if (!PyCallable_Check(progress.ptr())) {
      throw py::type_error(fmt::format(
          "progress = {} is invalid: must be a callable progress(done, total, message), None or "
          "False",
          py::str(py::repr(progress)).cast<std::string>()));
    }
    callback_ = py::reinterpret_borrow<py::object>(progress);
  }
  ProgressRelay(const ProgressRelay&) = delete;
  ProgressRelay& operator=(const ProgressRelay&) = delete;

  bool active() const { return static_cast<bool>(callback_); }

  // Any thread, without the GIL.
  void Post(double done, double total, std::string message) {
    const std::lock_guard<std::mutex> lock(mutex_);
    state_ = {done, total, std::move(message)};
    posted_ = true;
  }

  // Whether 50 ms have passed since the last call back (the thread that delivers only; no GIL
  // needed, so a run that polls after every step takes the GIL at most every 50 ms).
  bool Due() const { return std::chrono::steady_clock::now() >= next_; }

  // With the GIL: calls back with the state posted since the last call, if any. False once the
  // callable has raised (it is not called again).
  bool Deliver() {
    if (!callback_ || error_) return !error_;
    const auto now = std::chrono::steady_clock::now();
    State s;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!posted_) return true;
      s = state_;
      posted_ = false;
    }
    next_ = now + std::chrono::milliseconds(50);
    const auto number = [](double x) -> py::object {
      if (x == std::floor(x) && std::abs(x) < 9e15) return py::int_(static_cast<std::int64_t>(x));
      return py::float_(x);
    };
    try {
      callback_(number(s.done), number(s.total), s.message);
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
      return false;
    }
    return true;
  }

  // With the GIL: raises what the callable raised, if it did.
  void RaiseIfFailed() {
    if (error_) throw py::error_already_set(std::move(*error_));
  }

 private:
  struct State {
    double done = 0.0, total = 0.0;
    std::string message;
  };
  py::object callback_;
  std::mutex mutex_;  // guards state_ and posted_
  State state_;
  bool posted_ = false;
  std::chrono::steady_clock::time_point next_{};
  std::optional<py::error_already_set> error_;
};

// Takes `progress` out of the keyword arguments (it is no option of the command's table).
std::pair<py::kwargs, py::object> TakeProgress(const py::kwargs& kwargs) {
  py::kwargs rest = py::reinterpret_steal<py::kwargs>(PyDict_Copy(kwargs.ptr()));
  py::object progress = py::none();
  if (rest.contains("progress")) {
    progress = rest["progress"];
    PyDict_DelItemString(rest.ptr(), "progress");
  }
  return {std::move(rest), std::move(progress)};
}

// Runs `f(stop)` without the GIL. An interruption raises the handler's exception (after the
// library has returned), whatever `f` returned or threw.
template <typename F>
auto Released(F&& f, ProgressRelay* relay = nullptr) {
  InterruptPoll poll;
  const std::thread::id caller = std::this_thread::get_id();
  const Stop stop = [&poll, relay, caller] {
    if (poll()) return true;
    if (!relay || !relay->active() || std::this_thread::get_id() != caller || !relay->Due())
      return false;
    const py::gil_scoped_acquire gil;
    return !relay->Deliver();
  };
  using Result = decltype(f(stop));
  std::optional<Result> result;
  std::exception_ptr error;
  {
    py::gil_scoped_release release;
    try {
      result.emplace(f(stop));
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (poll.interrupted()) RaiseInterrupt();
  if (relay) {
    if (!error) relay->Deliver();
    relay->RaiseIfFailed();
  }
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

// As Released, for library calls that poll `stop` only from their own worker threads (the
// sweep): `f` runs on a helper thread while this one watches for signals every 50 ms.
template <typename F>
auto ReleasedWatched(F&& f, ProgressRelay* relay = nullptr) {
  InterruptPoll poll;
  std::atomic<bool> stop_flag{false};
  const Stop stop = [&stop_flag] { return stop_flag.load(); };
  using Result = decltype(f(stop));
  std::optional<Result> result;
  std::exception_ptr error;
  {
    py::gil_scoped_release release;
    std::packaged_task<void()> task([&] {
      try {
        result.emplace(f(stop));
      } catch (...) {
        error = std::current_exception();
      }
    });
    std::future<void> done = task.get_future();
    std::thread worker(std::move(task));
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (poll.on_main() && poll.CheckNow()) stop_flag = true;
      if (relay && relay->active()) {
        const py::gil_scoped_acquire gil;
        if (!relay->Deliver()) stop_flag = true;
      }
    }
    worker.join();
  }
  if (poll.interrupted()) RaiseInterrupt();
  if (relay) {
    if (!error) relay->Deliver();
    relay->RaiseIfFailed();
  }
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

// ---------------------------------------------------------------------------------------------
// The commands.

py::dict Simulate(const py::kwargs& all) {
  const CallScope scope;
  const auto [kwargs, progress] = TakeProgress(all);
  ProgressRelay relay(progress);
  const commands::SimulateRequest request =
      BuildRequest("simulate", commands::SimulateOptions(), kwargs);
  // The pipeline of `platoon simulate`, the samples kept in memory; progress in simulated time.
  commands::SimulateSinks sinks;
  const double t_end = request.spec.t_end;
  if (relay.active()) {
    sinks.progress = [&relay, t_end](double t) {
      relay.Post(t, t_end, fmt::format("t = {:.6g} of {:.6g} s", t, t_end));
    };
  }
  commands::SampledRun run = Released(
      [&](const Stop& stop) { return commands::RunSimulation(request.spec, sinks, stop); }, &relay);
  commands::SampledTrajectories& s = run.samples;
  const auto rows = static_cast<py::ssize_t>(s.t.size());
  py::dict out = ToDict(commands::SimulateJson(request.spec, run.result, rows));
  const auto columns = static_cast<py::ssize_t>(s.vehicles.size());
  out["t"] = OwnedArray(std::move(s.t), {rows});
  out["vehicles"] = OwnedArray(std::move(s.vehicles), {columns});
  for (std::size_t q = 0; q < s.quantities.size(); ++q) {
    out[py::str(std::string(QuantityName(s.quantities[q])))] =
        OwnedArray(std::move(s.values[q]), {rows, columns});
  }
  return out;
}

py::dict Stability(const py::kwargs& kwargs) {
  const CallScope scope;
  const commands::StabilityRequest request =
      BuildRequest("stability", commands::StabilityOptions(), kwargs);
  const commands::StabilityReport report = Released([&](const Stop& stop) {
    return commands::RunStability(request, /*cap_is_error=*/false, stop);
  });
  return ToDict(commands::ToJson(report));
}

py::dict Waves(const py::kwargs& kwargs) {
  const CallScope scope;
  const commands::WavesRequest request = BuildRequest("waves", commands::WavesOptions(), kwargs);
  commands::WavesReport report =
      Released([&](const Stop&) { return commands::RunWaves(request, /*spectrum=*/true); });
  py::dict out = ToDict(commands::ToJson(request, report));
  const auto modes = static_cast<py::ssize_t>(report.spectrum.size());
  const auto roots = static_cast<py::ssize_t>(report.roots);
  std::vector<std::int64_t> m(static_cast<std::size_t>(modes));
  std::vector<double> phi(m.size()), velocity(m.size() * roots), damping(m.size() * roots);
  for (std::size_t k = 0; k < m.size(); ++k) {
    const CircularMode& mode = report.spectrum[k];
    m[k] = mode.m;
    phi[k] = mode.phi;
    for (py::ssize_t r = 0; r < roots; ++r) {
      const std::complex<double>& nu = mode.nu[static_cast<std::size_t>(r)];
      // eq. wvgen; at phi = 0 the phase velocity is undefined (the CSV's empty cell).
      velocity[k * roots + r] =
          mode.phi == 0.0 ? std::numeric_limits<double>::quiet_NaN() : -nu.imag() / mode.phi;
      damping[k * roots + r] = nu.real();
    }
  }
  out["m"] = OwnedArray(std::move(m), {modes});
  out["phi"] = OwnedArray(std::move(phi), {modes});
  out["velocity"] = OwnedArray(std::move(velocity), {modes, roots});
  out["damping"] = OwnedArray(std::move(damping), {modes, roots});
  return out;
}

py::dict Frequency(const py::kwargs& kwargs) {
  const CallScope scope;
  const commands::FrequencyRequest request =
      BuildRequest("frequency", commands::FrequencyOptionsTable(), kwargs);
  // The Bode plot is drawn by gnuplot, as on the command line (app/gnuplot.cc).
  commands::FrequencyRun run = Released([&](const Stop& stop) {
    return commands::RunFrequency(request, /*bode=*/true, cli::RenderBode, stop);
  });
  py::dict out = ToDict(commands::ToJson(request, run));
  if (run.growth_mode || run.headway) return out;
  commands::BodeTable& b = run.bode;
  const auto rows = static_cast<py::ssize_t>(b.omega.size());
  const auto columns = static_cast<py::ssize_t>(b.vehicles.size());
  out["vehicles"] = OwnedArray(std::move(b.vehicles), {columns});
  out["omega"] = OwnedArray(std::move(b.omega), {rows});
  out["mag"] = OwnedArray(std::move(b.mag), {rows, columns});
  out["phase"] = OwnedArray(std::move(b.phase), {rows, columns});
  return out;
}

py::object Transient(const py::kwargs& kwargs) {
  const CallScope scope;
  const commands::TransientRequest request =
      BuildRequest("transient", commands::TransientOptionsTable(), kwargs);
  const commands::TransientRun run =
      Released([&](const Stop& stop) { return commands::RunTransient(request, stop); });
  return ToPython(commands::ToJson(request, run));
}

py::dict Optimize(const py::kwargs& kwargs) {
  const CallScope scope;
  const commands::OptimizeRequest request =
      BuildRequest("optimize", commands::OptimizeOptions(), kwargs);
  const commands::OptimizeReport report =
      Released([&](const Stop& stop) { return commands::RunOptimize(request, stop); });
  return ToDict(commands::ToJson(request, report));
}

py::dict Sweep(const py::kwargs& all) {
  const CallScope scope;
  const auto [kwargs, progress] = TakeProgress(all);
  ProgressRelay relay(progress);
  const commands::SweepRequest request = BuildRequest("sweep", commands::SweepOptions(), kwargs);
  commands::SweepRunOptions options;
  if (relay.active()) {
    options.progress = [&relay](const SweepProgress& p) {
      relay.Post(static_cast<double>(p.done), static_cast<double>(p.total),
                 fmt::format("{} of {} points ({} reused), ETA {:.0f} s", p.done, p.total, p.reused,
                             p.eta_seconds));
    };
  }
  commands::SweepRun run = ReleasedWatched(
      [&](const Stop& stop) {
        // The pipeline of `platoon sweep`, the table kept in memory as well.
        return commands::RunSweepRequest(request, options, stop);
      },
      &relay);
  py::dict out = ToDict(commands::SweepJson(request, run.outcome, &run.columns));
  for (commands::SweepColumnData& column : run.columns) {
    const auto rows = static_cast<py::ssize_t>(column.numbers.size() + column.texts.size());
    if (column.integer) {
      std::vector<std::int64_t> integers(column.numbers.begin(), column.numbers.end());
      out[py::str(column.name)] = OwnedArray(std::move(integers), {rows});
    } else if (column.kind == commands::SweepColumnData::kNumber) {
      out[py::str(column.name)] = OwnedArray(std::move(column.numbers), {rows});
    } else if (column.kind == commands::SweepColumnData::kFlag &&
               std::find(column.texts.begin(), column.texts.end(), "") == column.texts.end()) {
      py::array_t<bool> flags(rows);
      auto view = flags.mutable_unchecked<1>();
      for (py::ssize_t i = 0; i < rows; ++i) view(i) = column.texts[i] == "true";
      out[py::str(column.name)] = flags;
    } else if (column.kind == commands::SweepColumnData::kFlag) {
      // Some cells are empty (not applicable, not computed): True, False or None.
      py::list cells;
      for (const std::string& c : column.texts) {
        cells.append(c.empty() ? py::object(py::none()) : py::object(py::bool_(c == "true")));
      }
      out[py::str(column.name)] = py::module_::import("numpy").attr("array")(cells, "object");
    } else {
      py::list words;
      for (const std::string& w : column.texts) words.append(w);
      out[py::str(column.name)] = py::module_::import("numpy").attr("array")(words, "object");
    }
  }
  return out;
}

py::dict Reproduce(const py::kwargs& kwargs) {
  const CallScope scope;
  const reproduction::ReproductionOptions options =
      BuildRequest("reproduce", commands::ReproduceOptions(), kwargs);
  // The figures are drawn by gnuplot, as on the command line (the same code, app/gnuplot.cc).
  const commands::DrawPlot draw = [](const std::filesystem::path& dir,
                                     const reproduction::Plot& plot) {
    cli::RenderFigure(dir, plot.stem, plot.label, plot.gnuplot, plot.width, plot.height);
  };
  const commands::ReproduceRun run = ReleasedWatched(
      [&](const Stop& stop) { return commands::RunReproduce(options, draw, stop); });
  py::dict out = ToDict(run.report);
  out["out"] = options.out;
  return out;
}

// The state space (model/state_space.h): the names of `platoon export --json` and each matrix
// as (shape, rows, cols, values) triplet arrays, which platoon.state_space makes scipy.sparse.
py::dict StateSpaceCall(const py::kwargs& kwargs) {
  const CallScope scope;
  const commands::ExportRequest request =
      BuildRequest("state_space", commands::ExportOptions(), kwargs);
  // With `out` the files of `platoon export` are written too (format npz or mtx); a format
  // without a file to write would be silently ignored.
  if (!request.out.empty()) {
    commands::ValidateExportFiles(request);
  } else if (kwargs.contains("format") && !kwargs["format"].is_none()) {
    throw py::value_error(fmt::format("format = {} is invalid: it applies only with out, the file "
                                      "to write",
                                      py::str(py::repr(kwargs["format"])).cast<std::string>()));
  }
  std::vector<std::string> files;
  StateSpace ss = Released([&](const Stop&) {
    StateSpace s = commands::RunExport(request);
    if (!request.out.empty()) files = commands::WriteExport(request, s);
    return s;
  });
  py::dict out = ToDict(commands::ToJson(request, ss));
  out["files"] = files;
  const auto put = [&out](const char* name, SparseTriplets& m) {
    const auto nnz = static_cast<py::ssize_t>(m.nonzeros());
    out[name] = py::make_tuple(py::make_tuple(m.rows, m.cols), OwnedArray(std::move(m.row), {nnz}),
                               OwnedArray(std::move(m.col), {nnz}),
                               OwnedArray(std::move(m.value), {nnz}));
  };
  put("A", ss.a);
  put("B", ss.b);
  put("C", ss.c);
  put("D", ss.d);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Docstrings and option listings, from the option tables.

template <typename Request>
std::string Docstring(const commands::CommandHelp& help, const OptionTable<Request>& table,
                      const std::string& returns) {
  std::string doc =
      fmt::format("{}(**options) -> {}\n\n{}\n", help.name,
                  help.name == "transient" ? "dict | list[dict]" : "dict", help.summary);
  const std::string_view footer = help.python_footer.empty() ? help.footer : help.python_footer;
  if (!footer.empty()) doc += fmt::format("\n{}\n", footer);
  doc += fmt::format("\nReturns {}\n", returns);
  doc += fmt::format(
      "\nKeyword arguments are the options of `platoon {} --help` with '_' for '-'; a list, "
      "tuple, range or numpy array is accepted where the command line takes a comma list. A bad value "
      "raises ValueError with the command line's message, an unknown keyword TypeError; "
      "Ctrl-C raises KeyboardInterrupt.\n",
      help.name);
  std::string group = "-";
  for (const auto& entry : table.entries()) {
    const OptionInfo& o = entry.info;
    const std::string heading = o.group.empty() ? "Options" : o.group + " options";
    if (heading != group) {
      doc += fmt::format("\n{}:\n", heading);
      group = heading;
    }
    std::string kind;
    if (o.kind == OptionKind::kFlag) kind = " (True/False)";
    if (o.kind == OptionKind::kRepeated) kind = " (one or a list of several)";
    // A help of several lines (a list of choices) keeps its first line beside the name and
    // the default, the rest indented below.
    const std::size_t newline = o.help.find('\n');
    doc += fmt::format("  {}{}: {}", o.name, kind, o.help.substr(0, newline));
    if (!o.default_text.empty()) doc += fmt::format(" (default: {})", o.default_text);
    doc += "\n";
    if (newline != std::string::npos) {
      std::string rest = o.help.substr(newline + 1);
      std::size_t pos = 0;
      while (pos <= rest.size()) {
        const std::size_t end = rest.find('\n', pos);
        doc += "    " + rest.substr(pos, end - pos) + "\n";
        if (end == std::string::npos) break;
        pos = end + 1;
      }
    }
  }
  return doc;
}

template <typename Request>
py::list OptionList(const OptionTable<Request>& table) {
  py::list list;
  for (const auto& entry : table.entries()) {
    const OptionInfo& o = entry.info;
    const char* kind = o.kind == OptionKind::kFlag         ? "flag"
                       : o.kind == OptionKind::kRepeated   ? "repeated"
                       : o.kind == OptionKind::kPositional ? "positional"
                                                           : "value";
    list.append(py::make_tuple(o.name, o.group, o.help, kind, o.default_text));
  }
  return list;
}

}  // namespace
}  // namespace platoon::python

PYBIND11_MODULE(_core, m) {
  using namespace platoon;
  using namespace platoon::python;
  py::options options;
  options.disable_function_signatures();
  m.doc() =
      "platoon: simulate, analyse and design vehicular platoons with different position and "
      "velocity asymmetries (Herman, Martinec, Veerman, Systems & Control Letters 2016). Every "
      "command of the `platoon` command line is a function here.";
  m.attr("__version__") = std::string(Version());

  ImportNumpy();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def("simulate", &python::Simulate,
        Docstring(commands::SimulateHelp(), commands::SimulateOptions(),
                  "the dict of `platoon simulate --json` (status, t_final, "
                  "max_abs_spacing_error, solver, command, parameters, samples) and numpy "
                  "arrays: t (samples,) [s]; vehicles (the chosen vehicle of each column); one "
                  "(samples, vehicles) array per chosen quantity: e (z_0 - z_i [m]), x [m], v "
                  "[m/s]. A diverged run is a result with status 'diverged', its arrays ending "
                  "where it stopped.")
            .c_str());
  m.def("stability", &python::Stability,
        Docstring(commands::StabilityHelp(), commands::StabilityOptions(),
                  "the dict of `platoon stability --json` (above path_cap the path spectrum is "
                  "skipped with path_skipped, as with --json).")
            .c_str());
  m.def("waves", &python::Waves,
        Docstring(commands::WavesHelp(), commands::WavesOptions(),
                  "the dict of `platoon waves --json` (c_plus, c_minus, n, modes, out) and the "
                  "branches as numpy arrays: m and phi (modes,), velocity -Im(nu)/phi "
                  "[vehicles/s] (NaN at phi = 0) and damping Re(nu) [1/s] (modes, roots), roots "
                  "sorted by real part, descending.")
            .c_str());
  m.def("frequency", &python::Frequency,
        Docstring(commands::FrequencyHelp(), commands::FrequencyOptionsTable(),
                  "the dict of `platoon frequency --json` (n, input, output, stable, "
                  "hinf_norm, peak_frequency, per_vehicle, local_string_stable for output gap, "
                  "reason when there is no norm, omega_min, omega_max and points of the "
                  "norm's search grid, out, plot) and the Bode data as numpy arrays: omega "
                  "(rows,) [rad/s] (the grid of omega, else the automatic one), vehicles (the "
                  "vehicle of each column), mag |G_i(j omega)| and phase [deg] (rows, "
                  "vehicles), the values of the CSV of `out`. With n_list the dict of "
                  "{points, growth} only.")
            .c_str());
  m.def("transient", &python::Transient,
        Docstring(commands::TransientHelp(), commands::TransientOptionsTable(),
                  "the dict of `platoon transient --json` ({predicted, measured, "
                  "relative_errors, n}), or with n_list the list of them.")
            .c_str());
  m.def("optimize", &python::Optimize,
        Docstring(commands::OptimizeHelp(), commands::OptimizeOptions(),
                  "the dict of `platoon optimize --json`; an infeasible problem gives "
                  "{feasible: False, message}.")
            .c_str());
  m.def("sweep", &python::Sweep,
        Docstring(commands::SweepHelp(), commands::SweepOptions(),
                  "the dict of `platoon sweep --json` and one numpy array per CSV column, keyed "
                  "by its header (the swept parameters, then the metrics): numbers as float "
                  "(NaN where the cell is empty), n as int, flags as bool (an object array of "
                  "True, False and None where some cells are empty), words as object arrays. "
                  "Without `out` the table is kept in memory only.")
            .c_str());

  m.def("reproduce", &python::Reproduce,
        Docstring(commands::ReproduceHelp(), commands::ReproduceOptions(),
                  "report.json as a dict (checks with full-precision computed values and their "
                  "status, figures with their run times, total_seconds, quick, summary), and "
                  "out, the directory that holds the figures and report.md / report.html.")
            .c_str());

  m.def("state_space", &python::StateSpaceCall,
        Docstring(commands::ExportHelp(), commands::ExportOptions(),
                  "the dict of `platoon export --json` (n, states, inputs, outputs, "
                  "output_vehicles, nonzeros), files (those written: with out) and A, B, C, D "
                  "as (shape, rows, cols, values).")
            .c_str());
  m.attr("_state_space_options") = OptionList(commands::ExportOptions());

  py::dict tables;
  tables["simulate"] = OptionList(commands::SimulateOptions());
  tables["stability"] = OptionList(commands::StabilityOptions());
  tables["waves"] = OptionList(commands::WavesOptions());
  tables["frequency"] = OptionList(commands::FrequencyOptionsTable());
  tables["transient"] = OptionList(commands::TransientOptionsTable());
  tables["optimize"] = OptionList(commands::OptimizeOptions());
  tables["sweep"] = OptionList(commands::SweepOptions());
  tables["reproduce"] = OptionList(commands::ReproduceOptions());
  m.attr("_options") = tables;
}
