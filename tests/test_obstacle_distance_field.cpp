// ObstacleDistanceField against brute-force exact distances on random scenes (disks, rotated boxes,
// a grid layer): exact within the band, within 7 h / sqrt(2) beyond it with the right sign.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include "amrrt/path_optimization/obstacle_distance_field.hpp"
#include "amrrt/scene/grid_map.hpp"

namespace amrrt {
namespace {

double box_sdf(const OrientedBox& box, const Vec2& p) {
  const Vec2 d = p - box.center;
  const Vec2 u = heading_vector(box.heading);
  const Vec2 local(std::abs(d.dot(u)), std::abs(cross(u, d)));
  const Vec2 q = local - Vec2(0.5 * box.length, 0.5 * box.width);
  return q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0);
}

// Distance to the nearest edge, negative inside (even-odd crossings of a ray towards +x).
double polygon_sdf(const std::vector<Vec2>& v, const Vec2& p) {
  double distance = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (size_t j = v.size() - 1, k = 0; k < v.size(); j = k++) {  // edge v[j] -> v[k]
    const Vec2 &a = v[j], &b = v[k];
    const Vec2 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    distance = std::min(distance, (a + t * ab - p).norm());
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) / (b.y() - a.y()) * ab.x())
      inside = !inside;
  }
  return inside ? -distance : distance;
}

double brute_clearance(const Bounds2& b, const std::vector<StaticObstacle>& obstacles,
                       const OccupancyGrid* grid, const Vec2& p) {
  double best = std::min({p.x() - b.min.x(), p.y() - b.min.y(), b.max.x() - p.x(), b.max.y() - p.y()});
  for (const StaticObstacle& o : obstacles) {
    if (const auto* c = std::get_if<Circle>(&o.shape))
      best = std::min(best, (p - c->center).norm() - c->radius);
    else if (const auto* polygon = std::get_if<Polygon>(&o.shape))
      best = std::min(best, polygon_sdf(polygon->vertices, p));
    else
      best = std::min(best, box_sdf(std::get<OrientedBox>(o.shape), p));
  }
  if (grid)
    for (int y = 0; y < grid->height; ++y)
      for (int x = 0; x < grid->width; ++x)
        if (grid->is_occupied(x, y))
          best = std::min(best, box_sdf({grid->origin + grid->resolution * Vec2(x + 0.5, y + 0.5),
                                         grid->resolution, grid->resolution, 0.0},
                                        p));
  return best;
}

// Disjoint disks and rotated boxes (kept apart by their bounding circles) inside a 20 x 15 m map.
std::vector<StaticObstacle> random_obstacles(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(0.0, 20.0), y(0.0, 15.0), size(0.2, 2.5), heading(-M_PI, M_PI);
  std::vector<StaticObstacle> out;
  std::vector<Circle> reach;
  for (int tries = 0; tries < 200 && out.size() < 14; ++tries) {
    const Vec2 c(x(rng), y(rng));
    const bool disk = tries % 2 == 0;
    const double a = size(rng), w = size(rng);
    const double r = disk ? 0.5 * a : 0.5 * std::hypot(a, w);
    // Inside the map (the bound holds for obstacles within the field's grid).
    if (c.x() < r || c.y() < r || c.x() > 20.0 - r || c.y() > 15.0 - r) continue;
    if (std::any_of(reach.begin(), reach.end(),
                    [&](const Circle& o) { return (o.center - c).norm() < o.radius + r; }))
      continue;
    reach.push_back({c, r});
    StaticObstacle o;
    if (disk)
      o.shape = Circle{c, 0.5 * a};
    else
      o.shape = OrientedBox{c, a, w, heading(rng)};
    out.push_back(std::move(o));
  }
  return out;
}

