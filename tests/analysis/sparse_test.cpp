// The sparse matrix: compact values and the transpose the column-wise Gauss–Seidel runs on.
#include "tasknet/analysis/sparse.hpp"

#include <gtest/gtest.h>

#include <random>
#include <tuple>
#include <vector>

namespace tasknet::analysis {
namespace {

using Entry = std::tuple<std::uint32_t, std::uint32_t, double>;  // row, column, value

// A random n×n matrix with about `per_row` entries a row (self-loops included) whose values are
// drawn from `distinct` different numbers.
std::vector<Entry> random_entries(std::uint32_t n, int per_row, std::uint32_t distinct,
                                  unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> col(0, n - 1), value(0, distinct - 1);
  std::vector<Entry> entries;
  for (std::uint32_t i = 0; i < n; ++i)
    for (int k = 0; k < per_row; ++k)
      entries.emplace_back(i, k == 0 && i % 7 == 0 ? i : col(rng), 0.5 + value(rng));
  return entries;
}

SparseRows build(std::uint32_t n, const std::vector<Entry>& entries) {
  SparseRows::Builder b(n);
  for (const auto& [i, j, v] : entries) b.count(i, v);
  b.start_fill();
  for (const auto& [i, j, v] : entries) b.fill(i, j, v);
  return b.finish();
}

std::vector<Entry> entries_of(const SparseRows& m) {
  std::vector<Entry> out;
  for (std::uint32_t i = 0; i < m.rows(); ++i)
    for (std::uint64_t e = m.row_begin(i); e < m.row_end(i); ++e)
      out.emplace_back(i, m.col(e), m.value(e));
  return out;
}

std::vector<Entry> swapped_and_sorted(std::vector<Entry> entries) {
  for (auto& [i, j, v] : entries) std::swap(i, j);
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(std::get<0>(a), std::get<1>(a)) < std::tie(std::get<0>(b), std::get<1>(b));
  });
  return entries;
}

struct ModeCase {
  std::uint32_t distinct;
  ValueMode mode;
};

class Transpose : public ::testing::TestWithParam<ModeCase> {};

TEST_P(Transpose, ListsEveryColumnInRowOrderWithItsValues) {
  const std::uint32_t n = 3000;
  const auto entries = random_entries(n, 25, GetParam().distinct, 7);
  const SparseRows m = build(n, entries);
  ASSERT_EQ(m.mode(), GetParam().mode);
  const auto expected = swapped_and_sorted(entries);
  const SparseRows copy = SparseRows::transpose(m);
  EXPECT_EQ(entries_of(copy), expected);
  EXPECT_EQ(entries_of(m), entries);  // a copy leaves its source alone
  for (auto order : {SparseRows::ReadOrder::kIncreasing, SparseRows::ReadOrder::kDecreasing}) {
    SparseRows source = build(n, entries);
    ASSERT_TRUE(source.sole_owner());
    SparseRows consumed = SparseRows::transpose(std::move(source), order);
    EXPECT_EQ(entries_of(consumed), expected);
    EXPECT_EQ(consumed.mode(), GetParam().mode);
    EXPECT_EQ(source.rows(), 0u);  // NOLINT(bugprone-use-after-move): consuming empties it
    // Turned back, each row holds its entries in column order.
    const SparseRows again = SparseRows::transpose(std::move(consumed), order);
    EXPECT_EQ(entries_of(again), swapped_and_sorted(expected));
  }
}

// 1 value: nothing stored; 200: 8-bit codes; 3000: 16-bit codes; a million (over 65,536 of them
// among the 75,000 entries): doubles.
INSTANTIATE_TEST_SUITE_P(
    ValueModes, Transpose,
    ::testing::Values(ModeCase{1, ValueMode::kConstant}, ModeCase{200, ValueMode::kCode8},
                      ModeCase{3000, ValueMode::kCode16}, ModeCase{1000000, ValueMode::kRaw}),
    [](const auto& info) { return "Distinct" + std::to_string(info.param.distinct); });

TEST(Transpose, SharedArraysAreCopiedNotConsumed) {
  const std::uint32_t n = 500;
  const auto entries = random_entries(n, 4, 1, 3);
  SparseRows owner = build(n, entries);
  SparseRows::ValueBuilder values;
  values.count(0.5);
  values.start_fill(owner.entries());
  const SparseRows& view = owner;
  // A second matrix over the same arrays: neither is then the sole owner.
  auto starts = std::make_shared<RowStarts>();
  auto cols = std::make_shared<Columns>();
  for (std::uint32_t i = 0; i <= n; ++i) starts->push_back(view.row_starts()[i]);
  for (std::uint64_t e = 0; e < view.entries(); ++e) cols->push_back(view.cols()[e]);
  SparseRows shared = SparseRows::over(starts, cols, n, values);
  EXPECT_FALSE(shared.sole_owner());
  const SparseRows t = SparseRows::transpose(std::move(shared), SparseRows::ReadOrder::kIncreasing);
  EXPECT_EQ(entries_of(t), swapped_and_sorted(entries));
  EXPECT_EQ(shared.rows(), n);  // NOLINT(bugprone-use-after-move): not consumed, still whole
  EXPECT_EQ(entries_of(shared), entries);
}

}  // namespace
}  // namespace tasknet::analysis
