// Incremental world updates (CollisionWorld::with_obstacles, ObstacleDistanceField::update) against
// worlds and fields built from scratch with the same obstacles, over seeded random sequences of
// removals, additions and reorderings: every query answers exactly the same at dense sample points.
// obstacles_meeting against the obstacles' own bounding boxes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/path_optimization/obstacle_distance_field.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/grid_map.hpp"

namespace amrrt {
namespace {

const Bounds2 kBounds{{0.0, 0.0}, {16.0, 10.0}};

// A random circle, rotated box or non-convex star polygon, possibly overlapping others or the walls.
StaticObstacle random_obstacle(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(-0.5, 16.5), y(-0.5, 10.5), size(0.2, 2.0), angle(-M_PI, M_PI),
      share(0.4, 1.0);
  const Vec2 c(x(rng), y(rng));
  switch (std::uniform_int_distribution<int>(0, 2)(rng)) {
    case 0:
      return {Circle{c, 0.5 * size(rng)}, "disk"};
    case 1:
      return {OrientedBox{c, size(rng), size(rng), angle(rng)}, "box"};
    default: {
      Polygon star;
      const int n = std::uniform_int_distribution<int>(5, 9)(rng);
      const double r = size(rng);
      for (int k = 0; k < n; ++k)
        star.vertices.push_back(c + share(rng) * r * heading_vector(2.0 * M_PI * k / n));
      return {star, "star"};
    }
  }
}

// The next obstacle list: some removed, some added, sometimes shuffled or with a duplicate.
std::vector<StaticObstacle> edit(std::vector<StaticObstacle> obstacles, std::mt19937_64& rng) {
  const int removals = std::uniform_int_distribution<int>(0, 3)(rng);
  for (int k = 0; k < removals && !obstacles.empty(); ++k)
    obstacles.erase(obstacles.begin() +
                    std::uniform_int_distribution<std::size_t>(0, obstacles.size() - 1)(rng));
  const int additions = std::uniform_int_distribution<int>(0, 3)(rng);
  for (int k = 0; k < additions; ++k) obstacles.push_back(random_obstacle(rng));
  if (std::bernoulli_distribution(0.3)(rng)) std::shuffle(obstacles.begin(), obstacles.end(), rng);
  if (!obstacles.empty() && std::bernoulli_distribution(0.2)(rng)) obstacles.push_back(obstacles.front());
  return obstacles;
}

std::shared_ptr<const OccupancyGrid> random_grid(std::mt19937_64& rng) {
  auto grid = std::make_shared<OccupancyGrid>();
  grid->width = 80;
  grid->height = 50;
  grid->resolution = 0.2;
  grid->occupied.assign(80 * 50, 0);
  std::bernoulli_distribution occupied(0.01);
  for (auto& cell : grid->occupied) cell = occupied(rng);
  return grid;
}

// Every query of `updated` answers exactly as `fresh` at a 0.2 m lattice of poses and along random motions.
void expect_same_answers(const CollisionWorld& updated, const CollisionWorld& fresh, std::mt19937_64& rng) {
  int collisions = 0, free = 0;
  for (double y = -0.3; y <= 10.3; y += 0.2)
    for (double x = -0.3; x <= 16.3; x += 0.2) {
      const Pose2 pose{x, y, 0.3 * x - 0.7 * y};
      const Vec2 p(x, y);
      const bool valid = fresh.is_valid(pose);
      ASSERT_EQ(updated.is_valid(pose), valid) << x << ", " << y;
      ASSERT_EQ(updated.is_valid(pose, 0.15), fresh.is_valid(pose, 0.15)) << x << ", " << y;
      ASSERT_EQ(updated.clearance(pose), fresh.clearance(pose)) << x << ", " << y;
      ASSERT_EQ(updated.point_clearance(p), fresh.point_clearance(p)) << x << ", " << y;
      (valid ? free : collisions)++;
    }
  std::uniform_real_distribution<double> x(0.0, 16.0), y(0.0, 10.0), angle(-M_PI, M_PI), step(-3.0, 3.0);
  for (int k = 0; k < 600; ++k) {
    const Pose2 a{x(rng), y(rng), angle(rng)};
    const Pose2 b{a.x + step(rng), a.y + step(rng), a.heading + 0.3 * step(rng)};
    ASSERT_EQ(updated.is_motion_valid(a, b), fresh.is_motion_valid(a, b)) << k;
    ASSERT_EQ(updated.is_motion_valid(a, b, 0.1), fresh.is_motion_valid(a, b, 0.1)) << k;
  }
  // Both kinds of answer were asked about.
  EXPECT_GT(collisions, 100);
  EXPECT_GT(free, 100);
}

// Even-odd crossings of a ray towards +x.
bool inside_polygon(const std::vector<Vec2>& v, const Vec2& p) {
  bool inside = false;
  for (std::size_t j = v.size() - 1, k = 0; k < v.size(); j = k++)
    if ((v[j].y() > p.y()) != (v[k].y() > p.y()) &&
        p.x() < v[j].x() + (p.y() - v[j].y()) / (v[k].y() - v[j].y()) * (v[k].x() - v[j].x()))
      inside = !inside;
  return inside;
}

// Every obstacle the region surely meets (a circle within its radius of the region; a vertex in the
// region, or one of 11 x 11 points of the region inside the shape) is found; every one found has its
// bounding box (the test's own) within a micrometre of the region.
void expect_meeting(const CollisionWorld& world, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(0.0, 16.0), y(0.0, 10.0), size(0.1, 4.0);
  int surely = 0;
  for (int k = 0; k < 50; ++k) {
    const Vec2 lo(x(rng), y(rng));
    const Bounds2 region{lo, lo + Vec2(size(rng), size(rng))};
    const std::vector<std::size_t> found = world.obstacles_meeting(region);
    ASSERT_TRUE(std::is_sorted(found.begin(), found.end()));
    ASSERT_TRUE(std::adjacent_find(found.begin(), found.end()) == found.end());
    const auto in_region = [&](const Vec2& p) {
      return p.x() >= region.min.x() && p.x() <= region.max.x() && p.y() >= region.min.y() &&
             p.y() <= region.max.y();
    };
    for (std::size_t i = 0; i < world.obstacles().size(); ++i) {
      const Shape& shape = world.obstacles()[i].shape;
      bool sure = false;
      Vec2 box_lo, box_hi;
      if (const auto* c = std::get_if<Circle>(&shape)) {
        const Vec2 nearest = c->center.cwiseMax(region.min).cwiseMin(region.max);
        sure = (nearest - c->center).norm() < c->radius - 1e-6;
        box_lo = c->center - Vec2::Constant(c->radius);
        box_hi = c->center + Vec2::Constant(c->radius);
      } else {
        const std::vector<Vec2> v = shape_vertices(shape);
        box_lo = box_hi = v[0];
        for (const Vec2& q : v) {
          sure = sure || in_region(q);
          box_lo = box_lo.cwiseMin(q);
          box_hi = box_hi.cwiseMax(q);
        }
        for (int a = 0; a <= 10 && !sure; ++a)
          for (int b = 0; b <= 10 && !sure; ++b)
            sure = inside_polygon(v, region.min + Vec2(a * 0.1 * region.width(), b * 0.1 * region.height()));
      }
      const bool present = std::binary_search(found.begin(), found.end(), i);
      surely += sure;
      if (sure) {
        ASSERT_TRUE(present) << "obstacle " << i << " missing, region " << k;
      }
      if (present) {
        ASSERT_TRUE(box_lo.x() <= region.max.x() + 1e-6 && box_hi.x() >= region.min.x() - 1e-6 &&
                    box_lo.y() <= region.max.y() + 1e-6 && box_hi.y() >= region.min.y() - 1e-6)
            << "obstacle " << i << " is far from region " << k;
      }
    }
  }
  EXPECT_GT(surely, 10);
}

void run_sequence(const Footprint& robot, bool with_grid, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::shared_ptr<const OccupancyGrid> grid = with_grid ? random_grid(rng) : nullptr;
  std::vector<StaticObstacle> obstacles;
  for (int k = 0; k < 12; ++k) obstacles.push_back(random_obstacle(rng));
  CollisionWorld world(kBounds, robot, obstacles, grid);
  for (int step = 0; step < 10; ++step) {
    SCOPED_TRACE("seed " + std::to_string(seed) + ", step " + std::to_string(step));
    // Every fourth step replaces nearly everything (the build-from-scratch path of with_obstacles).
    obstacles = step % 4 == 3
                    ? edit(std::vector<StaticObstacle>(obstacles.begin(), obstacles.begin() + 1), rng)
                    : edit(obstacles, rng);
    if (step % 4 == 3)
      for (int k = 0; k < 70; ++k) obstacles.push_back(random_obstacle(rng));
    CollisionWorld next = world.with_obstacles(obstacles);
    EXPECT_EQ(next.shares_parts(world), step % 4 != 3);
    const CollisionWorld fresh(kBounds, robot, obstacles, grid);
    ASSERT_EQ(next.obstacles().size(), obstacles.size());
    for (std::size_t i = 0; i < obstacles.size(); ++i) EXPECT_EQ(next.obstacles()[i].name, obstacles[i].name);
    expect_same_answers(next, fresh, rng);
    expect_meeting(next, rng);
    world = std::move(next);
  }
}

TEST(WorldUpdate, DiskWorldAnswersAsAFreshWorld) {
  for (std::uint64_t seed : {1u, 2u, 3u}) run_sequence(Footprint::disk(0.3), false, seed);
}

TEST(WorldUpdate, RectangleWorldAnswersAsAFreshWorld) {
  for (std::uint64_t seed : {4u, 5u})
    run_sequence(Footprint::rectangle(1.2, 0.6, Vec2(0.3, 0.0)), false, seed);
}

TEST(WorldUpdate, WorldWithAGridLayerAnswersAsAFreshWorld) {
  for (std::uint64_t seed : {6u, 7u}) run_sequence(Footprint::disk(0.25), true, seed);
}

TEST(WorldUpdate, AddedObstaclesAreCheckedAndNamedByTheirIndex) {
  const CollisionWorld world(kBounds, Footprint::disk(0.3), {{Circle{Vec2(3.0, 3.0), 1.0}, "a"}});
  const std::vector<StaticObstacle> bad{{Circle{Vec2(3.0, 3.0), 1.0}, "a"},
                                        {Circle{Vec2(5.0, 5.0), -1.0}, "bad"}};
  try {
    (void)world.with_obstacles(bad);
    FAIL() << "a negative radius was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 1 ('bad')"), std::string::npos) << e.what();
  }
  const std::vector<StaticObstacle> far{{Circle{Vec2(1e9, 0.0), 1.0}, "far"}};
  try {
    (void)world.with_obstacles(far);
    FAIL() << "an obstacle out of range was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[0]"), std::string::npos) << e.what();
  }
  // The world itself is unchanged.
  EXPECT_FALSE(world.is_valid(Pose2{3.0, 3.0, 0.0}));
  EXPECT_EQ(world.obstacles().size(), 1u);
}

