#pragma once
/// @file
/// Replanning inside a vehicle stack: a persistent planner called once per control cycle
/// (typically 10 Hz) with the ego state and fresh predictions of the moving obstacles.
///
/// It owns the per-world data (the collision world and, through its MotionPlanner, the distance
/// field and the car's guide world), built once and updated where set_obstacles() changes the
/// static obstacles (CollisionWorld::with_obstacles, ObstacleDistanceField::update; the Voronoi graph
/// of AM-RRT* is built again for a changed world). Each cycle:
///  1. stitches onto the previous trajectory as Apollo's trajectory stitcher does: the new
///     trajectory begins with the previous one's points from the ego time t to t + latency
///     (the stitch time), and planning starts from the previous trajectory's state there, so
///     position, heading, speed, acceleration and curvature continue. When the ego has deviated
///     from the previous trajectory (at its time) by more than the thresholds, or there is none,
///     planning starts from the ego state at t instead;
///  2. reuses the previous path from the stitch point on when it is still collision-free in the
///     current world (re-checked with the exact checker, pose by pose and motion by motion) and
///     the goal is unchanged: only the speed stage is replanned, against the new predictions
///     (the previous speed profile is kept when it was safe against the same predictions, covers
///     half a horizon more, and the new profile gets less far by its end);
///  3. otherwise (or when the reused path has no safe speed) runs the whole pipeline
///     (MotionPlanner::plan) from the stitch state, within what is left of the deadline.
/// Slow dynamic obstacles (a lead car crawling or stopped in the lane) are a path decision: when their
/// predicted occupancy over the horizon blocks the way, the path is planned around it
/// (ReplannerConfig::SlowObstacles::around_budget): for a car first by a nudge or lane change along the
/// previous path back onto it past the blocked stretch (SlowObstacles::around_lateral_range), then by the
/// whole path stage in a world with the occupancy; without a way around, the speed stage follows or stops
/// behind them. Where an obstacle standing still (moving under 0.25 m over the horizon) blocks the reused
/// path, the speed stage plans along it only up to the safe gap behind it, so that the car stops there in one
/// go and then holds; a car (planner.vehicle) stops short of that gap by the length of a curvature-bounded
/// S-curve past the obstacle when that S-curve is clear of the static obstacles (it cannot reverse out of a
/// stop too close to pull out), or as soon as it can when it is already nearer. A search that found no way
/// around is repeated when their sampled occupancy changes (ReplannerConfig::SlowObstacles::occupancy_step),
/// and, when AM-RRT* found a guide the car could not follow or the deadline cut it while the slow obstacles
/// stand still, in the next cycles with the next path seeds (up to 4 times, and up to 4 more once the car is
/// at rest when the first failure was met moving); and, when following is the fallback, only when the time
/// left before the deadline covers what the last attempt took (its world with the occupancy is rebuilt, which
/// cannot be interrupted), and never with less left than building that world takes (estimated from the static
/// world's build). The call keeps a whole-call deadline and returns the best result it has by then (every
/// stage polls it: ReplanResult::cut says which stage was cut); a caller's atomic flag cancels it from
/// another thread.
///
/// Time: seconds in the frame of the predictions' trajectories. Units and frame: motion_planner.hpp.
/// Thread safety: one instance per thread (cycle() keeps state); the cancel flag may be set from any thread.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/pipeline/predicted_occupancy.hpp"

