#include "platoon/common/output_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace platoon {

OutputFile::OutputFile(std::string path, std::string field)
    : path_(std::move(path)), temp_path_(fmt::format("{}.tmp-{}", path_, ::getpid())) {
  stream_.open(temp_path_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!stream_) {
    throw std::invalid_argument(fmt::format("{} = \"{}\" is invalid: cannot be written ({})", field,
                                            path_, std::strerror(errno)));
  }
}

OutputFile::~OutputFile() {
  if (!committed_) {
    stream_.close();
    std::remove(temp_path_.c_str());
  }
}

void OutputFile::Commit() {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok || stream_.fail()) {
    throw std::runtime_error(fmt::format("writing \"{}\" failed", temp_path_));
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    throw std::runtime_error(fmt::format("renaming \"{}\" to \"{}\" failed: {}", temp_path_, path_,
                                         std::strerror(errno)));
  }
  committed_ = true;
}

}  // namespace platoon
