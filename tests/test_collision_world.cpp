#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "amrrt/scene/collision_world.hpp"

namespace amrrt {
namespace {

// FCL decides polygon pieces: MPR for overlap (tolerance ~2e-14) and GJK for distances
// (tolerance 1e-6 m). Circles and walls are closed-form.
constexpr double kExact = 1e-9;
constexpr double kGjk = 1e-5;

const Bounds2 kBounds{Vec2(0.0, 0.0), Vec2(20.0, 20.0)};

StaticObstacle circle(Vec2 c, double r) { return {Circle{c, r}, "circle"}; }
StaticObstacle box(Vec2 c, double length, double width, double heading) {
  return {OrientedBox{c, length, width, heading}, "box"};
}
StaticObstacle polygon(std::vector<Vec2> v) { return {Polygon{std::move(v)}, "polygon"}; }

// A U open upwards: outer [2, 8] x [2, 8], notch [4, 6] x [4, 8].
StaticObstacle u_shape() { return polygon({{2, 2}, {8, 2}, {8, 8}, {6, 8}, {6, 4}, {4, 4}, {4, 8}, {2, 8}}); }

// ---- independent reference geometry (geometry.hpp predicates only) -----------------------

// Signed distance from a point to one obstacle: edge distances, sign by containment.
double reference_point_distance(const Shape& shape, const Vec2& p) {
  if (const auto* c = std::get_if<Circle>(&shape)) return (p - c->center).norm() - c->radius;
  const std::vector<Vec2> v = shape_vertices(shape);
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < v.size(); ++i)
    d = std::min(d, point_segment_distance(p, v[i], v[(i + 1) % v.size()]));
  return polygon_contains(v, p) ? -d : d;
}

double reference_wall_distance(const Bounds2& b, const Vec2& p) {
  return std::min({p.x() - b.min.x(), p.y() - b.min.y(), b.max.x() - p.x(), b.max.y() - p.y()});
}

double reference_point_clearance(const Bounds2& b, const std::vector<StaticObstacle>& obs, const Vec2& p) {
  double d = reference_wall_distance(b, p);
  for (const auto& o : obs) d = std::min(d, reference_point_distance(o.shape, p));
  return d;
}

// Clearance of a footprint at a pose: exact when separated; any negative value when it overlaps.
double reference_clearance(const Bounds2& b, const std::vector<StaticObstacle>& obs, const Footprint& f,
                           const Pose2& pose) {
  if (f.is_disk()) return reference_point_clearance(b, obs, pose.position()) - f.radius;
  const auto corners = std::get<OrientedBox>(f.at(pose)).corners();
  const std::vector<Vec2> r(corners.begin(), corners.end());
  double d = std::numeric_limits<double>::infinity();
  for (const Vec2& c : r) d = std::min(d, reference_wall_distance(b, c));
  for (const auto& o : obs) {
    if (const auto* c = std::get_if<Circle>(&o.shape)) {
      double e = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < 4; ++i) e = std::min(e, point_segment_distance(c->center, r[i], r[(i + 1) % 4]));
      d = std::min(d, (polygon_contains(r, c->center) ? -e : e) - c->radius);
      continue;
    }
    const std::vector<Vec2> v = shape_vertices(o.shape);
    bool overlap = polygon_contains(v, r[0]) || polygon_contains(r, v[0]);
    double e = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < 4 && !overlap; ++i) {
      for (size_t j = 0; j < v.size(); ++j) {
        const Vec2 &a = r[i], &a2 = r[(i + 1) % 4], &c = v[j], &c2 = v[(j + 1) % v.size()];
        if (segments_intersect(a, a2, c, c2)) {
          overlap = true;
          break;
        }
        e = std::min({e, point_segment_distance(a, c, c2), point_segment_distance(c, a, a2)});
      }
    }
    d = std::min(d, overlap ? -1.0 : e);
  }
  return d;
}

Pose2 interpolate(const Pose2& a, const Pose2& b, double t) {
  const double turn = wrap_angle(b.heading - a.heading);
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.heading + t * turn};
}

