#pragma once
// Output that is never left half-written: data goes to a temporary file in the target's
// directory, which is renamed over the target only by Commit().

#include <fstream>
#include <functional>
#include <memory>
#include <ostream>
#include <string>

namespace platoon {

class OutputFile {
 public:
  // Creates a new temporary file "<path>.tmp-<random>" beside the target, exclusively
  // (O_CREAT | O_EXCL, retried under another name if taken), so several OutputFiles for the
  // same target, in one process or in several, each write their own. Throws
  // std::invalid_argument naming `field` when the directory cannot be written or the target
  // exists and is not a regular file (a directory, a device, a FIFO).
  explicit OutputFile(std::string path, std::string field = "out");
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Removes the temporary file unless Commit() succeeded.
  ~OutputFile();

  std::ostream& stream() { return stream_; }
  const std::string& path() const { return path_; }
  // Flushes, closes and renames onto the target (the last Commit of several for one target
  // wins, whole); throws std::runtime_error on I/O failure. The rename is atomic for readers
  // and against a killed process; there is no fsync (it costs milliseconds per file), so after
  // a power loss the file system's own ordering decides.
  void Commit();

  // For tests of crash safety: when set, called with the target before every rename of
  // Commit(); a hook that throws acts as a kill at that point (the rename and whatever the
  // caller would have done next do not happen). Not for concurrent use.
  static std::function<void(const std::string& target)> commit_hook;

 private:
  class Buffer;  // the stream's buffer, writing to the temporary file's descriptor

  std::string path_;
  std::string temp_path_;
  std::unique_ptr<Buffer> buffer_;
  std::ostream stream_;
  bool committed_ = false;
  int slot_ = -1;  // where RemovePendingOutputFiles finds temp_path_, or -1
};

// Unlinks the temporary file of every OutputFile that is neither committed nor destroyed.
// Async-signal-safe (it only reads fixed slots and calls unlink), for a signal handler that
// ends the process at once: a run killed that way leaves no "<path>.tmp-..." behind. At most
// kTrackedOutputFiles files are tracked at a time; any beyond are left to their destructors.
void RemovePendingOutputFiles() noexcept;
inline constexpr int kTrackedOutputFiles = 64;

}  // namespace platoon
