#include "tasknet/analysis/sparse.hpp"

#include <cassert>

namespace tasknet::analysis {

std::size_t SparseRows::memory_bytes() const {
  std::size_t bytes = code8_.bytes() + code16_.bytes() + raw_.bytes() + dictionary_.size() * sizeof(double);
  if (owned_rows_ && owned_rows_.use_count() == 1) bytes += owned_rows_->bytes();
  if (owned_cols_ && owned_cols_.use_count() == 1) bytes += owned_cols_->bytes();
  return bytes;
}

void SparseRows::ValueBuilder::count(double value) {
  if (raw_ || codes_.count(value)) return;
  if (codes_.size() == 65536) {
    raw_ = true;
    return;
  }
  codes_.emplace(value, static_cast<std::uint16_t>(codes_.size()));
  dictionary_.push_back(value);
}

void SparseRows::ValueBuilder::start_fill(std::uint64_t entries) {
  if (raw_) {
    mode_ = ValueMode::kRaw;
    dictionary_.clear();
    codes_.clear();
    raw_values_.resize(entries);
  } else if (dictionary_.size() <= 1) {
    mode_ = ValueMode::kConstant;
  } else if (dictionary_.size() <= 256) {
    mode_ = ValueMode::kCode8;
    code8_.resize(entries);
  } else {
    mode_ = ValueMode::kCode16;
    code16_.resize(entries);
  }
}

void SparseRows::ValueBuilder::fill(std::uint64_t e, double value) {
  switch (mode_) {
    case ValueMode::kConstant: assert(dictionary_.empty() || value == dictionary_[0]); break;
    case ValueMode::kCode8: code8_[e] = static_cast<std::uint8_t>(codes_.at(value)); break;
    case ValueMode::kCode16: code16_[e] = codes_.at(value); break;
    case ValueMode::kRaw: raw_values_[e] = value; break;
  }
}

void SparseRows::ValueBuilder::finish(SparseRows& m) {
  m.mode_ = mode_;
  m.dictionary_ = std::move(dictionary_);
  m.code8_ = std::move(code8_);
  m.code16_ = std::move(code16_);
  m.raw_ = std::move(raw_values_);
}

SparseRows::Builder::Builder(std::size_t rows)
    : rows_(rows), row_start_(std::make_shared<RowStarts>()), cols_(std::make_shared<Columns>()) {
  row_start_->resize(rows + 1, 0);
}

void SparseRows::Builder::count(std::size_t row, double value) {
  ++(*row_start_)[row + 1];
  values_.count(value);
}

void SparseRows::Builder::start_fill() {
  RowStarts& rs = *row_start_;
  for (std::size_t r = 1; r <= rows_; ++r) rs[r] += rs[r - 1];
  cursor_.assign(rs.begin(), rs.end() - 1);
  cols_->resize(rs[rows_]);
  values_.start_fill(rs[rows_]);
}

void SparseRows::Builder::fill(std::size_t row, std::uint32_t col, double value) {
  const std::uint64_t e = cursor_[row]++;
  assert(e < (*row_start_)[row + 1]);
  (*cols_)[e] = col;
  values_.fill(e, value);
}

SparseRows SparseRows::Builder::finish() {
  SparseRows m;
  m.rows_ = rows_;
  m.row_start_ = row_start_->data();
  m.cols_ = cols_->data();
  m.owned_rows_ = std::move(row_start_);
  m.owned_cols_ = std::move(cols_);
  values_.finish(m);
  return m;
}

SparseRows SparseRows::over(std::shared_ptr<const RowStarts> row_start, std::shared_ptr<const Columns> cols,
                            std::size_t rows, ValueBuilder& values) {
  SparseRows m;
  m.rows_ = rows;
  m.row_start_ = row_start->data();
  m.cols_ = cols->data();
  m.owned_rows_ = std::move(row_start);
  m.owned_cols_ = std::move(cols);
  values.finish(m);
  return m;
}

SparseRows SparseRows::restricted(const std::vector<std::uint32_t>& keep) const {
  std::unordered_map<std::uint32_t, std::uint32_t> position;
  position.reserve(keep.size() * 2);
  for (std::uint32_t i = 0; i < keep.size(); ++i) position.emplace(keep[i], i);
  Builder b(keep.size());
  with_values([&](auto values) {
    for (std::uint32_t i = 0; i < keep.size(); ++i)
      for (std::uint64_t e = row_begin(keep[i]); e < row_end(keep[i]); ++e)
        if (cols_[e] != keep[i] && position.count(cols_[e])) b.count(i, values(e));
    b.start_fill();
    for (std::uint32_t i = 0; i < keep.size(); ++i)
      for (std::uint64_t e = row_begin(keep[i]); e < row_end(keep[i]); ++e)
        if (cols_[e] != keep[i])
          if (auto it = position.find(cols_[e]); it != position.end()) b.fill(i, it->second, values(e));
  });
  return b.finish();
}

}  // namespace tasknet::analysis
