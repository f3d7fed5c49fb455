// The order of AM-RRT*'s parent tries after the cheapest (detail::least_pairs, detail::pairs_above)
// against sorting all (cost, index) pairs as the oracle, with many exact cost ties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <random>
#include <vector>

#include "path_planning/amrrt_parent_order.hpp"

namespace amrrt {
namespace {

using detail::CostIndex;

struct Record {
  double cost;
};

/// Costs from few distinct values when `ties`, so that equal costs are common.
std::vector<Record> random_records(std::mt19937& rng, std::size_t n, bool ties) {
  std::uniform_int_distribution<int> level(0, 5);
  std::uniform_real_distribution<double> real(0.0, 10.0);
  std::vector<Record> records(n);
  for (Record& r : records) r.cost = ties ? 0.5 * level(rng) : real(rng);
  return records;
}

/// Every pair but `skip`'s, ascending.
std::vector<CostIndex> sorted_pairs(const std::vector<Record>& records, std::size_t skip) {
  std::vector<CostIndex> pairs;
  for (std::size_t i = 0; i < records.size(); ++i)
    if (i != skip) pairs.emplace_back(records[i].cost, i);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

TEST(AmrrtParentOrder, LeastPairsAreTheSortedPrefix) {
  std::mt19937 rng(7);
  for (int round = 0; round < 3000; ++round) {
    const std::size_t n = 1 + rng() % 60, k = 1 + rng() % 20, skip = rng() % n;
    const std::vector<Record> records = random_records(rng, n, round % 2 == 0);
    const std::vector<CostIndex> oracle = sorted_pairs(records, skip);
    const CostIndex guard{-1.0, 12345};
    std::vector<CostIndex> out(k + 1, guard);
    const std::size_t size = detail::least_pairs(records.data(), n, skip, k, out.data());
    ASSERT_EQ(size, std::min(k, n - 1)) << "round " << round;
    for (std::size_t i = 0; i < size; ++i) ASSERT_EQ(out[i], oracle[i]) << "round " << round << " at " << i;
    for (std::size_t i = size; i <= k; ++i) ASSERT_EQ(out[i], guard) << "round " << round;
  }
}

TEST(AmrrtParentOrder, PairsAboveAreTheRestInIndexOrder) {
  std::mt19937 rng(11);
  for (int round = 0; round < 3000; ++round) {
    const std::size_t n = 1 + rng() % 60;
    const std::vector<Record> records = random_records(rng, n, round % 2 == 0);
    const std::size_t at = rng() % n;
    const CostIndex last{records[at].cost, at};
    std::vector<CostIndex> oracle;
    for (std::size_t i = 0; i < n; ++i)
      if (CostIndex(records[i].cost, i) > last) oracle.emplace_back(records[i].cost, i);
    std::vector<CostIndex> out(n);
    const std::size_t size = detail::pairs_above(records.data(), n, last, out.data());
    ASSERT_EQ(size, oracle.size()) << "round " << round;
    for (std::size_t i = 0; i < size; ++i) ASSERT_EQ(out[i], oracle[i]) << "round " << round << " at " << i;
  }
}

}  // namespace
}  // namespace amrrt
