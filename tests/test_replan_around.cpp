// The Replanner's local way around slow obstacles (src/pipeline/replan_around.hpp): a nudge into the
// adjacent lane of a straight two-lane corridor past a standing box, judged by the test's own geometry
// (the footprint's corners sampled every few cm against the boxes by separating axes, three-point
// curvature of the points), and no way around when the other lane is closed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "amrrt/pipeline/replanner.hpp"
#include "pipeline/replan_around.hpp"

namespace amrrt::replan {
namespace {

constexpr double kKappaMax = 0.2;  // 1/m: a 5 m turning radius
constexpr double kSpacing = 0.02;  // metres between the previous path's points and the result's samples
const Bounds2 kCorridor{Vec2(0.0, 0.0), Vec2(80.0, 7.0)};  // two 3.5 m lanes, y in [0, 3.5] and [3.5, 7]
// A car, its reference point (rear axle) 1.35 m behind its centre.
const Footprint kCar = Footprint::rectangle(4.5, 1.8, Vec2(1.35, 0.0));
// A car standing in the right lane at x = 30, grown by 1.3 m (as the Replanner's occupancy inflation).
const OrientedBox kStanding{Vec2(30.0, 1.75), 4.5 + 2.6, 1.8 + 2.6, 0.0};
// Roadworks over the left lane, leaving 0.65 m beside the grown standing car: no way past.
const OrientedBox kClosedLane{Vec2(40.0, 5.8), 60.0, 2.4, 0.0};

// The previous path: the right lane's centre line from x = 0 to 70, straight.
std::vector<Vec2> lane_centre() {
  std::vector<Vec2> path;
  for (int i = 0; i <= 3500; ++i) path.emplace_back(i * kSpacing, 1.75);
  return path;
}

// The footprint's corners at a pose, by the test's own rigid transform.
std::array<Vec2, 4> car_corners(const Vec2& p, double heading) {
  const Vec2 u(std::cos(heading), std::sin(heading)), v(-std::sin(heading), std::cos(heading));
  const Vec2 c = p + 1.35 * u;
  return {c - 2.25 * u - 0.9 * v, c + 2.25 * u - 0.9 * v, c + 2.25 * u + 0.9 * v, c - 2.25 * u + 0.9 * v};
}

// Separating axis test of two convex quadrilaterals.
bool overlap(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b) {
  for (const auto* poly : {&a, &b})
    for (int i = 0; i < 4; ++i) {
      const Vec2 e = (*poly)[(i + 1) % 4] - (*poly)[i];
      const Vec2 n(-e.y(), e.x());
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const Vec2& p : a) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const Vec2& p : b) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      if (amax < bmin || bmax < amin) return false;
    }
  return true;
}

std::array<Vec2, 4> box_corners(const OrientedBox& b) {
  return {b.center + Vec2(-0.5 * b.length, -0.5 * b.width), b.center + Vec2(0.5 * b.length, -0.5 * b.width),
          b.center + Vec2(0.5 * b.length, 0.5 * b.width), b.center + Vec2(-0.5 * b.length, 0.5 * b.width)};
}

LocalAround around(const std::vector<OrientedBox>& boxes, const std::vector<StaticObstacle>& pieces) {
  std::vector<StaticObstacle> obstacles;
  for (const OrientedBox& b : boxes) obstacles.push_back(StaticObstacle{b, "box"});
  const CollisionWorld occupied(kCorridor, kCar, obstacles);
  const std::vector<Vec2> path = lane_centre();
  LocalAroundOptions options;
  options.max_curvature = kKappaMax;
  options.lateral_range = 4.0;
  const std::vector<double> curvature(path.size(), 0.0);
  return local_way_around(AroundInput{occupied, pieces, path, curvature, 10.0}, Pose2{10.0, 1.75, 0.0},
                          kSpacing, options);
}

