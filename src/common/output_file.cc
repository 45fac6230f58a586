#include "platoon/common/output_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <random>
#include <stdexcept>
#include <streambuf>

#include "platoon/common/input_file.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

constexpr int kSuffixLength = 12;  // base-36 characters, about 62 bits
constexpr int kAttempts = 100;     // names tried before giving up (only clashes retry)

// A name nobody can predict: the process's random engine mixed with a counter, so two
// OutputFiles in one process never try the same name twice, and other processes (on other
// machines sharing the directory, whose process ids may coincide) almost never.
std::string RandomSuffix() {
  static std::atomic<std::uint64_t> counter{0};
  thread_local std::mt19937_64 engine = [] {
    std::random_device device;
    std::seed_seq seed{device(), device(), device(), device(), static_cast<unsigned>(::getpid())};
    return std::mt19937_64(seed);
  }();
  std::uint64_t x = engine() ^ (counter.fetch_add(1) * 0x9E3779B97F4A7C15ull);
  static constexpr char kDigits[] = "0123456789abcdefghijklmnopqrstuvwxyz";
  std::string s(kSuffixLength, '0');
  for (char& c : s) {
    c = kDigits[x % 36];
    x /= 36;
    if (x == 0) x = engine();
  }
  return s;
}

// "<path>.tmp-<suffix>", or "<dir>/.tmp-<suffix>" where the longer name would exceed the
// file system's limit on a name.
std::string TempName(const std::string& path, const std::string& suffix) {
  const std::filesystem::path target(path);
  const std::string name = target.filename().string();
  if (name.size() + 5 + suffix.size() <= NAME_MAX) return path + ".tmp-" + suffix;
  return (target.parent_path() / (".tmp-" + suffix)).string();
}

// The temporary files a signal handler may have to remove. A slot is free (0), being filled
// (1) or holds a pending path (2); the handler reads only slots in state 2.
struct PendingSlot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
PendingSlot g_pending[kTrackedOutputFiles];
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the slots");

int TrackPending(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int k = 0; k < kTrackedOutputFiles; ++k) {
    int expected = 0;
    if (!g_pending[k].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_pending[k].path, path.c_str(), path.size() + 1);
    g_pending[k].state.store(2, std::memory_order_release);
    return k;
  }
  return -1;
}

void Untrack(int& slot) {
  if (slot >= 0) g_pending[slot].state.store(0, std::memory_order_release);
  slot = -1;
}

}  // namespace

std::string OutputTarget(const std::string& path, std::string_view field) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::canonical(path, ec);
  if (!ec) return resolved.string();
  const std::filesystem::path link = std::filesystem::read_symlink(path, ec);
  throw std::invalid_argument(EscapeControl(
      fmt::format("{} = \"{}\" is invalid: it is a symbolic link to \"{}\", which leads to no "
                  "file; create the target, remove the link or write to another file",
                  field, path, link.string())));
}

void RemovePendingOutputFiles() noexcept {
  for (PendingSlot& slot : g_pending) {
    if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path);
  }
}

// An unformatted buffer over a file descriptor: std::ofstream cannot adopt the descriptor
// that O_EXCL created, and reopening the file by name would let someone swap it in between.
class OutputFile::Buffer : public std::streambuf {
 public:
  explicit Buffer(int fd) : fd_(fd) { setp(data_, data_ + sizeof data_); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer() override { Close(); }

  int fd() const { return fd_; }
  int error() const { return error_; }

  // Writes what is buffered; false (with error()) on failure.
  bool Flush() {
    const bool ok = Write(pbase(), pptr() - pbase());
    setp(data_, data_ + sizeof data_);
    return ok;
  }

  // Closes the descriptor; returns 0 or the errno of close.
  int Close() {
    if (fd_ < 0) return 0;
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 || errno == EINTR ? 0 : errno;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!Flush()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }

  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n <= epptr() - pptr()) {
      std::memcpy(pptr(), s, static_cast<std::size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    if (!Flush() || !Write(s, n)) return 0;
    return n;
  }

  int sync() override { return Flush() ? 0 : -1; }

 private:
  bool Write(const char* p, std::streamsize n) {
    if (n == 0) return error_ == 0;
    if (fd_ < 0 && error_ == 0) error_ = EBADF;
    if (error_ != 0) return false;
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, static_cast<std::size_t>(n));
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      p += w;
      n -= w;
    }
    return true;
  }

  int fd_;
  int error_ = 0;
  char data_[1 << 16];
};

OutputFile::OutputFile(std::string path, std::string field)
    : path_(std::move(path)), target_(OutputTarget(path_, field)), stream_(nullptr) {
  // The rename of Commit() would put a regular file in place of whatever is there: a device
  // (/dev/full, /dev/null), a FIFO or a directory must stay what it is.
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode)                          ? "a directory"
                       : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                       : S_ISFIFO(st.st_mode)                       ? "a FIFO"
                                                                    : "not a regular file";
    throw std::invalid_argument(EscapeControl(
        fmt::format("{} = \"{}\" is invalid: must be a regular file or a new one (it is {})", field,
                    path_, kind)));
  }
  if (const std::optional<std::string> input = RecordedInputAt(path_)) {
    throw std::invalid_argument(EscapeControl(
        fmt::format("{} = \"{}\" is invalid: it is the input {} of this run; write to another file",
                    field, path_, *input)));
  }
  int fd = -1;
  for (int attempt = 0; attempt < kAttempts && fd < 0; ++attempt) {
    temp_path_ = TempName(target_, RandomSuffix());
    fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    throw std::invalid_argument(EscapeControl(fmt::format(
        "{} = \"{}\" is invalid: cannot be written ({})", field, path_, std::strerror(errno))));
  }
  buffer_ = std::make_unique<Buffer>(fd);
  stream_.rdbuf(buffer_.get());
  slot_ = TrackPending(temp_path_);
}

OutputFile::~OutputFile() {
  Untrack(slot_);
  if (!committed_) {
    buffer_->Close();
    ::unlink(temp_path_.c_str());
  }
}

std::function<void(const std::string&)> OutputFile::commit_hook;

void OutputFile::Commit() {
  if (committed_) throw std::logic_error(fmt::format("\"{}\" was committed already", path_));
  stream_.flush();
  bool ok = static_cast<bool>(stream_) && buffer_->Flush();
  int error = buffer_->error();
  if (const int close_error = buffer_->Close(); ok && close_error != 0) {
    ok = false;
    error = close_error;
  }
  stream_.setstate(std::ios::badbit);  // nothing more goes to the closed file
  if (!ok) {
    throw std::runtime_error(EscapeControl(fmt::format("writing \"{}\" failed: {}", temp_path_,
                                                       std::strerror(error != 0 ? error : EIO))));
  }
  if (commit_hook) commit_hook(path_);
  if (std::rename(temp_path_.c_str(), target_.c_str()) != 0) {
    throw std::runtime_error(EscapeControl(fmt::format("renaming \"{}\" to \"{}\" failed: {}",
                                                       temp_path_, path_, std::strerror(errno))));
  }
  Untrack(slot_);
  committed_ = true;
}

}  // namespace platoon
