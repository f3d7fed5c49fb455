#pragma once
// The curve one stage of MotionPlanner hands to the next, sampled with its own curvature, and the
// checks run on it: the curvature a car's path is planned within and the dynamic tracking check.
#include <cstddef>
#include <optional>
#include <vector>

#include "amrrt/path_optimization/bspline.hpp"
#include "amrrt/path_planning/arc_path.hpp"
#include "amrrt/pipeline/motion_planner.hpp"

namespace amrrt {

// The followed curve as points with their own curvature.
struct SampledCurve {
  std::vector<Vec2> points;
  std::vector<double> curvature;  // empty for a raw polyline
};

// Every `spacing` metres of arc, and closer in tight turns, so that the polyline turns by at most
// 0.02 rad per vertex: its segments' directions then stay within half of that of the curve's tangent.
SampledCurve sample_spline(const BSpline2d& spline, double spacing);

// Every piece of `path` in steps of at most `spacing` metres, each sample with its piece's curvature.
SampledCurve sample_arcs(const ArcPath& path, double spacing);

double max_abs(const std::vector<double>& values);

// The curvature a car's path is planned within: its kinematic limit, and no more than the dynamic
// bicycle reaches in a steady turn with most of its steering at its tightest turn's speed.
double planning_curvature_limit(const KinematicBicycleParams& car, const SpeedLimits& limits);

// Largest distance between `curve`, as far as the trajectory drives it, and the rear axle of the
// dynamic bicycle driving it at the trajectory's speed v(s) (at least a fifth of its top speed, and
// enough that the drive takes at most ~1e5 simulation steps), or none when the drive is infeasible
// (a steady turn beyond the steering limit at that speed). `steps`: the simulation steps it took.
std::optional<double> tracking_error(const SampledCurve& curve, const KinematicBicycleParams& car,
                                     const std::vector<TrajectoryPoint>& trajectory,
                                     std::size_t* steps = nullptr);

}  // namespace amrrt