void expect_within_bound(const CollisionWorld& world, const std::vector<StaticObstacle>& obstacles,
                         const OccupancyGrid* grid, double h, double band) {
  const ObstacleDistanceField field(world, h, band);
  EXPECT_LT(field.num_exact_nodes(), field.num_nodes());
  const Bounds2& b = world.bounds();
  int near = 0, far = 0;
  // The nodes where the interpolation passes through them (the outermost ones are extrapolated).
  const int nx = static_cast<int>(std::ceil(b.width() / h)) + 3,
            ny = static_cast<int>(std::ceil(b.height() / h)) + 3;
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      const Vec2 p = b.min - Vec2::Constant(2 * h) + h * Vec2(i, j);
      const double exact = brute_clearance(b, obstacles, grid, p), value = field.distance(p);
      if (std::abs(exact) <= band + 1e-9) {
        ++near;
        ASSERT_NEAR(value, exact, 1e-9) << p.transpose();
      } else {
        ++far;
        ASSERT_GT(value * exact, 0.0) << p.transpose();
        ASSERT_GT(std::abs(value), band - 1e-9) << p.transpose();
        ASSERT_LE(std::abs(value - exact), 7.0 * h / std::sqrt(2.0) + 1e-9) << p.transpose();
      }
    }
  EXPECT_GT(near, 1000);
  EXPECT_GT(far, 1000);
}

TEST(ObstacleDistanceField, BruteForceBoundOnRandomDisksAndBoxes) {
  std::mt19937_64 rng(17);
  for (int scene = 0; scene < 4; ++scene) {
    const std::vector<StaticObstacle> obstacles = random_obstacles(rng);
    const CollisionWorld world({{0, 0}, {20, 15}}, Footprint::disk(0.2), obstacles);
    expect_within_bound(world, obstacles, nullptr, scene % 2 ? 0.1 : 0.07, 0.3);
  }
}

TEST(ObstacleDistanceField, BruteForceBoundOnRandomStarPolygons) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> x(0.0, 20.0), y(0.0, 15.0), radius(0.8, 3.0), share(0.35, 1.0);
  for (int scene = 0; scene < 3; ++scene) {
    std::vector<StaticObstacle> obstacles;
    std::vector<Circle> reach;
    for (int tries = 0; tries < 200 && obstacles.size() < 8; ++tries) {
      const Vec2 c(x(rng), y(rng));
      const double r = radius(rng);
      if (c.x() < r || c.y() < r || c.x() > 20.0 - r || c.y() > 15.0 - r) continue;
      if (std::any_of(reach.begin(), reach.end(),
                      [&](const Circle& o) { return (o.center - c).norm() < o.radius + r; }))
        continue;
      reach.push_back({c, r});
      // Non-convex: vertices at increasing angles, each at its own share of r.
      Polygon polygon;
      const int n = 5 + tries % 9;
      for (int k = 0; k < n; ++k)
        polygon.vertices.push_back(c + share(rng) * r * heading_vector(2.0 * M_PI * k / n));
      obstacles.push_back({polygon, ""});
    }
    const CollisionWorld world({{0, 0}, {20, 15}}, Footprint::disk(0.2), obstacles);
    expect_within_bound(world, obstacles, nullptr, scene % 2 ? 0.1 : 0.07, 0.3);
  }
}

std::shared_ptr<OccupancyGrid> empty_grid(int width, int height, double resolution) {
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = width;
  grid->height = height;
  grid->resolution = resolution;
  grid->occupied.assign(static_cast<size_t>(width) * height, 0);
  return grid;
}

TEST(ObstacleDistanceField, BruteForceBoundOnAGridLayer) {
  std::mt19937_64 rng(23);
  const auto grid = empty_grid(40, 30, 0.5);
  std::bernoulli_distribution block(0.04);
  // Sparse 2 x 2 blocks, so that free space far from every cell exists.
  for (int y = 0; y + 1 < 30; y += 2)
    for (int x = 0; x + 1 < 40; x += 2)
      if (block(rng))
        for (int k = 0; k < 4; ++k) grid->occupied[static_cast<size_t>(y + k / 2) * 40 + x + k % 2] = 1;
  const CollisionWorld world({{0, 0}, {20, 15}}, Footprint::disk(0.2), {}, grid);
  expect_within_bound(world, {}, grid.get(), 0.1, 0.3);
}

