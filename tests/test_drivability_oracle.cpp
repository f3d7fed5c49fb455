// The drivability oracle judged on hand-made motions whose verdict is known: each check must pass on a
// motion just inside its limit and fail on one just outside.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drivability_oracle.hpp"

namespace amrrt::oracle {
namespace {

const Footprint kCar = Footprint::rectangle(4.5, 1.8, Vec2(1.35, 0.0));  // rear axle reference

Scene open_scene(const Footprint& robot = kCar) {
  Scene scene;
  scene.bounds = {Vec2(-50, -50), Vec2(50, 50)};
  scene.robot = robot;
  scene.goal_tolerance = 0.5;
  return scene;
}

// Samples every dt seconds at constant speed v along the polyline, heading its direction of travel.
std::vector<TrajectoryPoint> drive(const std::vector<Vec2>& path, double v, double dt = 0.1) {
  std::vector<double> s{0.0};
  for (size_t k = 1; k < path.size(); ++k) s.push_back(s.back() + (path[k] - path[k - 1]).norm());
  std::vector<TrajectoryPoint> out;
  for (int i = 0;; ++i) {
    const double arc = std::min(v * dt * i, s.back());
    size_t k = 0;
    while (k + 2 < path.size() && s[k + 1] < arc) ++k;
    const Vec2 d = path[k + 1] - path[k];
    const Vec2 q = path[k] + d * ((arc - s[k]) / (s[k + 1] - s[k]));
    out.push_back({dt * i, arc, q.x(), q.y(), std::atan2(d.y(), d.x()), 0.0, v, 0.0});
    if (arc >= s.back()) break;
  }
  return out;
}

std::vector<Vec2> arc(double radius, double angle, double spacing) {
  std::vector<Vec2> out;
  const int n = int(std::ceil(radius * angle / spacing));
  for (int i = 0; i <= n; ++i) {
    const double a = angle * i / n;
    out.emplace_back(radius * std::sin(a), radius * (1.0 - std::cos(a)));  // from (0, 0) heading +x, left
  }
  return out;
}

Limits car_limits() {
  Limits l;
  l.max_curvature = std::tan(0.6) / 2.7;
  l.v_max = 8.0;
  l.a_min = -3.0;
  l.a_max = 2.0;
  l.omega_max = 0.5;
  return l;
}

TEST(DrivabilityOracle, RectangleCornerClippingACircleByOneMillimetreCollides) {
  const Pose2 pose{1.0, 2.0, 0.3};
  const Vec2 corner = pose.to_world(Vec2(3.6, 0.9));  // front left
  const Vec2 out = (heading_vector(pose.heading) + heading_vector(pose.heading + M_PI / 2)).normalized();
  const double r = 0.4;
  EXPECT_NEAR(footprint_clearance(kCar, pose, Circle{corner + out * (r - 0.001), r}), -0.001, 1e-9);
  EXPECT_NEAR(footprint_clearance(kCar, pose, Circle{corner + out * (r + 0.001), r}), 0.001, 1e-9);

  // The same along a driven path: the corner reaches the circle at the path's end.
  const std::vector<Vec2> path{{0, 0}, {5, 0}};
  const Vec2 end_corner(5.0 + 3.6, 0.9), diag = Vec2(1, 1).normalized();
  for (double gap : {-0.001, 0.001}) {
    Scene scene = open_scene();
    scene.goal = {5, 0, 0};
    scene.obstacles.push_back({Circle{end_corner + diag * (r + gap), r}, "post"});
    const DrivabilityReport rep = check_motion(scene, path, drive(path, 1.0), car_limits());
    if (gap < 0) {
      EXPECT_GE(rep.static_collision.violations, 1u);
      EXPECT_NEAR(rep.static_collision.worst, 0.001, 1e-9);
      EXPECT_EQ(rep.static_collision.what, "post");
      EXPECT_FALSE(rep.ok());
    } else {
      EXPECT_EQ(rep.static_collision.violations, 0u);
      EXPECT_NEAR(rep.static_collision.worst, -0.001, 1e-9);
      EXPECT_TRUE(rep.ok()) << rep.summary();
    }
  }
}

TEST(DrivabilityOracle, SideSweepingPastACircleByOneMillimetreCollidesBetweenVertices) {
  // The footprint's side passes 1 mm into a circle midway along a 10 m edge: only dense samples see it.
  const std::vector<Vec2> path{{0, 0}, {10, 0}};
  for (double gap : {-0.001, 0.001}) {
    Scene scene = open_scene();
    scene.goal = {10, 0, 0};
    scene.obstacles.push_back({Circle{Vec2(6.123, 0.9 + 0.3 + gap), 0.3}, ""});
    const DrivabilityReport rep = check_motion(scene, path, drive(path, 2.0), car_limits());
    EXPECT_EQ(rep.static_collision.violations > 0, gap < 0) << rep.summary();
  }
}

TEST(DrivabilityOracle, NonConvexPolygonsCollideOnlyWhereTheyHaveArea) {
  // A U with its notch 3 m wide: a disk of 1 m radius in the notch is clear, on an arm it is not.
  const Polygon u{{{0, 0}, {6, 0}, {6, 5}, {4.5, 5}, {4.5, 1}, {1.5, 1}, {1.5, 5}, {0, 5}}};
  const Footprint disk = Footprint::disk(1.0);
  EXPECT_NEAR(footprint_clearance(disk, {3.0, 3.0, 0.0}, u), 0.5, 1e-12);
  EXPECT_NEAR(footprint_clearance(disk, {3.0, 1.5, 0.0}, u), -0.5, 1e-12);
  EXPECT_LT(footprint_clearance(disk, {0.75, 3.0, 0.0}, u), -1.0);  // centre inside the arm
  // A rectangle crossing an arm with no vertex inside it (edges intersect only).
  const Footprint bar = Footprint::rectangle(4.0, 0.2);
  EXPECT_LE(footprint_clearance(bar, {1.0, 3.0, 0.0}, u), 0.0);
  EXPECT_NEAR(footprint_clearance(bar, {3.0, 3.2, M_PI / 2}, u), 0.2, 1e-12);
  // The rectangle obstacle kind: a car beside a parked car 0.2 m away, then overlapping it by 0.05 m.
  const OrientedBox parked{Vec2(1.35, 0.9 + 0.2 + 0.9), 4.5, 1.8, 0.0};
  EXPECT_NEAR(footprint_clearance(kCar, {0, 0, 0}, parked), 0.2, 1e-12);
  EXPECT_NEAR(footprint_clearance(kCar, {0.5, 0.25, 0}, parked), -0.05, 1e-12);  // a corner 5 cm in
}

TEST(DrivabilityOracle, BoundsAreWalls) {
  Scene scene = open_scene();
  scene.bounds = {Vec2(-1, -1.0), Vec2(20, 1.0)};
  scene.goal = {10, 0, 0};
  const std::vector<Vec2> path{{0, 0}, {10, 0}};
  EXPECT_EQ(check_motion(scene, path, drive(path, 1.0), car_limits()).static_collision.violations, 0u);
  scene.bounds.max.y() = 0.899;
  const DrivabilityReport rep = check_motion(scene, path, drive(path, 1.0), car_limits());
  EXPECT_GT(rep.static_collision.violations, 0u);
  EXPECT_EQ(rep.static_collision.what, "bounds");
  EXPECT_NEAR(footprint_bounds_clearance(kCar, {0, 0, 0}, scene.bounds), -0.001, 1e-12);
}

TEST(DrivabilityOracle, TurningThroughAPolylineCornerSweepsTheFootprint) {
  // A 90-degree corner: both legs' footprints are clear of a post that only the turning car reaches.
  const std::vector<Vec2> path{{0, 0}, {5, 0}, {5, 5}};
  Scene scene = open_scene();
  scene.goal = {5, 5, M_PI / 2};
  // The front edge sweeps 3.6 to 3.71 m from the corner: a post 2 cm inside that at 45 degrees.
  const Vec2 reach = Vec2(5, 0) + 3.63 * heading_vector(M_PI / 4);
  scene.obstacles.push_back({Circle{reach, 0.05}, ""});
  EXPECT_GT(footprint_clearance(kCar, {5, 0, 0}, Circle{reach, 0.05}), 0.0);
  EXPECT_GT(footprint_clearance(kCar, {5, 0, M_PI / 2}, Circle{reach, 0.05}), 0.0);
  EXPECT_GT(check_motion(scene, path, drive(path, 1.0), Limits{}).static_collision.violations, 0u);
}

TEST(DrivabilityOracle, CurvatureOfAnArcAndOfAKink) {
  Scene scene = open_scene();
  const std::vector<Vec2> circle = arc(5.0, 1.0, 0.02);  // kappa 0.2
  scene.goal = {circle.back().x(), circle.back().y(), 1.0};
  Limits l = car_limits();
  l.omega_max = 10.0;
  DrivabilityReport rep = check_motion(scene, circle, drive(circle, 2.0), l);
  EXPECT_NEAR(rep.curvature.worst, 0.2, 1e-9);
  EXPECT_EQ(rep.curvature.violations, 0u) << rep.summary();
  l.max_curvature = 0.195;
  EXPECT_GT(check_motion(scene, circle, drive(circle, 2.0), l).curvature.violations, 0u);

  // A 0.05 rad kink between 3 m edges: measured with 0.1 m legs, 2 sin(theta) / (0.2 cos(theta / 2)).
  const double theta = 0.05;
  const std::vector<Vec2> kink{{0, 0}, {3, 0}, Vec2(3, 0) + 3.0 * heading_vector(theta)};
  scene.goal = {kink.back().x(), kink.back().y(), theta};
  rep = check_motion(scene, kink, drive(kink, 2.0), car_limits());
  EXPECT_NEAR(rep.curvature.worst, 2.0 * std::sin(theta) / (0.2 * std::cos(theta / 2)), 1e-9);
  EXPECT_EQ(rep.curvature.violations, 1u);
  EXPECT_NEAR(rep.curvature.where, 3.0, 1e-12);
  // Without a curvature limit (a disk robot) the kink is still measured but not a violation.
  Limits free = car_limits();
  free.max_curvature.reset();
  free.omega_max = 100.0;
  rep = check_motion(scene, kink, drive(kink, 2.0), free);
  EXPECT_EQ(rep.curvature.violations, 0u);
  EXPECT_TRUE(rep.ok()) << rep.summary();
}

TEST(DrivabilityOracle, YawRateIsSpeedTimesTheCurveCurvature) {
  Scene scene = open_scene();
  const std::vector<Vec2> circle = arc(5.0, 1.0, 0.02);
  scene.goal = {circle.back().x(), circle.back().y(), 1.0};
  DrivabilityReport rep = check_motion(scene, circle, drive(circle, 2.4), car_limits());
  EXPECT_NEAR(rep.yaw_rate.worst, 0.48, 1e-6);
  EXPECT_EQ(rep.yaw_rate.violations, 0u);
  rep = check_motion(scene, circle, drive(circle, 2.6), car_limits());
  EXPECT_NEAR(rep.yaw_rate.worst, 0.52, 1e-6);
  EXPECT_GT(rep.yaw_rate.violations, 0u);
}

TEST(DrivabilityOracle, AccelerationStepAndSpeedLimit) {
  Scene scene = open_scene();
  const std::vector<Vec2> path{{0, 0}, {20, 0}};
  scene.goal = {20, 0, 0};
  for (double dv : {0.19, 0.25}) {  // in 0.1 s: 1.9 and 2.5 m/s^2 against a_max = 2
    std::vector<TrajectoryPoint> traj;
    double s = 0.0, v = 1.0;
    for (int i = 0; i <= 40 && s < 20.0; ++i) {
      traj.push_back({0.1 * i, s, s, 0.0, 0.0, 0.0, v, 0.0});
      const double v_next = i == 10 ? v + dv : v;  // the step: one interval of dv / 0.1 s
      s += 0.1 * 0.5 * (v + v_next);
      v = v_next;
    }
    scene.goal = {traj.back().x, 0, 0};
    const DrivabilityReport rep = check_motion(scene, path, traj, car_limits());
    EXPECT_NEAR(rep.acceleration.worst, dv / 0.1 - 2.0, 1e-9);
    EXPECT_EQ(rep.acceleration.violations, dv > 0.2 ? 1u : 0u) << rep.summary();
    EXPECT_EQ(rep.speed_consistency.violations, 0u);
  }
  // Speeds that do not match the motion: the samples advance at 1 m/s but claim 2 m/s.
  std::vector<TrajectoryPoint> liar = drive(path, 1.0);
  for (TrajectoryPoint& p : liar) p.v = 2.0;
  EXPECT_GT(check_motion(scene, path, liar, car_limits()).speed_consistency.violations, 0u);
  // Over v_max.
  scene.goal = {20, 0, 0};
  EXPECT_GT(check_motion(scene, path, drive(path, 8.2), car_limits()).speed.violations, 0u);
  EXPECT_EQ(check_motion(scene, path, drive(path, 8.0), car_limits()).speed.violations, 0u);
}

TEST(DrivabilityOracle, HeadingCuspsOffPathAndEnd) {
  Scene scene = open_scene();
  const std::vector<Vec2> path{{0, 0}, {10, 0}};
  scene.goal = {10, 0, 0};
  std::vector<TrajectoryPoint> traj = drive(path, 1.0);
  traj[5].heading = 0.1;  // one sample's heading off the direction of travel
  DrivabilityReport rep = check_motion(scene, path, traj, car_limits());
  EXPECT_EQ(rep.heading.violations, 1u);
  EXPECT_NEAR(rep.heading.worst, 0.1, 1e-12);
  traj[5].heading = 0.0;
  traj[5].y = 0.02;  // one sample beside the path
  EXPECT_EQ(check_motion(scene, path, traj, car_limits()).off_path.violations, 1u);

  // A reversal: 1 m east then back west (the bug scene's start, in miniature).
  const std::vector<Vec2> back{{0, 0}, {1, 0}, {1.0 - 1e-3, 0.01}, {-3, 0.5}};
  scene.goal = {-3, 0.5, M_PI};
  scene.robot = Footprint::disk(0.2);
  rep = check_motion(scene, back, drive(back, 1.0), Limits{});
  EXPECT_EQ(rep.cusp.violations > 0, true) << rep.summary();
  // Backward motion along a straight path.
  traj = drive(path, 1.0);
  std::swap(traj[5].x, traj[6].x);
  scene.goal = {10, 0, 0};
  EXPECT_GT(check_motion(scene, path, traj, Limits{}).cusp.violations, 0u);

  // The start heading: reported against the scene's.
  scene.start.heading = 0.3;
  EXPECT_EQ(check_motion(scene, path, drive(path, 1.0), Limits{}).start_heading.violations, 1u);

  // Ending 1 m short of a goal with 0.5 m tolerance.
  scene.goal = {11, 0, 0};
  rep = check_motion(scene, path, drive(path, 1.0), Limits{});
  EXPECT_EQ(rep.end.violations, 1u);
  EXPECT_NEAR(rep.end.worst, 1.0, 1e-9);
  EXPECT_FALSE(rep.ok());
  CheckOptions no_end;
  no_end.end = false;
  EXPECT_TRUE(check_motion(scene, path, drive(path, 1.0), Limits{}, no_end).ok());
}

TEST(DrivabilityOracle, MovingObstacleCollidesOnlyWhenItIsThereAtTheSameTime) {
  // A disk crossing the road at x = 5 m; the car's front passes there between t = 1.4 and 3.1 s at 2 m/s.
  const std::vector<Vec2> path{{0, 0}, {12, 0}};
  for (double crossing_time : {2.0, 8.0}) {
    Scene scene = open_scene();
    scene.goal = {12, 0, 0};
    DynamicObstacle walker;
    walker.name = "walker";
    walker.footprint = Footprint::disk(0.3);
    walker.trajectory.start_time = crossing_time - 5.0;
    walker.trajectory.start = {5.0, -5.0, M_PI / 2};
    walker.trajectory.velocity = Vec2(0.0, 1.0);
    scene.dynamic_obstacles.push_back(walker);
    const DrivabilityReport rep = check_motion(scene, path, drive(path, 2.0), car_limits());
    EXPECT_EQ(rep.dynamic_collision.violations > 0, crossing_time < 5.0) << rep.summary();
    EXPECT_EQ(rep.static_collision.violations, 0u);
    CheckOptions ignore;
    ignore.dynamic_obstacles = false;
    EXPECT_EQ(check_motion(scene, path, drive(path, 2.0), car_limits(), ignore).dynamic_collision.violations,
              0u);
  }
}

TEST(DrivabilityOracle, DensePosesOfADubinsStylePathAreCheckedOneByOne) {
  Scene scene = open_scene();
  scene.obstacles.push_back({Circle{Vec2(2.0, 0.0), 0.5}, "rock"});
  const Check clear = check_static_poses(scene, {{-5, 0, 0}, {-4, 0, 0}});
  EXPECT_EQ(clear.violations, 0u);
  const Check hit = check_static_poses(scene, {{-5, 0, 0}, {-2.0, 0, 0}});  // front at 1.6 m: 0.1 m in
  EXPECT_EQ(hit.violations, 1u);
  EXPECT_NEAR(hit.worst, 0.1, 1e-12);
  EXPECT_EQ(hit.where, 1.0);
  EXPECT_EQ(hit.what, "rock");
}

TEST(DrivabilityOracle, RejectsDegenerateInput) {
  const Scene scene = open_scene();
  EXPECT_THROW(check_motion(scene, {{0, 0}, {0, 0}}, drive({{0, 0}, {1, 0}}, 1.0), Limits{}),
               std::invalid_argument);
  EXPECT_THROW(check_motion(scene, {{0, 0}, {1, 0}}, {}, Limits{}), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt::oracle
