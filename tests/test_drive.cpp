// The drive simulation (apps/drive_simulation.hpp): car model steps, constant-velocity prediction,
// the footprint gap, the collision oracle, and drives through the Replanner past (or stopping behind)
// a lead car that stops in the lane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <variant>

#include "../apps/drive_simulation.hpp"
#include "amrrt/pipeline/motion_planner.hpp"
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

TEST(Drive, OracleAgreesWithTheSeparatingAxisTestOnRandomBoxes) {
  // footprint_hits (boundary samples and vertices) against boxes_overlap-free geometry: two boxes
  // overlap iff the SAT finds no separating axis (footprint_gap 0); disagreements only within the
  // sampling spacing of touching.
  const Footprint car = Footprint::rectangle(4.4, 1.8, Vec2(-0.2, 0.0));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-6.0, 6.0), angle(-M_PI, M_PI), size(0.3, 5.0);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Pose2 ego{xy(rng), xy(rng), angle(rng)};
    const OrientedBox box{Vec2(xy(rng), xy(rng)), size(rng), size(rng), angle(rng)};
    const Footprint other = Footprint::rectangle(box.length, box.width);
    const double gap = footprint_gap(car, ego, other, Pose2{box.center.x(), box.center.y(), box.heading});
    const bool hit = footprint_hits(car, ego, box, 0.02);
    if (gap > 0.02) {
      EXPECT_FALSE(hit) << i;
    }
    if (gap == 0.0) {
      EXPECT_TRUE(hit) << i;
      ++hits;
    }
  }
  EXPECT_GT(hits, 200);
  // A non-convex polygon (an L) and disks: one inside the car, one just ahead of its front (x = 2.0 m).
  const Polygon ell{{Vec2(0, 0), Vec2(10, 0), Vec2(10, 2), Vec2(2, 2), Vec2(2, 10), Vec2(0, 10)}};
  EXPECT_TRUE(footprint_hits(car, Pose2{5.0, 1.0, 0.0}, ell, 0.02));
  EXPECT_FALSE(footprint_hits(car, Pose2{6.5, 5.0, 0.0}, ell, 0.02));  // in the notch
  EXPECT_TRUE(footprint_hits(car, Pose2{0.0, 0.0, 0.3}, Circle{Vec2(1.5, 0.6), 0.05}, 0.02));
  EXPECT_FALSE(footprint_hits(car, Pose2{0.0, 0.0, 0.0}, Circle{Vec2(2.15, 0.0), 0.1}, 0.02));
}

// The drive course's south straight with a lead car that drives at 4 km/h and stops at x = 30 m for
// good; the goal at x = 55 m in the same lane. `close_other_lane`: roadworks along the whole adjacent lane.
Scene stopping_lead_car_course(bool close_other_lane) {
  Scene course = load_scene(std::string(AMRRT_SCENES_DIR) + "/drive_course.yaml");
  course.obstacles.erase(std::remove_if(course.obstacles.begin(), course.obstacles.end(),
                                        [](const StaticObstacle& o) { return o.name == "roadworks"; }),
                         course.obstacles.end());
  if (close_other_lane)
    course.obstacles.push_back(StaticObstacle{OrientedBox{Vec2(40.0, 5.8), 60.0, 2.4, 0.0}, "closed_lane"});
  DynamicObstacle& lead = course.dynamic_obstacles.front();
  course.dynamic_obstacles.resize(1);
  lead.trajectory.waypoints = {{0.0, Pose2{24.0, 1.75, 0.0}},
                               {6.0 / (4.0 / 3.6), Pose2{30.0, 1.75, 0.0}},
                               {1000.0, Pose2{30.0, 1.75, 0.0}}};
  course.goal = Pose2{55.0, 1.75, 0.0};
  course.goal_tolerance = 0.5;
  return course;
}

DriveConfig test_config() {
  DriveConfig config;
  // Searches end by their iterations, not by the clock (deterministic, also under the sanitizers).
  config.cycle_budget = 30.0;
  config.around_budget = 5.0;
  // PSEED=N offsets the seeds (sweeps over seeds by hand; unset in CI).
  if (const char* o = std::getenv("PSEED")) config.seed += std::stoul(o);
  return config;
}

MotionPlannerConfig course_planner() {
  MotionPlannerConfig planner =
      load_motion_planner_config(std::string(AMRRT_SCENES_DIR) + "/drive_course.yaml");
  planner.path.iterations = 500;  // keeps the test fast under the sanitizers
  return planner;
}

TEST(Drive, OvertakesAStoppingLeadCarAndReachesTheGoalWhenTheOtherLaneIsFree) {
  const Scene course = stopping_lead_car_course(false);
  const DriveConfig config = test_config();
  const DriveResult r = run_drive(course, course_planner(), config, 60.0);
  ASSERT_FALSE(r.cycles.empty());
  EXPECT_FALSE(r.collision) << r.collision_with << " at " << r.collision_time << " s";
  EXPECT_TRUE(r.reached_goal) << "after " << r.time << " s; last: " << r.cycles.back().message;
  EXPECT_GE(r.overtake_time, 0.0) << "the ego passed the lead car";
  EXPECT_GE(r.min_gap, config.danger_distance);
  EXPECT_LE(r.max_speed, config.speed_limit + 1e-9);
  // Into the adjacent lane while passing (its centre is 3.5 m left of the driving lane's).
  double max_y = 0.0;
  for (const CycleRecord& c : r.cycles) max_y = std::max(max_y, c.ego.y);
  EXPECT_GT(max_y, 4.0);
}

TEST(Drive, StopsBehindAStoppingLeadCarWhenTheOtherLaneIsClosed) {
  const Scene course = stopping_lead_car_course(true);
  const DriveConfig config = test_config();
  const DriveResult r = run_drive(course, course_planner(), config, 25.0);
  ASSERT_FALSE(r.cycles.empty());
  EXPECT_FALSE(r.collision) << r.collision_with << " at " << r.collision_time << " s";
  EXPECT_FALSE(r.reached_goal);
  EXPECT_LT(r.overtake_time, 0.0);
  EXPECT_GE(r.min_gap, config.danger_distance);
  const CycleRecord& last = r.cycles.back();
  EXPECT_LT(last.v, 0.05) << "stopped";
  EXPECT_LT(last.ego.x, last.lead.x) << "behind the lead car";
  // In its lane: the footprint between the lane's lines (y in [0, 3.5] on the south straight). The
  // path bends toward the gap left of the lead car before the speed stage stops the car, so the car
  // stops up to ~0.6 m left of the lane's centre (DriveConfig::seed 2..21), with its 1.8 m width inside.
  const Shape footprint = course.robot.at(last.ego);
  ASSERT_TRUE(std::holds_alternative<OrientedBox>(footprint));
  for (const Vec2& c : std::get<OrientedBox>(footprint).corners()) {
    EXPECT_GT(c.y(), 0.0) << "in its lane";
    EXPECT_LT(c.y(), 3.5) << "in its lane";
  }
}

}  // namespace
}  // namespace amrrt::drive
