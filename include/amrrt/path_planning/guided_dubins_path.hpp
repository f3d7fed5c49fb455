#pragma once
/// @file
/// A curvature-bounded, footprint-exact path for a car along a guide: the step that turns
/// AM-RRT*'s polyline (planned for a disk proxy of the car) into a path the car can drive.
///
/// Stations are placed along the guide every `station_spacing` metres. At each station a
/// small set of candidate poses is tried: lateral offsets from the guide (along its normal) times
/// heading offsets from the guide's tangent; candidates whose footprint collides are dropped.
/// The start pose and the goal (its heading when `goal_heading` is given, otherwise the guide's
/// end tangent plus heading offsets) close the lattice. Every edge joins a candidate to one of
/// the next `lookahead` stations by the shortest forward Dubins path at radius 1 / kappa_max,
/// so the result is G1 with |kappa| <= kappa_max everywhere and never reverses. The shortest
/// path through this layered graph is found lazily: dynamic programming over the stations on
/// Dubins lengths, then the exact-conservative arc check (arc_path.hpp) of the winning
/// edges only; an edge that fails is removed and the DP repeated. A pass that finds nothing is
/// repeated once with twice the offsets and headings.
///
/// The result is certified by check_arc_path: the footprint sweeping the returned arcs touches
/// nothing. Complexity: O(stations x lookahead x candidates^2) Dubins lengths per pass, plus
/// one arc check per removed or accepted edge.
///
/// When nothing is found, the result names the guide's bottleneck: past the last station the
/// footprint reached (through edges not rejected), within the stations an edge from there could
/// reach, the guide's point nearest an obstacle or wall. A guide planned for a disk proxy may
/// thread a gap there that the car cannot pass: a caller can block it and plan the guide again.
///
/// Units: metres, radians, 1/m. World frame. The footprint's reference point (the car's rear
/// axle for the kinematic bicycle) is the point whose path is curvature-bounded.

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/path_planning/arc_path.hpp"
#include "amrrt/path_planning/arc_path_check.hpp"

namespace amrrt {

/// Settings of plan_guided_dubins_path.
struct GuidedDubinsOptions {
  double max_curvature = 0.25;     ///< kappa_max, 1/m, > 0 (tan(delta_max) / wheelbase)
  double station_spacing = 0.0;    ///< metres, >= 0; 0: 1.5 / max_curvature
  int lateral_offsets = 2;         ///< offsets on each side of the guide, >= 0
  double lateral_step = 0.0;       ///< metres between offsets, >= 0; 0: a quarter of the footprint's width
  int heading_offsets = 1;         ///< heading offsets on each side of the tangent, >= 0
  double heading_step = 0.25;      ///< radians between heading offsets, > 0
  int lookahead = 3;               ///< stations an edge may skip to, >= 1
  double max_chord_margin = 0.01;  ///< metres, > 0: chord margin of check_arc_path
  /// Stop (and report a timeout) when this time point passes; none: no deadline.
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// The clock the deadline is read on; null: steady_clock::now.
  std::function<std::chrono::steady_clock::time_point()> clock;
  /// @throws std::invalid_argument naming the first field out of its range.
  void validate() const;
};

/// What plan_guided_dubins_path returns.
struct GuidedDubinsResult {
  bool found = false;      ///< a certified path was found
  bool timed_out = false;  ///< the deadline passed first
  ArcPath path;            ///< start to goal; empty unless found
  double length = 0.0;     ///< metres
  int passes = 0;          ///< lattice passes run (1 or 2)
  int arc_checks = 0;      ///< edges checked exactly
  std::string message;     ///< why nothing was found (empty when found)
  /// Not found (and not timed out): the guide's point of least CollisionWorld::point_clearance in
  /// the stretch the footprint could not get past (see above); none when the goal pose is the cause.
  std::optional<Vec2> bottleneck;
};

/// Plans a curvature-bounded path for `world`'s footprint from `start` to `goal_position` along
/// `guide` (a polyline from near the start to near the goal, at least two points), ending with
/// heading `goal_heading` when given. Never throws for a collision in the inputs: the result
/// then says why nothing was found.
/// @throws std::invalid_argument for invalid options, a guide of fewer than two points or a
/// non-finite input.
GuidedDubinsResult plan_guided_dubins_path(const CollisionWorld& world, const std::vector<Vec2>& guide,
                                           const Pose2& start, const Vec2& goal_position,
                                           std::optional<double> goal_heading,
                                           const GuidedDubinsOptions& options);

}  // namespace amrrt
