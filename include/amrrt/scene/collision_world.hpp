#pragma once
/// @file
/// The exact 2-D collision world of a scene: convex obstacle parts in a broadphase tree,
/// every test closed-form (the 2-D geometry core, docs/architecture.md "Exactness"). Asked by all.
///
/// Motions are decided exactly, never by sampling states along them: a disk sweeping a
/// segment is a capsule; a rectangle translating at fixed heading sweeps the convex hull of
/// its two end placements; a rectangle that also turns is split into sub-motions whose swept
/// area is covered, conservatively, by an inflated convex hull (so a reported-valid motion is
/// truly valid; a grazing one may be rejected).
///
/// A grid layer (Scene::occupancy) holds large occupancy grids as a bitmap: queries visit only
/// the cells the query region reaches, so a 4096^2 checkerboard costs its 2 MiB bitmap, not
/// millions of boxes.
///
/// The map bounds are walls: a pose is valid only when the whole footprint lies inside them.
/// Units: metres and radians, world frame.
/// Thread safety: all const member functions may be called concurrently.

#include <memory>
#include <vector>

#include "amrrt/scene/scene.hpp"

namespace amrrt {

class CollisionWorld {
 public:
  /// Builds the world from the scene's bounds, robot footprint, static obstacles and grid layer.
  /// @throws std::invalid_argument as the constructor from parts below.
  explicit CollisionWorld(const Scene& scene);
  /// Builds the world from parts. `occupancy` (may be null) is a grid layer: every occupied cell
  /// is a closed square obstacle, decided exactly like one box per cell (see Scene::occupancy).
  /// @throws std::invalid_argument for a non-positive footprint size,
  /// bounds with max <= min, an invalid obstacle (non-positive size, non-simple polygon; the
  /// message names the obstacle's index and name), an inconsistent grid, or a value outside the
  /// ranges of amrrt/scene/input_limits.hpp (the message names the field, e.g. `obstacles[1].center`,
  /// `occupancy.extent.max[0]`).
  CollisionWorld(const Bounds2& bounds, const Footprint& robot, const std::vector<StaticObstacle>& obstacles,
                 std::shared_ptr<const OccupancyGrid> occupancy = nullptr);
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  const Bounds2& bounds() const;
  const Footprint& robot() const;
  /// The static obstacles; the grid layer's cells are not among them.
  const std::vector<StaticObstacle>& obstacles() const;
  /// The grid layer, null when the world has none.
  const std::shared_ptr<const OccupancyGrid>& occupancy() const;

  /// This world with `obstacles` in place of obstacles() (same bounds, robot and grid layer): it answers
  /// every query exactly as CollisionWorld(bounds(), robot(), obstacles, occupancy()) does. Built from
  /// this world's parts, shared: only the obstacles that are not among those of the world built from
  /// scratch that this one comes from are checked, split into parts and indexed, plus a linear pass that
  /// matches shapes (names aside); with more changes than a quarter of those obstacles (and 64) it is
  /// built from scratch. This world is unchanged.
  /// @throws std::invalid_argument as the constructor does, for the obstacles it checks.
  CollisionWorld with_obstacles(const std::vector<StaticObstacle>& obstacles) const;

  /// True when this world and `other` come from the same world built from scratch (each is it, or was
  /// made from it or from such a world by with_obstacles): data derived from one is worth updating for
  /// the other rather than building anew (their bounds, robot and grid layer are the same).
  bool shares_parts(const CollisionWorld& other) const;

  /// Indices into obstacles() of the obstacles with a convex part whose bounding box meets `region`
  /// (closed, metres), ascending.
  std::vector<std::size_t> obstacles_meeting(const Bounds2& region) const;

  /// True when the footprint at `pose` lies inside the bounds and touches no obstacle.
  /// With `margin` > 0 (metres) the footprint must also keep that distance from obstacles and walls.
  bool is_valid(const Pose2& pose, double margin = 0.0) const;

  /// True when the footprint moving from `a` to `b` — position linear, heading turning the
  /// shortest way at a uniform rate — never leaves the bounds or touches an obstacle.
  bool is_motion_valid(const Pose2& a, const Pose2& b, double margin = 0.0) const;

  /// Signed clearance of the footprint at `pose`, metres: the distance to the nearest obstacle
  /// or wall, negative (minus the penetration depth) when it overlaps one (for the grid layer,
  /// the depth into the deepest overlapped cell).
  double clearance(const Pose2& pose) const;

  /// Signed distance from a point (no footprint) to the nearest obstacle or wall, metres;
  /// negative inside an obstacle or outside the bounds (inside grid cells: minus the distance
  /// to the boundary of the cell holding the point).
  double point_clearance(const Vec2& point) const;

 private:
  struct Impl;
  explicit CollisionWorld(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace amrrt
