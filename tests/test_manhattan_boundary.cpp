// The traced boundary of the free space among rectangles, checked cell by cell against the grid it
// came from: the winding number of the rings at every cell centre says free or occupied.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "path_planning/manhattan_boundary.hpp"

namespace amrrt::detail {
namespace {

constexpr int kCell = 10;  // units per cell

struct Grid {
  int width, height;
  std::vector<char> occupied;
  bool at(int x, int y) const { return occupied[static_cast<std::size_t>(y) * width + x] != 0; }
};

/// Random cells (seed), about `fill` of them occupied, with solid blocks so that runs and corners of
/// every kind (diagonal contacts included) occur.
Grid random_grid(int width, int height, double fill, unsigned seed) {
  Grid g{width, height, std::vector<char>(static_cast<std::size_t>(width) * height, 0)};
  std::mt19937 rng(seed);
  std::bernoulli_distribution occupied(fill);
  for (char& c : g.occupied) c = occupied(rng);
  for (int y = height / 4; y < height / 2; ++y)
    for (int x = width / 4; x < width / 2; ++x) g.occupied[static_cast<std::size_t>(y) * width + x] = 1;
  return g;
}

/// One rectangle per occupied cell, plus overlapping 2 x 1 and 1 x 2 rectangles where both cells are
/// occupied: the union is exactly the occupied cells.
std::vector<IntRect> cell_rects(const Grid& g) {
  std::vector<IntRect> rects;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (!g.at(x, y)) continue;
      rects.push_back({x * kCell, y * kCell, (x + 1) * kCell, (y + 1) * kCell});
      if (x + 1 < g.width && g.at(x + 1, y) && (x + y) % 3 == 0)
        rects.push_back({x * kCell, y * kCell, (x + 2) * kCell, (y + 1) * kCell});
      if (y + 1 < g.height && g.at(x, y + 1) && (x + y) % 5 == 0)
        rects.push_back({x * kCell, y * kCell, (x + 1) * kCell, (y + 2) * kCell});
    }
  return rects;
}

/// Winding number of the rings around p (p on no edge).
int winding(const std::vector<IntRing>& rings, double px, double py) {
  int w = 0;
  for (const IntRing& ring : rings)
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
      const auto& a = ring[i];
      const auto& b = ring[(i + 1) % n];
      if (a[0] != b[0]) continue;  // only vertical edges cross a horizontal ray
      if (a[0] <= px) continue;    // the ray goes towards +x
      const double y0 = std::min(a[1], b[1]), y1 = std::max(a[1], b[1]);
      if (py > y0 && py < y1) w += b[1] > a[1] ? 1 : -1;
    }
  return w;
}

void expect_rings_well_formed(const std::vector<IntRing>& rings) {
  struct Edge {
    std::array<int, 2> a, b;
  };
  std::vector<Edge> edges;
  for (const IntRing& ring : rings) {
    ASSERT_GE(ring.size(), 4u);
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
      const auto& a = ring[i];
      const auto& b = ring[(i + 1) % n];
      const auto& c = ring[(i + 2) % n];
      EXPECT_TRUE((a[0] == b[0]) != (a[1] == b[1])) << "edge not axis-parallel or empty";
      EXPECT_TRUE((a[0] == b[0]) != (b[0] == c[0])) << "corner between collinear edges";
      edges.push_back({a, b});
    }
  }
  // Edges meet only at their end points: a vertical and a horizontal edge never cross inside both,
  // and two collinear edges never overlap.
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j) {
      const Edge& e = edges[i];
      const Edge& f = edges[j];
      const bool ev = e.a[0] == e.b[0], fv = f.a[0] == f.b[0];
      const auto inside = [](int v, int p, int q) { return v > std::min(p, q) && v < std::max(p, q); };
      const auto within = [](int v, int p, int q) { return v >= std::min(p, q) && v <= std::max(p, q); };
      if (ev != fv) {
        const Edge& v = ev ? e : f;
        const Edge& h = ev ? f : e;
        const bool touch = within(v.a[0], h.a[0], h.b[0]) && within(h.a[1], v.a[1], v.b[1]);
        const bool cross = inside(v.a[0], h.a[0], h.b[0]) || inside(h.a[1], v.a[1], v.b[1]);
        EXPECT_FALSE(touch && cross) << "edges cross";
      } else if (ev && e.a[0] == f.a[0]) {
        EXPECT_FALSE(std::max(std::min(e.a[1], e.b[1]), std::min(f.a[1], f.b[1])) <
                     std::min(std::max(e.a[1], e.b[1]), std::max(f.a[1], f.b[1])))
            << "vertical edges overlap";
      } else if (!ev && e.a[1] == f.a[1]) {
        EXPECT_FALSE(std::max(std::min(e.a[0], e.b[0]), std::min(f.a[0], f.b[0])) <
                     std::min(std::max(e.a[0], e.b[0]), std::max(f.a[0], f.b[0])))
            << "horizontal edges overlap";
      }
    }
}

