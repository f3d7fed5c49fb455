#pragma once
// Replanner's helpers (src/pipeline only) for stopping behind obstacles: whether standing still is
// safe, and where an obstacle that stands still blocks the path. Units and frame: motion_planner.hpp.

#include <optional>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"
#include "amrrt/speed_planning/reference_line.hpp"

namespace amrrt::replan {

/// True when `robot` standing at `pose` from time t keeps `danger_distance` from every prediction over
/// `horizon` seconds: the predicted footprints every 0.1 s, each grown by half its motion to the next
/// sample (translation, and rotation times its bounding radius), so that the samples cover the motion in
/// between. `bounds`: the map's (widened here, so that its walls do not count).
bool standing_is_safe(const Bounds2& bounds, const Footprint& robot, const Pose2& pose, double t,
                      const std::vector<DynamicObstacle>& predictions, double horizon,
                      double danger_distance);

/// Metres a prediction may move over the horizon and still count as standing still (a stopped car
/// re-predicted from noisy observations, or one crawling at a few cm/s: standing short of where it is
/// now is as safe).
inline constexpr double kStandingStill = 0.25;

/// Metres the footprint of `obstacle` sweeps beyond where it is at t over the next `horizon` seconds (its
/// predicted poses every 0.5 s, translation plus rotation times its bounding radius; at most the true value
/// between samples of a smooth motion).
double predicted_motion(const DynamicObstacle& obstacle, double t, double horizon);

/// The arc length along `line`, in [from_s, until_s), up to which `robot` (heading along the line) keeps
/// `danger_distance` from the obstacles predicted to stand still from t over `horizon` seconds (moving
/// at most kStandingStill; each footprint grown by what it moves), to within 1 cm short of where it
/// first comes closer. None when none comes closer before until_s, or when the robot at from_s is
/// already that close to one. The result lies on the grid k x 1 cm - grid_offset (pass the arc length of
/// line's start along a longer path it was cut from, so that cycles along that path find the same stop).
/// Probes every 0.25 m: an obstacle thinner than that in s may be missed (the caller's speed stage still
/// keeps the distance; this only tells it where the way ends).
std::optional<double> standing_obstacle_stop(const ReferenceLine& line, const Bounds2& bounds,
                                             const Footprint& robot, double from_s, double until_s, double t,
                                             const std::vector<DynamicObstacle>& predictions, double horizon,
                                             double danger_distance, double grid_offset = 0.0);

/// Longitudinal metres a car turning at most `kappa` (1/m, > 0) needs to move `offset` metres (>= 0)
/// sideways and be straight again: two opposite arcs of radius 1/kappa (an S-curve; beyond 2/kappa
/// sideways, two quarter circles joined by a sideways straight).
double pull_out_length(double offset, double kappa);

/// Where along `line` a car turning at most `kappa` (1/m, > 0) should stop behind the obstacles standing
/// still (as standing_obstacle_stop) so that it can still pull out past them: `gap_s` is the stop at the
/// safe gap (standing_obstacle_stop's result), the result lies behind it by the pull-out length (on its
/// 1 cm grid) for the sideways move that clears them by `danger_distance`, to the left or the right, at
/// kappa or, failing that, at a half or a third of it, when that S-curve and the straight run past them
/// keep the robot collision-free in `world` (the static obstacles, poses every 0.1 m) and
/// `danger_distance` from them. None when no side
/// is clear (a closed lane: stopping at the gap is all there is) or no obstacle stands still. The result
/// may lie behind the car (it is past the point from which it could pull out).
std::optional<double> pull_out_stop(const ReferenceLine& line, const CollisionWorld& world, double gap_s,
                                    double t, const std::vector<DynamicObstacle>& predictions, double horizon,
                                    double danger_distance, double kappa);

/// `predictions` with those that stand still from t over `horizon` (as standing_obstacle_stop) moved by
/// `by` (metres, world frame): for the speed stage, so that it keeps its distance from where the car should
/// stop (pull_out_stop) as it does from the obstacle itself.
std::vector<DynamicObstacle> standing_ones_moved(const std::vector<DynamicObstacle>& predictions, double t,
                                                 double horizon, const Vec2& by);

/// `path` (with `curvature`, one per point, or empty) up to arc length s in (0, length]: its points
/// before s, then the point at s (curvature interpolated).
void path_until(const std::vector<Vec2>& path, const std::vector<double>& curvature, double s,
                std::vector<Vec2>& out, std::vector<double>& out_curvature);

}  // namespace amrrt::replan
