#pragma once
/// @file
/// A polyline with its corners replaced by collision-free circular arcs: the path a robot without a
/// vehicle model follows when the B-spline stage fails or is cut. A polyline's corner is a point of
/// infinite curvature; a robot that drives through it at speed breaks any yaw-rate limit. Rounded,
/// the path is G1 with its curvature known at every sample, so the speed stage can keep
/// v |kappa| <= omega_max exactly.
///
/// Each corner gets the arc tangent to both legs with the longest tangent length up to half of each
/// leg (so arcs of neighbouring corners never overlap) whose footprint sweep, heading along the arc,
/// `world` accepts (CollisionWorld::is_motion_valid between samples); the tangent length is halved
/// up to 8 times. Arcs are sampled at most `spacing` and 0.05 rad apart. A corner where no such arc is free
/// stays sharp: its vertex carries kSharpCornerCurvature, so that a speed planner slows to a crawl there.
///
/// Units: metres, 1/m (positive turning left). World frame.

#include <cstddef>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/stop_condition.hpp"

namespace amrrt {

/// Curvature (1/m) given to a corner that could not be rounded.
inline constexpr double kSharpCornerCurvature = 1e3;

struct RoundedPolyline {
  std::vector<Vec2> points;       ///< samples at most `spacing` apart, the polyline's ends kept
  std::vector<double> curvature;  ///< signed curvature at each sample, 1/m
  int rounded_corners = 0;        ///< corners replaced by an arc
  int sharp_corners = 0;          ///< corners left sharp (no free arc)
};

/// Rounds the corners of `path` (see the file comment) and samples the result at most `spacing` apart.
/// A turn below 1e-9 rad is not a corner.
/// @pre the polyline itself is collision-free in `world` (a planner's path).
/// @throws std::invalid_argument for fewer than two points, a non-finite point or a spacing that is not
///         positive and finite.
RoundedPolyline round_corners(const CollisionWorld& world, const std::vector<Vec2>& path, double spacing);

/// What round_corners(world, path, spacing) will cost, known before it runs (a caller keeps time for it).
struct RoundingEstimate {
  std::size_t first_arc_checks = 0;  ///< motion checks of every corner's first (longest) arc
  double seconds_per_check = 0.0;    ///< one check's measured time on `clock` (0: none timed)
  double seconds() const { return static_cast<double>(first_arc_checks) * seconds_per_check; }
};

/// Counts the first arcs' motion checks and times `timed_checks` of them (the first corners' arcs)
/// on `clock`'s clock (its deadline and cancel flag are not read).
/// @throws std::invalid_argument as round_corners does.
RoundingEstimate estimate_rounding(const CollisionWorld& world, const std::vector<Vec2>& path, double spacing,
                                   const StopCondition& clock, std::size_t timed_checks);

}  // namespace amrrt
