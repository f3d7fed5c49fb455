#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <random>
#include <stdexcept>

#include "amrrt/path_planning/reference_shortest_path.hpp"

namespace amrrt {
namespace {

constexpr double kTol = 1e-3;
constexpr double kRobotRadius = 0.5;

Scene make_scene(Vec2 start, Vec2 goal, std::vector<Shape> shapes, double robot_radius = kRobotRadius,
                 Bounds2 bounds = {Vec2(-10, -10), Vec2(10, 10)}) {
  Scene scene;
  scene.name = "reference-path-test";
  scene.bounds = bounds;
  scene.robot = Footprint::disk(robot_radius);
  scene.start = Pose2{start.x(), start.y(), 0.0};
  scene.goal = Pose2{goal.x(), goal.y(), 0.0};
  scene.goal_tolerance = 0.1;
  for (size_t i = 0; i < shapes.size(); ++i)
    scene.obstacles.push_back({shapes[i], "obstacle" + std::to_string(i)});
  return scene;
}

double polyline_length(const std::vector<Vec2>& points) {
  double sum = 0.0;
  for (size_t i = 1; i < points.size(); ++i) sum += (points[i] - points[i - 1]).norm();
  return sum;
}

Pose2 pose(const Vec2& p) { return {p.x(), p.y(), 0.0}; }

/// Properties every found result must have: ends at start and goal, every segment valid,
/// length equal to the polyline's, and the bounds consistent and within tolerance.
void expect_consistent(const Scene& scene, const CollisionWorld& world, const ReferencePath& path,
                       double tolerance = kTol) {
  ASSERT_TRUE(path.found);
  ASSERT_GE(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints.front(), scene.start.position());
  EXPECT_EQ(path.waypoints.back(), scene.goal.position());
  for (size_t i = 1; i < path.waypoints.size(); ++i)
    EXPECT_TRUE(world.is_motion_valid(pose(path.waypoints[i - 1]), pose(path.waypoints[i])))
        << "segment " << i;
  EXPECT_NEAR(path.length, polyline_length(path.waypoints), 1e-9);
  EXPECT_LE(path.lower_bound, path.length);
  EXPECT_LE(path.length, path.lower_bound * (1.0 + tolerance));
  EXPECT_TRUE(path.within_tolerance);
}

/// Shortest length from `s` over two convex corners c1 and c2 = c1 + (a, 0) of an obstacle
/// below a horizontal top edge, to the mirror image of s: tangent, arc of radius r, straight
/// run along the offset edge, arc, tangent. `s` lies below the top offset line, left of c1.
double two_corner_wrap(const Vec2& s, const Vec2& c1, double a, double r) {
  const Vec2 to_corner = c1 - s;
  const double dist = to_corner.norm();
  const double climb = std::atan2(to_corner.y(), to_corner.x()) + std::asin(r / dist);  // tangent heading
  return 2.0 * (std::sqrt(dist * dist - r * r) + r * climb) + a;
}

TEST(ReferenceShortestPath, NoObstaclesGivesTheStraightLine) {
  const Scene scene = make_scene({-7, -3}, {6, 4}, {});
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  expect_consistent(scene, world, path);
  EXPECT_EQ(path.waypoints.size(), 2u);
  EXPECT_NEAR(path.length, (Vec2(6, 4) - Vec2(-7, -3)).norm(), 1e-12);
  EXPECT_NEAR(path.lower_bound, path.length, 1e-12);
}

TEST(ReferenceShortestPath, CircleOnTheLineMatchesClosedForm) {
  const double radius = 1.5, d = 6.0, rho = radius + kRobotRadius;
  const Scene scene = make_scene({-d, 0}, {d, 0}, {Circle{Vec2::Zero(), radius}});
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  // Two tangents of length sqrt(d^2 - rho^2) and the arc between the tangent points, which
  // lie acos(rho / d) from the start and goal directions.
  const double expected = 2.0 * std::sqrt(d * d - rho * rho) + rho * (M_PI - 2.0 * std::acos(rho / d));
  expect_consistent(scene, world, path);
  EXPECT_GE(path.length, expected - 1e-9);
  EXPECT_LE(path.length, expected * (1.0 + kTol));
  EXPECT_LE(path.lower_bound, expected + 1e-9);
  EXPECT_GE(path.lower_bound, expected * (1.0 - kTol));
  // Every bend keeps at least the inflated radius from the centre.
  for (const Vec2& p : path.waypoints) EXPECT_GE(p.norm(), rho - 1e-9);
}

TEST(ReferenceShortestPath, ToleranceTightensTheBracket) {
  const Scene scene = make_scene({-6, 0.3}, {6, -0.2}, {Circle{Vec2::Zero(), 1.5}});
  const CollisionWorld world(scene);
  const ReferencePath coarse = reference_shortest_path(scene, world, 2e-2);
  const ReferencePath fine = reference_shortest_path(scene, world, 1e-4);
  expect_consistent(scene, world, coarse, 2e-2);
  expect_consistent(scene, world, fine, 1e-4);
  // Both bracket the same optimum.
  EXPECT_LE(coarse.lower_bound, fine.length);
  EXPECT_LE(fine.lower_bound, coarse.length);
  EXPECT_LT(fine.length - fine.lower_bound, coarse.length - coarse.lower_bound);
  EXPECT_GT(fine.chain_resolution, coarse.chain_resolution);
}

TEST(ReferenceShortestPath, BoxIsWrappedAtTwoCornersClosedForm) {
  const double length = 4.0, width = 2.0, d = 6.0;
  const Scene scene = make_scene({-d, 0}, {d, 0}, {OrientedBox{Vec2::Zero(), length, width, 0.0}});
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  const double expected = two_corner_wrap({-d, 0}, {-0.5 * length, 0.5 * width}, length, kRobotRadius);
  expect_consistent(scene, world, path);
  EXPECT_GE(path.length, expected - 1e-9);
  EXPECT_LE(path.length, expected * (1.0 + kTol));
  EXPECT_LE(path.lower_bound, expected + 1e-9);
  // The same box turned by 90 degrees about the line through start and goal's midpoint, with
  // start and goal turned alike, has the same optimum.
  const Scene turned = make_scene({0, -d}, {0, d}, {OrientedBox{Vec2::Zero(), length, width, M_PI / 2}});
  const CollisionWorld turned_world(turned);
  const ReferencePath turned_path = reference_shortest_path(turned, turned_world, kTol);
  expect_consistent(turned, turned_world, turned_path);
  EXPECT_LE(turned_path.lower_bound, expected + 1e-9);
  EXPECT_GE(turned_path.length, expected - 1e-9);
}

/// A vertical wall at x in [4.9, 5.1] from y = 2 to the top, with a 0.8 m slit at y in
/// [4.6, 5.4]: narrower than the robot (2r = 1 m).
std::vector<Shape> slit_wall(double bottom) {
  return {OrientedBox{Vec2(5.0, 0.5 * (bottom + 4.6)), 0.2, 4.6 - bottom, 0.0},
          OrientedBox{Vec2(5.0, 7.7), 0.2, 4.6, 0.0}};
}

TEST(ReferenceShortestPath, NarrowSlitIsNotUsedPathGoesAroundTheWall) {
  const Bounds2 bounds{Vec2(0, 0), Vec2(10, 10)};
  const Scene scene = make_scene({2, 5}, {8, 5}, slit_wall(2.0), kRobotRadius, bounds);
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  expect_consistent(scene, world, path);
  // Mirror the geometry vertically about y = 5 so it becomes a wrap over the top corners.
  const double expected = two_corner_wrap({2, 5}, {4.9, 5.0 + (5.0 - 2.0)}, 0.2, kRobotRadius);
  EXPECT_GE(path.length, expected - 1e-9);
  EXPECT_LE(path.length, expected * (1.0 + kTol));
  ASSERT_GT(path.waypoints.size(), 2u);
  for (size_t i = 1; i + 1 < path.waypoints.size(); ++i)
    EXPECT_LE(path.waypoints[i].y(), 2.0 + 1e-9) << "bends below the wall";
}

TEST(ReferenceShortestPath, SealedWallMeansProvablyUnreachable) {
  const Bounds2 bounds{Vec2(0, 0), Vec2(10, 10)};
  const Scene scene = make_scene({2, 5}, {8, 5}, slit_wall(0.0), kRobotRadius, bounds);
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  EXPECT_FALSE(path.found);
  EXPECT_TRUE(path.waypoints.empty());
  EXPECT_EQ(path.lower_bound, std::numeric_limits<double>::infinity());
  // A smaller robot fits through the slit: then the straight line is optimal.
  const Scene small = make_scene({2, 5}, {8, 5}, slit_wall(0.0), 0.3, bounds);
  const CollisionWorld small_world(small);
  const ReferencePath through = reference_shortest_path(small, small_world, kTol);
  expect_consistent(small, small_world, through);
  EXPECT_NEAR(through.length, 6.0, 1e-9);
}

TEST(ReferenceShortestPath, UShapeOpeningTowardStartIsWrappedLikeItsHull) {
  // Outer square [-1, 1]^2 with a notch x in [-1, 0.5], y in [-0.5, 0.5] open to the left.
  const Polygon u_shape{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {-1, 0.5}, {0.5, 0.5}, {0.5, -0.5}, {-1, -0.5}}};
  const Scene scene = make_scene({-4, 0}, {4, 0}, {u_shape});
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  expect_consistent(scene, world, path);
  const double hull_wrap = two_corner_wrap({-4, 0}, {-1, 1}, 2.0, kRobotRadius);
  EXPECT_GE(path.length, hull_wrap - 1e-9);
  EXPECT_LE(path.length, hull_wrap * (1.0 + kTol));
  for (const Vec2& p : path.waypoints)
    EXPECT_FALSE(std::abs(p.x()) < 1.0 && std::abs(p.y()) < 1.0) << "entered the U";
  // The start inside the notch: the path must first leave it through the mouth.
  const Scene inside = make_scene({-0.2, 0}, {4, 0}, {u_shape}, 0.3);
  const CollisionWorld inside_world(inside);
  const ReferencePath out = reference_shortest_path(inside, inside_world, kTol);
  expect_consistent(inside, inside_world, out);
  EXPECT_GT(out.length, 1.2 + 4.0);  // at least out of the mouth and back past the U
}

TEST(ReferenceShortestPath, PathAlongAnEdgeLineStillWrapsTheBox) {
  // Start and goal on the line of the box's top edge: the straight line grazes the box, which
  // the inflated obstacle blocks (the inner pieces must leave no seam along that line).
  const Scene scene = make_scene({-6, 1}, {6, 1}, {OrientedBox{Vec2::Zero(), 4.0, 2.0, 0.0}});
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  const double expected = two_corner_wrap({-6, 1}, {-2, 1}, 4.0, kRobotRadius);
  expect_consistent(scene, world, path);
  EXPECT_GE(path.length, expected - 1e-9);
  EXPECT_LE(path.lower_bound, expected + 1e-9);
  EXPECT_GE(path.lower_bound, expected * (1.0 - kTol));
  // The same rectangle as a clockwise polygon with extra collinear vertices.
  const Polygon same{{{-2, -1}, {-2, 1}, {0, 1}, {2, 1}, {2, 0}, {2, -1}, {0, -1}}};
  const Scene as_polygon = make_scene({-6, 1}, {6, 1}, {same});
  const CollisionWorld polygon_world(as_polygon);
  const ReferencePath polygon_path = reference_shortest_path(as_polygon, polygon_world, kTol);
  expect_consistent(as_polygon, polygon_world, polygon_path);
  EXPECT_GE(polygon_path.length, expected - 1e-9);
  EXPECT_LE(polygon_path.lower_bound, expected + 1e-9);
}

/// A wall x in [-0.1, 0.1] across bounds [-5, 5]^2 with a slit of width 2 (r + half_excess) about y = 0.
Scene slit_scene(double half_excess) {
  const double lip = kRobotRadius + half_excess;
  return make_scene({-3, 2}, {3, 2},
                    {OrientedBox{Vec2(0, 0.5 * (5.0 + lip)), 0.2, 5.0 - lip, 0.0},
                     OrientedBox{Vec2(0, -0.5 * (5.0 + lip)), 0.2, 5.0 - lip, 0.0}},
                    kRobotRadius, Bounds2{Vec2(-5, -5), Vec2(5, 5)});
}

TEST(ReferenceShortestPath, RefinementOpensASlitTheFirstChainsClose) {
  // The path hugs the upper lip's corners; at the initial resolution the outer chains stand
  // (s - 1) r + kContactClearance ~ 2.6e-4 m below them, more than the 1.6e-4 m of spare slit.
  const double half_excess = 8e-5;
  const Scene scene = slit_scene(half_excess);
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  // Mirrored about y = 0 this is a wrap over the corners (+-0.1, r + half_excess).
  const double expected = two_corner_wrap({-3, -2}, {-0.1, -(kRobotRadius + half_excess)}, 0.2, kRobotRadius);
  expect_consistent(scene, world, path);
  EXPECT_GE(path.length, expected - 1e-9);
  EXPECT_LE(path.length, expected * (1.0 + kTol));
  EXPECT_LE(path.lower_bound, expected + 1e-9);
  // Refined: finer chains than a scene without the slit problem gets.
  const Scene plain = make_scene({-3, 2}, {3, 2}, {Circle{Vec2::Zero(), 1.0}});
  const CollisionWorld plain_world(plain);
  const int initial_resolution = reference_shortest_path(plain, plain_world, kTol).chain_resolution;
  EXPECT_GT(path.chain_resolution, initial_resolution);
  EXPECT_GE(initial_resolution, 8);
}

TEST(ReferenceShortestPath, SlitTooNarrowForAnyChainReportsOnlyTheBound) {
  const double half_excess = 1e-7;
  const Scene scene = slit_scene(half_excess);
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  const double expected = two_corner_wrap({-3, -2}, {-0.1, -(kRobotRadius + half_excess)}, 0.2, kRobotRadius);
  EXPECT_FALSE(path.found);
  EXPECT_FALSE(path.within_tolerance);
  EXPECT_TRUE(std::isfinite(path.lower_bound));  // a path may exist: not proven unreachable
  EXPECT_LE(path.lower_bound, expected + 1e-9);
  EXPECT_GE(path.lower_bound, expected * (1.0 - kTol));
}

TEST(ReferenceShortestPath, StartEqualsGoal) {
  const Scene scene = make_scene({1, 1}, {1, 1}, {Circle{Vec2(4, 4), 1.0}});
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  ASSERT_TRUE(path.found);
  ASSERT_EQ(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints[0], Vec2(1, 1));
  EXPECT_EQ(path.waypoints[1], Vec2(1, 1));
  EXPECT_EQ(path.length, 0.0);
  EXPECT_EQ(path.lower_bound, 0.0);
}

TEST(ReferenceShortestPath, EnclosedOrCollidingGoalIsNotFound) {
  // Four boxes fence the goal in.
  const std::vector<Shape> fence{OrientedBox{Vec2(5, 3), 4.4, 0.4, 0}, OrientedBox{Vec2(5, 7), 4.4, 0.4, 0},
                                 OrientedBox{Vec2(3, 5), 0.4, 4.4, 0}, OrientedBox{Vec2(7, 5), 0.4, 4.4, 0}};
  const Scene scene = make_scene({-5, -5}, {5, 5}, fence);
  const CollisionWorld world(scene);
  const ReferencePath path = reference_shortest_path(scene, world, kTol);
  EXPECT_FALSE(path.found);
  EXPECT_EQ(path.lower_bound, std::numeric_limits<double>::infinity());

  const Scene colliding = make_scene({-5, -5}, {0.2, 0}, {Circle{Vec2::Zero(), 1.0}});
  const CollisionWorld colliding_world(colliding);
  const ReferencePath none = reference_shortest_path(colliding, colliding_world, kTol);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.length, std::numeric_limits<double>::infinity());
}