// Dense sampling of a motion. Samples are at most 1e-4 m apart (in the displacement of any
// footprint point), and closer to 1e-4 m wherever the clearance is small: far from
// obstacles a sample with clearance c lets the next one be c / 2 away, as all points between
// then keep clearance >= c / 2. Returns the least sampled clearance (stopping at the first
// colliding sample).
double reference_motion_clearance(const Bounds2& b, const std::vector<StaticObstacle>& obs,
                                  const Footprint& f, const Pose2& from, const Pose2& to) {
  const double rho = f.bounding_radius();
  const double sweep =
      (to.position() - from.position()).norm() + rho * std::abs(wrap_angle(to.heading - from.heading));
  double least = std::numeric_limits<double>::infinity();
  for (double t = 0.0;;) {
    const double c = reference_clearance(b, obs, f, interpolate(from, to, t));
    least = std::min(least, c);
    if (t >= 1.0 || sweep == 0.0 || c < -kExact) break;  // a colliding sample settles it
    t = std::min(1.0, t + std::max(1e-4, 0.5 * c) / sweep);
  }
  return least;
}

// ---- closed-form cases ---------------------------------------------------------------------

TEST(CollisionWorld, DiskCircleClearanceIsCentreDistanceMinusRadii) {
  const CollisionWorld world(kBounds, Footprint::disk(0.5), {circle({10, 10}, 1.0)});
  EXPECT_NEAR(world.clearance({13.0, 10.0, 0.0}), 3.0 - 1.5, kExact);
  EXPECT_NEAR(world.clearance({10.0 + 0.6, 10.0 + 0.8, 2.0}), 1.0 - 1.5, kExact);  // penetration
  EXPECT_NEAR(world.clearance({10.0 + 1.5, 10.0, 0.0}), 0.0, kExact);
  EXPECT_TRUE(world.is_valid({10.0 + 1.5 + 1e-9, 10.0, 0.0}));
  EXPECT_FALSE(world.is_valid({10.0 + 1.5 - 1e-9, 10.0, 0.0}));
  EXPECT_TRUE(world.is_valid({13.0, 10.0, 0.0}, 1.5 - 1e-9));
  EXPECT_FALSE(world.is_valid({13.0, 10.0, 0.0}, 1.5 + 1e-9));
}

TEST(CollisionWorld, DiskBoxClearanceMatchesRectangleDistance) {
  // Box 4 x 2 at (10, 10) turned by 0.3 rad; distances in its own frame are closed-form.
  const double heading = 0.3;
  const CollisionWorld world(kBounds, Footprint::disk(0.5), {box({10, 10}, 4.0, 2.0, heading)});
  auto world_point = [&](double u, double v) -> Vec2 {
    return Vec2(10, 10) + u * heading_vector(heading) + v * heading_vector(heading + M_PI / 2);
  };
  const Vec2 beside = world_point(0.5, 1.0 + 2.0);        // 2 m off the long side
  const Vec2 corner = world_point(2.0 + 0.3, 1.0 + 0.4);  // 0.5 m off a corner
  EXPECT_NEAR(world.clearance({beside.x(), beside.y(), 0.0}), 2.0 - 0.5, kGjk);
  EXPECT_NEAR(world.clearance({corner.x(), corner.y(), 0.0}), 0.5 - 0.5, kGjk);
  const Vec2 inside = world_point(1.2, 0.7);  // 0.3 m inside the long side
  EXPECT_NEAR(world.clearance({inside.x(), inside.y(), 0.0}), -0.3 - 0.5, kExact);
  const Vec2 grazing = world_point(0.0, 1.5);
  const Vec2 normal = heading_vector(heading + M_PI / 2);
  const Vec2 out = grazing + 1e-9 * normal, in = grazing - 1e-9 * normal;
  EXPECT_TRUE(world.is_valid({out.x(), out.y(), 0.0}));
  EXPECT_FALSE(world.is_valid({in.x(), in.y(), 0.0}));
}

