#pragma once
/// @file
/// Speed-planning problems: a scene turned into one (the road is the straight line from the
/// scene's start to its goal), and seeded random problems for tests and benchmarks.
///
/// Units: metres, seconds, radians.

#include <cstdint>
#include <string>
#include <vector>

#include "amrrt/scene/scene.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/speed_profile.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"

namespace amrrt {

/// Everything a speed planner is given: the road, the robot, the obstacles, the start state.
struct SpeedScenario {
  std::string name;
  ReferenceLine path;
  Footprint robot;
  std::vector<StaticObstacle> obstacles;
  std::vector<DynamicObstacle> dynamic_obstacles;
  SpeedState start;
};

/// The scene's road: straight from scene.start to scene.goal, the robot at s = 0 with
/// `initial_speed` (m/s), at t = 0. @throws std::invalid_argument when start and goal coincide.
SpeedScenario speed_scenario_from_scene(const Scene& scene, double initial_speed);

/// A random problem from `seed` (same seed, same problem): a straight or circular-arc road
/// (radius 3-60 m, so the yaw-rate limit binds on some), 25-40 m long; a disk or rectangular
/// robot at s = 0 with a speed in [0, 4] m/s; up to three dynamic obstacles, each a lead
/// vehicle ahead, a vehicle closing from behind, an oncoming vehicle or a crossing one (disk
/// or rectangle, 0-6 m/s), and with probability 1/4 a static box on or beside the road.
SpeedScenario random_speed_scenario(std::uint64_t seed);

/// The obstacle space of a scenario: from its start over `horizon` seconds, s up to what
/// v_max allows within the horizon (plus a slice's worth), default resolutions.
StObstacleSpace make_st_obstacle_space(const SpeedScenario& scenario, const SpeedLimits& limits,
                                       double horizon = 5.0,
                                       double danger_distance = StSpaceConfig{}.danger_distance);

}  // namespace amrrt