// The field updated step by step holds exactly the values of a field built for the same obstacles,
// at every node and between them (the interpolation and its gradient), and the update recomputes
// only part of the nodes.
void run_field_sequence(bool with_grid, double h, double band, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::shared_ptr<const OccupancyGrid> grid = with_grid ? random_grid(rng) : nullptr;
  std::vector<StaticObstacle> obstacles;
  for (int k = 0; k < 14; ++k) obstacles.push_back(random_obstacle(rng));
  auto world = std::make_shared<const CollisionWorld>(kBounds, Footprint::disk(0.3), obstacles, grid);
  ObstacleDistanceField field(*world, h, band, true);
  std::uniform_real_distribution<double> x(-0.3, 16.3), y(-0.3, 10.3);
  int partial = 0;
  for (int step = 0; step < 8; ++step) {
    SCOPED_TRACE("seed " + std::to_string(seed) + ", step " + std::to_string(step));
    obstacles = edit(obstacles, rng);
    auto next = std::make_shared<const CollisionWorld>(world->with_obstacles(obstacles));
    field.update(*world, *next);
    const ObstacleDistanceField fresh(*next, h, band);
    ASSERT_EQ(field.num_nodes(), fresh.num_nodes());
    EXPECT_EQ(field.num_exact_nodes(), fresh.num_exact_nodes());
    if (field.num_updated_nodes() < field.num_nodes() / 2) ++partial;
    for (double py = -0.3; py <= 10.3; py += h)
      for (double px = -0.3; px <= 16.3; px += h) {
        const Vec2 p(px, py);
        ASSERT_EQ(field.distance(p), fresh.distance(p)) << px << ", " << py;
      }
    for (int k = 0; k < 2000; ++k) {
      const Vec2 p(x(rng), y(rng));
      Vec2 g, fg;
      ASSERT_EQ(field.distance(p, &g), fresh.distance(p, &fg)) << p.transpose();
      ASSERT_EQ(g, fg) << p.transpose();
    }
    world = next;
  }
  EXPECT_GE(partial, 4);
}

