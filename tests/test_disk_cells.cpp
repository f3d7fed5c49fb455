// The cells that shortcut a disk robot's collision queries, against the test's own brute-force
// distances: a "clear" (clear_of) must hold at every point of a densely sampled segment, a "blocked"
// (blocks) needs a sample within the radius of a part, and a well-clear segment must be seen as clear.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "scene/disk_cells.hpp"

namespace amrrt::detail {
namespace {

using geometry::Box2;
using geometry::ConvexPart;

// The test's own distance from p to a disk or a counter-clockwise convex polygon (0 inside).
double oracle_distance(const ConvexPart& part, const Vec2& p) {
  if (part.circle) return std::max(0.0, (p - part.circle->center).norm() - part.circle->radius);
  const std::vector<Vec2>& v = part.polygon;
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2 a = v[k], b = v[(k + 1) % v.size()], ab = b - a;
    if (ab.x() * (p - a).y() - ab.y() * (p - a).x() < 0.0) inside = false;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return inside ? 0.0 : best;
}

struct Parts {
  std::vector<ConvexPart> parts;
  std::vector<Box2> boxes;
  double clearance(const Vec2& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const ConvexPart& part : parts) d = std::min(d, oracle_distance(part, p));
    return d;
  }
  // Least clearance of samples 2 mm apart along [a, b] (both ends included).
  double segment_clearance(const Vec2& a, const Vec2& b) const {
    const int n = 1 + static_cast<int>((b - a).norm() / 2e-3);
    double d = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= n; ++i) d = std::min(d, clearance(a + (b - a) * (static_cast<double>(i) / n)));
    return d;
  }
};

// Random disks, rotated rectangles and convex pentagons in a 10 x 8 m map.
Parts random_parts(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.5, 9.5), uy(0.5, 7.5), size(0.1, 0.8), angle(0.0, 2.0 * M_PI);
  Parts out;
  for (int k = 0; k < 18; ++k) {
    ConvexPart part;
    const Vec2 c(ux(rng), uy(rng));
    if (k % 3 == 0) {
      part.circle = Circle{c, size(rng)};
    } else {
      const int n = k % 3 == 1 ? 4 : 5;
      const double r = size(rng), a0 = angle(rng), stretch = k % 3 == 1 ? 0.3 : 1.0;
      for (int i = 0; i < n; ++i) {
        const double a = a0 + 2.0 * M_PI * i / n;
        const Vec2 local(r * std::cos(a), stretch * r * std::sin(a));
        const double h = a0;  // rotate the stretched shape
        part.polygon.emplace_back(c.x() + std::cos(h) * local.x() - std::sin(h) * local.y(),
                                  c.y() + std::sin(h) * local.x() + std::cos(h) * local.y());
      }
    }
    Box2 box;
    if (part.circle) {
      box.add(c);
      box.inflate(part.circle->radius);
    } else {
      for (const Vec2& v : part.polygon) box.add(v);
    }
    out.parts.push_back(part);
    out.boxes.push_back(box);
  }
  return out;
}

DiskCells marked_cells(const Parts& p, const Bounds2& bounds, double radius) {
  DiskCells cells(bounds, radius / 4.0, radius);
  for (std::size_t k = 0; k < p.parts.size(); ++k)
    cells.mark(p.parts[k], p.boxes[k], cells.window(p.boxes[k]));
  return cells;
}

