#include "tasknet/analysis/sparse.hpp"

#include <cassert>

namespace tasknet::analysis {

std::size_t SparseRows::memory_bytes() const {
  return row_start_.size() * sizeof(std::uint64_t) + cols_.bytes() + code8_.bytes() +
         code16_.bytes() + raw_.bytes() + dictionary_.size() * sizeof(double);
}

SparseRows::Builder::Builder(std::size_t rows) { out_.row_start_.assign(rows + 1, 0); }

void SparseRows::Builder::count(std::size_t row, double value) {
  ++out_.row_start_[row + 1];
  if (raw_) return;
  if (codes_.size() <= 65536 && !codes_.count(value)) {
    if (codes_.size() == 65536) {
      raw_ = true;
      return;
    }
    const auto code = static_cast<std::uint16_t>(codes_.size());
    codes_.emplace(value, code);
    out_.dictionary_.push_back(value);
  }
}

void SparseRows::Builder::start_fill() {
  for (std::size_t r = 1; r < out_.row_start_.size(); ++r) out_.row_start_[r] += out_.row_start_[r - 1];
  const std::uint64_t nnz = out_.row_start_.back();
  cursor_.assign(out_.row_start_.begin(), out_.row_start_.end() - 1);
  out_.cols_.resize(nnz);
  if (raw_) {
    out_.mode_ = ValueMode::kRaw;
    out_.dictionary_.clear();
    codes_.clear();
    out_.raw_.resize(nnz);
  } else if (out_.dictionary_.size() <= 1) {
    out_.mode_ = ValueMode::kConstant;
  } else if (out_.dictionary_.size() <= 256) {
    out_.mode_ = ValueMode::kCode8;
    out_.code8_.resize(nnz);
  } else {
    out_.mode_ = ValueMode::kCode16;
    out_.code16_.resize(nnz);
  }
}

void SparseRows::Builder::fill(std::size_t row, std::uint32_t col, double value) {
  const std::uint64_t e = cursor_[row]++;
  assert(e < out_.row_start_[row + 1]);
  out_.cols_[e] = col;
  switch (out_.mode_) {
    case ValueMode::kConstant: assert(value == out_.dictionary_[0]); break;
    case ValueMode::kCode8: out_.code8_[e] = static_cast<std::uint8_t>(codes_.at(value)); break;
    case ValueMode::kCode16: out_.code16_[e] = codes_.at(value); break;
    case ValueMode::kRaw: out_.raw_[e] = value; break;
  }
}

SparseRows SparseRows::Builder::finish() {
  for (std::size_t r = 0; r + 1 < out_.row_start_.size(); ++r) {
    assert(cursor_.empty() || cursor_[r] == out_.row_start_[r + 1]);
  }
  return std::move(out_);
}

SparseRows SparseRows::restricted(const std::vector<std::uint32_t>& keep) const {
  std::unordered_map<std::uint32_t, std::uint32_t> position;
  position.reserve(keep.size() * 2);
  for (std::uint32_t i = 0; i < keep.size(); ++i) position.emplace(keep[i], i);
  Builder b(keep.size());
  with_values([&](auto values) {
    for (std::uint32_t i = 0; i < keep.size(); ++i)
      for (std::uint64_t e = row_begin(keep[i]); e < row_end(keep[i]); ++e)
        if (position.count(cols_[e])) b.count(i, values(e));
    b.start_fill();
    for (std::uint32_t i = 0; i < keep.size(); ++i)
      for (std::uint64_t e = row_begin(keep[i]); e < row_end(keep[i]); ++e)
        if (auto it = position.find(cols_[e]); it != position.end()) b.fill(i, it->second, values(e));
  });
  return b.finish();
}

}  // namespace tasknet::analysis