TEST(ReferenceShortestPath, RejectsRectangleRobotAndBadTolerance) {
  Scene scene = make_scene({-5, 0}, {5, 0}, {});
  const CollisionWorld disk_world(scene);
  EXPECT_THROW(reference_shortest_path(scene, disk_world, 0.0), std::invalid_argument);
  EXPECT_THROW(reference_shortest_path(scene, disk_world, -1e-3), std::invalid_argument);
  scene.robot = Footprint::rectangle(1.0, 0.5);
  const CollisionWorld rect_world(scene);
  try {
    reference_shortest_path(scene, rect_world, kTol);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disk"), std::string::npos) << e.what();
  }
}

/// Random obstacles (circles, turned boxes, convex and non-convex polygons) whose bounding
/// disks keep every passage either closed or clearly wider than the robot.
Scene random_scene(uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-8.5, 8.5), size(0.4, 1.4), angle(-M_PI, M_PI);
  const Vec2 start(-9, -9), goal(9, 9);
  std::vector<Shape> shapes;
  std::vector<std::pair<Vec2, double>> disks;  // bounding disks
  int attempts = 0;
  while (static_cast<int>(shapes.size()) < count && ++attempts < 10000) {
    const Vec2 c(coord(rng), coord(rng));
    const double s = size(rng);
    const double wall_reach = 10.0 - 2.0 * kRobotRadius - 0.2;
    bool ok = (c - start).norm() > s + 1.0 && (c - goal).norm() > s + 1.0 &&
              std::abs(c.x()) + s < wall_reach && std::abs(c.y()) + s < wall_reach;
    for (const auto& [other, radius] : disks) {
      const double gap = (c - other).norm() - s - radius;
      if (gap < 2.0 * kRobotRadius + 0.2) ok = false;
    }
    if (!ok) continue;
    const int kind = static_cast<int>(shapes.size() % 4);
    if (kind == 0) {
      shapes.push_back(Circle{c, s});
    } else if (kind == 1) {
      shapes.push_back(OrientedBox{c, s * 1.4, s * 0.8, angle(rng)});  // half-diagonal < s
    } else if (kind == 2) {
      Polygon triangle;
      const double a = angle(rng);
      for (int k = 0; k < 3; ++k)
        triangle.vertices.push_back(c + s * heading_vector(a + 2.0 * M_PI * k / 3.0));
      shapes.push_back(triangle);
    } else {
      Polygon arrow;  // non-convex, clockwise
      const double a = angle(rng);
      for (const Vec2& p : {Vec2(1, 0), Vec2(-0.7, -0.7), Vec2(-0.2, 0), Vec2(-0.7, 0.7)})
        arrow.vertices.push_back(c + s * Pose2{0, 0, a}.to_world(p));
      shapes.push_back(arrow);
    }
    disks.push_back({c, s});
  }
  return make_scene(start, goal, shapes);
}

