#pragma once
/// @file
/// Where slow moving obstacles will be over a planning horizon, as static obstacles for the path
/// stage: a lead car that crawls or stops in the lane is a path decision (go around it), not only
/// a speed decision (Replanner uses it; fast obstacles stay the speed stage's business).
/// Units: metres, seconds. World frame.

#include <vector>

#include "amrrt/scene/scene.hpp"

namespace amrrt {

/// How predictions become occupancy.
struct OccupancyOptions {
  double horizon = 5.0;    ///< seconds ahead of t covered, > 0
  double step = 1.0;       ///< seconds between the sampled poses, > 0; the times are multiples of it
  double max_speed = 2.0;  ///< m/s, >= 0: obstacles faster than this (mean over the horizon) are left out
  double inflation = 1.0;  ///< metres, >= 0, added around each footprint (the speed stage's d_danger)
};

/// The footprints of the obstacles no faster than options.max_speed at the times
/// floor(t / step) * step + k * step, k = 0 .. ceil(horizon / step) + 2 (covering [t, t + horizon + step]),
/// each grown by `inflation` (a disk's radius, a rectangle's half length and width), named "<name>@<time>".
/// Sampling at multiples of the step keeps the result unchanged while t moves within one step. Consecutive
/// samples of one obstacle overlap when it moves at most 2 x inflation + its footprint's length per step.
/// @throws std::invalid_argument for options out of range.
std::vector<StaticObstacle> predicted_occupancy(const std::vector<DynamicObstacle>& predictions, double t,
                                                const OccupancyOptions& options);

}  // namespace amrrt
