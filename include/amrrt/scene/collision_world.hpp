#pragma once
/// @file
/// The exact 2-D collision world of a scene, built once on FCL (obstacles extruded into
/// prisms and held in a broadphase tree). Every planner, smoother and test asks it.
///
/// Motions are decided exactly, never by sampling states along them: a disk sweeping a
/// segment is a capsule; a rectangle translating at fixed heading sweeps the convex hull of
/// its two end placements; a rectangle that also turns is split into sub-motions whose swept
/// area is covered, conservatively, by an inflated convex hull (so a reported-valid motion is
/// truly valid; a grazing one may be rejected).
///
/// The map bounds are walls: a pose is valid only when the whole footprint lies inside them.
/// Units: metres and radians, world frame. FCL stays out of this header (pimpl).
/// Thread safety: all const member functions may be called concurrently.

#include <memory>
#include <vector>

#include "amrrt/scene/scene.hpp"

namespace amrrt {

class CollisionWorld {
 public:
  /// Builds the world from the scene's bounds, robot footprint and static obstacles.
  explicit CollisionWorld(const Scene& scene);
  /// Builds the world from parts. @throws std::invalid_argument for a non-positive footprint size,
  /// bounds with max <= min, an invalid obstacle (non-positive size, non-simple polygon; the
  /// message names the obstacle's index and name), or a value outside the ranges of
  /// amrrt/scene/input_limits.hpp (the message names the field, e.g. `obstacles[1].center`).
  CollisionWorld(const Bounds2& bounds, const Footprint& robot, const std::vector<StaticObstacle>& obstacles);
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  const Bounds2& bounds() const;
  const Footprint& robot() const;
  const std::vector<StaticObstacle>& obstacles() const;

  /// True when the footprint at `pose` lies inside the bounds and touches no obstacle.
  /// With `margin` > 0 (metres) the footprint must also keep that distance from obstacles and walls.
  bool is_valid(const Pose2& pose, double margin = 0.0) const;

  /// True when the footprint moving from `a` to `b` — position linear, heading turning the
  /// shortest way at a uniform rate — never leaves the bounds or touches an obstacle.
  bool is_motion_valid(const Pose2& a, const Pose2& b, double margin = 0.0) const;

  /// Signed clearance of the footprint at `pose`, metres: the distance to the nearest obstacle
  /// or wall, negative (minus the penetration depth) when it overlaps one.
  double clearance(const Pose2& pose) const;

  /// Signed distance from a point (no footprint) to the nearest obstacle or wall, metres;
  /// negative inside an obstacle or outside the bounds.
  double point_clearance(const Vec2& point) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amrrt
