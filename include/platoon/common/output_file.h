#pragma once
// Output that is never left half-written: data goes to a temporary file in the target's
// directory, which is renamed over the target only by Commit().

#include <fstream>
#include <string>

namespace platoon {

class OutputFile {
 public:
  // Opens "<path>.tmp-<pid>"; throws std::invalid_argument naming `field` when the directory
  // cannot be written.
  explicit OutputFile(std::string path, std::string field = "out");
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Removes the temporary file unless Commit() succeeded.
  ~OutputFile();

  std::ostream& stream() { return stream_; }
  const std::string& path() const { return path_; }
  // Flushes, closes and renames onto the target; throws std::runtime_error on I/O failure.
  void Commit();

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace platoon