TEST(WorldUpdate, DistanceFieldUpdateEqualsAFreshField) {
  run_field_sequence(false, 0.1, 0.6, 11);
  run_field_sequence(false, 0.07, 0.4, 12);
}

TEST(WorldUpdate, DistanceFieldUpdateWithAGridLayerEqualsAFreshField) {
  run_field_sequence(true, 0.1, 0.5, 13);
}

TEST(WorldUpdate, AFieldBuiltWithoutUpdatesIsRebuilt) {
  const auto world = std::make_shared<const CollisionWorld>(
      kBounds, Footprint::disk(0.3), std::vector<StaticObstacle>{{Circle{Vec2(4, 4), 1}, ""}});
  const auto next = std::make_shared<const CollisionWorld>(
      world->with_obstacles({{Circle{Vec2(4, 4), 1}, ""}, {Circle{Vec2(9, 6), 0.5}, ""}}));
  ObstacleDistanceField field(*world, 0.1, 0.5);
  field.update(*world, *next);
  EXPECT_EQ(field.num_updated_nodes(), field.num_nodes());
  const ObstacleDistanceField fresh(*next, 0.1, 0.5);
  for (double px = 0.0; px <= 16.0; px += 0.05)
    ASSERT_EQ(field.distance(Vec2(px, 6.0)), fresh.distance(Vec2(px, 6.0)));
}

