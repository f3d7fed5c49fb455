// Tests of vehicle_planning.hpp: options, planning radius, track_arc_path (drive_path: test_vehicle_ompl).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/vehicle/steady_state.hpp"
#include "vehicle_test_support.hpp"

namespace amrrt {
namespace {

using namespace vehicle_test;

TEST(PlanningTurningRadius, KinematicIsLOverTanDeltaAndDynamicReachesItsSteadyTurn) {
  EXPECT_NEAR(planning_turning_radius(kinematic_options(45)), 0.33, 1e-12);
  EXPECT_NEAR(planning_turning_radius(kinematic_options(30)), 0.33 / std::tan(30 * kDeg), 1e-12);
  VehiclePlanningOptions d = dynamic_options(30);
  const double radius = planning_turning_radius(d);
  EXPECT_NEAR(1.0 / radius, dynamic_steady_state_curvature(d.dynamic, d.speed, 0.85 * 30 * kDeg), 1e-12);
  // The linear-tyre car understeers: it turns wider than the kinematic car at the same steering.
  EXPECT_GT(radius, 0.3302 / std::tan(0.85 * 30 * kDeg));
}

TEST(VehiclePlanningOptions, ValidateNamesTheField) {
  VehiclePlanningOptions o;
  o.speed = 0.0;
  try {
    o.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speed"), std::string::npos) << e.what();
  }
  o = VehiclePlanningOptions{};
  o.kinematic.max_steering = 2.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(TrackArcPath, FollowsAnArcAtThePlanningRadiusWithinTheLimits) {
  const VehiclePlanningOptions o = dynamic_options(30);
  const double radius = planning_turning_radius(o);
  const ArcPath path = {{Pose2{0, 0, 0}, 0.0, 0.5},
                        {Pose2{0.5, 0, 0}, 1.0 / radius, radius * M_PI},
                        {Pose2{0.5, 2 * radius, M_PI}, 0.0, 0.5}};
  const TrackedDrive drive =
      track_arc_path(o, path, dynamic_state_at_rear_axle(o.dynamic, o.speed, {}, 0, 0));
  ASSERT_TRUE(drive.feasible());
  for (const double steering : drive.steering) EXPECT_LE(std::abs(steering), o.dynamic.max_steering);
  EXPECT_LT(drive.max_tracking_error, 0.02);
  const Pose2& end = drive.poses.back();  // rear axle
  EXPECT_NEAR(end.x, 0.0, 0.02);
  EXPECT_NEAR(end.y, 2 * radius, 0.02);
  EXPECT_NEAR(wrap_angle(rear_axle_course(o.dynamic, o.speed, drive.track.back()) - M_PI), 0.0, 0.05);
  // Mid-arc the car is in its steady turn: yaw rate = v kappa.
  const DynamicState& mid = drive.track[drive.track.size() / 2];
  EXPECT_NEAR(mid.yaw_rate, o.speed / radius, 0.02 * o.speed / radius);
}

TEST(TrackArcPath, AMinSpeedWithNoFiniteStepBudgetIsAnErrorNamingIt) {
  const VehiclePlanningOptions o = dynamic_options(30);
  const ArcPath path = {{Pose2{0, 0, 0}, 0.0, 2.0}};
  const DynamicState start = dynamic_state_at_rear_axle(o.dynamic, 2.0, {}, 0, 0);
  const auto speed = [](double) { return 2.0; };
  for (const double bad :
       {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    try {
      (void)track_arc_path(o, path, start, speed, bad);
      ADD_FAILURE() << "no error for min_speed " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("min_speed"), std::string::npos) << e.what();
    }
  }
  // 3 length / (min_speed dt): min_speed dt underflows to 0 (the budget was an infinite size_t).
  try {
    (void)track_arc_path(o, path, start, speed, 1e-300);
    ADD_FAILURE() << "no error for min_speed 1e-300";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("step budget"), std::string::npos) << e.what();
  }
  // A small but representable one still drives the path at speed_at (the budget only bounds it).
  const TrackedDrive drive = track_arc_path(o, path, start, speed, 1e-6);
  EXPECT_TRUE(drive.feasible());
  EXPECT_NEAR(drive.poses.back().x, 2.0, 0.05);
}

TEST(TrackArcPath, RejectsACurvatureBeyondTheSteeringLimit) {
  const VehiclePlanningOptions o = dynamic_options(30);
  const double reachable = dynamic_steady_state_curvature(o.dynamic, o.speed, o.dynamic.max_steering);
  const ArcPath path = {{Pose2{0, 0, 0}, 1.2 * reachable, 1.0}};
  const TrackedDrive drive = track_arc_path(o, path, DynamicState{});
  EXPECT_FALSE(drive.feasible());
}

}  // namespace
}  // namespace amrrt
