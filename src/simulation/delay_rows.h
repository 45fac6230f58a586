#pragma once
// The rows of the delayed platoon's right-hand side (delay_stepper.cc) as the diagonals of each
// block of the state: within a block (rows b m .. b m + m - 1) an offset index - row that a
// quarter of the block's rows read becomes a diagonal over the rows from the first to the last
// that read it (zeros between), so an evaluation runs contiguous loads the compiler vectorizes;
// the other entries (the leader's, the ends of the platoon) stay a short list.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace platoon::delay_detail {

// An entry of the assembled rows: the coefficient of the source at index.
struct SourceEntry {
  std::int64_t index = 0;
  double value = 0.0;
};

// A diagonal of the assembled rows: rows first..last read source[row + offset] with
// value[row - first] (0 where a row in between does not).
struct Diagonal {
  std::int64_t offset = 0;
  std::size_t first = 0, last = 0;
  std::vector<double> value;
  bool in_state = false;  // reads the state (sources below state_size), Apply
};

// The diagonals of one block of the state, and the rows [common_first, common_end) that every
// one of them spans: there they run four at a time (one pass over the output per four), those
// whose value is one number over these rows (`uniform`, the identical vehicles of a uniform
// platoon) first, with that number in place of a stream of values.
struct DiagonalBlock {
  std::vector<Diagonal> diagonals;
  std::size_t common_first = 0, common_end = 0;
  std::vector<std::size_t> uniform, varying;  // indices into diagonals
};

// An entry of a row that no diagonal holds; `vehicle`: the row's index within its block.
struct RestEntry {
  std::size_t row = 0, vehicle = 0;
  SourceEntry entry;
};

class DelayRows {
 public:
  // The most diagonals one block keeps (Build puts the others with the rest).
  static constexpr std::size_t kMaxDiagonals = 64;
  // From the rows in compressed form (row r: entries[row_start[r] .. row_start[r + 1])), blocks
  // of block_rows rows; sources at or past diagonal_end (the leader's) are never diagonals.
  // Each row sums its diagonals in increasing offset (RunBlock), then its listed entries.
  // The sources below state_size are the state, which Apply may read from its own array.
  void Build(const std::vector<std::size_t>& row_start, const std::vector<SourceEntry>& entries,
             std::size_t block_rows, std::int64_t diagonal_end, std::int64_t state_size) {
    blocks_.clear();
    rest_.clear();
    state_size_ = state_size;
    split_ = true;
    rows_ = row_start.size() - 1;
    const std::size_t m = block_rows;
    block_rows_ = m;
    for (std::size_t first = 0; first < rows_; first += m) {
      const std::size_t end = std::min(rows_, first + m);
      std::vector<std::pair<std::int64_t, std::size_t>> offsets;  // offset, rows reading it
      for (std::size_t r = first; r < end; ++r) {
        for (std::size_t k = row_start[r]; k < row_start[r + 1]; ++k) {
          if (entries[k].index >= diagonal_end) continue;
          const std::int64_t o = entries[k].index - static_cast<std::int64_t>(r);
          auto it = std::find_if(offsets.begin(), offsets.end(),
                                 [o](const auto& x) { return x.first == o; });
          if (it == offsets.end()) {
            offsets.push_back({o, 1});
          } else {
            ++it->second;
          }
        }
      }
      std::sort(offsets.begin(), offsets.end());
      DiagonalBlock block;
      block.common_first = first;
      block.common_end = end;
      std::vector<std::int64_t> chosen;
      for (const auto& [o, rows] : offsets) {
        if (4 * rows >= end - first && chosen.size() < kMaxDiagonals) chosen.push_back(o);
      }
      for (const std::int64_t o : chosen) {
        Diagonal diagonal;
        diagonal.offset = o;
        diagonal.first = end;
        diagonal.last = first;
        for (std::size_t r = first; r < end; ++r) {
          for (std::size_t k = row_start[r]; k < row_start[r + 1]; ++k) {
            if (entries[k].index < diagonal_end &&
                entries[k].index - static_cast<std::int64_t>(r) == o) {
              diagonal.first = std::min(diagonal.first, r);
              diagonal.last = std::max(diagonal.last, r);
            }
          }
        }
        diagonal.value.assign(diagonal.last - diagonal.first + 1, 0.0);
        for (std::size_t r = diagonal.first; r <= diagonal.last; ++r) {
          for (std::size_t k = row_start[r]; k < row_start[r + 1]; ++k) {
            if (entries[k].index < diagonal_end &&
                entries[k].index - static_cast<std::int64_t>(r) == o) {
              diagonal.value[r - diagonal.first] += entries[k].value;
            }
          }
        }
        const std::int64_t low = static_cast<std::int64_t>(diagonal.first) + o;
        const std::int64_t high = static_cast<std::int64_t>(diagonal.last) + o;
        diagonal.in_state = high < state_size;
        if (low < state_size && high >= state_size) split_ = false;
        block.common_first = std::max(block.common_first, diagonal.first);
        block.common_end = std::min(block.common_end, diagonal.last + 1);
        block.diagonals.push_back(std::move(diagonal));
      }
      if (block.common_end < block.common_first) block.common_end = block.common_first;
      for (std::size_t j = 0; j < block.diagonals.size(); ++j) {
        const Diagonal& g = block.diagonals[j];
        const auto lo = g.value.begin() + static_cast<std::ptrdiff_t>(block.common_first - g.first);
        const auto hi = g.value.begin() + static_cast<std::ptrdiff_t>(block.common_end - g.first);
        const bool one = std::all_of(lo, hi, [&](double v) { return v == *lo; });
        (one ? block.uniform : block.varying).push_back(j);
      }
      blocks_.push_back(std::move(block));
      for (std::size_t r = first; r < end; ++r) {
        for (std::size_t k = row_start[r]; k < row_start[r + 1]; ++k) {
          const SourceEntry& e = entries[k];
          const bool on_diagonal =
              e.index < diagonal_end && std::binary_search(chosen.begin(), chosen.end(),
                                                           e.index - static_cast<std::int64_t>(r));
          if (!on_diagonal) rest_.push_back({r, r - first, e});
        }
      }
    }
  }

