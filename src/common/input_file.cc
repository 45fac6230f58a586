#include "platoon/common/input_file.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>

#include "platoon/common/validation.h"

namespace platoon {
namespace {

std::mutex inputs_mutex;
// (device, inode) -> `<field> = "<path>"`
std::map<std::pair<dev_t, ino_t>, std::string>& Inputs() {
  static std::map<std::pair<dev_t, ino_t>, std::string> inputs;
  return inputs;
}

}  // namespace

void RecordInput(std::string_view field, const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  Inputs().emplace(std::pair{info.st_dev, info.st_ino}, fmt::format("{} = \"{}\"", field, path));
}

std::optional<std::string> RecordedInputAt(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return std::nullopt;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  const auto it = Inputs().find({info.st_dev, info.st_ino});
  if (it == Inputs().end()) return std::nullopt;
  return it->second;
}

void ForgetInputs() {
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  Inputs().clear();
}

std::string ReadRegularFile(std::string_view field, const std::string& path) {
  const auto fail = [&](std::string_view why) {
    ThrowInvalid(field, fmt::format("\"{}\"", path), why);
  };
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    fail(fmt::format("cannot be read ({})", std::strerror(errno)));
  }
  if (!S_ISREG(info.st_mode)) fail("is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(fmt::format("cannot be read ({})", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("cannot be read (read error)");
  RecordInput(field, path);
  return text.str();
}

}  // namespace platoon
