#pragma once
/// @file
/// Path-quality metrics shared by every benchmark, after the Bench-MR wheeled-robot benchmark:
/// length, maximum and mean curvature, maximum heading change, angle over length (AOL),
/// minimum and mean clearance and the number of cusps. The exact definitions are in
/// docs/path-metrics.md.
///
/// Every metric except the length is computed on the path resampled at a fixed arc-length
/// spacing (`resample_polyline`), so that values of different planners and smoothers are
/// comparable: a polyline with few long edges and one with many short ones are measured at
/// the same points. Curvature and heading change of a polyline with corners grow as
/// 1 / spacing (a corner is a point of infinite curvature); compare paths at the same spacing.
///
/// Units: metres, radians, 1/metres. World frame.

#include <optional>
#include <vector>

#include "amrrt/scene/collision_world.hpp"

namespace amrrt {

/// Default resampling spacing of compute_path_metrics, metres.
inline constexpr double kDefaultMetricSpacing = 0.05;

/// Points along a polyline at arc length 0, h, 2h, ... and its last point (the last interval
/// is the remainder, in (0, h]; a remainder below 1e-9 m merges into the previous interval).
/// A polyline of one point, or of only repeated points, resamples to that single point.
/// @throws std::invalid_argument for an empty polyline, a non-finite point, or a spacing that
/// is not positive and finite.
std::vector<Vec2> resample_polyline(const std::vector<Vec2>& polyline, double spacing);

/// Path-quality figures of one path.
struct PathMetrics {
  double length = 0.0;                     ///< metres, of the given polyline (not of the resampling)
  double max_curvature = 0.0;              ///< 1/m, largest |kappa| at a non-cusp vertex of the resampling
  double mean_curvature = 0.0;             ///< 1/m, mean |kappa| over the non-cusp interior vertices
  double max_heading_change = 0.0;         ///< radians in [0, pi], largest turn at one resampled vertex
  double angle_over_length = 0.0;          ///< rad/m, total |turn| over the resampling divided by length
  int cusps = 0;                           ///< resampled vertices turning by more than pi/2
  std::optional<double> min_clearance;     ///< metres, CollisionWorld::clearance, when a world was given
  std::optional<double> mean_clearance;    ///< metres, mean over the resampled points, when a world was given
  double spacing = kDefaultMetricSpacing;  ///< metres, the resampling spacing used
};

/// Computes the metrics of a polyline (start first). `world`, when not null, supplies the
/// clearance of the robot's footprint at each resampled point, with the heading of the path
/// there (direction to the next resampled point; the last point takes the previous heading).
/// @throws std::invalid_argument as resample_polyline.
PathMetrics compute_path_metrics(const std::vector<Vec2>& polyline, const CollisionWorld* world,
                                 double spacing = kDefaultMetricSpacing);

}  // namespace amrrt
