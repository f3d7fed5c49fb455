#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "amrrt/path_planning/guided_dubins_path.hpp"

namespace amrrt {
namespace {

constexpr double kCarCurvature = 0.2534;  // tan(0.6) / 2.7

// A passenger car about its rear axle.
Footprint car() { return Footprint::rectangle(4.5, 1.8, Vec2(1.35, 0.0)); }

// A road of `width` metres: east along y in [0, width] to x = 40, then north along x in
// [40 - width, 40] — an L with a square outer corner, walls everywhere else.
CollisionWorld l_road(double width) {
  std::vector<StaticObstacle> walls;
  walls.push_back(
      {OrientedBox{Vec2(20.0 - 0.5 * width, 30.0 + 0.5 * width), 40.0 - width, 60.0 - width, 0.0}, "inside"});
  return CollisionWorld(Bounds2{Vec2(0, 0), Vec2(40, 60)}, car(), walls);
}

// Independent checks of a returned path: the footprint at poses every centimetre (exact pose
// test, not the swept-motion certificate the planner used), and the curvature of the sampled
// positions by three-point circumradius.
void expect_drivable(const CollisionWorld& world, const ArcPath& path, double max_curvature) {
  ASSERT_FALSE(path.empty());
  const double length = arc_path_length(path);
  std::vector<Pose2> poses;
  for (double s = 0.0; s <= length; s += 0.01) poses.push_back(arc_path_pose_at(path, s));
  int collisions = 0;
  for (const Pose2& p : poses) collisions += world.is_valid(p) ? 0 : 1;
  EXPECT_EQ(collisions, 0);
  double worst = 0.0;
  for (std::size_t i = 10; i + 10 < poses.size(); i += 5) {
    const Vec2 a = poses[i - 10].position(), b = poses[i].position(), c = poses[i + 10].position();
    const double area2 = std::abs(cross(b - a, c - a));
    worst = std::max(worst, 2.0 * area2 / ((b - a).norm() * (c - b).norm() * (c - a).norm()));
  }
  EXPECT_LE(worst, max_curvature * 1.01);
  // G1: every piece starts where the previous one ended, heading included.
  for (std::size_t i = 1; i < path.size(); ++i) {
    EXPECT_NEAR((path[i].start.position() - path[i - 1].end().position()).norm(), 0.0, 1e-6);
    EXPECT_NEAR(wrap_angle(path[i].start.heading - path[i - 1].end().heading), 0.0, 1e-6);
  }
}

// The car's path along `guide` from `start` to `goal`, in any goal heading.
GuidedDubinsResult car_along(const CollisionWorld& world, const std::vector<Vec2>& guide, const Pose2& start,
                             const Vec2& goal) {
  GuidedDubinsOptions options;
  options.max_curvature = kCarCurvature;
  return plan_guided_dubins_path(world, guide, start, goal, std::nullopt, options);
}

TEST(GuidedDubinsPath, TurnsACarRoundARoadCornerWithinItsCurvature) {
  const CollisionWorld world = l_road(7.0);
  // A guide hugging the inside corner, as a shortest path for a disk would.
  const std::vector<Vec2> guide{{2.0, 2.0}, {32.0, 2.0}, {38.0, 8.0}, {38.0, 50.0}};
  GuidedDubinsOptions options;
  options.max_curvature = kCarCurvature;
  const Pose2 start{2.0, 2.0, 0.0};
  const GuidedDubinsResult r =
      plan_guided_dubins_path(world, guide, start, Vec2(38.0, 50.0), M_PI / 2, options);
  ASSERT_TRUE(r.found) << r.message;
  expect_drivable(world, r.path, kCarCurvature);
  EXPECT_NEAR(r.path.front().start.heading, 0.0, 1e-12);
  const Pose2 end = r.path.back().end();
  EXPECT_NEAR(end.x, 38.0, 1e-6);
  EXPECT_NEAR(end.y, 50.0, 1e-6);
  EXPECT_NEAR(wrap_angle(end.heading - M_PI / 2), 0.0, 1e-6);
  EXPECT_NEAR(r.length, arc_path_length(r.path), 1e-9);
  EXPECT_LT(r.length, 36.0 + 42.0);  // no detours: shorter than the road's outer edge
}

TEST(GuidedDubinsPath, LeavesInTheStartHeadingEvenWhenItPointsAway) {
  const CollisionWorld world(Bounds2{Vec2(0, 0), Vec2(60, 40)}, car(), {});
  const std::vector<Vec2> guide{{30.0, 20.0}, {50.0, 20.0}};
  GuidedDubinsOptions options;
  options.max_curvature = kCarCurvature;
  const Pose2 start{30.0, 20.0, M_PI};  // facing west, the route goes east
  const GuidedDubinsResult r =
      plan_guided_dubins_path(world, guide, start, Vec2(50.0, 20.0), std::nullopt, options);
  ASSERT_TRUE(r.found) << r.message;
  expect_drivable(world, r.path, kCarCurvature);
  EXPECT_NEAR(wrap_angle(r.path.front().start.heading - M_PI), 0.0, 1e-12);
}

TEST(GuidedDubinsPath, SaysWhyWhenTheCornerIsTooTightForTheCar) {
  const CollisionWorld world = l_road(2.4);  // a 2.4 m lane cannot take a 3.95 m turning radius
  const std::vector<Vec2> guide{{2.0, 1.2}, {38.8, 1.2}, {38.8, 50.0}};
  const GuidedDubinsResult r = car_along(world, guide, Pose2{2.0, 1.2, 0.0}, Vec2(38.8, 50.0));
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.timed_out);
  EXPECT_TRUE(r.path.empty());
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.passes, 2);
}

