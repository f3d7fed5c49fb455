#pragma once
// The order in which AM-RRT*'s parent choice tries the neighbours after the cheapest: ascending
// (cost, index) pairs (private to the planner's source files).

#include <cstddef>
#include <utility>

namespace amrrt::detail {

using CostIndex = std::pair<double, std::size_t>;  // (cost through the neighbour, its index)

/// The min(k, n - 1) least (cost, index) pairs of records[0, n) other than records[skip], in
/// ascending order, into `out` (which holds k); returns their number. k >= 1, skip < n. One pass
/// that keeps the least so far sorted: once k are kept, a record enters only below the largest
/// kept, which few do (about k ln(n / k) of n in random order), so it is cheaper than writing all
/// n pairs and selecting among them. Indices rise through the pass, so a pair ties after every
/// kept one of the same cost: only a strictly lower cost moves it ahead.
template <class Record>
std::size_t least_pairs(const Record* records, std::size_t n, std::size_t skip, std::size_t k,
                        CostIndex* out) {
  std::size_t size = 0;
  const auto insert = [&](double cost, std::size_t index) {
    std::size_t j = size < k ? size++ : k - 1;
    for (; j > 0 && cost < out[j - 1].first; --j) out[j] = out[j - 1];
    out[j] = {cost, index};
  };
  const auto scan = [&](std::size_t begin, std::size_t end) {
    std::size_t i = begin;
    for (; i < end && size < k; ++i) insert(records[i].cost, i);
    if (i == end) return;
    // The largest kept in a register (the stores into `out` may alias the records' costs).
    for (double limit = out[k - 1].first; i < end; ++i)
      if (const double cost = records[i].cost; cost < limit) insert(cost, i), limit = out[k - 1].first;
  };
  scan(0, skip);
  scan(skip + 1, n);
  return size;
}

/// The pairs of records[0, n) above `last` (cost, then index), in index order, into `out` (which
/// holds n); returns their number. Branch-free: each pair is written, and kept when above.
template <class Record>
std::size_t pairs_above(const Record* records, std::size_t n, CostIndex last, CostIndex* out) {
  CostIndex* next = out;
  for (std::size_t i = 0; i < n; ++i) {
    const double cost = records[i].cost;
    *next = {cost, i};
    next += (cost > last.first) | ((cost == last.first) & (i > last.second));
  }
  return static_cast<std::size_t>(next - out);
}

}  // namespace amrrt::detail
