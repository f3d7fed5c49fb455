// The drive simulation's parts (apps/drive_simulation.hpp): car model steps, pure pursuit
// tracking, constant-velocity prediction, the footprint gap, and a shortened drive.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../apps/drive_simulation.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt::drive {
namespace {

const DynamicBicycleParams kCar = DynamicBicycleParams::passenger_car();

TEST(Drive, StraightStepsMoveAtTheCommandedSpeed) {
  CarState s;
  s.v = 2.0;
  for (int i = 0; i < 200; ++i) s = step_car(kCar, s, 0.0, 0.0, 0.005, 3.0, 1.0);
  EXPECT_NEAR(s.body.x, 2.0, 1e-9);  // 1 s at 2 m/s
  EXPECT_NEAR(s.body.y, 0.0, 1e-12);
  // Acceleration integrates exactly (Euler on a constant) and is clamped at v_max.
  for (int i = 0; i < 400; ++i) s = step_car(kCar, s, 1.0, 0.0, 0.005, 3.0, 1.0);
  EXPECT_NEAR(s.v, 3.0, 1e-12);
}

TEST(Drive, LowSpeedKinematicTurnMatchesTheBicycleRadius) {
  // Kinematic bicycle about the CG: the CG circles with radius L_r / sin(beta).
  const double delta = 0.3;
  CarState s;
  s.v = 0.5;
  const double L = kCar.wheelbase(), beta = std::atan(kCar.cg_to_rear * std::tan(delta) / L);
  const double radius = kCar.cg_to_rear / std::sin(beta);
  const double quarter_turn_time = 0.5 * M_PI * radius / s.v;
  const int steps = static_cast<int>(std::lround(quarter_turn_time / 0.001));
  for (int i = 0; i < steps; ++i) s = step_car(kCar, s, 0.0, delta, 0.001, 3.0, 1.0);
  // The CG started at the origin heading +x (velocity at yaw + beta); after a quarter turn the
  // velocity direction has turned by pi/2.
  EXPECT_NEAR(wrap_angle(s.body.yaw + beta - (beta + M_PI / 2)), 0.0, 2e-3);
  const Vec2 centre = radius * heading_vector(beta + M_PI / 2);
  EXPECT_NEAR((Vec2(s.body.x, s.body.y) - centre).norm(), radius, 2e-3 * radius);
}

TEST(Drive, PurePursuitConvergesToAStraightLaneWithTheDynamicModel) {
  const ReferenceLine lane({Vec2(0, 0), Vec2(200, 0)});
  CarState s;
  s.body.y = 1.0;  // one metre off the lane centre
  s.v = 2.0;
  double max_error = 0.0;
  for (int i = 0; i < 6000; ++i) {  // 30 s
    const double steering = pure_pursuit_steering(kCar, s.body.pose(), lane, std::max(3.0, 1.5 * s.v));
    s = step_car(kCar, s, 0.0, steering, 0.005, 3.0, 1.0);
    if (i > 3000) max_error = std::max(max_error, std::abs(s.body.y));
  }
  EXPECT_LT(max_error, 0.02) << "settled within 2 cm after 15 s";
  EXPECT_LT(std::abs(s.body.yaw), 0.01);
}

TEST(Drive, PurePursuitTracksTheLaneArcOfTheCourse) {
  // A 5.25 m radius quarter arc (the course's corner) at 7 km/h: the car stays near it.
  std::vector<Vec2> arc{Vec2(-20, -5.25)};
  for (int k = 0; k <= 90; ++k)
    arc.emplace_back(5.25 * std::cos(-M_PI / 2 + k * M_PI / 180),
                     5.25 * std::sin(-M_PI / 2 + k * M_PI / 180));
  arc.emplace_back(5.25, 20.0);
  const ReferenceLine lane(arc);
  CarState s;
  s.body.x = -20;
  s.body.y = -5.25;
  s.v = 7.0 / 3.6;
  double max_error = 0.0;
  for (int i = 0; i < 12000 && s.body.y < 15.0; ++i) {
    const double steering = pure_pursuit_steering(kCar, s.body.pose(), lane, std::max(3.0, 1.5 * s.v));
    s = step_car(kCar, s, 0.0, steering, 0.005, 3.0, 1.0);
    max_error = std::max(
        max_error, (lane.point_at(lane.project(s.body.pose().position())) - s.body.pose().position()).norm());
  }
  EXPECT_GT(s.body.y, 15.0) << "the car went round the corner";
  EXPECT_LT(max_error, 0.6) << "pure pursuit cuts the corner by less than 0.6 m";
}

TEST(Drive, ConstantVelocityPredictionExtrapolatesTheObservedState) {
  const Footprint car = Footprint::rectangle(4.4, 1.8);
  const DynamicObstacle o = predict_constant_velocity("lead", car, Pose2{10, 2, 0.5}, Vec2(1.0, -0.5), 3.0);
  const Pose2 p = o.trajectory.pose_at(5.0);
  EXPECT_NEAR(p.x, 12.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(o.trajectory.pose_at(3.0).x, 10.0, 1e-12);
  EXPECT_EQ(o.name, "lead");
}

TEST(Drive, FootprintGapOfAlignedAndCrossedCars) {
  const Footprint car = Footprint::rectangle(4.0, 2.0);
  EXPECT_NEAR(footprint_gap(car, Pose2{0, 0, 0}, car, Pose2{5, 0, 0}), 1.0, 1e-12);
  EXPECT_NEAR(footprint_gap(car, Pose2{0, 0, 0}, car, Pose2{0, 3.5, 0}), 1.5, 1e-12);
  EXPECT_EQ(footprint_gap(car, Pose2{0, 0, 0}, car, Pose2{3.9, 0.5, 0.2}), 0.0);
  // A car turned by 90 degrees ahead: its near side is 1 m (half width) before its centre.
  EXPECT_NEAR(footprint_gap(car, Pose2{0, 0, 0}, car, Pose2{5, 0, M_PI / 2}), 2.0, 1e-9);
}

TEST(Drive, ShortenedDriveAcceleratesToTheTargetAndFollowsSafely) {
  const Scene course = load_scene(std::string(AMRRT_SCENES_DIR) + "/drive_course.yaml");
  DriveConfig config;
  const DriveResult r = run_drive(course, config, 20.0);
  ASSERT_FALSE(r.cycles.empty());
  EXPECT_FALSE(r.collision);
  EXPECT_GE(r.min_gap, config.danger_distance);
  EXPECT_LE(r.max_speed, config.speed_limit + 1e-9);
  EXPECT_NEAR(r.cycles.size(), 200u, 1u);  // 10 Hz for 20 s
  // The ego reaches about 7 km/h, then slows down behind the 4 km/h car (the adjacent lane is closed).
  // (It may start overtaking before 20 s, once the path past the roadworks is clear.)
  double peak = 0.0, slowest_following = std::numeric_limits<double>::infinity();
  bool followed = false;
  for (const CycleRecord& c : r.cycles) {
    peak = std::max(peak, c.v);
    followed = followed || c.phase == Phase::Follow;
    if (c.phase == Phase::Follow) slowest_following = std::min(slowest_following, c.v);
  }
  EXPECT_GT(peak, 0.9 * config.target_speed);
  EXPECT_TRUE(followed);
  EXPECT_LT(slowest_following, 0.8 * config.target_speed) << "following the slower car";
}

}  // namespace
}  // namespace amrrt::drive