TEST(CollisionWorld, CapsuleMotionPassesCircleAtExactDistance) {
  const CollisionWorld world(kBounds, Footprint::disk(0.5), {circle({10, 10}, 1.0)});
  for (double offset : {1e-9, 1e-6, 0.1}) {
    const double y = 10.0 + 1.5 + offset;
    EXPECT_TRUE(world.is_motion_valid({5, y, 0}, {15, y, 0})) << offset;
    EXPECT_FALSE(world.is_motion_valid({5, 10.0 + 1.5 - offset, 0}, {15, 10.0 + 1.5 - offset, 0})) << offset;
    // Margins fold into the capsule radius.
    EXPECT_TRUE(world.is_motion_valid({5, y + 0.2, 0}, {15, y + 0.2, 0}, 0.2)) << offset;
    EXPECT_FALSE(world.is_motion_valid({5, y + 0.2 - 2 * offset, 0}, {15, y + 0.2 - 2 * offset, 0}, 0.2))
        << offset;
  }
  // Stopping short: the end cap decides (distance from (8.5 - d, 10) to the circle is 1.5 + d).
  EXPECT_TRUE(world.is_motion_valid({2, 10, 0}, {8.5 - 1e-9, 10, 0}));
  EXPECT_FALSE(world.is_motion_valid({2, 10, 0}, {8.5 + 1e-9, 10, 0}));
  // Both ends clear, the middle crosses: no sampling gap.
  EXPECT_TRUE(world.is_valid({5, 10, 0}) && world.is_valid({15, 10, 0}));
  EXPECT_FALSE(world.is_motion_valid({5, 10, 0}, {15, 10, 0}));
}

TEST(CollisionWorld, CapsuleMotionPassesBoxAndRotatedCornerAtExactDistance) {
  // Axis-aligned box [9, 11] x [9, 11] and a diamond with its top corner at (15, 10 + sqrt 2).
  const CollisionWorld world(kBounds, Footprint::disk(0.5),
                             {box({10, 10}, 2.0, 2.0, 0.0), box({15, 10}, 2.0, 2.0, M_PI / 4)});
  for (double offset : {1e-9, 1e-6}) {
    const double above_box = 11.5 + offset, below_box = 11.5 - offset;
    EXPECT_TRUE(world.is_motion_valid({6, above_box, 0}, {12, above_box, 0})) << offset;
    EXPECT_FALSE(world.is_motion_valid({6, below_box, 0}, {12, below_box, 0})) << offset;
    const double above_corner = 10.0 + std::sqrt(2.0) + 0.5 + offset;
    const double below_corner = 10.0 + std::sqrt(2.0) + 0.5 - offset;
    EXPECT_TRUE(world.is_motion_valid({13, above_corner, 0}, {17, above_corner, 0})) << offset;
    EXPECT_FALSE(world.is_motion_valid({13, below_corner, 0}, {17, below_corner, 0})) << offset;
  }
  // A diagonal motion grazing the box corner (11, 11): closest approach = offset along the normal.
  const Vec2 n = Vec2(1, 1).normalized(), t(-n.y(), n.x());
  for (double offset : {1e-6, -1e-6}) {
    const Vec2 c = Vec2(11, 11) + (0.5 + offset) * n;
    const Vec2 a = c - 2.0 * t, b = c + 2.0 * t;
    EXPECT_EQ(world.is_motion_valid({a.x(), a.y(), 0}, {b.x(), b.y(), 0}), offset > 0) << offset;
  }
}