// An optimizer's field is built without the update state (a one-off plan does not pay for it); after
// keep_field_updatable (what MotionPlanner::prepare calls) the first set_world is an update, not a
// rebuild of every node, and the field equals a fresh optimizer's at dense points.
TEST(WorldUpdate, AnOptimizerKeptUpdatableUpdatesItsFirstChange) {
  const auto world = std::make_shared<const CollisionWorld>(
      kBounds, Footprint::disk(0.3), std::vector<StaticObstacle>{{Circle{Vec2(4, 4), 1}, ""}});
  const auto next = std::make_shared<const CollisionWorld>(
      world->with_obstacles({{Circle{Vec2(4, 4), 1}, ""}, {Circle{Vec2(9, 6), 0.5}, ""}}));
  BSplineOptimizer optimizer(world);
  EXPECT_FALSE(optimizer.distance_field().updatable());
  const double before = optimizer.distance_field().distance(Vec2(6.0, 6.0));
  optimizer.keep_field_updatable();
  ASSERT_TRUE(optimizer.distance_field().updatable());
  EXPECT_EQ(optimizer.distance_field().distance(Vec2(6.0, 6.0)), before);
  optimizer.set_world(next);
  EXPECT_LT(optimizer.distance_field().num_updated_nodes(), optimizer.distance_field().num_nodes());
  BSplineOptimizer not_kept(world);  // without it the first change rebuilds every node
  not_kept.set_world(next);
  EXPECT_EQ(not_kept.distance_field().num_updated_nodes(), not_kept.distance_field().num_nodes());
  const BSplineOptimizer fresh(next);
  for (double py = 0.0; py <= 10.0; py += 0.5)
    for (double px = 0.0; px <= 16.0; px += 0.05)
      ASSERT_EQ(optimizer.distance_field().distance(Vec2(px, py)),
                fresh.distance_field().distance(Vec2(px, py)))
          << px << ", " << py;
}

}  // namespace
}  // namespace amrrt
