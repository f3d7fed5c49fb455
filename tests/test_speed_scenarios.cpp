// Tests of speed-planning problems built from scenes and from seeds.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/speed_scenarios.hpp"

namespace amrrt {
namespace {

Scene follow_scene() { return load_scene(std::string(AMRRT_SCENES_DIR) + "/speed_follow.yaml"); }

TEST(SpeedScenarioFromScene, StraightRoadFromStartToGoalWithTheObstacle) {
  const Scene scene = follow_scene();
  const SpeedScenario scenario = speed_scenario_from_scene(scene, 1.5);
  EXPECT_EQ(scenario.name, "speed_follow");
  // start (2, 15), goal (42, 15).
  EXPECT_NEAR(scenario.path.length(), 40.0, 1e-9);
  EXPECT_NEAR((scenario.path.point_at(0.0) - Vec2(2.0, 15.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((scenario.path.point_at(40.0) - Vec2(42.0, 15.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((scenario.path.point_at(10.0) - Vec2(12.0, 15.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(scenario.path.heading_at(20.0), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(scenario.path.max_abs_curvature(), 0.0);
  ASSERT_EQ(scenario.dynamic_obstacles.size(), 1u);
  EXPECT_EQ(scenario.dynamic_obstacles[0].name, "slow_car");
  const Pose2 car = scenario.dynamic_obstacles[0].trajectory.pose_at(2.0);  // 1 m/s along x from x = 9
  EXPECT_NEAR(car.x, 11.0, 1e-9);
  EXPECT_NEAR(car.y, 15.0, 1e-9);
  EXPECT_TRUE(scenario.obstacles.empty());
  EXPECT_TRUE(scenario.robot.is_disk());
  EXPECT_NEAR(scenario.robot.radius, 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(scenario.start.t, 0.0);
  EXPECT_DOUBLE_EQ(scenario.start.s, 0.0);
  EXPECT_DOUBLE_EQ(scenario.start.v, 1.5);
}

TEST(SpeedScenarioFromScene, RejectsCoincidentStartAndGoal) {
  Scene scene = follow_scene();
  scene.goal = scene.start;
  EXPECT_THROW(speed_scenario_from_scene(scene, 0.0), std::invalid_argument);
}

TEST(RandomSpeedScenario, DeterministicPerSeedAndInRange) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SpeedScenario a = random_speed_scenario(seed);
    const SpeedScenario b = random_speed_scenario(seed);
    EXPECT_EQ(a.name, b.name);
    EXPECT_DOUBLE_EQ(a.path.length(), b.path.length());
    ASSERT_EQ(a.path.vertices().size(), b.path.vertices().size());
    for (size_t i = 0; i < a.path.vertices().size(); ++i)
      EXPECT_EQ(a.path.vertices()[i], b.path.vertices()[i]);
    EXPECT_DOUBLE_EQ(a.start.v, b.start.v);
    EXPECT_EQ(a.robot.kind, b.robot.kind);
    EXPECT_DOUBLE_EQ(a.robot.bounding_radius(), b.robot.bounding_radius());
    ASSERT_EQ(a.dynamic_obstacles.size(), b.dynamic_obstacles.size());
    for (size_t i = 0; i < a.dynamic_obstacles.size(); ++i) {
      const Pose2 pa = a.dynamic_obstacles[i].trajectory.pose_at(1.3),
                  pb = b.dynamic_obstacles[i].trajectory.pose_at(1.3);
      EXPECT_DOUBLE_EQ(pa.x, pb.x);
      EXPECT_DOUBLE_EQ(pa.y, pb.y);
    }
    EXPECT_EQ(a.obstacles.size(), b.obstacles.size());
    // The documented ranges (length 25-40 m up to the 0.1 m arc sampling, speed in [0, 4]).
    EXPECT_GE(a.path.length(), 25.0 - 0.1);
    EXPECT_LE(a.path.length(), 40.0 + 1e-9);
    EXPECT_GE(a.start.v, 0.0);
    EXPECT_LE(a.start.v, 4.0);
    EXPECT_LE(a.dynamic_obstacles.size(), 3u);
    EXPECT_LE(a.obstacles.size(), 1u);
  }
}

TEST(RandomSpeedScenario, DiffersAcrossSeeds) {
  const SpeedScenario a = random_speed_scenario(1), b = random_speed_scenario(2);
  EXPECT_NE(a.name, b.name);
  EXPECT_NE(a.path.length(), b.path.length());
  EXPECT_NE(a.start.v, b.start.v);
}

TEST(MakeStObstacleSpace, ObstacleAtTimeZeroIsOccupied) {
  const SpeedScenario scenario = speed_scenario_from_scene(follow_scene(), 0.0);
  const SpeedLimits limits;
  const StObstacleSpace space = make_st_obstacle_space(scenario, limits, 5.0);
  EXPECT_DOUBLE_EQ(space.config().t_begin, 0.0);
  EXPECT_DOUBLE_EQ(space.config().s_begin, 0.0);
  EXPECT_GE(space.t_end(), 5.0 - 1e-9);
  EXPECT_GE(space.s_end(), limits.v_max * 5.0);  // everything reachable within the horizon
  // The car's centre at t = 0 is x = 9, i.e. s = 7 on the road starting at x = 2.
  const double car_s =
      scenario.path.project(scenario.dynamic_obstacles[0].trajectory.pose_at(0.0).position());
  EXPECT_NEAR(car_s, 7.0, 1e-9);
  EXPECT_FALSE(space.is_free(car_s, 0.0));
  EXPECT_DOUBLE_EQ(space.distance(car_s, 0.0), 0.0);
  // Its rear is at x = 7 (s = 5): the robot (radius 0.4) at s = 0 is 4.6 m clear.
  EXPECT_TRUE(space.is_free(0.0, 0.0));
  // Occupied reaches the car's front plus robot radius 0.4 m plus danger distance 0.5 m:
  // s = 9.9 at t = 0 (front at x = 11), s = 10.9 at t = 1 (the car moved 1 m).
  EXPECT_TRUE(space.is_free(10.5, 0.0));
  EXPECT_FALSE(space.is_free(10.5, 1.0));
}

}  // namespace
}  // namespace amrrt