// A guide 1.1 m from a wall, under a cone whose edge is 2.0 m from it: a 1.8 m wide car on the guide
// touches the cone, off it the wall or the cone, so nothing is found; the bottleneck named is the
// guide's point in the gap (the test's own geometry: under the cone, between wall and cone).
TEST(GuidedDubinsPath, NamesTheGapItCannotPass) {
  const Circle cone{Vec2(15.0, 2.5), 0.5};
  const CollisionWorld world(Bounds2{Vec2(0, 0), Vec2(30, 10)}, car(), {{cone, "cone"}});
  const std::vector<Vec2> guide{{3.0, 2.0}, {9.0, 1.1}, {21.0, 1.1}, {25.0, 2.0}};
  const GuidedDubinsResult r = car_along(world, guide, Pose2{3.0, 2.0, 0.0}, Vec2(25.0, 2.0));
  ASSERT_FALSE(r.found);
  EXPECT_FALSE(r.timed_out);
  ASSERT_TRUE(r.bottleneck);
  EXPECT_NEAR(r.bottleneck->x(), cone.center.x(), 0.1);
  EXPECT_NEAR(r.bottleneck->y(), 1.1, 1e-9);
  // Round the cone's north side the same car finds its way: no bottleneck then.
  const std::vector<Vec2> north{{3.0, 2.0}, {9.0, 4.0}, {21.0, 4.0}, {25.0, 2.0}};
  const GuidedDubinsResult free = car_along(world, north, Pose2{3.0, 2.0, 0.0}, Vec2(25.0, 2.0));
  ASSERT_TRUE(free.found) << free.message;
  expect_drivable(world, free.path, kCarCurvature);
  EXPECT_FALSE(free.bottleneck);
}

TEST(GuidedDubinsPath, StopsAtItsDeadline) {
  const CollisionWorld world = l_road(7.0);
  const std::vector<Vec2> guide{{2.0, 2.0}, {32.0, 2.0}, {38.0, 8.0}, {38.0, 50.0}};
  GuidedDubinsOptions options;
  options.max_curvature = kCarCurvature;
  options.deadline = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  const GuidedDubinsResult r =
      plan_guided_dubins_path(world, guide, Pose2{2.0, 2.0, 0.0}, Vec2(38.0, 50.0), std::nullopt, options);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.timed_out);
}

TEST(GuidedDubinsPath, ACollidingStartIsAnswerNotAThrow) {
  const CollisionWorld world = l_road(7.0);
  GuidedDubinsOptions options;
  const GuidedDubinsResult r = plan_guided_dubins_path(
      world, {{20.0, 30.0}, {38.0, 50.0}}, Pose2{20.0, 30.0, 0.0}, Vec2(38.0, 50.0), std::nullopt, options);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.message, "the start pose collides");
}

TEST(GuidedDubinsOptions, ValidateNamesTheField) {
  GuidedDubinsOptions o;
  o.max_curvature = 0.0;
  EXPECT_THROW(
      {
        try {
          o.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("max_curvature"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  o = GuidedDubinsOptions{};
  o.lookahead = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