/// Feasible path on an 8-connected grid (exact world checks): any feasible path is at least
/// the lower bound.
double grid_path_length(const CollisionWorld& world, const Vec2& start, const Vec2& goal, double cell) {
  const Bounds2& b = world.bounds();
  const int nx = static_cast<int>(std::floor(b.width() / cell)) + 1;
  const int ny = static_cast<int>(std::floor(b.height() / cell)) + 1;
  auto point = [&](int k) {
    return k < nx * ny ? Vec2(b.min.x() + (k % nx) * cell, b.min.y() + (k / nx) * cell)
                       : (k == nx * ny ? start : goal);
  };
  const int n = nx * ny + 2, s = nx * ny, g = nx * ny + 1;
  auto nearest = [&](const Vec2& p) {
    const int i = static_cast<int>(std::lround((p.x() - b.min.x()) / cell));
    const int j = static_cast<int>(std::lround((p.y() - b.min.y()) / cell));
    return j * nx + i;
  };
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>> open;
  dist[s] = 0;
  open.push({0, s});
  while (!open.empty()) {
    auto [d, k] = open.top();
    open.pop();
    if (d > dist[k]) continue;
    if (k == g) return d;
    std::vector<int> next;
    if (k == s)
      next = {nearest(start)};
    else {
      const int i = k % nx, j = k / nx;
      for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj)
          if ((di || dj) && i + di >= 0 && i + di < nx && j + dj >= 0 && j + dj < ny)
            next.push_back((j + dj) * nx + i + di);
      if (k == nearest(goal)) next.push_back(g);
    }
    for (int m : next) {
      const double nd = d + (point(m) - point(k)).norm();
      if (nd < dist[m] && world.is_motion_valid(pose(point(k)), pose(point(m)))) {
        dist[m] = nd;
        open.push({nd, m});
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

TEST(ReferenceShortestPath, RandomScenesAreValidBracketedAndBeatAGridPath) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scene scene = random_scene(seed, 18);
    const CollisionWorld world(scene);
    const ReferencePath path = reference_shortest_path(scene, world, kTol);
    expect_consistent(scene, world, path);
    EXPECT_GE(path.length, (scene.goal.position() - scene.start.position()).norm() - 1e-12);
    const double grid = grid_path_length(world, scene.start.position(), scene.goal.position(), 0.25);
    ASSERT_TRUE(std::isfinite(grid));
    EXPECT_GE(grid, path.lower_bound);
    // An 8-connected grid path is at most ~8 % (plus discretisation) longer than the optimum.
    EXPECT_LE(path.length, grid * (1.0 + kTol));
    EXPECT_LE(grid, 1.15 * path.length);
    // Brackets at two tolerances overlap.
    const ReferencePath coarse = reference_shortest_path(scene, world, 2e-2);
    expect_consistent(scene, world, coarse, 2e-2);
    EXPECT_LE(coarse.lower_bound, path.length);
    EXPECT_LE(path.lower_bound, coarse.length);
  }
}

}  // namespace
}  // namespace amrrt

