#pragma once
/// @file
/// Paths of constant-curvature pieces (lines and circular arcs) and the shortest forward Dubins
/// path between two poses (the steering function of steering-constrained planning,
/// vehicle_planning.hpp, and of MotionPlanner's curvature-bounded path for cars). Their collision
/// checks are arc_path_check.hpp.
///
/// Units: metres, radians, 1/m (positive curvature turns left). World frame of geometry.hpp.
/// No OMPL in this header.

#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt {

/// 1/m: a piece of smaller |curvature| is a straight line.
inline constexpr double kStraightArcCurvature = 1e-12;

/// A piece of constant curvature (a straight line when curvature is 0).
struct ArcSegment {
  Pose2 start;             ///< pose where the piece begins (heading: tangent direction)
  double curvature = 0.0;  ///< 1/m, positive turning left
  double length = 0.0;     ///< metres, >= 0
  /// Pose at arc length s in [0, length] from the start.
  Pose2 pose_at(double s) const;
  Pose2 end() const { return pose_at(length); }
};

/// A forward path of constant-curvature pieces, start to end (G1: each piece starts where
/// the previous ended).
using ArcPath = std::vector<ArcSegment>;

/// The shortest forward Dubins path from `from` to `to` with turning radius `radius` (> 0): the
/// best of the six Dubins words, each verified to end at `to` (1e-6). Zero-length pieces are
/// dropped. @throws std::invalid_argument for a radius that is not positive and finite.
ArcPath dubins_arc_path(const Pose2& from, const Pose2& to, double radius);
/// Total length, metres.
double arc_path_length(const ArcPath& path);
/// Pose at arc length s (clamped to [0, length]) along the path.
Pose2 arc_path_pose_at(const ArcPath& path, double s);
/// Curvature (1/m) at arc length s (the later piece at a junction).
double arc_path_curvature_at(const ArcPath& path, double s);
/// Poses along the path: its start, then each piece in max(1, ceil(length / spacing)) equal steps, so
/// consecutive poses are at most `spacing` (metres) apart and every piece's end is a sample (junctions
/// once). Empty for an empty path. @throws std::invalid_argument for spacing <= 0 or not finite.
std::vector<Pose2> sample_arc_path(const ArcPath& path, double spacing);

/// A tracking reference through sampled points of a curve and their curvature (1/m; empty: straight):
/// from each kept sample one piece of its own curvature to the first later sample at least
/// `piece_length` metres away (> 0), headed along the samples' central difference. The pieces start
/// on the samples, so the path is only approximately G1 (a tracker follows it; not for exact checks).
/// Fewer than two points give an empty path. @throws std::invalid_argument for piece_length <= 0 or a
/// curvature list of another size than points.
ArcPath arc_path_through(const std::vector<Vec2>& points, const std::vector<double>& curvature,
                         double piece_length);

/// Length of the shortest forward Dubins path (dubins_arc_path), metres, without building it;
/// infinity when no word reaches `to` (numerically degenerate input). @pre radius > 0 and finite.
double dubins_path_length(const Pose2& from, const Pose2& to, double radius);

}  // namespace amrrt
