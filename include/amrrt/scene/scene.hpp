#pragma once
/// @file
/// The scene: the one value every stage reads. Map bounds, the robot's footprint, start and
/// goal, static obstacles (from the scene file or from an occupancy map) and dynamic
/// obstacles with their predicted trajectories. Plain data, cheap to copy and compare.
///
/// Units: metres, seconds, radians. Frame: world frame of geometry.hpp.
/// Loading and validation live in scene_io.hpp; this header has no I/O.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt {

struct OccupancyGrid;  // amrrt/scene/grid_map.hpp

/// The robot's (or a dynamic obstacle's) footprint in its body frame (x forward, y left).
///
/// A disk of `radius` centred on the reference point, or a rectangle `length` x `width`
/// whose centre lies at `center_offset` from the reference point (for example, a car whose
/// reference point is the rear axle has center_offset = (wheelbase/2 + overhang difference, 0)).
struct Footprint {
  enum class Kind { Disk, Rectangle };
  Kind kind = Kind::Disk;
  double radius = 0.0;                ///< Disk: metres, > 0
  double length = 0.0;                ///< Rectangle: metres along x, > 0
  double width = 0.0;                 ///< Rectangle: metres along y, > 0
  Vec2 center_offset = Vec2::Zero();  ///< Rectangle: centre in the body frame, metres

  static Footprint disk(double radius_m) {
    Footprint f;
    f.kind = Kind::Disk;
    f.radius = radius_m;
    return f;
  }
  static Footprint rectangle(double length_m, double width_m, Vec2 center_offset_m = Vec2::Zero()) {
    Footprint f;
    f.kind = Kind::Rectangle;
    f.length = length_m;
    f.width = width_m;
    f.center_offset = center_offset_m;
    return f;
  }
  bool is_disk() const { return kind == Kind::Disk; }

  /// Radius of the smallest disk about the reference point that contains the footprint.
  double bounding_radius() const {
    if (is_disk()) return radius;
    return (center_offset.cwiseAbs() + Vec2(0.5 * length, 0.5 * width)).norm();
  }
  /// The footprint placed at a pose: a circle for a disk, an oriented box for a rectangle.
  Shape at(const Pose2& pose) const {
    if (is_disk()) return Circle{pose.position(), radius};
    return OrientedBox{pose.to_world(center_offset), length, width, pose.heading};
  }
};

/// A static obstacle.
struct StaticObstacle {
  Shape shape;
  std::string name;  ///< optional, for messages and pictures
};

/// A predicted trajectory of a dynamic obstacle.
///
/// Either constant velocity from `start_time` (stationary at `start` before it), or timed
/// waypoints, linearly interpolated and held at the first/last waypoint outside their span.
/// Headings of waypoints are interpolated along the shortest turn.
struct Trajectory {
  enum class Kind { ConstantVelocity, Waypoints };
  struct Waypoint {
    double t = 0.0;  ///< seconds, strictly increasing
    Pose2 pose;
  };
  Kind kind = Kind::ConstantVelocity;
  double start_time = 0.0;          ///< ConstantVelocity: seconds
  Pose2 start;                      ///< ConstantVelocity: pose at start_time
  Vec2 velocity = Vec2::Zero();     ///< ConstantVelocity: metres per second, world frame
  std::vector<Waypoint> waypoints;  ///< Waypoints: at least one

  /// Pose at time t (seconds).
  Pose2 pose_at(double t) const;
};

/// A moving obstacle: its footprint and where it is predicted to be.
struct DynamicObstacle {
  std::string name;
  Footprint footprint;
  Trajectory trajectory;
};

/// Everything a planning problem needs to know about the world.
struct Scene {
  std::string name;             ///< scene name (the file's `name:` or its stem)
  std::string source;           ///< file it was loaded from, empty when built in code
  Bounds2 bounds;               ///< the map; its edges are walls for the robot's footprint
  Footprint robot;              ///< robot footprint about its reference point
  Pose2 start;                  ///< start pose
  Pose2 goal;                   ///< goal pose
  double goal_tolerance = 0.0;  ///< metres: a path ends within this distance of goal.position()
  /// True when a path must arrive in goal.heading (a car parking); otherwise the heading is free.
  bool goal_heading_constrained = false;
  std::vector<StaticObstacle> obstacles;
  /// Static obstacles held as a grid (null when none): every occupied cell is a closed square
  /// obstacle. The loader puts a map here instead of into `obstacles` when merging its cells
  /// would give more than kMaxMergedMapBoxes boxes (a checkerboard cannot be merged).
  std::shared_ptr<const OccupancyGrid> occupancy;
  std::vector<DynamicObstacle> dynamic_obstacles;
};

}  // namespace amrrt