namespace amrrt {

/// Settings of a Replanner.
struct ReplannerConfig {
  /// The pipeline of a full replan; its speed.segments is replaced by speed_segments and its
  /// speed.st_rrt.stall_iterations by 0 (a cycle draws all the s-t RRT samples of its horizon).
  MotionPlannerConfig planner;
  /// Speed horizons a cycle plans, >= 1 (the trajectory covers about speed_segments x speed.horizon
  /// seconds; the next cycles extend it). Chaining to the end of a long path costs a horizon each.
  int speed_segments = 1;
  /// Seconds from the ego time to the stitch time, >= 0 (the stack's planning + actuation delay).
  double latency = 0.1;
  /// The ego continues the previous trajectory while it is within these of the previous
  /// trajectory's point at its time: metres of position, radians of heading, m/s of speed (>= 0).
  double max_position_deviation = 0.5;
  double max_heading_deviation = 0.3;
  double max_speed_deviation = 1.0;
  /// Seconds of wall time a cycle may take when the request sets no deadline, > 0.
  double cycle_budget = 0.1;
  /// How a Replanner treats slow dynamic obstacles (a lead car crawling or stopped in the lane): those
  /// predicted no faster than max_speed (mean over the speed horizon) also enter the path stage. Their
  /// footprints, sampled every occupancy_step seconds over the horizon and grown by speed.danger_distance +
  /// occupancy_margin, are obstacles of a world the path is planned around (predicted_occupancy.hpp) when
  /// they block the way. Without a way around, the car follows or stops behind them on its path.
  struct SlowObstacles {
    bool avoid = true;              ///< false: slow obstacles are the speed stage's only, as fast ones
    double max_speed = 2.0;         ///< m/s, in [0, 1e3]
    double occupancy_step = 1.0;    ///< seconds, > 0, at most 1e4 steps per speed horizon
    double occupancy_margin = 0.1;  ///< metres, >= 0
    /// Seconds of wall time, in (0, 86400], the search for a way around may take in a cycle that already
    /// has the fallback of following them along the previous path (at most half of what is left; without
    /// that fallback, half of what is left).
    double around_budget = 0.012;
    /// Metres (and radians of heading), >= 0: a search that found no way around is tried again once the
    /// sampled occupancy differs from the one it failed in by more than this (predictions re-estimated
    /// every cycle move it by their noise; exact comparison would search every cycle).
    double retry_tolerance = 0.05;
    /// Metres, in [0, 100]: a car's search for a way around first nudges along its previous path (a lane
    /// change: a lattice of lateral offsets up to this far on either side of it, twice as far when that
    /// finds nothing, to a rejoin point on it past the blocked stretch), and plans the full path stage only
    /// when that fails. Default: a 3.5 m lane and half a metre. 0: the full path stage only.
    double around_lateral_range = 4.0;

