#pragma once
/// @file
/// An independent judge of a planned motion: is it drivable by the scene's robot within given limits?
///
/// Independent of the code it judges: it uses no CollisionWorld, no planner, no ReferenceLine and no
/// predicate of geometry.hpp (only its value types). Its own exact 2-D tests place the footprint (a
/// disk, or an oriented rectangle with its offset) against circles, oriented rectangles and simple
/// polygons, convex or not (point containment by crossing number plus closed edge intersections;
/// touching counts as a collision, as in the scene format), and keep it inside the map bounds (walls,
/// touching from inside allowed).
///
/// What is judged is the polyline the trajectory follows (MotionPlan::optimized_path) up to the arc
/// length the trajectory reaches, with the trajectory's samples on it:
///  - static collision: the footprint at poses every kSampleSpacing metres of arc, heading the polyline's
///    direction of travel; at each vertex it also turns from the incoming to the outgoing direction
///    in steps of at most kAngleStep radians (the polyline is what is followed, so its corners are
///    turned through);
///  - dynamic collision: along each trajectory interval, at substeps of at most kSampleSpacing of arc,
///    kTimeStep seconds and kAngleStep of heading, the footprint against every moving obstacle placed
///    by Trajectory::pose_at at that time (arc length linear in time within an interval);
///  - curvature: the 3-point circumradius curvature at every polyline vertex, the neighbours taken on
///    the adjacent edges at most kMaxCurvatureLeg metres away (a vertex between edges longer than that
///    is a corner measured at that scale); against max_curvature (1 + kRelativeTolerance), where a
///    limit applies;
///  - yaw rate: v |kappa| at every vertex, v from the trajectory at that arc length (v^2 linear in s
///    between samples, exact for constant acceleration), against omega_max (1 + kRelativeTolerance);
///  - acceleration: (v[i+1] - v[i]) / (t[i+1] - t[i]) within [a_min, a_max] widened by
///    kRelativeTolerance; speed: 0 <= v <= v_max (1 + kRelativeTolerance); speed consistency: the arc
///    travelled per interval over its duration equals the mean of its two speeds within
///    kSpeedConsistencyTolerance (so that the speeds checked are the ones driven);
///  - off path: each trajectory sample within kOffPathTolerance of the polyline;
///  - heading: each sample's heading within kHeadingTolerance of the direction of travel there; start
///    heading: the polyline's first direction against the scene's start heading (reported; whether it
///    must hold is the caller's choice);
///  - cusps: the direction of travel turning by more than kCuspAngle within kCuspWindow metres of arc,
///    or the trajectory moving backwards along the polyline by more than kOffPathTolerance;
///  - end: the last sample within the goal tolerance plus kEndTolerance of the goal position.
/// Units: metres, seconds, radians. World frame of geometry.hpp.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt::oracle {

inline constexpr double kSampleSpacing = 0.01;             ///< m of arc between footprint samples
inline constexpr double kAngleStep = 0.01;                 ///< rad of heading between footprint samples
inline constexpr double kTimeStep = 0.01;                  ///< s between dynamic-obstacle samples
inline constexpr double kMaxCurvatureLeg = 0.1;            ///< m, longest leg of the 3-point curvature
inline constexpr double kRelativeTolerance = 0.01;         ///< on kappa_max, omega_max, v_max, a_min, a_max
inline constexpr double kAbsoluteTolerance = 1e-6;         ///< added to every limit (rounding)
inline constexpr double kSpeedConsistencyTolerance = 0.1;  ///< m/s
inline constexpr double kOffPathTolerance = 0.01;          ///< m
inline constexpr double kHeadingTolerance = 0.05;          ///< rad
inline constexpr double kCuspAngle = 1.5707963267948966;   ///< rad (pi / 2)
inline constexpr double kCuspWindow = 0.05;                ///< m of arc
inline constexpr double kEndTolerance = 0.01;              ///< m beyond the goal tolerance
/// m: clearances are computed up to this (obstacles whose bounding disk is farther are skipped), so a
/// reported smallest clearance above it reads as this value.
inline constexpr double kClearanceCap = 0.5;

