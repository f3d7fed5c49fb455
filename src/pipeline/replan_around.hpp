#pragma once
// Replanner's local way around slow obstacles (src/pipeline only): a lateral nudge or lane change along
// the previous path, as Apollo's and Autoware's Frenet lattices do, tried before the full AM-RRT* search.
// The guided-Dubins lattice (guided_dubins_path.hpp) runs with the previous path itself as its guide, from
// the start pose to a rejoin pose on that path past the stretch the occupancy blocks, with lateral offsets
// wide enough to reach an adjacent lane; the rest of the previous path follows from the rejoin point on.
// Units and frame: motion_planner.hpp.

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/stop_condition.hpp"

namespace amrrt::replan {

struct LocalAroundOptions {
  double max_curvature = 0.25;  // kappa_max, 1/m, > 0
  // Metres, > 0: the lattice's first pass reaches this far on either side of the path (its second twice as
  // far), in at most kMaxLateralOffsets steps of no less than a quarter of the footprint's width.
  double lateral_range = 4.0;
  std::optional<std::chrono::steady_clock::time_point> deadline;  // none: no deadline
  std::function<std::chrono::steady_clock::time_point()> clock;   // null: steady_clock::now
};

struct LocalAround {
  bool found = false;
  bool timed_out = false;  // the deadline stopped the lattice
  std::string message;     // why nothing was found
  // From the start position to the end of `path`: the lattice's arcs sampled every `spacing` metres (each
  // sample with its arc's curvature), then `path` from the rejoin vertex on with its own curvature.
  std::vector<Vec2> points;
  std::vector<double> curvature;
  double rejoin_s = 0.0;  // metres along `path` (from its first point) of the rejoin vertex
  double length = 0.0;    // metres of `points`
};

// Metres along a path that a car of curvature limit kappa_max needs to shift sideways by `offset` metres
// and come back to its heading: two opposite arcs of radius 1 / kappa_max (an S-curve).
double s_curve_length(double offset, double max_curvature);

// What a way around is planned in and along.
struct AroundInput {
  const CollisionWorld& occupied;             // the static world with the slow obstacles' occupancy
  const std::vector<StaticObstacle>& pieces;  // that occupancy alone
  const std::vector<Vec2>& path;              // the previous path
  const std::vector<double>& curvature;       // its curvature, 1/m, one per point
  double start_s = 0.0;                       // metres along `path` of the start
};

// The way around the pieces along the path from `start`. The rejoin vertex is the first at or past the
// last pose along the path (footprint on its tangent, every 0.25 m) that the pieces block, plus the S-curve
// length of the lateral range and the footprint's length (or the path's end when nearer). The path from
// there on is assumed free of the static obstacles (the caller checked it); past the last blocked pose it
// is free of the pieces at every probe. Not found when nothing blocks the path past start_s, the path or
// its curvature are too short, or the lattice fails. `spacing`: metres, > 0.
// @throws std::invalid_argument for a spacing or range out of range, and from plan_guided_dubins_path.
LocalAround local_way_around(const AroundInput& in, const Pose2& start, double spacing,
                             const LocalAroundOptions& options);

// local_way_around for `planner`'s car (MotionPlanner::vehicle_for; its planning curvature limit) from
// `start` (a moving car's state: position, heading, speed, acceleration, time), then the speed stage along
// the result against `predictions` until `speed_stop`, as a full plan's stage 3: a MotionPlan whose path
// (optimized_path, from the start, PathSource::CurvatureBoundedArcs) and trajectory a full plan's would
// be, with status Ok or NoSafeSpeed; NoPath (message: why) without a way around or for a robot that is not
// a car; Failed (message) on an unexpected error, never an exception. `guide` becomes its guide_path (the
// next full plan's warm start).
MotionPlan plan_local_way_around(const MotionPlanner& planner, const AroundInput& in,
                                 const TrajectoryPoint& start,
                                 const std::vector<DynamicObstacle>& predictions,
                                 const std::vector<Vec2>& guide, LocalAroundOptions options,
                                 const StopCondition& speed_stop);

}  // namespace amrrt::replan
