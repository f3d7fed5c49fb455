#pragma once
/// @file
/// The reference path of speed planning, rho(s) = (x(s), y(s), heading(s)) parametrized by
/// arc length s (the paper's Eq. 14), with its curvature kappa(s) and the projection of a
/// point onto it.
///
/// The path is stored as a polyline. Any sampled curve (a B-spline, for example) becomes one
/// through from_curve(); sample it densely (spacing well below the curvature window). A smooth
/// curve whose curvature is known at its samples is best given with it (the two-vector
/// constructor): the line then carries the curve's own curvature.
///
/// Curvature of a curve given with its curvature. On the chord between samples i and i + 1,
/// kappa is the one of kappa_i, kappa_{i+1} with the larger magnitude: piecewise constant and,
/// on a densely sampled curve, never below the curve's own |kappa| at the samples (conservative
/// for the yaw-rate limit). heading(s) is interpolated linearly between the samples' tangent
/// directions (central chord directions; at the two ends the end chord's, turned back by half
/// its sample's curvature times the chord).
///
/// Curvature of a polyline without curvature. A polyline's true curvature is a sum of Dirac impulses (the
/// turning angle at each vertex). Here every vertex's turning angle is spread uniformly over an arc-length
/// window of `curvature_window` metres centred on the vertex (clipped to the path's ends and
/// renormalized, so the total turn is kept): kappa(s) is a box-filtered discrete curvature, a
/// piecewise-constant function of s. For a densely sampled smooth curve (spacing h) this is the
/// curve's curvature smoothed over the window, with a relative error up to about h / window
/// (whether a window holds n or n + 1 vertices); for a coarse polyline it models a robot that
/// takes each corner as a circular arc over the window. heading(s) is the integral of
/// kappa(s), so heading and curvature are consistent; the position follows the polyline
/// exactly (within half a window of a corner it differs from the arc by at most
/// window * turn / 8).
///
/// Units: metres, radians, 1/m for curvature (positive turning left). World frame.
/// Thread safety: all const member functions may be called concurrently.

#include <functional>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt {

class ReferenceLine {
 public:
  /// One constant-curvature stretch of the path: kappa = `curvature` on [s_begin, s_end).
  struct CurvatureStep {
    double s_begin = 0.0;
    double s_end = 0.0;
    double curvature = 0.0;
  };

  /// Builds the path through `points` (consecutive duplicates are dropped).
  /// @throws std::invalid_argument when fewer than two distinct points remain, a point is not
  ///         finite, or `curvature_window_m` is not positive.
  explicit ReferenceLine(const std::vector<Vec2>& points, double curvature_window_m = 0.5);

  /// Builds the path through the samples `points` of a smooth curve with the curve's signed
  /// curvature `curvatures[i]` (1/m) at each sample. A sample that repeats its predecessor is
  /// dropped with its curvature. curvature_window() is 0.
  /// @throws std::invalid_argument when the sizes differ, fewer than two distinct points remain,
  ///         or a point or curvature is not finite.
  ReferenceLine(const std::vector<Vec2>& points, const std::vector<double>& curvatures);

  /// Samples `curve(u)` at `samples` (>= 2) evenly spaced parameters in [u_begin, u_end] and
  /// builds the path through the samples. @throws std::invalid_argument as the constructor,
  /// or for samples < 2 or u_end <= u_begin.
  static ReferenceLine from_curve(const std::function<Vec2(double)>& curve, double u_begin, double u_end,
                                  int samples, double curvature_window_m = 0.5);

  /// Total arc length, metres.
  double length() const { return cumulative_s_.back(); }
  /// The polyline's vertices (after dropping duplicates).
  const std::vector<Vec2>& vertices() const { return vertices_; }
  /// The box filter's window, metres; 0 for a line built with its curvature.
  double curvature_window() const { return window_; }

  /// Position at arc length s; s is clamped to [0, length()].
  Vec2 point_at(double s) const;
  /// Heading (radians, wrapped to [-pi, pi)) at arc length s, clamped as point_at().
  double heading_at(double s) const;
  /// (point_at(s), heading_at(s)).
  Pose2 pose_at(double s) const;
  /// Signed curvature at arc length s (1/m), clamped as point_at().
  double curvature_at(double s) const;
  /// Largest |kappa| over [s0, s1] (clamped to the path; s0 <= s1).
  double max_abs_curvature(double s0, double s1) const;
  /// Largest |kappa| over the whole path.
  double max_abs_curvature() const { return max_abs_curvature_; }
  /// The constant-curvature stretches that overlap [s0, s1], clipped to it, in order.
  std::vector<CurvatureStep> curvature_steps(double s0, double s1) const;

  /// Arc length of the point of the path nearest to `point` (the first one on ties).
  double project(const Vec2& point) const;

 private:
  size_t segment_index(double s) const;  // segment containing s (clamped)
  size_t step_index(double s) const;     // curvature step containing s (clamped)

  void set_arc_lengths();  // cumulative_s_ from vertices_
  void finish_steps();     // heading_at_break_ and max_abs_curvature_ from the steps

  std::vector<Vec2> vertices_;
  std::vector<double> cumulative_s_;  // arc length at each vertex
  double window_ = 0.0;
  double initial_heading_ = 0.0;
  std::vector<double> vertex_heading_;    // unwrapped tangent at each vertex; empty for the box filter
  std::vector<double> breakpoints_;       // curvature steps: [breakpoints_[k], breakpoints_[k+1])
  std::vector<double> step_curvature_;    // kappa on step k
  std::vector<double> heading_at_break_;  // integral of kappa from 0 to breakpoints_[k], unwrapped
  double max_abs_curvature_ = 0.0;
};

}  // namespace amrrt