TEST(CollisionWorld, PointClearanceIsExactSignedDistance) {
  const std::vector<StaticObstacle> obs = {circle({14, 9}, 1.0), box({14, 3}, 4.0, 2.0, 0.5), u_shape()};
  const Bounds2 bounds{Vec2(0, 0), Vec2(20, 12)};
  const CollisionWorld world(bounds, Footprint::disk(0.1), obs);
  EXPECT_NEAR(world.point_clearance({14, 10.5}), 0.5, 1e-12);
  EXPECT_NEAR(world.point_clearance({14, 9.25}), -0.75, 1e-12);
  EXPECT_NEAR(world.point_clearance({19.5, 11}), 0.5, 1e-12);              // right wall
  EXPECT_NEAR(world.point_clearance({21, 6}), -1.0, 1e-12);                // outside the bounds
  EXPECT_NEAR(world.point_clearance({5, 7}), 1.0, 1e-12);                  // in the U's notch
  EXPECT_NEAR(world.point_clearance({5, 3.5}), -0.5, 1e-12);               // in the U's base
  EXPECT_NEAR(world.point_clearance({3, 6}), -std::min(1.0, 2.0), 1e-12);  // in the U's left arm
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-1, 21), uy(-1, 13);
  for (int i = 0; i < 2000; ++i) {
    const Vec2 p(ux(rng), uy(rng));
    EXPECT_NEAR(world.point_clearance(p), reference_point_clearance(bounds, obs, p), 1e-12) << p.transpose();
  }
}

TEST(CollisionWorld, WallsBoundTheWholeFootprint) {
  const CollisionWorld disk(kBounds, Footprint::disk(0.5), {});
  EXPECT_TRUE(disk.is_valid({0.5, 10, 0}));
  EXPECT_FALSE(disk.is_valid({0.5 - 1e-9, 10, 0}));
  EXPECT_TRUE(disk.is_valid({0.8, 10, 0}, 0.3 - 1e-9));
  EXPECT_FALSE(disk.is_valid({0.8, 10, 0}, 0.3 + 1e-9));
  EXPECT_NEAR(disk.clearance({1.5, 19.0, 0}), 0.5, kExact);
  EXPECT_NEAR(disk.clearance({10, 20.25, 0}), -0.75, kExact);
  EXPECT_TRUE(disk.is_motion_valid({1, 1, 0}, {19.5, 19.5, 0}));
  EXPECT_FALSE(disk.is_motion_valid({1, 1, 0}, {19.5 + 1e-9, 19.5, 0}));

  // Rectangle 2 x 1 whose centre is 0.5 m ahead of the reference point, turned 90 degrees:
  // it spans x in [9.5, 10.5], y in [10 - 0.5, 10 + 1.5] about reference (10, 10).
  const CollisionWorld rect(kBounds, Footprint::rectangle(2.0, 1.0, {0.5, 0.0}), {});
  EXPECT_NEAR(rect.clearance({10, 18.5, M_PI / 2}), 0.0, kExact);
  EXPECT_NEAR(rect.clearance({10, 19.0, M_PI / 2}), -0.5, kExact);
  EXPECT_NEAR(rect.clearance({10, 0.7, M_PI / 2}), 0.2, kExact);
  EXPECT_TRUE(rect.is_valid({10, 18.5, M_PI / 2}));
  EXPECT_FALSE(rect.is_valid({10, 18.5 + 1e-9, M_PI / 2}));
  // Turning in place from 90 to 0 degrees sweeps a corner higher than either end pose reaches.
  // The corner (1.5, 0.5) in the body frame rises to 1.58 m above the reference point at
  // 71.6 degrees, more than at either end (1.5 m at 90, 0.5 m at 0).
  EXPECT_TRUE(rect.is_valid({10, 18.45, M_PI / 2}) && rect.is_valid({10, 18.45, 0.0}));
  EXPECT_FALSE(rect.is_motion_valid({10, 18.45, M_PI / 2}, {10, 18.45, 0.0}));
  EXPECT_TRUE(rect.is_motion_valid({10, 10, M_PI / 2}, {10, 10, 0.0}));
}

