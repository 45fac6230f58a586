#pragma once
// Output that is never left half-written: data goes to a temporary file in the target's
// directory, which is renamed over the target only by Commit().

#include <fstream>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace platoon {

// The file that an output named `path` replaces. One rule for every output: a symbolic link is
// written through, so the file it resolves to (fs::canonical) is replaced and the link stays a
// link, as the shell's `>` would have it; a link that resolves to nothing (dangling, or a loop)
// is refused, for the data would go nowhere the user can name: std::invalid_argument
// `<field> = "<path>" is invalid: it is a symbolic link to "<target>", which leads to no file;
// create the target, remove the link or write to another file`. Anything else is `path` itself.
std::string OutputTarget(const std::string& path, std::string_view field);

class OutputFile {
 public:
  // Creates a new temporary file "<target>.tmp-<random>" beside the target (OutputTarget:
  // `path`, or the file a symbolic link there resolves to), exclusively (O_CREAT | O_EXCL,
  // retried under another name if taken), so several OutputFiles for the same target, in one
  // process or in several, each write their own. Throws std::invalid_argument naming `field`
  // when the directory cannot be written, the target exists and is not a regular file (a
  // directory, a device, a FIFO) or `path` is a symbolic link to nothing.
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

  std::string path_;    // as given, for messages
  std::string target_;  // OutputTarget(path_): what Commit() renames onto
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
