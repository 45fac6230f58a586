#include "platoon/mpi/row_codec.h"

#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "platoon/study/metric_table.h"

namespace platoon::mpi {
namespace {

// The kind byte of a cell; kEmpty for a cell without a value.
constexpr std::uint8_t kEmpty = 0xff;

template <typename T>
void Put(std::string& out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

void PutText(std::string& out, const std::string& text) {
  Put(out, static_cast<std::uint32_t>(text.size()));
  out += text;
}

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    T value;
    std::memcpy(&value, Take(sizeof(T)).data(), sizeof(T));
    return value;
  }
  std::string GetText() { return std::string(Take(Get<std::uint32_t>())); }
  bool done() const { return pos_ == bytes_.size(); }

 private:
  std::string_view Take(std::size_t n) {
    if (n > bytes_.size() - pos_) throw std::runtime_error("malformed worker message (truncated)");
    const std::string_view part = bytes_.substr(pos_, n);
    pos_ += n;
    return part;
  }
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

std::uint8_t KindOf(const MetricCell& cell) {
  if (!cell) return kEmpty;
  if (std::holds_alternative<double>(*cell)) return static_cast<std::uint8_t>(MetricKind::kNumber);
  if (std::holds_alternative<bool>(*cell)) return static_cast<std::uint8_t>(MetricKind::kFlag);
  return static_cast<std::uint8_t>(MetricKind::kText);
}

}  // namespace

std::string EncodeReport(const WorkerReport& report) {
  std::string out;
  Put(out, static_cast<std::int32_t>(report.stream));
  Put(out, static_cast<std::uint8_t>(report.wants_work ? 1 : 0));
  Put(out, static_cast<std::uint32_t>(report.rows.size()));
  for (const PointRow& row : report.rows) {
    Put(out, row.index);
    PutText(out, row.error);
    Put(out, static_cast<std::uint32_t>(row.cells.size()));
    for (const MetricCell& cell : row.cells) {
      Put(out, KindOf(cell));
      if (cell) PutText(out, FormatCell(cell));
    }
  }
  return out;
}

WorkerReport DecodeReport(std::string_view bytes) {
  Reader in(bytes);
  WorkerReport report;
  report.stream = in.Get<std::int32_t>();
  report.wants_work = in.Get<std::uint8_t>() != 0;
  const auto rows = in.Get<std::uint32_t>();
  for (std::uint32_t r = 0; r < rows; ++r) {
    PointRow row;
    row.index = in.Get<std::int64_t>();
    row.error = in.GetText();
    const auto cells = in.Get<std::uint32_t>();
    for (std::uint32_t c = 0; c < cells; ++c) {
      const auto kind = in.Get<std::uint8_t>();
      if (kind == kEmpty) {
        row.cells.emplace_back();
      } else if (kind <= static_cast<std::uint8_t>(MetricKind::kText)) {
        const std::string text = in.GetText();
        try {
          row.cells.push_back(ParseCell(static_cast<MetricKind>(kind), text));
        } catch (const std::invalid_argument& e) {
          throw std::runtime_error(std::string("malformed worker message: ") + e.what());
        }
      } else {
        throw std::runtime_error("malformed worker message (cell kind)");
      }
    }
    report.rows.push_back(std::move(row));
  }
  if (!in.done()) throw std::runtime_error("malformed worker message (trailing bytes)");
  return report;
}

}  // namespace platoon::mpi