  // True when no diagonal reads both the state and the sources past it: Apply may then take
  // the state from its own array.
  bool split() const { return split_; }

  // out[r] = sum over row r's entries of value * source[index], for the rows of the first
  // `vehicles` rows of every block (the active window, delay_stepper.cc); the other rows of out
  // are left as they are. source[index] is state[index] below state_size (split() must hold
  // unless state is src) and src[index] past it. Each row's sum runs in the same order whatever
  // `vehicles` is.
  void Apply(const double* state, const double* src, double* __restrict out,
             std::size_t vehicles) const {
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
      const std::size_t first = k * block_rows_;
      RunBlock(blocks_[k], state, src, out, first, first + std::min(vehicles, block_rows_));
    }
    for (const RestEntry& e : rest_) {
      if (e.vehicle >= vehicles) continue;
      const double x = e.entry.index < state_size_ ? state[e.entry.index] : src[e.entry.index];
      out[e.row] += e.entry.value * x;
    }
  }

 private:
  // o[r] (= 0 +, or +=) sum_j v_j x_j[r] over K diagonals, v_j one number (kUniform) or a
  // stream; the first pass over a row assigns (0 + the sum: what a zeroed row plus it gives).
  template <int K, bool kUniform, bool kAssign>
  static void Pass(double* __restrict o, std::size_t count, const double* const* v,
                   const double* const* x) {
    const double* __restrict x0 = x[0];
    const double* __restrict x1 = x[K > 1 ? 1 : 0];
    const double* __restrict x2 = x[K > 2 ? 2 : 0];
    const double* __restrict x3 = x[K > 3 ? 3 : 0];
    const double* __restrict v0 = v[0];
    const double* __restrict v1 = v[K > 1 ? 1 : 0];
    const double* __restrict v2 = v[K > 2 ? 2 : 0];
    const double* __restrict v3 = v[K > 3 ? 3 : 0];
    const double s0 = *v0, s1 = *v1, s2 = *v2, s3 = *v3;
    for (std::size_t r = 0; r < count; ++r) {
      double sum = (kUniform ? s0 : v0[r]) * x0[r];
      if constexpr (K > 1) sum += (kUniform ? s1 : v1[r]) * x1[r];
      if constexpr (K > 2) sum += (kUniform ? s2 : v2[r]) * x2[r];
      if constexpr (K > 3) sum += (kUniform ? s3 : v3[r]) * x3[r];
      o[r] = kAssign ? 0.0 + sum : o[r] + sum;
    }
  }

  template <bool kUniform>
  static void Passes(double* __restrict o, std::size_t count, const double* const* v,
                     const double* const* x, std::size_t n, bool& assign) {
    for (std::size_t j = 0; j < n; j += 4) {
      const std::size_t k = std::min<std::size_t>(4, n - j);
      const bool a = assign;
      assign = false;
      if (k == 4) {
        a ? Pass<4, kUniform, true>(o, count, v + j, x + j)
          : Pass<4, kUniform, false>(o, count, v + j, x + j);
      } else if (k == 3) {
        a ? Pass<3, kUniform, true>(o, count, v + j, x + j)
          : Pass<3, kUniform, false>(o, count, v + j, x + j);
      } else if (k == 2) {
        a ? Pass<2, kUniform, true>(o, count, v + j, x + j)
          : Pass<2, kUniform, false>(o, count, v + j, x + j);
      } else {
        a ? Pass<1, kUniform, true>(o, count, v + j, x + j)
          : Pass<1, kUniform, false>(o, count, v + j, x + j);
      }
    }
  }

  // The rows [begin, end) of block b (end: the window's end in this block).
  static void RunBlock(const DiagonalBlock& b, const double* state, const double* src,
                       double* __restrict out, std::size_t begin, std::size_t end) {
    const std::size_t lo = std::max(begin, std::min(b.common_first, end));
    const std::size_t hi = std::max(lo, std::min(b.common_end, end));
    const bool any = !b.diagonals.empty();
    // The common rows are assigned by the first pass; the others start from zero.
    std::fill(out + begin, out + (any ? lo : end), 0.0);
    if (any) std::fill(out + hi, out + end, 0.0);
    for (const Diagonal& g : b.diagonals) {
      const std::size_t last = std::min(g.last + 1, end);
      for (std::size_t r = g.first; r < last; ++r) {
        if (r >= lo && r < hi) {
          r = hi - 1;
          continue;
        }
        const double* from = g.in_state ? state : src;
        out[r] += g.value[r - g.first] * from[static_cast<std::int64_t>(r) + g.offset];
      }
    }
    const std::size_t count = hi - lo;
    if (count == 0 || !any) return;
    // Pointers at row lo: the uniform diagonals, then the varying ones.
    const std::size_t n = b.diagonals.size();
    const double* v[kMaxDiagonals];
    const double* x[kMaxDiagonals];
    std::size_t j = 0;
    for (const auto* list : {&b.uniform, &b.varying}) {
      for (const std::size_t d : *list) {
        const Diagonal& g = b.diagonals[d];
        v[j] = g.value.data() + (lo - g.first);
        x[j] = (g.in_state ? state : src) + static_cast<std::int64_t>(lo) + g.offset;
        ++j;
      }
    }
    bool assign = true;
    double* __restrict o = out + lo;
    Passes<true>(o, count, v, x, b.uniform.size(), assign);
    const std::size_t u = b.uniform.size();
    Passes<false>(o, count, v + u, x + u, n - u, assign);
  }
  std::size_t rows_ = 0, block_rows_ = 1;
  std::int64_t state_size_ = 0;
  bool split_ = true;
  std::vector<DiagonalBlock> blocks_;
  std::vector<RestEntry> rest_;
};

}  // namespace platoon::delay_detail