TEST(CollisionWorld, NonConvexPolygonNotchIsFree) {
  const CollisionWorld world(kBounds, Footprint::disk(0.4), {u_shape()});
  EXPECT_TRUE(world.is_valid({5, 6, 0}));     // in the notch
  EXPECT_FALSE(world.is_valid({5, 3, 0}));    // in the base
  EXPECT_FALSE(world.is_valid({3, 6, 0}));    // in the left arm
  EXPECT_FALSE(world.is_valid({5, 4.3, 0}));  // disk overlapping the notch floor
  EXPECT_NEAR(world.clearance({5, 6, 0}), 1.0 - 0.4, kGjk);
  // Above the notch the nearest points are the arms' inner top corners (4, 8) and (6, 8).
  EXPECT_NEAR(world.clearance({5, 9, 0}), std::sqrt(2.0) - 0.4, kGjk);
  EXPECT_TRUE(world.is_motion_valid({5, 5, 0}, {5, 12, 0}));   // out through the opening
  EXPECT_FALSE(world.is_motion_valid({5, 6, 0}, {10, 6, 0}));  // through the right arm
  // Inside a non-convex obstacle the depth is that into the deepest convex piece: between the
  // disk radius and the true depth (1 m to the base's edges, plus the radius).
  EXPECT_LE(world.clearance({5, 3, 0}), -0.4 + kExact);
  EXPECT_GE(world.clearance({5, 3, 0}), -1.4 - kExact);
  EXPECT_NEAR(world.clearance({6.2, 6, 0}), -0.2 - 0.4, kExact);  // 0.2 m into the right arm
}

TEST(CollisionWorld, RotatedBoxesAgainstRectangleRobot) {
  // Robot 2 x 1 at the origin frame (10, 10), heading 0: spans x in [9, 11]. A unit square
  // turned 45 degrees whose left corner is at x = 11 + d.
  const double half_diag = std::sqrt(0.5);
  for (double d : {0.3, 1e-3, -1e-3, -0.2}) {
    const CollisionWorld world(kBounds, Footprint::rectangle(2.0, 1.0),
                               {box({11.0 + d + half_diag, 10.0}, 1.0, 1.0, M_PI / 4)});
    EXPECT_EQ(world.is_valid({10, 10, 0}), d > 0) << d;
    EXPECT_NEAR(world.clearance({10, 10, 0}), d, d > 0 ? kGjk : kExact) << d;
    EXPECT_EQ(world.is_valid({10, 10, 0}, 0.1), d >= 0.1) << d;
  }
}

TEST(CollisionWorld, RectangleTranslationSweepsTheHull) {
  // A 2 x 1 robot moving diagonally past a small circle that neither end pose touches.
  const CollisionWorld world(kBounds, Footprint::rectangle(2.0, 1.0), {circle({10, 10}, 0.2)});
  EXPECT_TRUE(world.is_valid({7, 7, 0}) && world.is_valid({13, 13, 0}));
  EXPECT_FALSE(world.is_motion_valid({7, 7, 0}, {13, 13, 0}));
  // Passing just above: the top edge y = cy + 0.5 at x in [cx - 1, cx + 1] vs the circle.
  EXPECT_TRUE(world.is_motion_valid({5, 10.7 + 1e-9, 0}, {15, 10.7 + 1e-9, 0}));
  EXPECT_FALSE(world.is_motion_valid({5, 10.7 - 1e-9, 0}, {15, 10.7 - 1e-9, 0}));
  EXPECT_TRUE(world.is_motion_valid({5, 10.8, 0}, {15, 10.8, 0}, 0.1 - 1e-9));
  EXPECT_FALSE(world.is_motion_valid({5, 10.8, 0}, {15, 10.8, 0}, 0.1 + 1e-9));
}