// Long thin spikes at every angle (the scaling benchmark's star, small): each edge is splatted only on
// the nodes of each row near it, which must still reach every node within the band of it.
TEST(ObstacleDistanceField, BruteForceBoundOnLongSlantedSpikes) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), outer(4.0, 7.0);
  Polygon star;
  constexpr int kPoints = 23;
  for (int k = 0; k < 2 * kPoints; ++k) {
    const double angle = M_PI * (k + jitter(rng)) / kPoints;
    star.vertices.push_back(Vec2(10.0, 7.5) + (k % 2 == 0 ? outer(rng) : 0.8) * heading_vector(angle));
  }
  const std::vector<StaticObstacle> obstacles{{star, "star"}};
  const CollisionWorld world({{0, 0}, {20, 15}}, Footprint::disk(0.2), obstacles);
  expect_within_bound(world, obstacles, nullptr, 0.07, 0.3);
  expect_within_bound(world, obstacles, nullptr, 0.1, 0.75);
}

// A dense grid layer (a checkerboard of single cells, random cells, a free half): the ring search
// for the nearest cells stops early, and must still find the nearest one; field nodes on and off the
// cell grid.
TEST(ObstacleDistanceField, BruteForceBoundOnADenseGridLayer) {
  std::mt19937_64 rng(37);
  std::bernoulli_distribution cell(0.5);
  const auto grid = empty_grid(60, 40, 0.2);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 30; ++x)  // the right half stays free
      grid->occupied[static_cast<size_t>(y) * 60 + x] = y < 20 ? (x + y) % 2 : cell(rng);
  const CollisionWorld world({{0, 0}, {12, 8}}, Footprint::disk(0.2), {}, grid);
  expect_within_bound(world, {}, grid.get(), 0.1, 0.3);
  expect_within_bound(world, {}, grid.get(), 0.07, 0.5);
}

// A fake clock: it reads t0 for the first `calls` reads, then a second later.
std::function<std::chrono::steady_clock::time_point()> clock_expiring_after(int calls) {
  const auto t0 = std::chrono::steady_clock::time_point{};
  return [t0, calls, count = std::make_shared<int>(0)] {
    return ++*count <= calls ? t0 : t0 + std::chrono::seconds(1);
  };
}

TEST(ObstacleDistanceField, StopCutsTheBuildAndANeverStoppingOneChangesNothing) {
  std::mt19937_64 rng(41);
  const std::vector<StaticObstacle> obstacles = random_obstacles(rng);
  const CollisionWorld world({{0, 0}, {20, 15}}, Footprint::disk(0.2), obstacles);
  StopCondition stop;
  stop.deadline = std::chrono::steady_clock::time_point{} + std::chrono::milliseconds(500);
  for (const int reads : {0, 1, 3}) {  // before the build, after its first polls
    stop.clock = clock_expiring_after(reads);
    EXPECT_THROW(ObstacleDistanceField(world, 0.02, 0.3, false, stop), ObstacleDistanceField::Stopped)
        << reads;
    EXPECT_THROW(ObstacleDistanceField(world, 0.02, 0.3, true, stop), ObstacleDistanceField::Stopped)
        << reads;
  }
  std::atomic<bool> cancel{true};
  StopCondition cancelled;
  cancelled.cancel = &cancel;
  EXPECT_THROW(ObstacleDistanceField(world, 0.05, 0.3, false, cancelled), ObstacleDistanceField::Stopped);
  // A deadline that never comes: the same field as without a stop.
  stop.clock = clock_expiring_after(1 << 30);
  const ObstacleDistanceField plain(world, 0.05, 0.3), polled(world, 0.05, 0.3, false, stop);
  std::uniform_real_distribution<double> x(-0.5, 20.5), y(-0.5, 15.5);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p(x(rng), y(rng));
    ASSERT_EQ(plain.distance(p), polled.distance(p)) << p.transpose();
  }
  EXPECT_EQ(plain.num_exact_nodes(), polled.num_exact_nodes());
}

}  // namespace
}  // namespace amrrt