    /// The sampling of predicted_occupancy for a speed stage planning `speed.horizon` seconds ahead and
    /// keeping `speed.danger_distance` (inflation = danger_distance + occupancy_margin).
    OccupancyOptions occupancy(const MotionPlannerConfig::SpeedPlanning& speed) const;
    /// @throws std::invalid_argument naming the first field out of range ("slow_obstacles.<field>" of
    /// ReplannerConfig), the occupancy step against a speed horizon of `speed_horizon` seconds.
    void validate(double speed_horizon) const;
  };
  SlowObstacles slow_obstacles;
  /// True: a changed world (set_obstacles, the world with the slow obstacles' occupancy) is updated from
  /// the one before it, where the obstacles differ; false: built from scratch. Both give the same worlds,
  /// distance fields and plans.
  bool update_worlds = true;
  /// Metres, >= 0: at rest, a new speed profile that gets less than this far is not started (a sampling
  /// speed planner's stops behind a slow obstacle land anywhere short of the safe gap, so restarting for
  /// each creeps up in stop-and-go steps): the car holds where it stopped, when standing there keeps
  /// speed.danger_distance from every prediction over the horizon. 0: never held. (Behind an obstacle
  /// standing still the car stops at the gap itself; see the file comment.)
  double min_restart_distance = 2.0;
  /// @throws std::invalid_argument naming the first field out of range (planner fields as
  /// MotionPlannerConfig, slow_obstacles as SlowObstacles::validate).
  void validate() const;
};

/// The vehicle's state at the start of a cycle (rear axle or the footprint's reference point).
struct EgoState {
  double x = 0.0;        ///< metres
  double y = 0.0;        ///< metres
  double heading = 0.0;  ///< radians
  double kappa = 0.0;    ///< 1/m, positive turning left
  double v = 0.0;        ///< m/s, >= 0
  double a = 0.0;        ///< m/s^2
  double t = 0.0;        ///< seconds, the predictions' time frame
};

/// Where to go.
struct ReplanGoal {
  Pose2 pose;
  double tolerance = 0.0;            ///< metres, >= 0
  bool heading_constrained = false;  ///< arrive in pose.heading
};

/// One cycle's input.
struct ReplanRequest {
  EgoState ego;
  std::vector<DynamicObstacle> predictions;  ///< the moving obstacles' predicted trajectories
  std::optional<ReplanGoal> goal;            ///< a new goal; none keeps the current one
  /// Whole-call deadline; none: now + ReplannerConfig::cycle_budget.
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// Cancels the cycle once true (may be set from another thread; must outlive the call).
  const std::atomic<bool>* cancel = nullptr;
  /// The clock `deadline` is read on; null: steady_clock::now (tests inject a counter).
  std::function<std::chrono::steady_clock::time_point()> clock;
};

/// Outcome of a cycle.
enum class ReplanStatus {
  Ok,           ///< a new trajectory, safe against the predictions
  NoSafeSpeed,  ///< a new trajectory along a valid path, but it is the braking profile: NOT safe
  /// The deadline passed before a new trajectory was found: the trajectory is the previous one from
  /// the ego time on (empty without one), not re-checked.
  DeadlineExceeded,
  Cancelled,     ///< the cancel flag was seen: the trajectory is the previous one from the ego time on
  NoPath,        ///< no path in the budget and nothing to fall back on; the trajectory is the previous one
  InvalidStart,  ///< the stitch (or ego) pose collides or is out of bounds
  InvalidGoal,   ///< the goal collides or is out of bounds
  Failed,        ///< a stage failed on an unexpected error (message names it)
};
/// Name of a status, e.g. "ok", "deadline_exceeded".
std::string to_string(ReplanStatus status);

/// Where the cycle planned from.
enum class StitchMode {
  Previous,  ///< the previous trajectory at the stitch time (it starts with that trajectory's points)
  Ego,       ///< the ego state: first cycle, previous trajectory ended, or deviation over a threshold
};

/// What a cycle returns.
struct ReplanResult {
  ReplanStatus status = ReplanStatus::NoPath;
  std::string message;  ///< what happened: why it replanned from the ego, what was reused or cut
  /// From the ego time on: the stitched prefix (previous points in [t, stitch time)), then the
  /// new plan from the stitch time. Every point's relative_time is measured from ego.t, its s along
  /// `path` from the stitch point (negative on the prefix).
  std::vector<TrajectoryPoint> trajectory;
  StitchMode stitch_mode = StitchMode::Ego;
  double stitch_time = 0.0;   ///< seconds: where the new plan starts
  bool path_reused = false;   ///< only the speed was replanned, along the previous path
  bool deadline_cut = false;  ///< the deadline stopped or skipped a stage (message names it)
  MotionPlan::StageCuts cut;  ///< which stage of the trajectory's plan was cut (MotionPlan::cut)
  /// The followed path and its curvature (1/m per point): from the stitch point, or, when the previous
  /// path was reused, from its sample at or before the stitch point (so that the path keeps the curve's
  /// samples; the stitch point lies on its first segment, at s = 0).
  std::vector<Vec2> path;
  std::vector<double> path_curvature;
  /// The full pipeline's plan when the trajectory came from it, or a failed full replan's (stage times,
  /// tree, raw path, status); else none.
  std::optional<MotionPlan> full_plan;
  StageTime total_time;
};

/// The trajectory's state at time t (seconds): linear between its samples in every field, the
/// heading turning the shorter way; the first or last point outside its span (t and
/// relative_time shifted to t). @throws std::invalid_argument for an empty trajectory.
TrajectoryPoint trajectory_point_at(const std::vector<TrajectoryPoint>& trajectory, double t);

struct ReplannerSetup;

class Replanner {
 public:
  /// A replanner for a robot of footprint `robot` among `obstacles` (and the cells of `occupancy`, a
  /// grid layer, may be null: Scene::occupancy) inside `bounds`, heading for `goal`.
  /// @throws std::invalid_argument from config.validate(), from CollisionWorld's constructor for
  /// invalid geometry, and for a goal out of range.
  Replanner(ReplannerConfig config, const Bounds2& bounds, const Footprint& robot,
            const std::vector<StaticObstacle>& obstacles, const ReplanGoal& goal,
            std::shared_ptr<const OccupancyGrid> occupancy = nullptr);
  /// The scene's bounds, robot, static obstacles, grid layer and goal (its dynamic obstacles are the
  /// caller's predictions).
  Replanner(ReplannerConfig config, const Scene& scene);
  /// As the constructors, within `stop` (the caller's setup budget or cancel flag); see ReplannerSetup.
  /// @throws std::invalid_argument as the constructors.
  static ReplannerSetup create(ReplannerConfig config, const Bounds2& bounds, const Footprint& robot,
                               const std::vector<StaticObstacle>& obstacles, const ReplanGoal& goal,
                               std::shared_ptr<const OccupancyGrid> occupancy, const StopCondition& stop);
  static ReplannerSetup create(ReplannerConfig config, const Scene& scene, const StopCondition& stop);
  ~Replanner();
  Replanner(Replanner&&) noexcept;
  Replanner& operator=(Replanner&&) noexcept;