namespace amrrt {
namespace {

/// Independent of CollisionWorld: the disk of radius r at p is inside the bounds and at least
/// r (minus `slack`) from every obstacle, by closed-form distances.
bool disk_clear(const Scene& scene, const Vec2& p, double r, double slack) {
  if (p.x() - r < scene.bounds.min.x() - slack || p.y() - r < scene.bounds.min.y() - slack ||
      p.x() + r > scene.bounds.max.x() + slack || p.y() + r > scene.bounds.max.y() + slack)
    return false;
  for (const StaticObstacle& o : scene.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o.shape)) {
      if ((p - c->center).norm() < c->radius + r - slack) return false;
      continue;
    }
    const std::vector<Vec2> v = shape_vertices(o.shape);
    if (polygon_contains(v, p)) return false;
    for (size_t i = 0; i < v.size(); ++i)
      if (point_segment_distance(p, v[i], v[(i + 1) % v.size()]) < r - slack) return false;
  }
  return true;
}

/// Every point of the polyline, sampled every 5 mm, passes disk_clear.
void expect_polyline_clear(const Scene& scene, const std::vector<Vec2>& points) {
  for (size_t i = 1; i < points.size(); ++i) {
    const int samples = 1 + static_cast<int>((points[i] - points[i - 1]).norm() / 0.005);
    for (int k = 0; k <= samples; ++k) {
      const Vec2 p = points[i - 1] + (points[i] - points[i - 1]) * (static_cast<double>(k) / samples);
      ASSERT_TRUE(disk_clear(scene, p, scene.robot.radius, 1e-9))
          << "segment " << i << " at " << p.transpose();
    }
  }
}

