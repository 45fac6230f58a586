#include "platoon/common/input_file.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "platoon/common/validation.h"

namespace platoon {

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
  return text.str();
}

}  // namespace platoon
