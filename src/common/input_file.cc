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
struct RecordedInput {
  std::string path;
  std::string text;  // `<field> = "<path>"`
};

// (device, inode) -> the input there
std::map<std::pair<dev_t, ino_t>, RecordedInput>& Inputs() {
  static std::map<std::pair<dev_t, ino_t>, RecordedInput> inputs;
  return inputs;
}

}  // namespace

std::string PlainText(std::string_view text) {
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  if (text.substr(0, kBom.size()) == kBom) text.remove_prefix(kBom.size());
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') continue;
    out += text[i];
  }
  return out;
}

void RecordInput(std::string_view field, const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  const std::pair key{info.st_dev, info.st_ino};
  const auto it = Inputs().find(key);
  struct stat earlier {};
  // The first name of a file is kept, unless that name is gone (the inode now another file's).
  if (it != Inputs().end() && ::stat(it->second.path.c_str(), &earlier) == 0 &&
      earlier.st_dev == info.st_dev && earlier.st_ino == info.st_ino) {
    return;
  }
  Inputs().insert_or_assign(key, RecordedInput{path, fmt::format("{} = \"{}\"", field, path)});
}

std::optional<std::string> RecordedInputAt(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return std::nullopt;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  const auto it = Inputs().find({info.st_dev, info.st_ino});
  if (it == Inputs().end()) return std::nullopt;
  // An input deleted since may have left its inode to a new file (a temporary one above all):
  // that file is no input.
  struct stat now {};
  if (::stat(it->second.path.c_str(), &now) != 0 || now.st_dev != info.st_dev ||
      now.st_ino != info.st_ino) {
    Inputs().erase(it);
    return std::nullopt;
  }
  return it->second.text;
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