ReferenceOptions grid_options() {
  ReferenceOptions options;
  options.method = ReferenceMethod::Grid;
  return options;
}

TEST(ReferenceShortestPath, GridMethodIsACollisionFreeUpperBoundNearTheOptimum) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scene scene = random_scene(seed, 18);
    const CollisionWorld world(scene);
    const ReferencePath exact = reference_shortest_path(scene, world, kTol);
    const ReferencePath grid = reference_shortest_path(scene, world, grid_options());
    ASSERT_TRUE(exact.found);
    ASSERT_TRUE(grid.found);
    EXPECT_EQ(grid.method, ReferenceMethod::Grid);
    EXPECT_EQ(grid.waypoints.front(), scene.start.position());
    EXPECT_EQ(grid.waypoints.back(), scene.goal.position());
    expect_polyline_clear(scene, grid.waypoints);
    EXPECT_NEAR(grid.length, polyline_length(grid.waypoints), 1e-9);
    EXPECT_GE(grid.length, exact.lower_bound - 1e-9);  // an upper bound of the true optimum
    EXPECT_LE(grid.length, 1.03 * exact.length);       // any-angle: close to it
    EXPECT_DOUBLE_EQ(grid.lower_bound, (scene.goal.position() - scene.start.position()).norm());
    EXPECT_DOUBLE_EQ(grid.grid_cell, kRobotRadius / 4.0);
  }
}