/// The limits a motion is judged against.
struct Limits {
  std::optional<double> max_curvature;  ///< 1/m, > 0; none: no curvature limit (a disk robot)
  double v_max = 4.0;                   ///< m/s, > 0
  double a_min = -1.0;                  ///< m/s^2, < 0
  double a_max = 1.0;                   ///< m/s^2, > 0
  double omega_max = 1.0;               ///< rad/s, > 0
};

/// The limits a MotionPlanner was configured with: speed.st_rrt.limits, and the vehicle's
/// tan(delta_max) / L if it has one, else smoothing.max_curvature if set.
Limits limits_of(const MotionPlannerConfig& config);

/// One check: how many samples violate it, and the worst value of the checked quantity over all
/// samples (violation when it exceeds the check's limit), with where it occurred.
struct Check {
  std::size_t violations = 0;
  double worst = 0.0;  ///< the largest value of the quantity (see DrivabilityReport)
  double where = 0.0;  ///< arc length (m) or time (s) of `worst`, as the field says
  std::string what;    ///< for collisions: the obstacle hit at `worst` ("bounds" for the walls)
};

/// What check_motion found. Quantities (limits in the file comment):
struct DrivabilityReport {
  Check static_collision;             ///< penetration depth, m (negative: the smallest clearance); where: s
  Check dynamic_collision;            ///< penetration depth, m (negative: the smallest clearance); where: t
  Check curvature;                    ///< |kappa|, 1/m; where: s (no violations without a limit)
  Check yaw_rate;                     ///< v |kappa|, rad/s; where: s
  Check acceleration;                 ///< excess beyond [a_min, a_max], m/s^2 (negative: margin); where: t
  Check speed;                        ///< excess beyond [0, v_max], m/s; where: t
  Check speed_consistency;            ///< |ds/dt - mean v|, m/s; where: t
  Check off_path;                     ///< distance of a sample from the polyline, m; where: t
  Check heading;                      ///< |heading - direction of travel|, rad; where: t
  Check start_heading;                ///< |first direction - start heading|, rad (0 or 1 violation)
  Check cusp;                         ///< turn within kCuspWindow (rad) or backward motion; where: s
  Check end;                          ///< distance of the last sample from the goal, m (0 or 1 violation)
  std::size_t footprint_samples = 0;  ///< static footprint placements tested
  double arc_length = 0.0;            ///< m of polyline judged

  /// Collisions, curvature, yaw rate, acceleration, speed, speed consistency, off path, heading,
  /// cusps and end all without violations (the start heading is not included).
  bool ok() const;
  /// One line: every check's violations and worst value.
  std::string summary() const;
};

/// Which checks apply.
struct CheckOptions {
  bool dynamic_obstacles = true;  ///< false: moving obstacles are ignored (a braking fallback)
  bool end = true;                ///< false: the motion need not reach the goal
};

/// Judges `trajectory` following the polyline `path` (start to goal) for scene.robot among the scene's
/// obstacles and bounds, against `limits` and the scene's goal and goal tolerance.
/// @throws std::invalid_argument for a path of fewer than two distinct points or an empty trajectory.
DrivabilityReport check_motion(const Scene& scene, const std::vector<Vec2>& path,
                               const std::vector<TrajectoryPoint>& trajectory, const Limits& limits,
                               const CheckOptions& options = {});

/// The static part alone for given poses (for example a Dubins path sampled densely): the footprint at
/// each pose against the scene's static obstacles and bounds; `where` is the pose's index.
Check check_static_poses(const Scene& scene, const std::vector<Pose2>& poses);

/// Signed clearance between scene.robot at `pose` and one obstacle shape, m: > 0 apart, <= 0
/// touching or overlapping (then minus the deepest intrusion of a vertex or circle found).
double footprint_clearance(const Footprint& robot, const Pose2& pose, const Shape& obstacle);
/// Signed clearance of the footprint at `pose` from the walls of `bounds` (negative: outside).
double footprint_bounds_clearance(const Footprint& robot, const Pose2& pose, const Bounds2& bounds);

}  // namespace amrrt::oracle
