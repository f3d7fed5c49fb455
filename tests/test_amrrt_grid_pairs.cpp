// The inner loops of AM-RRT*'s grid queries over cells of entry pairs (detail::RadiusScan,
// detail::NearestScan) and of the rewiring's first test (detail::cheaper_through), both their
// SSE2 and their portable loops, against plain loops over the entries as the oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "path_planning/amrrt_grid_pairs.hpp"

namespace amrrt {
namespace {

struct FakeMotion {
  int id;
};
struct Record {  // the layout RadiusScan asks of AMRRTstar::Neighbour
  double distance;
  double cost;
  FakeMotion* motion;
  double parent_cost;
};
using Pair = detail::EntryPair<FakeMotion>;
using Scan = detail::RadiusScan<FakeMotion, Record>;

struct Point {
  double x, y, cost;
  FakeMotion* motion;
};

/// The entries as a cell lays them out: pairs, an odd count leaving its last lane padding.
std::vector<Pair> as_pairs(const std::vector<Point>& points) {
  std::vector<Pair> pairs((points.size() + 1) / 2);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Pair& p = pairs[i / 2];
    p.x[i % 2] = points[i].x;
    p.y[i % 2] = points[i].y;
    p.entry[i % 2] = {points[i].motion, points[i].cost};
  }
  return pairs;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Scans `cells` (one call each) into a buffer with a guard record past its contract (one more
/// record than entries) and compares with the oracle: every point within, in order, distance the
/// square root of dx * dx + dy * dy to the bit, cost parent + distance, and the least cost.
void expect_oracle(const std::vector<std::vector<Point>>& cells, double qx, double qy, double radius,
                   bool vector_loop) {
  std::vector<std::vector<Pair>> pairs;
  std::size_t entries = 0;
  for (const auto& cell : cells) pairs.push_back(as_pairs(cell)), entries += cell.size();
  const double bound = radius * radius;
  std::vector<Record> out(entries + 2);
  const double kGuard = -12345.0;
  out[entries + 1].distance = kGuard;
  Scan scan(qx, qy, bound, out.data());
  for (const auto& cell : pairs) {
    if (vector_loop)
      scan(cell.data(), cell.data() + cell.size());
    else
      scan.portable(cell.data(), cell.data() + cell.size());
  }
  std::vector<Record> expected;
  double least = std::numeric_limits<double>::infinity();
  for (const auto& cell : cells)
    for (const Point& p : cell) {
      const double dx = qx - p.x, dy = qy - p.y;
      const double d2 = dx * dx + dy * dy;
      if (!(d2 <= bound)) continue;
      const double distance = std::sqrt(d2);
      expected.push_back({distance, p.cost + distance, p.motion, p.cost});
      least = std::min(least, p.cost + distance);
    }
  ASSERT_EQ(static_cast<std::size_t>(scan.end() - out.data()), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(out[i].motion, expected[i].motion) << i;
    EXPECT_TRUE(same_bits(out[i].distance, expected[i].distance)) << i;
    EXPECT_TRUE(same_bits(out[i].cost, expected[i].cost)) << i;
    EXPECT_TRUE(same_bits(out[i].parent_cost, expected[i].parent_cost)) << i;
  }
  EXPECT_TRUE(same_bits(scan.least(), least));
  EXPECT_EQ(out[entries + 1].distance, kGuard) << "wrote past the scratch record";
}

/// `cells` cells of 0 to `max_size` random points each (empty, odd and even cells) on
/// [-3, 3]^2 with costs in [0, 20), numbered through `motions` (which must hold them all).
std::vector<std::vector<Point>> random_cells(std::mt19937& rng, int cells, int max_size,
                                             std::vector<FakeMotion>& motions) {
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0), cost(0.0, 20.0);
  std::uniform_int_distribution<int> cell_size(0, max_size);
  std::vector<std::vector<Point>> result(static_cast<std::size_t>(cells));
  std::size_t used = 0;
  for (auto& cell : result) {
    cell.resize(static_cast<std::size_t>(cell_size(rng)));
    for (Point& p : cell) p = {coordinate(rng), coordinate(rng), cost(rng), &motions.at(used++)};
  }
  return result;
}

class RadiusScanLoops : public ::testing::TestWithParam<bool> {};

TEST_P(RadiusScanLoops, KeepsEntriesOnTheCircleAndAtTheQuery) {
  std::vector<FakeMotion> motions(5);
  // (3, 4) and (-4, 3) lie exactly 5 from the origin (squared distance 25 to the bit), (5, 0.001)
  // just outside, the origin at distance 0; a single entry is an odd cell.
  const std::vector<std::vector<Point>> cells = {
      {{3.0, 4.0, 1.0, &motions[0]}},
      {},
      {{5.0, 0.001, 0.5, &motions[1]}, {0.0, 0.0, 7.0, &motions[2]}, {-4.0, 3.0, 2.0, &motions[3]}},
      {{0.0, -5.0, 0.0, &motions[4]}}};
  expect_oracle(cells, 0.0, 0.0, 5.0, GetParam());
  expect_oracle(cells, 0.0, 0.0, 0.0, GetParam());  // only the entry at the query
}

TEST_P(RadiusScanLoops, FindsNothingInEmptyOrFarCells) {
  std::vector<FakeMotion> motions(3);
  expect_oracle({{}, {}}, 1.0, 1.0, 10.0, GetParam());
  expect_oracle(
      {{{100.0, 100.0, 1.0, &motions[0]}, {-100.0, 5.0, 1.0, &motions[1]}}, {{7.0, 7.0, 1.0, &motions[2]}}},
      1.0, 1.0, 2.0, GetParam());
}

TEST_P(RadiusScanLoops, TheLeastCostIsOfAKeptEntry) {
  // The cheapest entry lies outside: it must not count, nor must the padding lane of the odd cell.
  std::vector<FakeMotion> motions(3);
  expect_oracle({{{0.1, 0.0, 9.0, &motions[0]}, {50.0, 0.0, 0.0, &motions[1]}, {0.0, 0.2, 3.0, &motions[2]}}},
                0.0, 0.0, 1.0, GetParam());
}

/// NearestScan over `cells` from `best`, against the first entry of least squared distance
/// below it (null if none).
void expect_nearest(const std::vector<std::vector<Point>>& cells, double qx, double qy, double best,
                    bool vector_loop) {
  const FakeMotion* nearest = nullptr;
  detail::NearestScan<FakeMotion> scan(qx, qy, best);
  for (const auto& cell : cells) {
    const std::vector<Pair> pairs = as_pairs(cell);
    const double before = scan.best();  // lowered by every entry taken (a pointer could be reused)
    if (vector_loop)
      scan(pairs.data(), pairs.data() + pairs.size());
    else
      scan.portable(pairs.data(), pairs.data() + pairs.size());
    if (scan.best() < before) {
      const detail::MotionCost<FakeMotion>* in_cell = scan.nearest();
      // Checked here: the pairs are freed after this cell.
      ASSERT_LT(scan.best(), best);
      std::size_t slot = cell.size();  // of the entry found
      for (std::size_t i = 0; i < cell.size(); ++i)
        if (in_cell == &pairs[i / 2].entry[i % 2]) slot = i;
      ASSERT_LT(slot, cell.size()) << "not an entry of the cell";
      EXPECT_EQ(in_cell->motion, cell[slot].motion);
      nearest = in_cell->motion;
    }
  }
  const FakeMotion* expected = nullptr;
  double expected_key = best;
  for (const auto& cell : cells)
    for (const Point& p : cell) {
      const double dx = qx - p.x, dy = qy - p.y;
      if (const double d2 = dx * dx + dy * dy; d2 < expected_key) expected_key = d2, expected = p.motion;
    }
  EXPECT_TRUE(same_bits(scan.best(), expected_key));
  EXPECT_EQ(nearest, expected);
}

TEST_P(RadiusScanLoops, BothQueriesEqualPlainLoopsOnRandomCells) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
  std::vector<FakeMotion> motions(100);
  for (int trial = 0; trial < 300; ++trial) {
    const auto cells = random_cells(rng, 1 + trial % 9, 7, motions);
    const double qx = coordinate(rng), qy = coordinate(rng);
    expect_oracle(cells, qx, qy, 0.5 + trial % 5, GetParam());
    const double best = trial % 3 == 0 ? std::numeric_limits<double>::infinity() : 0.01 * (trial % 50);
    expect_nearest(cells, qx, qy, best, GetParam());
  }
}

TEST_P(RadiusScanLoops, NearestKeepsTheFirstOfEqualDistances) {
  // (1, 0), (0, 1) and (-1, 0) all at squared distance 1, in both lanes of a pair and across
  // cells: the first wins; the padding lane of the odd cell is never nearest.
  std::vector<FakeMotion> motions(4);
  const std::vector<std::vector<Point>> cells = {
      {{0.0, 1.0, 0.0, &motions[1]}, {1.0, 0.0, 0.0, &motions[2]}, {3.0, 3.0, 0.0, &motions[0]}},
      {{-1.0, 0.0, 0.0, &motions[3]}}};
  const std::vector<Pair> first = as_pairs(cells[0]), second = as_pairs(cells[1]);
  detail::NearestScan<FakeMotion> scan(0.0, 0.0);
  for (const auto* pairs : {&first, &second}) {
    if (GetParam())
      scan(pairs->data(), pairs->data() + pairs->size());
    else
      scan.portable(pairs->data(), pairs->data() + pairs->size());
  }
  ASSERT_NE(scan.nearest(), nullptr);
  EXPECT_EQ(scan.nearest()->motion, &motions[1]);
  EXPECT_EQ(scan.best(), 1.0);
  expect_nearest({{}, {}}, 0.0, 0.0, std::numeric_limits<double>::infinity(), GetParam());
}

TEST_P(RadiusScanLoops, CheaperThroughEqualsAPlainLoop) {
  // Record counts 0 to 9 (odd ones leave a record after the last pair), random distances and
  // parent costs against a plain loop; ties (cost + distance == parent_cost) are not cheaper.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> value(0.0, 4.0);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Record> records(static_cast<std::size_t>(trial % 10));
    const double cost = value(rng);
    for (Record& r : records) {
      r.distance = value(rng);
      r.parent_cost = trial % 4 == 0 ? cost + r.distance : 2.0 * value(rng);
    }
    std::vector<std::size_t> expected;
    for (std::size_t i = 0; i < records.size(); ++i)
      if (cost + records[i].distance < records[i].parent_cost) expected.push_back(i);
    std::vector<std::size_t> out(records.size() + 1, 99);
    const std::size_t count =
        GetParam() ? detail::cheaper_through(records.data(), records.size(), cost, out.data())
                   : detail::cheaper_through_portable(records.data(), records.size(), cost, out.data());
    ASSERT_EQ(count, expected.size()) << "trial " << trial;
    EXPECT_EQ(std::vector<std::size_t>(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(count)),
              expected);
    EXPECT_EQ(out.back(), 99u) << "wrote past the records' count";
  }
}

INSTANTIATE_TEST_SUITE_P(VectorAndPortable, RadiusScanLoops, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "Vector" : "Portable";
                         });

}  // namespace
}  // namespace amrrt
