// Scene value types: Trajectory::pose_at and Footprint, against closed-form values.

#include <gtest/gtest.h>

#include <cmath>

#include "amrrt/scene/scene.hpp"

namespace amrrt {
namespace {

constexpr double kTol = 1e-12;

Trajectory constant_velocity(double start_time, const Pose2& start, const Vec2& velocity) {
  Trajectory t;
  t.kind = Trajectory::Kind::ConstantVelocity;
  t.start_time = start_time;
  t.start = start;
  t.velocity = velocity;
  return t;
}

Trajectory waypoints(const std::vector<Trajectory::Waypoint>& points) {
  Trajectory t;
  t.kind = Trajectory::Kind::Waypoints;
  t.waypoints = points;
  return t;
}

void expect_pose(const Pose2& actual, double x, double y, double heading) {
  EXPECT_NEAR(actual.x, x, kTol);
  EXPECT_NEAR(actual.y, y, kTol);
  EXPECT_NEAR(wrap_angle(actual.heading - heading), 0.0, kTol);
}

TEST(TrajectoryConstantVelocity, StationaryBeforeStartTime) {
  const Trajectory t = constant_velocity(2.0, {1.0, -1.0, 0.4}, {0.5, 2.0});
  expect_pose(t.pose_at(-10.0), 1.0, -1.0, 0.4);
  expect_pose(t.pose_at(0.0), 1.0, -1.0, 0.4);
  expect_pose(t.pose_at(2.0), 1.0, -1.0, 0.4);
}

TEST(TrajectoryConstantVelocity, MovesLinearlyAfterStartTimeAndKeepsHeading) {
  const Trajectory t = constant_velocity(2.0, {1.0, -1.0, 0.4}, {0.5, 2.0});
  expect_pose(t.pose_at(3.0), 1.5, 1.0, 0.4);
  expect_pose(t.pose_at(12.0), 6.0, 19.0, 0.4);
}

TEST(TrajectoryWaypoints, HoldsFirstAndLastPoseOutsideTheirSpan) {
  const Trajectory t = waypoints({{1.0, {0.0, 0.0, 0.1}}, {3.0, {4.0, 2.0, 0.5}}});
  expect_pose(t.pose_at(-5.0), 0.0, 0.0, 0.1);
  expect_pose(t.pose_at(1.0), 0.0, 0.0, 0.1);
  expect_pose(t.pose_at(3.0), 4.0, 2.0, 0.5);
  expect_pose(t.pose_at(100.0), 4.0, 2.0, 0.5);
}

TEST(TrajectoryWaypoints, InterpolatesPositionAndHeadingLinearly) {
  const Trajectory t = waypoints({{0.0, {0.0, 0.0, 0.0}}, {2.0, {4.0, 2.0, 1.0}}, {4.0, {4.0, 6.0, 1.0}}});
  expect_pose(t.pose_at(0.5), 1.0, 0.5, 0.25);
  expect_pose(t.pose_at(2.0), 4.0, 2.0, 1.0);  // exactly at an inner waypoint
  expect_pose(t.pose_at(3.0), 4.0, 4.0, 1.0);
  expect_pose(t.pose_at(3.5), 4.0, 5.0, 1.0);
}

TEST(TrajectoryWaypoints, HeadingTurnsTheShortWayAcrossPi) {
  // From 3.0 to -3.0 rad the short turn is 2 pi - 6 = 0.283 rad counter-clockwise, through pi.
  const Trajectory t = waypoints({{0.0, {0.0, 0.0, 3.0}}, {1.0, {1.0, 0.0, -3.0}}});
  const double turn = 2.0 * M_PI - 6.0;
  expect_pose(t.pose_at(0.5), 0.5, 0.0, 3.0 + 0.5 * turn);
  const double h = t.pose_at(0.25).heading;
  EXPECT_NEAR(h, wrap_angle(3.0 + 0.25 * turn), kTol);
  EXPECT_GE(h, -M_PI);
  EXPECT_LT(h, M_PI);
  // And the other way round: -3.0 to 3.0 turns clockwise through pi.
  const Trajectory back = waypoints({{0.0, {0.0, 0.0, -3.0}}, {1.0, {1.0, 0.0, 3.0}}});
  expect_pose(back.pose_at(0.5), 0.5, 0.0, -3.0 - 0.5 * turn);
}

TEST(TrajectoryWaypoints, HeadingTurnIsNeverMoreThanPi) {
  // 0.1 to 0.1 + 3 pi / 2 is the same as turning -pi / 2.
  const Trajectory t = waypoints({{0.0, {0.0, 0.0, 0.1}}, {2.0, {0.0, 0.0, 0.1 + 1.5 * M_PI}}});
  expect_pose(t.pose_at(1.0), 0.0, 0.0, 0.1 - 0.25 * M_PI);
}

TEST(TrajectoryWaypoints, SingleWaypointIsStationary) {
  const Trajectory t = waypoints({{5.0, {2.0, 3.0, -1.0}}});
  expect_pose(t.pose_at(0.0), 2.0, 3.0, -1.0);
  expect_pose(t.pose_at(5.0), 2.0, 3.0, -1.0);
  expect_pose(t.pose_at(9.0), 2.0, 3.0, -1.0);
}

TEST(Footprint, DiskBoundingRadiusIsItsRadius) {
  EXPECT_DOUBLE_EQ(Footprint::disk(0.3).bounding_radius(), 0.3);
}

TEST(Footprint, RectangleBoundingRadiusReachesTheFarthestCorner) {
  EXPECT_NEAR(Footprint::rectangle(4.0, 2.0).bounding_radius(), std::sqrt(5.0), kTol);
  // Centre 1 ahead and 0.5 to the left: the farthest corner is at (3, 1.5).
  EXPECT_NEAR(Footprint::rectangle(4.0, 2.0, {1.0, 0.5}).bounding_radius(), std::hypot(3.0, 1.5), kTol);
  EXPECT_NEAR(Footprint::rectangle(4.0, 2.0, {-1.0, -0.5}).bounding_radius(), std::hypot(3.0, 1.5), kTol);
}

TEST(Footprint, BoundingRadiusContainsEveryCornerAtAnyPose) {
  const Footprint f = Footprint::rectangle(1.3, 0.7, {0.4, -0.2});
  for (double heading = -3.0; heading < 3.2; heading += 0.37) {
    const Pose2 pose{1.0, 2.0, heading};
    for (const Vec2& c : std::get<OrientedBox>(f.at(pose)).corners())
      EXPECT_LE((c - pose.position()).norm(), f.bounding_radius() + kTol);
  }
}

TEST(Footprint, DiskAtPoseIsACircleAtThePosition) {
  const Shape s = Footprint::disk(0.25).at({1.0, 2.0, 1.2});
  const auto& c = std::get<Circle>(s);
  EXPECT_NEAR(c.center.x(), 1.0, kTol);
  EXPECT_NEAR(c.center.y(), 2.0, kTol);
  EXPECT_DOUBLE_EQ(c.radius, 0.25);
}

TEST(Footprint, RectangleAtPoseRotatesTheCentreOffset) {
  const Footprint f = Footprint::rectangle(2.0, 1.0, {1.0, 0.0});
  const Shape placed = f.at({3.0, 4.0, M_PI / 2});
  const auto& b = std::get<OrientedBox>(placed);
  // Facing +y, the centre 1 m ahead is 1 m up.
  EXPECT_NEAR(b.center.x(), 3.0, kTol);
  EXPECT_NEAR(b.center.y(), 5.0, kTol);
  EXPECT_DOUBLE_EQ(b.length, 2.0);
  EXPECT_DOUBLE_EQ(b.width, 1.0);
  EXPECT_DOUBLE_EQ(b.heading, M_PI / 2);
  // Its corners span x in [2.5, 3.5] and y in [4, 6].
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const Vec2& c : b.corners()) {
    min_x = std::min(min_x, c.x());
    max_x = std::max(max_x, c.x());
    min_y = std::min(min_y, c.y());
    max_y = std::max(max_y, c.y());
  }
  EXPECT_NEAR(min_x, 2.5, kTol);
  EXPECT_NEAR(max_x, 3.5, kTol);
  EXPECT_NEAR(min_y, 4.0, kTol);
  EXPECT_NEAR(max_y, 6.0, kTol);
}

TEST(Footprint, LateralOffsetMovesTheCentreToTheLeft) {
  const Footprint f = Footprint::rectangle(1.0, 1.0, {0.0, 0.5});
  const Shape ahead = f.at({0.0, 0.0, 0.0});
  const auto& b = std::get<OrientedBox>(ahead);
  EXPECT_NEAR(b.center.x(), 0.0, kTol);
  EXPECT_NEAR(b.center.y(), 0.5, kTol);
  const Shape back = f.at({0.0, 0.0, M_PI});
  const auto& turned = std::get<OrientedBox>(back);
  EXPECT_NEAR(turned.center.x(), 0.0, kTol);
  EXPECT_NEAR(turned.center.y(), -0.5, kTol);
}

}  // namespace
}  // namespace amrrt
