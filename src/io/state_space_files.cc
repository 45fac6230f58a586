#include "platoon/io/state_space_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "platoon/common/validation.h"

namespace platoon {

static_assert(std::endian::native == std::endian::little,
              "the .npy arrays are written from memory as little-endian ('<f8', '<i8')");

void WriteMatrixMarket(std::ostream& os, const SparseTriplets& m, std::string_view comment) {
  std::string line(comment);
  std::replace(line.begin(), line.end(), '\n', ' ');
  os << "%%MatrixMarket matrix coordinate real general\n";
  if (!line.empty()) os << "% " << line << '\n';
  os << m.rows << ' ' << m.cols << ' ' << m.nonzeros() << '\n';
  for (std::size_t k = 0; k < m.nonzeros(); ++k) {
    os << m.row[k] + 1 << ' ' << m.col[k] + 1 << ' ' << FormatNumber(m.value[k]) << '\n';
  }
}

namespace {

// The .npy header (format 1.0): magic, version, header length, the dict padded with blanks to
// a multiple of 64 bytes, ending in '\n'.
std::string NpyHeader(std::string_view descr, const std::vector<std::int64_t>& shape) {
  std::string dims;
  for (std::int64_t d : shape) dims += fmt::format("{},", d);
  if (shape.size() > 1) dims.pop_back();  // (3,) for one dimension, (2, 3) for two
  std::string dict =
      fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}), }}", descr, dims);
  const std::size_t preamble = 10;
  const std::size_t total = (preamble + dict.size() + 1 + 63) / 64 * 64;
  dict.append(total - preamble - dict.size() - 1, ' ');
  dict += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>(dict.size() >> 8);
  return out + dict;
}

template <typename T>
std::string Raw(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

std::uint32_t Crc32(std::string_view data) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char byte : data) c = table[(c ^ byte) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void Put16(std::string& s, std::uint32_t v) {
  s += static_cast<char>(v & 0xff);
  s += static_cast<char>((v >> 8) & 0xff);
}
void Put32(std::string& s, std::uint32_t v) {
  Put16(s, v & 0xffff);
  Put16(s, v >> 16);
}

// A zip archive of stored (uncompressed) members, as numpy.load reads an .npz.
class ZipWriter {
 public:
  void Add(const std::string& name, const std::string& data) {
    const std::uint32_t crc = Crc32(data);
    Check(data.size());
    const auto offset = static_cast<std::uint32_t>(Check(archive_.size()));
    std::string header;
    Put32(header, 0x04034b50);  // local file header
    Fields(header, crc, data.size(), name);
    archive_ += header + name + data;
    Put32(central_, 0x02014b50);  // central directory entry
    Put16(central_, 20);          // made by: version 2.0
    Fields(central_, crc, data.size(), name);
    Put16(central_, 0);  // comment length
    Put16(central_, 0);  // disk number
    Put16(central_, 0);  // internal attributes
    Put32(central_, 0);  // external attributes
    Put32(central_, offset);
    central_ += name;
    ++count_;
  }

  void Write(std::ostream& os) {
    const auto start = static_cast<std::uint32_t>(Check(archive_.size()));
    Check(archive_.size() + central_.size());
    std::string end;
    Put32(end, 0x06054b50);  // end of central directory
    Put16(end, 0);
    Put16(end, 0);
    Put16(end, count_);
    Put16(end, count_);
    Put32(end, static_cast<std::uint32_t>(central_.size()));
    Put32(end, start);
    Put16(end, 0);
    os << archive_ << central_ << end;
  }

 private:
  std::string archive_, central_;
  std::uint32_t count_ = 0;

  static std::size_t Check(std::size_t bytes) {
    if (bytes >= std::numeric_limits<std::uint32_t>::max()) {
      ThrowInvalid("n", static_cast<double>(bytes),
                   "the npz archive would exceed 4 GiB, a zip's limit without zip64: use "
                   "--format mtx");
    }
    return bytes;
  }
  // version needed, flags, method (stored), time, date, crc, sizes, name and extra lengths.
  static void Fields(std::string& s, std::uint32_t crc, std::size_t size, const std::string& name) {
    Put16(s, 20);
    Put16(s, 0);
    Put16(s, 0);
    Put16(s, 0);
    Put16(s, (1 << 5) | 1);  // 1980-01-01: a fixed date, so equal inputs give equal files
    Put32(s, crc);
    Put32(s, static_cast<std::uint32_t>(size));
    Put32(s, static_cast<std::uint32_t>(size));
    Put16(s, static_cast<std::uint32_t>(name.size()));
    Put16(s, 0);
  }
};

}  // namespace

std::string NpyFloat64(const std::vector<double>& values) {
  return NpyHeader("<f8", {static_cast<std::int64_t>(values.size())}) + Raw(values);
}

std::string NpyInt64(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape) {
  return NpyHeader("<i8", shape) + Raw(values);
}

std::string NpyUnicode(const std::vector<std::string>& values) {
  // numpy's '<U' is UTF-32: the names are ASCII (state, input and output names), one code
  // unit per byte.
  std::size_t width = 1;
  for (const std::string& v : values) width = std::max(width, v.size());
  std::string out =
      NpyHeader(fmt::format("<U{}", width), {static_cast<std::int64_t>(values.size())});
  for (const std::string& v : values) {
    for (std::size_t k = 0; k < width; ++k) {
      Put32(out, k < v.size() ? static_cast<unsigned char>(v[k]) : 0u);
    }
  }
  return out;
}

void WriteStateSpaceNpz(std::ostream& os, const StateSpace& ss) {
  ZipWriter zip;
  const std::pair<const char*, const SparseTriplets*> matrices[] = {
      {"A", &ss.a}, {"B", &ss.b}, {"C", &ss.c}, {"D", &ss.d}};
  for (const auto& [name, m] : matrices) {
    const std::string prefix(name);
    const auto nnz = static_cast<std::int64_t>(m->nonzeros());
    zip.Add(prefix + "_row.npy", NpyInt64(m->row, {nnz}));
    zip.Add(prefix + "_col.npy", NpyInt64(m->col, {nnz}));
    zip.Add(prefix + "_data.npy", NpyFloat64(m->value));
    zip.Add(prefix + "_shape.npy", NpyInt64({m->rows, m->cols}, {2}));
  }
  zip.Add("states.npy", NpyUnicode(ss.states));
  zip.Add("inputs.npy", NpyUnicode(ss.inputs));
  zip.Add("outputs.npy", NpyUnicode(ss.outputs));
  zip.Add("output_vehicles.npy",
          NpyInt64(ss.output_vehicles, {static_cast<std::int64_t>(ss.output_vehicles.size())}));
  zip.Write(os);
}

}  // namespace platoon