TEST(ReferenceShortestPath, GridMethodFindsANarrowDoorAndReportsAClosedOne) {
  // A wall across the map with a door 0.25 m wider than the robot (two cells of r / 4): no cell
  // in the door is wholly free, so only the exact checks of its Near cells can pass it.
  const auto wall_with_door = [](double door) {
    const double half = 0.5 * door;
    return std::vector<Shape>{OrientedBox{Vec2(0, -5.0 - half), 0.4, 10.0, 0.0},
                              OrientedBox{Vec2(0, 5.0 + half), 0.4, 10.0, 0.0}};
  };
  const Scene open = make_scene({-5, -3}, {5, 3}, wall_with_door(2 * kRobotRadius + 0.25));
  const CollisionWorld open_world(open);
  const ReferencePath through = reference_shortest_path(open, open_world, grid_options());
  ASSERT_TRUE(through.found);
  expect_polyline_clear(open, through.waypoints);
  const ReferencePath exact = reference_shortest_path(open, open_world, kTol);
  EXPECT_LE(through.length, 1.02 * exact.length);

  const Scene closed = make_scene({-5, -3}, {5, 3}, wall_with_door(2 * kRobotRadius - 0.01));
  const CollisionWorld closed_world(closed);
  const ReferencePath none = reference_shortest_path(closed, closed_world, grid_options());
  EXPECT_FALSE(none.found);
  EXPECT_FALSE(none.timed_out);
  EXPECT_TRUE(std::isfinite(none.lower_bound));
}