TEST(ReplanAround, NudgesIntoTheFreeLanePastAStandingCarAndRejoinsThePath) {
  const LocalAround r = around({kStanding}, {StaticObstacle{kStanding, "occupancy"}});
  ASSERT_TRUE(r.found) << r.message;
  ASSERT_EQ(r.points.size(), r.curvature.size());
  ASSERT_GE(r.points.size(), 3u);
  // From the start to the previous path's end, rejoining it on its centre line past the standing car.
  EXPECT_NEAR((r.points.front() - Vec2(10.0, 1.75)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.points.back() - Vec2(70.0, 1.75)).norm(), 0.0, 1e-9);
  EXPECT_GT(r.rejoin_s, 30.0 + 0.5 * kStanding.length - 10.0);
  for (const Vec2& p : r.points)
    if (p.x() >= 10.0 + r.rejoin_s) {
      EXPECT_NEAR(p.y(), 1.75, 1e-9) << p.x();
    }
  const std::array<Vec2, 4> standing = box_corners(kStanding);
  double max_y = 0.0, length = 0.0;
  for (std::size_t i = 0; i + 1 < r.points.size(); ++i) {
    const Vec2 d = r.points[i + 1] - r.points[i];
    length += d.norm();
    ASSERT_LE(d.norm(), kSpacing + 1e-9);
    // Every sample (<= 2 cm apart) in the chord's heading, and half-way along it.
    const double heading = std::atan2(d.y(), d.x());
    for (const Vec2& p : {r.points[i], Vec2(r.points[i] + 0.5 * d)}) {
      const std::array<Vec2, 4> car = car_corners(p, heading);
      EXPECT_FALSE(overlap(car, standing)) << "at " << p.transpose();
      for (const Vec2& c : car) EXPECT_TRUE(kCorridor.contains(c)) << "off the road at " << p.transpose();
    }
    max_y = std::max(max_y, r.points[i].y());
    if (i == 0) {
      EXPECT_NEAR(heading, 0.0, 0.02) << "leaves in the start heading";
    }
  }
  EXPECT_GT(max_y, 3.95 + 0.9) << "the car's right side passes the grown standing car";
  EXPECT_NEAR(length, r.length, 1e-4);  // chords of the arcs, a little shorter
  // Curvature by three points ~0.2 m apart (the circle through them), within kappa_max; the headings of
  // consecutive chords turn by no more than kappa_max times their length (G1, no kink).
  for (std::size_t i = 10; i + 10 < r.points.size(); ++i) {
    const Vec2 a = r.points[i - 10], b = r.points[i], c = r.points[i + 10];
    const double cross = (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x();
    const double menger = 2.0 * std::abs(cross) / ((b - a).norm() * (c - b).norm() * (c - a).norm());
    EXPECT_LE(menger, kKappaMax * 1.01) << "at " << b.transpose();
    const Vec2 d0 = r.points[i] - r.points[i - 1], d1 = r.points[i + 1] - r.points[i];
    const double turn =
        std::abs(std::remainder(std::atan2(d1.y(), d1.x()) - std::atan2(d0.y(), d0.x()), 2 * M_PI));
    EXPECT_LE(turn, kKappaMax * std::max(d0.norm(), d1.norm()) * 1.01 + 1e-9) << "at " << b.transpose();
  }
  for (const double k : r.curvature) EXPECT_LE(std::abs(k), kKappaMax * (1.0 + 1e-9));
}

TEST(ReplanAround, FindsNoWayAroundWhenTheOtherLaneIsClosed) {
  const LocalAround r = around({kStanding, kClosedLane}, {StaticObstacle{kStanding, "occupancy"}});
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.timed_out);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.points.empty());
}

TEST(ReplanAround, ReportsAnOccupancyThatDoesNotBlockThePath) {
  const OrientedBox left_lane{Vec2(30.0, 5.6), 4.5, 1.8, 0.0};
  const LocalAround r = around({left_lane}, {StaticObstacle{left_lane, "occupancy"}});
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.message.find("does not block"), std::string::npos) << r.message;
}

TEST(ReplanAround, SCurveLengthMatchesTwoTangentArcs) {
  // Two opposite arcs of radius r, each turning by theta, shift by 2 r (1 - cos theta) over 2 r sin theta:
  // the shift reached over the returned length, by the arcs' endpoints.
  const double r = 1.0 / kKappaMax;
  for (const double offset : {0.5, 1.75, 3.5, 7.0}) {
    const double along = s_curve_length(offset, kKappaMax);
    const double theta = std::asin(std::min(1.0, along / (2.0 * r)));
    EXPECT_NEAR(2.0 * r * (1.0 - std::cos(theta)), offset, 1e-9) << offset;
  }
  EXPECT_NEAR(s_curve_length(12.0, kKappaMax), 2.0 * r, 1e-12) << "past two quarter turns: a straight across";
}

TEST(ReplanAround, TheConfigRejectsALateralRangeOutOfRangeNamingTheField) {
  for (const double range : {-0.1, 100.5, std::nan("")}) {
    ReplannerConfig config;
    config.slow_obstacles.around_lateral_range = range;
    try {
      config.validate();
      ADD_FAILURE() << range << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("slow_obstacles.around_lateral_range"), std::string::npos)
          << e.what();
    }
  }
  ReplannerConfig off;
  off.slow_obstacles.around_lateral_range = 0.0;  // the full search only
  EXPECT_NO_THROW(off.validate());
}

}  // namespace
}  // namespace amrrt::replan
