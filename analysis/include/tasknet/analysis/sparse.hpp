#pragma once
// Compressed sparse rows with compact values. Generators of nets have few distinct rates, so
// values are stored as 8- or 16-bit codes into a dictionary (or not at all when every entry has
// the same value); arbitrary values fall back to doubles.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "tasknet/analysis/detail/mapped_array.hpp"

namespace tasknet::analysis {

enum class ValueMode : std::uint8_t { kConstant, kCode8, kCode16, kRaw };

struct ConstantValues {
  double value;
  double operator()(std::uint64_t) const { return value; }
};
struct Code8Values {
  const double* dictionary;
  const std::uint8_t* codes;
  double operator()(std::uint64_t e) const { return dictionary[codes[e]]; }
};
struct Code16Values {
  const double* dictionary;
  const std::uint16_t* codes;
  double operator()(std::uint64_t e) const { return dictionary[codes[e]]; }
};
struct RawValues {
  const double* values;
  double operator()(std::uint64_t e) const { return values[e]; }
};

class SparseRows {
 public:
  std::size_t rows() const { return row_start_.empty() ? 0 : row_start_.size() - 1; }
  std::uint64_t nonzeros() const { return cols_.size(); }
  std::uint64_t row_begin(std::size_t r) const { return row_start_[r]; }
  std::uint64_t row_end(std::size_t r) const { return row_start_[r + 1]; }
  std::uint32_t col(std::uint64_t e) const { return cols_[e]; }
  const std::uint32_t* cols() const { return cols_.data(); }
  const std::vector<std::uint64_t>& row_starts() const { return row_start_; }
  double value(std::uint64_t e) const;
  ValueMode mode() const { return mode_; }
  std::size_t distinct_values() const { return mode_ == ValueMode::kRaw ? 0 : dictionary_.size(); }
  std::size_t memory_bytes() const;

  // Calls kernel(values) with a value accessor of the concrete storage type, so inner loops
  // compile to plain loads.
  template <class Kernel>
  decltype(auto) with_values(Kernel&& kernel) const {
    switch (mode_) {
      case ValueMode::kConstant: return kernel(ConstantValues{dictionary_.empty() ? 0.0 : dictionary_[0]});
      case ValueMode::kCode8: return kernel(Code8Values{dictionary_.data(), code8_.data()});
      case ValueMode::kCode16: return kernel(Code16Values{dictionary_.data(), code16_.data()});
      case ValueMode::kRaw: break;
    }
    return kernel(RawValues{raw_.data()});
  }

  class Builder;

  // A new matrix with only the rows and columns in `keep` (a sorted list of original indices),
  // renumbered to their position in `keep`.
  SparseRows restricted(const std::vector<std::uint32_t>& keep) const;

 private:
  std::vector<std::uint64_t> row_start_;
  detail::MappedArray<std::uint32_t> cols_;
  ValueMode mode_ = ValueMode::kConstant;
  std::vector<double> dictionary_;
  detail::MappedArray<std::uint8_t> code8_;
  detail::MappedArray<std::uint16_t> code16_;
  detail::MappedArray<double> raw_;
};

// Two-pass construction: declare each entry's row and value (count), then place every entry in
// the same order (fill). Entries of a row keep the order in which they were filled.
class SparseRows::Builder {
 public:
  explicit Builder(std::size_t rows);
  void count(std::size_t row, double value);
  void start_fill();
  void fill(std::size_t row, std::uint32_t col, double value);
  SparseRows finish();

 private:
  SparseRows out_;
  std::vector<std::uint64_t> cursor_;
  std::unordered_map<double, std::uint16_t> codes_;
  bool raw_ = false;
};

inline double SparseRows::value(std::uint64_t e) const {
  return with_values([e](auto values) { return values(e); });
}

}  // namespace tasknet::analysis