TEST(ReferenceShortestPath, AutomaticSwitchesToTheGridAboveTheNodeLimit) {
  const Scene scene = random_scene(3, 10);
  const CollisionWorld world(scene);
  ReferenceOptions options;
  EXPECT_EQ(reference_shortest_path(scene, world, options).method, ReferenceMethod::TangentGraph);
  options.max_tangent_nodes = 0;
  EXPECT_EQ(reference_shortest_path(scene, world, options).method, ReferenceMethod::Grid);
}

/// Many disks on a long map: minutes for the tangent graph, a large grid for the grid method.
Scene crowded_scene(int disks) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(2.0, 398.0), y(2.0, 98.0);
  std::vector<Shape> shapes;
  for (int k = 0; k < disks; ++k) shapes.push_back(Circle{Vec2(x(rng), y(rng)), 0.3});
  Scene scene = make_scene({0.5, 0.5}, {399.5, 99.5}, shapes, 0.2, Bounds2{Vec2(0, 0), Vec2(400, 100)});
  scene.obstacles.erase(std::remove_if(scene.obstacles.begin(), scene.obstacles.end(),
                                       [](const StaticObstacle& o) {
                                         const Vec2 c = std::get<Circle>(o.shape).center;
                                         return (c - Vec2(0.5, 0.5)).norm() < 1.0 ||
                                                (c - Vec2(399.5, 99.5)).norm() < 1.0;
                                       }),
                        scene.obstacles.end());
  return scene;
}

TEST(ReferenceShortestPath, TimeLimitEndsBothMethodsWithTimedOut) {
  const Scene scene = crowded_scene(3000);
  const CollisionWorld world(scene);
  for (const ReferenceMethod method : {ReferenceMethod::TangentGraph, ReferenceMethod::Grid}) {
    SCOPED_TRACE(method == ReferenceMethod::Grid ? "grid" : "tangent graph");
    ReferenceOptions options;
    options.method = method;
    options.time_limit_s = 0.05;
    options.grid_cell = 0.1;  // 4e6 cells: far more than 0.05 s of search
    // How far past the limit a call ends is a measurement (amrrt_bench_scaling), not a unit test:
    // under a sanitizer the same work takes ten times as long.
    const ReferencePath path = reference_shortest_path(scene, world, options);
    EXPECT_TRUE(path.timed_out);
    EXPECT_FALSE(path.found);
    EXPECT_TRUE(path.waypoints.empty());
  }
}

// A clock advancing 1 us per read, counting its reads.
struct TickingClock {
  std::shared_ptr<long> reads = std::make_shared<long>(0);
  std::function<StopCondition::Clock::time_point()> clock() const {
    return [r = reads] { return StopCondition::Clock::time_point{} + std::chrono::microseconds((*r)++); };
  }
};

