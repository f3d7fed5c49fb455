#include "amrrt/speed_planning/speed_scenarios.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "support/checked_int.hpp"

namespace amrrt {

SpeedScenario speed_scenario_from_scene(const Scene& scene, double initial_speed) {
  if ((scene.goal.position() - scene.start.position()).norm() <= 0.0)
    throw std::invalid_argument("speed_scenario_from_scene: scene '" + scene.name +
                                "': start and goal coincide");
  return {scene.name,
          ReferenceLine({scene.start.position(), scene.goal.position()}),
          scene.robot,
          scene.obstacles,
          scene.dynamic_obstacles,
          {0.0, 0.0, initial_speed, 0.0}};
}

namespace {

Footprint random_footprint(std::mt19937_64& rng, double max_length, double max_width) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (unit(rng) < 0.4) return Footprint::disk(0.3 + 0.7 * unit(rng));
  return Footprint::rectangle(1.0 + (max_length - 1.0) * unit(rng), 0.6 + (max_width - 0.6) * unit(rng));
}

// A trajectory that drives along the path from arc length s_start at `speed` (negative:
// backwards), sampled every 0.25 s over 7 s.
Trajectory along_path(const ReferenceLine& path, double s_start, double speed) {
  Trajectory trajectory;
  trajectory.kind = Trajectory::Kind::Waypoints;
  for (int i = 0; i <= 28; ++i) {
    const double t = 0.25 * i;
    const double s = s_start + speed * t;
    // Beyond the road's ends keep going straight along the end tangent.
    const double clamped = std::clamp(s, 0.0, path.length());
    Pose2 pose = path.pose_at(clamped);
    const Vec2 p = pose.position() + (s - clamped) * heading_vector(pose.heading);
    pose.x = p.x();
    pose.y = p.y();
    if (speed < 0.0) pose.heading = wrap_angle(pose.heading + M_PI);
    trajectory.waypoints.push_back({t, pose});
  }
  return trajectory;
}

}  // namespace

SpeedScenario random_speed_scenario(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  const double length = uniform(25.0, 40.0);
  std::vector<Vec2> points;
  if (unit(rng) < 0.5) {
    points = {Vec2(0.0, 0.0), Vec2(length, 0.0)};
  } else {
    const double radius = uniform(3.0, 60.0) * (unit(rng) < 0.5 ? 1.0 : -1.0);
    const int n = detail::checked_int(std::ceil(length / 0.1), "speed_scenarios: n");
    for (int i = 0; i <= n; ++i) {
      const double angle = length * i / n / radius;
      points.emplace_back(radius * std::sin(angle), radius * (1.0 - std::cos(angle)));
    }
  }
  SpeedScenario scenario{
      "random_" + std::to_string(seed),  ReferenceLine(points, 0.5), random_footprint(rng, 2.0, 1.0), {}, {},
      {0.0, 0.0, uniform(0.0, 4.0), 0.0}};
  const ReferenceLine& path = scenario.path;

  const int count = detail::checked_int(std::floor(uniform(0.0, 4.0)), "speed_scenarios: obstacles");
  for (int i = 0; i < count; ++i) {
    DynamicObstacle obstacle;
    obstacle.name = "obstacle_" + std::to_string(i);
    obstacle.footprint = random_footprint(rng, 4.5, 1.8);
    const double kind = unit(rng);
    if (kind < 0.35) {  // lead vehicle
      obstacle.trajectory = along_path(path, uniform(6.0, 22.0), uniform(0.0, 3.0));
    } else if (kind < 0.5) {  // closing from behind
      obstacle.trajectory = along_path(path, -uniform(4.0, 12.0), uniform(2.0, 6.0));
    } else if (kind < 0.6) {  // oncoming
      obstacle.trajectory = along_path(path, uniform(15.0, 30.0), -uniform(0.5, 3.0));
    } else {  // crossing: at rho(s_cross) at t_cross, heading 45-135 degrees off the road
      const double s_cross = uniform(4.0, 20.0), t_cross = uniform(0.0, 5.0), speed = uniform(1.0, 6.0);
      const Pose2 at = path.pose_at(s_cross);
      const double heading =
          wrap_angle(at.heading + uniform(0.25 * M_PI, 0.75 * M_PI) * (unit(rng) < 0.5 ? 1.0 : -1.0));
      Trajectory& trajectory = obstacle.trajectory;
      trajectory.kind = Trajectory::Kind::ConstantVelocity;
      trajectory.velocity = speed * heading_vector(heading);
      const Vec2 start = at.position() - trajectory.velocity * t_cross;
      trajectory.start = {start.x(), start.y(), heading};
    }
    scenario.dynamic_obstacles.push_back(std::move(obstacle));
  }
  if (unit(rng) < 0.25) {
    const Pose2 at = path.pose_at(uniform(6.0, 25.0));
    const Vec2 centre = at.position() + uniform(-2.0, 2.0) * heading_vector(at.heading + 0.5 * M_PI);
    scenario.obstacles.push_back(
        {OrientedBox{centre, uniform(0.5, 2.0), uniform(0.5, 2.0), uniform(-M_PI, M_PI)}, "box"});
  }
  return scenario;
}

StObstacleSpace make_st_obstacle_space(const SpeedScenario& scenario, const SpeedLimits& limits,
                                       double horizon, double danger_distance) {
  StSpaceConfig config;
  config.t_begin = scenario.start.t;
  config.horizon = horizon;
  config.s_begin = scenario.start.s;
  config.s_end = scenario.start.s + limits.v_max * (horizon + config.time_step) + config.s_step;
  config.danger_distance = danger_distance;
  return StObstacleSpace(scenario.path, scenario.robot, scenario.obstacles, scenario.dynamic_obstacles,
                         config);
}

}  // namespace amrrt