TEST(DiskCells, ClearSegmentsAndPointsKeepTheRadiusEverywhere) {
  const Bounds2 bounds{Vec2(0.0, 0.0), Vec2(10.0, 8.0)};
  const double robot = 0.2;
  for (unsigned seed = 1; seed <= 2; ++seed) {
    const Parts parts = random_parts(seed);
    const DiskCells cells = marked_cells(parts, bounds, robot);
    std::mt19937 rng(100 + seed);
    std::uniform_real_distribution<double> ux(0.0, 10.0), uy(0.0, 8.0), length(0.0, 1.5),
        angle(0.0, 2.0 * M_PI);
    int clear = 0, well_clear = 0, well_clear_seen = 0;
    for (int k = 0; k < 800; ++k) {
      const Vec2 a(ux(rng), uy(rng));
      const double l = k % 5 == 0 ? 0.0 : length(rng), h = angle(rng);
      const Vec2 b =
          (a + l * Vec2(std::cos(h), std::sin(h))).cwiseMax(Vec2(0.0, 0.0)).cwiseMin(Vec2(9.999, 7.999));
      const double d = parts.segment_clearance(a, b);
      // The robot's radius, with a planner's margin, and a radius of its own.
      for (const double radius : {robot, robot + 0.02, 0.05 + 0.5 * (k % 7) * robot}) {
        const bool said_clear = cells.decide(a, b, false, radius) == DiskCells::Verdict::kClear;
        if (said_clear) {
          ++clear;
          ASSERT_GT(d, radius) << "seed " << seed << " segment " << k << " radius " << radius;
        }
        // Well clear: 0.15 m more than the radius (a bound cell's diagonal is 0.14 m), within the largest
        // bound (2 robot radii).
        if (d > radius + 0.15 && radius + 0.15 < 2.0 * robot) {
          ++well_clear;
          well_clear_seen += said_clear;
        }
      }
    }
    EXPECT_GT(clear, 600) << "seed " << seed;
    EXPECT_GE(well_clear_seen, 0.95 * well_clear)
        << "seed " << seed << ": " << well_clear_seen << " / " << well_clear;
  }
}

TEST(DiskCells, BlockedSegmentsComeWithinTheRadius) {
  const Bounds2 bounds{Vec2(0.0, 0.0), Vec2(10.0, 8.0)};
  const double robot = 0.2;
  const Parts parts = random_parts(7);
  const DiskCells cells = marked_cells(parts, bounds, robot);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 10.0), uy(0.0, 8.0);
  int blocked = 0;
  for (int k = 0; k < 1500; ++k) {
    const Vec2 a(ux(rng), uy(rng)), b = (a + Vec2(ux(rng) - 5.0, uy(rng) - 4.0) * 0.2)
                                            .cwiseMax(Vec2(0.0, 0.0))
                                            .cwiseMin(Vec2(9.999, 7.999));
    if (cells.decide(a, b, true, robot) != DiskCells::Verdict::kBlocked) continue;
    ++blocked;
    ASSERT_LT(parts.segment_clearance(a, b), robot) << k;
    ASSERT_NE(cells.decide(a, b, false, robot), DiskCells::Verdict::kClear) << k;
  }
  EXPECT_GT(blocked, 150);
}

TEST(DiskCells, ClearedAndRemarkedCellsEqualFreshOnes) {
  // Clearing the window of one part and marking the others over it gives the cells of a build
  // without that part: the same answers.
  const Bounds2 bounds{Vec2(0.0, 0.0), Vec2(10.0, 8.0)};
  const double robot = 0.2;
  Parts parts = random_parts(11);
  DiskCells updated = marked_cells(parts, bounds, robot);
  const DiskCells::Window w = updated.window(parts.boxes[4]);
  updated.clear(w);
  parts.parts.erase(parts.parts.begin() + 4);
  parts.boxes.erase(parts.boxes.begin() + 4);
  for (std::size_t k = 0; k < parts.parts.size(); ++k) updated.mark(parts.parts[k], parts.boxes[k], w);
  const DiskCells fresh = marked_cells(parts, bounds, robot);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0.0, 10.0), uy(0.0, 8.0);
  for (int k = 0; k < 3000; ++k) {
    const Vec2 a(ux(rng), uy(rng)), b = (a + Vec2(ux(rng) - 5.0, uy(rng) - 4.0) * 0.2)
                                            .cwiseMax(Vec2(0.0, 0.0))
                                            .cwiseMin(Vec2(9.999, 7.999));
    ASSERT_EQ(updated.decide(a, b, false, robot), fresh.decide(a, b, false, robot)) << k;
    ASSERT_EQ(updated.decide(a, b, true, robot), fresh.decide(a, b, true, robot)) << k;
  }
}

}  // namespace
}  // namespace amrrt::detail