  const ReplannerConfig& config() const;
  const std::shared_ptr<const CollisionWorld>& world() const;
  const ReplanGoal& goal() const;

  /// Replaces the static obstacles (the grid layer is kept). When they differ from the current ones, the
  /// world() becomes a new world, and the data cached for it (distance field, guide world) is updated here
  /// (ReplannerConfig::update_worlds); the next cycle
  /// re-checks the previous path in the new world. `stop` (the caller's budget or cancel flag) bounds the
  /// distance field's update: returns false when it cut it (the world is replaced all the same; the next
  /// cycle's full plan builds the field within its own deadline), true otherwise.
  /// @throws std::invalid_argument as CollisionWorld's constructor (the replanner is unchanged then).
  bool set_obstacles(const std::vector<StaticObstacle>& obstacles, const StopCondition& stop = {});

  /// Forgets the previous trajectory and path (also the warm start of the next full plan): the next
  /// cycle plans from the ego state as a new Replanner would.
  void reset();

  /// One planning cycle (see the file comment). @throws std::invalid_argument for a non-finite or
  /// out-of-range ego state, goal or prediction (the message names the field). Every other outcome is a
  /// status.
  ReplanResult cycle(const ReplanRequest& request);

  /// The trajectory the last cycle returned (empty before the first and after reset()).
  const std::vector<TrajectoryPoint>& previous_trajectory() const;

 private:
  struct Impl;
  explicit Replanner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// How Replanner::create's setup ended.
enum class ReplannerSetupStatus {
  Ready,     ///< built whole: the collision world and the data MotionPlanner::prepare caches
  FieldCut,  ///< the stop's deadline cut the distance field's build (nothing of it is kept): the replanner
             ///< works; its first full plan builds the field within that cycle's deadline
  Stopped,   ///< the cancel flag, or the deadline before the collision world was built (its build cannot
             ///< be interrupted: the stop is read before and after it): no replanner
};

/// A Replanner built within a budget, or none, with what was cut.
struct ReplannerSetup {
  ReplannerSetupStatus status = ReplannerSetupStatus::Stopped;
  std::optional<Replanner> replanner;  ///< none exactly when Stopped
  std::string message;                 ///< what was cut (empty when Ready)
};

}  // namespace amrrt
