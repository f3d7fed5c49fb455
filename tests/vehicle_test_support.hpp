#pragma once
// Shared by the tests of the steering-constrained planning headers (arc_path_check, vehicle_ompl,
// vehicle_planning): the vehicle options used throughout, an open scene, and an independent
// dense pose check.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt::vehicle_test {

constexpr double kDeg = M_PI / 180.0;

inline VehiclePlanningOptions kinematic_options(double steering_deg) {
  VehiclePlanningOptions o;
  o.model = VehicleModelKind::Kinematic;
  o.kinematic.wheelbase = 0.33;
  o.kinematic.max_steering = steering_deg * kDeg;
  return o;
}

inline VehiclePlanningOptions dynamic_options(double steering_deg) {
  VehiclePlanningOptions o;
  o.model = VehicleModelKind::Dynamic;
  o.dynamic = DynamicBicycleParams::scale_car();
  o.dynamic.max_steering = steering_deg * kDeg;
  return o;
}

// An open world with a small disk robot and the given obstacles.
inline Scene open_scene(std::vector<StaticObstacle> obstacles) {
  Scene s;
  s.name = "open";
  s.bounds = {Vec2(-3, -3), Vec2(3, 3)};
  s.robot = Footprint::disk(0.05);
  s.obstacles = std::move(obstacles);
  return s;
}

// Independent check: the footprint at poses every 2 mm along the driven polyline.
inline bool dense_free(const CollisionWorld& world, const std::vector<Pose2>& poses) {
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    const Vec2 a = poses[i].position(), b = poses[i + 1].position();
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.002)));
    for (int k = 0; k < n; ++k) {
      const Vec2 p = a + (b - a) * (static_cast<double>(k) / n);
      if (!world.is_valid({p.x(), p.y(), poses[i].heading})) return false;
    }
  }
  return world.is_valid(poses.back());
}

}  // namespace amrrt::vehicle_test