TEST(ReferenceShortestPath, TheCallersStopEndsBothMethodsOnItsOwnClock) {
  const Scene scene = crowded_scene(3000);
  const CollisionWorld world(scene);
  for (const ReferenceMethod method : {ReferenceMethod::TangentGraph, ReferenceMethod::Grid}) {
    SCOPED_TRACE(method == ReferenceMethod::Grid ? "grid" : "tangent graph");
    for (const bool by_time_limit : {false, true}) {
      SCOPED_TRACE(by_time_limit ? "time_limit_s on the stop's clock" : "the stop's deadline");
      const TickingClock ticks;
      ReferenceOptions options;
      options.method = method;
      options.grid_cell = 0.1;
      options.stop.clock = ticks.clock();
      // 300 reads: the first one starts the time limit's count.
      if (by_time_limit)
        options.time_limit_s = 300e-6;
      else
        options.stop.deadline = StopCondition::Clock::time_point{} + std::chrono::microseconds(300);
      const ReferencePath path = reference_shortest_path(scene, world, options);
      EXPECT_TRUE(path.timed_out);
      EXPECT_FALSE(path.found);
      EXPECT_TRUE(path.waypoints.empty());
      EXPECT_GE(path.lower_bound, (scene.goal.position() - scene.start.position()).norm());
      // It stops at the first poll past the deadline.
      EXPECT_GT(*ticks.reads, 300);
      EXPECT_LE(*ticks.reads, 310);
    }
    // A set cancel flag ends it at the first poll.
    const std::atomic<bool> cancel{true};
    ReferenceOptions options;
    options.method = method;
    options.grid_cell = 0.1;
    options.stop.cancel = &cancel;
    const ReferencePath cancelled = reference_shortest_path(scene, world, options);
    EXPECT_TRUE(cancelled.timed_out);
    EXPECT_FALSE(cancelled.found);
  }
}

TEST(ReferenceShortestPath, AStopThatNeverFiresChangesNothing) {
  const Scene scene = random_scene(5, 12);
  const CollisionWorld world(scene);
  for (const ReferenceMethod method : {ReferenceMethod::TangentGraph, ReferenceMethod::Grid}) {
    ReferenceOptions options;
    options.method = method;
    const ReferencePath plain = reference_shortest_path(scene, world, options);
    const TickingClock ticks;
    options.stop.clock = ticks.clock();
    options.time_limit_s = 1e300;  // finite, past any clock: capped, not overflowed
    const ReferencePath polled = reference_shortest_path(scene, world, options);
    EXPECT_GT(*ticks.reads, 0);
    ASSERT_EQ(plain.found, polled.found);
    EXPECT_FALSE(polled.timed_out);
    EXPECT_EQ(plain.length, polled.length);
    EXPECT_EQ(plain.lower_bound, polled.lower_bound);
    EXPECT_EQ(plain.waypoints, polled.waypoints);
  }
}

TEST(ReferenceShortestPath, RejectsBadOptions) {
  const Scene scene = random_scene(1, 4);
  const CollisionWorld world(scene);
  ReferenceOptions options;
  options.time_limit_s = 0.0;
  EXPECT_THROW(reference_shortest_path(scene, world, options), std::invalid_argument);
  // A tolerance so fine that the chain resolution would overflow an int (pi / acos(1) = infinity).
  for (const double tolerance : {1e-300, 1e-7, 0.0, 0.6}) {
    options = ReferenceOptions{};
    options.relative_tolerance = tolerance;
    try {
      reference_shortest_path(scene, world, options);
      ADD_FAILURE() << "tolerance " << tolerance << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("relative_tolerance"), std::string::npos) << e.what();
    }
  }
  options = ReferenceOptions{};
  options.relative_tolerance = kMinRelativeTolerance;
  EXPECT_NO_THROW(reference_shortest_path(scene, world, options));
  options = ReferenceOptions{};
  options.grid_cell = -1.0;
  EXPECT_THROW(reference_shortest_path(scene, world, options), std::invalid_argument);
  options.grid_cell = 1e-3;  // 4e8 cells
  options.method = ReferenceMethod::Grid;
  EXPECT_THROW(reference_shortest_path(scene, world, options), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