TEST(CollisionWorld, InvalidInputThrows) {
  EXPECT_THROW(CollisionWorld(kBounds, Footprint::disk(0.0), {}), std::invalid_argument);
  EXPECT_THROW(CollisionWorld(kBounds, Footprint::rectangle(1.0, -1.0), {}), std::invalid_argument);
  EXPECT_THROW(CollisionWorld(Bounds2{Vec2(0, 0), Vec2(0, 5)}, Footprint::disk(1.0), {}),
               std::invalid_argument);
  EXPECT_THROW(CollisionWorld(kBounds, Footprint::disk(1.0), {circle({1, 1}, -1.0)}), std::invalid_argument);
  EXPECT_THROW(CollisionWorld(kBounds, Footprint::disk(1.0), {box({1, 1}, 1.0, 0.0, 0.0)}),
               std::invalid_argument);
  // A bow tie is not simple.
  EXPECT_THROW(CollisionWorld(kBounds, Footprint::disk(1.0), {polygon({{0, 0}, {2, 2}, {2, 0}, {0, 2}})}),
               std::invalid_argument);
  try {
    CollisionWorld(kBounds, Footprint::disk(1.0),
                   {circle({1, 1}, 1.0), {Polygon{{{0, 0}, {1, 1}}}, "wedge"}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 1 ('wedge')"), std::string::npos) << e.what();
  }
}

TEST(CollisionWorld, MovedWorldKeepsAnswering) {
  Scene scene;
  scene.bounds = kBounds;
  scene.robot = Footprint::disk(0.5);
  scene.obstacles = {circle({10, 10}, 1.0), u_shape()};
  CollisionWorld original(scene);
  CollisionWorld moved(std::move(original));
  EXPECT_FALSE(moved.is_valid({10, 10, 0}));
  EXPECT_TRUE(moved.is_valid({5, 6, 0}));
  EXPECT_NEAR(moved.clearance({13, 10, 0}), 1.5, kExact);
  CollisionWorld assigned(kBounds, Footprint::rectangle(1, 1), {});
  assigned = std::move(moved);
  EXPECT_TRUE(assigned.robot().is_disk());
  EXPECT_EQ(assigned.obstacles().size(), 2u);
  EXPECT_FALSE(assigned.is_motion_valid({5, 6, 0}, {15, 10, 0}));
  EXPECT_TRUE(assigned.is_motion_valid({12, 12, 0}, {15, 15, 0}));
}

TEST(CollisionWorld, AnswersDoNotLeakBetweenWorlds) {
  // region_valid remembers the last blocking piece per thread: a world built where a freed one
  // lived, with other obstacles, must not be answered with the old world's piece.
  for (int i = 0; i < 40; ++i) {
    const bool left = i % 2 == 0;
    Scene scene;
    scene.bounds = kBounds;
    scene.robot = Footprint::disk(0.5);
    scene.obstacles = {circle(left ? Vec2{5, 10} : Vec2{15, 10}, 1.0)};
    auto world = std::make_unique<CollisionWorld>(scene);
    // Blocked by this world's circle only; the other world's circle would block the other motion.
    EXPECT_FALSE(world->is_motion_valid({left ? 5.0 : 15.0, 5, 0}, {left ? 5.0 : 15.0, 15, 0})) << i;
    EXPECT_TRUE(world->is_motion_valid({left ? 15.0 : 5.0, 5, 0}, {left ? 15.0 : 5.0, 15, 0})) << i;
  }
}

TEST(CollisionWorld, ConcurrentQueriesAgreeWithSerialOnes) {
  const CollisionWorld world(kBounds, Footprint::disk(0.4),
                             {circle({5, 5}, 1.0), box({12, 6}, 3.0, 1.0, 0.4), u_shape()});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 20);
  std::vector<std::pair<Pose2, Pose2>> motions(2000);
  for (auto& m : motions) m = {{u(rng), u(rng), 0}, {u(rng), u(rng), 0}};
  std::vector<char> serial(motions.size());
  for (size_t i = 0; i < motions.size(); ++i)
    serial[i] = world.is_motion_valid(motions[i].first, motions[i].second);
  std::vector<char> parallel(motions.size());
  std::vector<double> clear_serial(motions.size()), clear_parallel(motions.size());
  for (size_t i = 0; i < motions.size(); ++i) clear_serial[i] = world.clearance(motions[i].first);
  std::vector<std::thread> threads;
  for (size_t k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      for (size_t i = k; i < motions.size(); i += 4) {
        parallel[i] = world.is_motion_valid(motions[i].first, motions[i].second);
        clear_parallel[i] = world.clearance(motions[i].first);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(serial, parallel);
  EXPECT_EQ(clear_serial, clear_parallel);
}

// ---- brute-force cross-checks against dense sampling ----------------------------------------

// A seeded random scene: circles, turned boxes, convex polygons and star-shaped (mostly
// non-convex) polygons.
std::vector<StaticObstacle> random_obstacles(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(1.0, 19.0), size(0.3, 1.8), angle(-M_PI, M_PI), unit(0.0, 1.0);
  std::vector<StaticObstacle> obs;
  for (int i = 0; i < 16; ++i) {
    const Vec2 c(pos(rng), pos(rng));
    switch (i % 4) {
      case 0:
        obs.push_back(circle(c, size(rng)));
        break;
      case 1:
        obs.push_back(box(c, 2 * size(rng), size(rng), angle(rng)));
        break;
      case 2: {  // convex: points on a circle at sorted random angles
        std::vector<double> a(6);
        for (double& x : a) x = angle(rng);
        std::sort(a.begin(), a.end());
        const double r = size(rng);
        std::vector<Vec2> v;
        for (double x : a) v.push_back(c + r * heading_vector(x));
        obs.push_back(polygon(v));
        break;
      }
      default: {  // star-shaped: evenly spaced angles, random radii
        std::vector<Vec2> v;
        const double r = size(rng);
        for (int k = 0; k < 7; ++k)
          v.push_back(c + r * (0.35 + 0.65 * unit(rng)) * heading_vector(2 * M_PI * k / 7));
        obs.push_back(polygon(v));
      }
    }
  }
  return obs;
}

struct CrossCheckCounts {
  int valid = 0, invalid = 0;
};

void cross_check_poses(const Footprint& robot, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto obs = random_obstacles(rng);
  const CollisionWorld world(kBounds, robot, obs);
  std::uniform_real_distribution<double> pos(-0.5, 20.5), angle(-M_PI, M_PI);
  CrossCheckCounts counts;
  for (int i = 0; i < 3000; ++i) {
    const Pose2 p{pos(rng), pos(rng), angle(rng)};
    const double ref = reference_clearance(kBounds, obs, robot, p);
    const bool valid = world.is_valid(p);
    if (std::abs(ref) > kGjk) {
      EXPECT_EQ(valid, ref > 0) << "pose " << p.x << " " << p.y << " " << p.heading << " ref " << ref;
    }
    if (std::abs(ref) > kGjk) {
      EXPECT_EQ(world.clearance(p) > 0, valid) << p.x << " " << p.y;
    }
    if (ref > 0) {
      EXPECT_NEAR(world.clearance(p), ref, kGjk) << p.x << " " << p.y << " " << p.heading;
    }
    (valid ? counts.valid : counts.invalid)++;
  }
  // The scene must exercise both outcomes.
  EXPECT_GT(counts.valid, 500);
  EXPECT_GT(counts.invalid, 500);
}

// exact valid => every dense sample valid; dense samples clear by more than `sure_margin`
// => exact valid.
void cross_check_motions(const Footprint& robot, double max_turn, double sure_margin, uint64_t seed,
                         int motions) {
  std::mt19937_64 rng(seed);
  const auto obs = random_obstacles(rng);
  const CollisionWorld world(kBounds, robot, obs);
  std::uniform_real_distribution<double> pos(0.0, 20.0), step(-2.5, 2.5), angle(-M_PI, M_PI),
      turn(-max_turn, max_turn);
  CrossCheckCounts counts;
  int sure = 0;
  for (int i = 0; i < motions; ++i) {
    const Pose2 a{pos(rng), pos(rng), angle(rng)};
    const Pose2 b{a.x + step(rng), a.y + step(rng), a.heading + turn(rng)};
    const bool valid = world.is_motion_valid(a, b);
    const double ref = reference_motion_clearance(kBounds, obs, robot, a, b);
    if (valid) {
      EXPECT_GT(ref, -kExact) << "exact valid, sample collides: " << i;
    }
    if (ref > sure_margin) {
      ++sure;
      EXPECT_TRUE(valid) << "samples clear by " << ref << " but exact rejects: " << i;
    }
    (valid ? counts.valid : counts.invalid)++;
  }
  EXPECT_GT(counts.valid, motions / 10);
  EXPECT_GT(counts.invalid, motions / 10);
  EXPECT_GT(sure, motions / 10);
}

TEST(CollisionWorldCrossCheck, DiskPoses) { cross_check_poses(Footprint::disk(0.45), 1); }
TEST(CollisionWorldCrossCheck, RectanglePoses) {
  cross_check_poses(Footprint::rectangle(1.2, 0.7, {0.3, 0.0}), 2);
}

// Samples with clearance c leave up to min(c / 2, 1e-4) unseen, so "clear by 2e-3" means the
// true clearance is at least 1e-3.
TEST(CollisionWorldCrossCheck, DiskMotions) {
  cross_check_motions(Footprint::disk(0.45), 0.0, 2e-3, 3, 1500);
}
// Thin walls and a small robot: the cells wholly inside the grown walls decide most blocked
// motions without an exact test, so wrong cells would show here as motions rejected although
// every sample clears (or accepted although one collides).
TEST(CollisionWorldCrossCheck, DiskMotionsAmongThinWalls) {
  for (const double radius : {0.2, 0.05}) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> pos(1.0, 19.0), thickness(0.02, 0.2), length(1.0, 8.0),
        angle(-M_PI, M_PI);
    std::vector<StaticObstacle> walls;
    for (int i = 0; i < 14; ++i)
      walls.push_back(box({pos(rng), pos(rng)}, length(rng), thickness(rng), angle(rng)));
    walls.push_back(circle({10, 10}, 0.3));
    const CollisionWorld world(kBounds, Footprint::disk(radius), walls);
    std::uniform_real_distribution<double> start(0.0, 20.0), step(-3.0, 3.0);
    int valid = 0, sure = 0;
    for (int i = 0; i < 1500; ++i) {
      const Pose2 a{start(rng), start(rng), 0.0};
      const Pose2 b{a.x + step(rng), a.y + step(rng), 0.0};
      const bool exact = world.is_motion_valid(a, b);
      const double ref = reference_motion_clearance(kBounds, walls, Footprint::disk(radius), a, b);
      if (exact) {
        EXPECT_GT(ref, -kExact) << "r " << radius << " motion " << i;
      }
      if (ref > 2e-3) {
        ++sure;
        EXPECT_TRUE(exact) << "r " << radius << " motion " << i << " clears by " << ref;
      }
      valid += exact;
    }
    EXPECT_GT(valid, 150);
    EXPECT_LT(valid, 1350);
    EXPECT_GT(sure, 150);
  }
}

// Motions along a wall, just outside and just inside the robot's reach of it: they pass next
// to (and, inside, through) the cells deep in the grown wall.
TEST(CollisionWorld, MotionsGrazingAWallAreDecidedExactly) {
  const double r = 0.2;
  const CollisionWorld world(kBounds, Footprint::disk(r), {box({10, 10}, 8.0, 0.2, 0.0)});
  for (const double gap : {1e-7, -1e-7}) {
    for (int i = 0; i <= 20; ++i) {
      const double y = 10.1 + r + gap;  // the wall's top face is at y = 10.1
      const Pose2 a{6.0 + 0.05 * i, y, 0.0}, b{14.0 - 0.05 * i, y, 0.0};
      EXPECT_EQ(world.is_motion_valid(a, b), gap > 0) << "gap " << gap << " i " << i;
      // Across the wall: always blocked.
      EXPECT_FALSE(world.is_motion_valid(Pose2{7.0 + 0.3 * i, 8.0, 0.0}, Pose2{7.5 + 0.2 * i, 12.0, 0.0}));
    }
  }
}

TEST(CollisionWorldCrossCheck, RectangleTranslations) {
  cross_check_motions(Footprint::rectangle(1.2, 0.7, {0.3, 0.0}), 0.0, 2e-3, 4, 800);
}
// Turning: the cover adds up to sqrt(2) * 1e-3 m of slack, so the converse needs a wider margin.
TEST(CollisionWorldCrossCheck, RectangleTurningMotions) {
  cross_check_motions(Footprint::rectangle(1.2, 0.7, {0.3, 0.0}), 1.5, 4e-3, 5, 800);
}

}  // namespace
}  // namespace amrrt
