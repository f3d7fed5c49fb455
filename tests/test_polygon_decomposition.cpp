// Large and repeated obstacles in CollisionWorld: its convex decomposition of non-convex polygons
// must keep the obstacle exactly (checked against a brute-force point-in-polygon oracle) and
// scale to tens of thousands of vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "amrrt/scene/collision_world.hpp"

namespace amrrt {
namespace {

constexpr double kRadius = 1e-3;  // a small disk robot: validity is nearly point-in-polygon

/// A star: `points` spikes between radii `inner` and `outer`, angles jittered, counter-clockwise.
std::vector<Vec2> star(int points, double inner, double outer, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), radius(0.6, 1.0);
  std::vector<Vec2> v;
  for (int k = 0; k < 2 * points; ++k) {
    const double angle = M_PI * (k + jitter(rng)) / points;
    const double r = k % 2 == 0 ? outer * radius(rng) : inner;
    v.push_back(r * heading_vector(angle));
  }
  return v;
}

/// A comb: `teeth` teeth of height 4 along x, each 0.3 wide with 0.2 gaps, on a 1 m spine (clockwise).
std::vector<Vec2> comb(int teeth) {
  std::vector<Vec2> v{{0.0, 0.0}};
  for (int k = 0; k < teeth; ++k) {
    const double x = 0.5 * k;
    v.insert(v.end(), {{x, 5.0}, {x + 0.3, 5.0}, {x + 0.3, 1.0}, {x + 0.5, 1.0}});
  }
  v.back() = {0.5 * teeth - 0.2, 0.0};
  return v;
}

/// Validity of the disk robot at p by brute force: outside the polygon and farther than kRadius
/// from every edge; nullopt within 1e-7 m of that threshold, where rounding may decide.
std::optional<bool> oracle(const std::vector<Vec2>& v, const Vec2& p) {
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < v.size(); ++i)
    nearest = std::min(nearest, point_segment_distance(p, v[i], v[(i + 1) % v.size()]));
  if (std::abs(nearest - kRadius) < 1e-7) return std::nullopt;
  return !polygon_contains(v, p) && nearest > kRadius;
}

/// Samples a grid over the polygon's box (and random points hugging its vertices) and compares
/// CollisionWorld's validity with the oracle. Returns the number of points compared.
int expect_same_validity(const std::vector<Vec2>& v, int per_side, uint64_t seed) {
  Vec2 lo = v.front(), hi = v.front();
  for (const Vec2& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Bounds2 bounds{lo - Vec2::Constant(1.0), hi + Vec2::Constant(1.0)};
  const CollisionWorld world(bounds, Footprint::disk(kRadius), {{Polygon{v}, "polygon"}});
  std::vector<Vec2> samples;
  for (int j = 0; j <= per_side; ++j)
    for (int i = 0; i <= per_side; ++i) samples.push_back(lo + (hi - lo).cwiseProduct(Vec2(i, j) / per_side));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(-4 * kRadius, 4 * kRadius);
  std::uniform_int_distribution<size_t> vertex(0, v.size() - 1);
  for (int k = 0; k < per_side * per_side / 4; ++k)
    samples.push_back(v[vertex(rng)] + Vec2(offset(rng), offset(rng)));
  int compared = 0, free = 0;
  for (const Vec2& p : samples) {
    const std::optional<bool> expected = oracle(v, p);
    if (!expected) continue;
    ++compared;
    free += *expected;
    EXPECT_EQ(world.is_valid({p.x(), p.y(), 0.0}), *expected) << "at " << p.transpose();
  }
  EXPECT_GT(free, compared / 10);  // both answers are exercised
  EXPECT_LT(free, compared - compared / 10);
  return compared;
}

TEST(PolygonDecomposition, StarsMatchTheOracle) {
  for (uint64_t seed = 1; seed <= 3; ++seed)
    EXPECT_GT(expect_same_validity(star(40, 1.0, 3.0, seed), 120, seed), 10000);
}

TEST(PolygonDecomposition, CombMatchesTheOracle) { EXPECT_GT(expect_same_validity(comb(60), 200, 4), 10000); }

TEST(PolygonDecomposition, ClockwiseAndCounterClockwiseAgree) {
  std::vector<Vec2> v = star(25, 0.5, 2.0, 9);
  std::reverse(v.begin(), v.end());
  EXPECT_GT(expect_same_validity(v, 100, 9), 5000);
}

TEST(PolygonDecomposition, TwentyThousandVertexPolygonBuildsFastAndStaysExact) {
  const std::vector<Vec2> v = star(10000, 20.0, 60.0, 5);
  ASSERT_EQ(v.size(), 20000u);
  // Its build time is measured by amrrt_bench_scaling (docs/scaling.md), not asserted here.
  const CollisionWorld world(Bounds2{Vec2(-70, -70), Vec2(70, 70)}, Footprint::disk(kRadius),
                             {{Polygon{v}, "star"}});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coord(-62.0, 62.0);
  int compared = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p(coord(rng), coord(rng));
    const std::optional<bool> expected = oracle(v, p);
    if (!expected) continue;
    ++compared;
    EXPECT_EQ(world.is_valid({p.x(), p.y(), 0.0}), *expected) << "at " << p.transpose();
  }
  EXPECT_GT(compared, 1900);
}

TEST(PolygonDecomposition, ManyIdenticalRectanglesBuildFast) {
  std::vector<StaticObstacle> obstacles(2000, StaticObstacle{OrientedBox{Vec2(5, 5), 2.0, 1.0, 0.3}, "box"});
  const CollisionWorld world(Bounds2{Vec2(0, 0), Vec2(10, 10)}, Footprint::disk(0.1), obstacles);
  EXPECT_FALSE(world.is_valid({5.0, 5.0, 0.0}));
  EXPECT_TRUE(world.is_valid({1.0, 1.0, 0.0}));
  EXPECT_FALSE(world.is_motion_valid({1.0, 5.0, 0.0}, {9.0, 5.0, 0.0}));
  EXPECT_TRUE(world.is_motion_valid({1.0, 1.0, 0.0}, {9.0, 1.0, 0.0}));
}

}  // namespace
}  // namespace amrrt
