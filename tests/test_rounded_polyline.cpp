// round_corners: the rounded path checked by the test's own geometry: circumradius curvature of
// consecutive samples against the curvature it reports, tangent continuity, distance from the
// original corner, and the disk robot's clearance from a circle obstacle computed in closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "amrrt/path_optimization/rounded_polyline.hpp"

namespace amrrt {
namespace {

// Curvature of the circle through three points (signed, positive turning left).
double circumcurvature(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double cross = (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x();
  return 2.0 * cross / ((b - a).norm() * (c - b).norm() * (c - a).norm());
}

double turn(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - b;
  return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
}

CollisionWorld empty_world(double robot_radius = 0.1) {
  return CollisionWorld({{-10.0, -10.0}, {10.0, 10.0}}, Footprint::disk(robot_radius), {});
}

TEST(RoundCorners, RightAngleBecomesAnArcOfHalfTheShorterLeg) {
  const CollisionWorld world = empty_world();
  const std::vector<Vec2> path{{0.0, 0.0}, {2.0, 0.0}, {2.0, 1.0}};
  const RoundedPolyline r = round_corners(world, path, 0.02);
  ASSERT_EQ(r.points.size(), r.curvature.size());
  EXPECT_EQ(r.rounded_corners, 1);
  EXPECT_EQ(r.sharp_corners, 0);
  EXPECT_EQ(r.points.front(), path.front());
  EXPECT_EQ(r.points.back(), path.back());
  // Tangent length 0.5 (half the 1 m leg), a 90 degree turn: radius 0.5, curvature +2.
  const double max_kappa = *std::max_element(r.curvature.begin(), r.curvature.end());
  EXPECT_NEAR(max_kappa, 2.0, 1e-9);
  for (std::size_t i = 1; i + 1 < r.points.size(); ++i) {
    const Vec2 &a = r.points[i - 1], &b = r.points[i], &c = r.points[i + 1];
    EXPECT_LE((b - a).norm(), 0.02 + 1e-12);
    // G1: no sample turns by more than the arc between its neighbours does.
    EXPECT_LE(std::abs(turn(a, b, c)), 2.0 * 0.02 + 1e-9) << i;
    // The reported curvature bounds the samples' own (on the arc equal, at a junction half of it).
    const double kappa = circumcurvature(a, b, c);
    EXPECT_LE(std::abs(kappa), std::max(std::abs(r.curvature[i]), 1e-9) * (1.0 + 1e-6) + 1e-9) << i;
    if (std::abs(r.curvature[i - 1]) > 0 && std::abs(r.curvature[i + 1]) > 0) {
      EXPECT_NEAR(kappa, r.curvature[i], 1e-6) << i;
    }
  }
  // The arc cuts the corner by r (sqrt(2) - 1) at its middle: 0.207 m from (2, 0).
  double nearest = 1e9;
  for (const Vec2& q : r.points) nearest = std::min(nearest, (q - Vec2(2.0, 0.0)).norm());
  EXPECT_NEAR(nearest, 0.5 * (std::sqrt(2.0) - 1.0), 2e-3);
}

TEST(RoundCorners, ArcShrinksToKeepClearOfAnObstacleInsideTheCorner) {
  // A disk obstacle just inside the corner: the full arc (radius 1) would pass through it.
  const double robot = 0.1;
  const Circle obstacle{{2.6, 0.45}, 0.2};
  const CollisionWorld world({{-10.0, -10.0}, {10.0, 10.0}}, Footprint::disk(robot), {{obstacle, "post"}});
  const std::vector<Vec2> path{{0.0, 0.0}, {3.0, 0.0}, {3.0, 2.0}};
  const RoundedPolyline r = round_corners(world, path, 0.01);
  EXPECT_EQ(r.rounded_corners, 1);
  for (const Vec2& q : r.points)
    ASSERT_GT((q - obstacle.center).norm(), obstacle.radius + robot) << q.transpose();
  const double max_kappa = *std::max_element(r.curvature.begin(), r.curvature.end());
  EXPECT_GT(max_kappa, 1.0 + 1e-9);  // tighter than the free arc of tangent 1
  // Samples on the polyline's legs stay on them: every point is within the corner's bounding box.
  for (const Vec2& q : r.points) {
    EXPECT_GE(q.x(), -1e-12);
    EXPECT_LE(q.x(), 3.0 + 1e-12);
    EXPECT_GE(q.y(), -1e-12);
  }
}

TEST(RoundCorners, ReversalStaysSharpAndSaysSo) {
  // A turn of (almost) pi has no arc within half of its legs: the vertex is kept, marked.
  const CollisionWorld world = empty_world();
  const std::vector<Vec2> path{{0.0, 0.0}, {2.0, 0.0}, {0.0, 1e-8}};
  const RoundedPolyline r = round_corners(world, path, 0.02);
  EXPECT_EQ(r.sharp_corners, 1);
  EXPECT_EQ(r.rounded_corners, 0);
  const auto corner = std::find(r.points.begin(), r.points.end(), Vec2(2.0, 0.0));
  ASSERT_NE(corner, r.points.end());
  EXPECT_DOUBLE_EQ(r.curvature[static_cast<std::size_t>(corner - r.points.begin())], kSharpCornerCurvature);
}

TEST(RoundCorners, StraightAndTwoPointPathsAreOnlyResampled) {
  const CollisionWorld world = empty_world();
  const RoundedPolyline r = round_corners(world, {{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}, {2.0, 0.0}}, 0.3);
  EXPECT_EQ(r.rounded_corners + r.sharp_corners, 0);
  for (double k : r.curvature) EXPECT_EQ(k, 0.0);
  EXPECT_EQ(r.points.back(), Vec2(2.0, 0.0));
  for (std::size_t i = 1; i < r.points.size(); ++i)
    EXPECT_LE((r.points[i] - r.points[i - 1]).norm(), 0.3 + 1e-12);
}

// The estimate's count in closed form: a corner's first arc has ceil(|turn| max(r / spacing, 1 / 0.05))
// checks, r = tangent / tan(|turn| / 2) with the tangent half the shorter leg; its time is measured
// by two readings of the given clock around the timed checks (here a fake clock, 1 us per reading).
TEST(EstimateRounding, CountsEveryFirstArcsChecksAndTimesThemOnTheGivenClock) {
  const CollisionWorld world = empty_world();
  const std::vector<Vec2> path{{0.0, 0.0}, {1.0, 0.0}, {1.0, 3.0}, {0.0, 3.0}, {0.0, 2.5}};  // arcs apart
  int readings = 0;
  StopCondition fake;
  fake.clock = [&readings] {
    return StopCondition::Clock::time_point{} + std::chrono::microseconds(++readings);
  };
  // Corners 1 and 2: tangent 0.5, radius 0.5, 90 degrees; corner 3: tangent 0.25, radius 0.25.
  const auto steps = [](double radius) { return std::ceil(0.5 * M_PI * std::max(radius / 0.02, 20.0)); };
  const std::size_t expected = static_cast<std::size_t>(2 * steps(0.5) + steps(0.25));
  const RoundingEstimate e = estimate_rounding(world, path, 0.02, fake, 8);
  EXPECT_EQ(e.first_arc_checks, expected);
  EXPECT_EQ(readings, 2);
  EXPECT_DOUBLE_EQ(e.seconds_per_check, 1e-6 / 8.0);
  EXPECT_DOUBLE_EQ(e.seconds(), static_cast<double>(expected) * 1e-6 / 8.0);
  // In an empty world every first arc is free: round_corners then makes exactly these checks, one per
  // sample after each arc's entry (the entry point, and those samples, carry the arc's curvature).
  const RoundedPolyline r = round_corners(world, path, 0.02);
  const auto on_arcs = static_cast<std::size_t>(
      std::count_if(r.curvature.begin(), r.curvature.end(), [](double k) { return k != 0.0; }));
  EXPECT_EQ(on_arcs, expected + 3);
  // Fewer samples than asked for: all of them timed; none asked: no time.
  readings = 0;
  EXPECT_DOUBLE_EQ(estimate_rounding(world, path, 0.02, fake, 100000).seconds_per_check,
                   1e-6 / static_cast<double>(expected + 2));
  EXPECT_EQ(estimate_rounding(world, path, 0.02, fake, 0).seconds_per_check, 0.0);
  EXPECT_THROW(estimate_rounding(world, {{0.0, 0.0}}, 0.02, fake, 8), std::invalid_argument);
}

TEST(RoundCorners, RejectsBadInput) {
  const CollisionWorld world = empty_world();
  EXPECT_THROW(round_corners(world, {{0.0, 0.0}}, 0.1), std::invalid_argument);
  EXPECT_THROW(round_corners(world, {{0.0, 0.0}, {1.0, 0.0}}, 0.0), std::invalid_argument);
  EXPECT_THROW(round_corners(world, {{0.0, 0.0}, {1.0, NAN}}, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