TEST(ManhattanBoundary, RingsMatchTheGridCellByCell) {
  for (unsigned seed : {1u, 2u, 3u})
    for (bool walls : {true, false}) {
      const Grid g = random_grid(41, 29, 0.45, seed);
      const IntRect frame{0, 0, g.width * kCell, g.height * kCell};
      const ManhattanBoundary b = manhattan_free_boundary(
          cell_rects(g), frame, walls, [] { return false; }, 1u << 20);
      ASSERT_EQ(b.outcome, ManhattanBoundary::Outcome::Done);
      // Walls: the free space is inside the anticlockwise bounds (1), obstacles wound back to 0.
      // Without: free space outside everything (0), obstacles wound clockwise (-1).
      for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
          const int expected = (g.at(x, y) ? 0 : 1) - (walls ? 0 : 1);
          EXPECT_EQ(winding(b.rings, (x + 0.5) * kCell, (y + 0.5) * kCell), expected)
              << "seed " << seed << " walls " << walls << " cell " << x << "," << y;
        }
      // Just outside the frame: an obstacle with walls (0), free space without (0).
      EXPECT_EQ(winding(b.rings, -0.5 * kCell, 0.5 * kCell), 0);
      expect_rings_well_formed(b.rings);
    }
}

TEST(ManhattanBoundary, DiagonalContactKeepsTwoRings) {
  // Two cells touching at a corner, away from the walls: the free space around them is one region, and
  // its ring passes the shared corner twice (a figure eight), never crossing itself there.
  const std::vector<IntRect> rects = {{0, 0, 10, 10}, {10, 10, 20, 20}};
  const ManhattanBoundary b = manhattan_free_boundary(
      rects, {0, 0, 20, 20}, false, [] { return false; }, 100);
  ASSERT_EQ(b.outcome, ManhattanBoundary::Outcome::Done);
  ASSERT_EQ(b.rings.size(), 1u);
  EXPECT_EQ(b.rings[0].size(), 8u);
  EXPECT_EQ(std::count(b.rings[0].begin(), b.rings[0].end(), std::array<int, 2>{10, 10}), 2);
  // With walls the free space is the two other cells, which meet only at that corner: a ring each.
  const ManhattanBoundary w = manhattan_free_boundary(
      rects, {0, 0, 20, 20}, true, [] { return false; }, 100);
  ASSERT_EQ(w.rings.size(), 2u);
  for (const IntRing& ring : w.rings) EXPECT_EQ(ring.size(), 4u);
}

TEST(ManhattanBoundary, StopsAndRefusesTooLargeGrids) {
  const Grid g = random_grid(200, 200, 0.3, 4);
  const std::vector<IntRect> rects = cell_rects(g);
  const IntRect frame{0, 0, g.width * kCell, g.height * kCell};
  int polls = 0;
  const ManhattanBoundary stopped = manhattan_free_boundary(
      rects, frame, true, [&] { return ++polls >= 2; }, 1u << 20);
  EXPECT_EQ(stopped.outcome, ManhattanBoundary::Outcome::Stopped);
  EXPECT_TRUE(stopped.rings.empty());
  EXPECT_EQ(polls, 2);
  const ManhattanBoundary large = manhattan_free_boundary(
      rects, frame, true, [] { return false; }, 200 * 199);
  EXPECT_EQ(large.outcome, ManhattanBoundary::Outcome::TooLarge);
  EXPECT_TRUE(large.rings.empty());
  // Overlapping rectangles that would be filled over and over: refused, not filled.
  std::vector<IntRect> piles = rects;
  piles.insert(piles.end(), 100, frame);
  EXPECT_EQ(manhattan_free_boundary(
                piles, frame, true, [] { return false; }, 1u << 16)
                .outcome,
            ManhattanBoundary::Outcome::TooLarge);
}

}  // namespace
}  // namespace amrrt::detail
