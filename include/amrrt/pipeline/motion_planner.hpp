#pragma once
/// @file
/// The whole motion-planning pipeline behind one call: from a scene (or a collision world, a
/// start, a goal and dynamic obstacles) to a time-parametrized trajectory.
///
/// Stages, each timed:
///  1. path planning: AM-RRT* (amrrt_star.hpp) on the exact collision world, stopped after
///     `path.iterations` iterations or `path.time_limit` seconds, whichever comes first;
///  2. path optimization: the B-spline optimizer (bspline_optimizer.hpp), which returns a
///     verified collision-free curve or, as a last resort, the planner's polyline;
///  3. speed planning: the s-t RRT (st_rrt.hpp) along the optimized path against the dynamic
///     obstacles' predicted trajectories (static obstacles are the path's business and are not
///     put in the s-t space: a path may pass them closer than d_danger), one horizon after the
///     other; a horizon in which no moving obstacle comes within d_danger of the path where the
///     robot can be (StSpaceConfig::reach) is the time-optimal
///     motion under the braking envelope capped at the expected speed (speed_envelope.hpp), with
///     no s-t RRT: on a static scene the whole profile is the time-optimal one.
/// The trajectory samples the speed profile every `speed.sample_step` seconds and places each
/// sample on the optimized path.
///
/// Determinism: the same config (seeds included) and inputs give the same trajectory, also when
/// other MotionPlanner instances plan on other threads at the same time, as long as no other
/// code creates OMPL random number generators concurrently: OMPL seeds each generator from one
/// process-wide sequence, so the planner creates all of its generators under a process-wide
/// lock right after re-seeding that sequence (see motion_planner.cpp).
///
/// Thread safety: separate instances may be used from separate threads at once; one instance
/// must not be used by two threads at once (plan() caches per-world data).
/// Units: metres, seconds, radians, m/s, m/s^2, 1/m. World frame of geometry.hpp.
/// OMPL, FCL and NLopt stay out of this header.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/path_planning/potential_params.hpp"
#include "amrrt/path_planning/voronoi_points.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"
#include "amrrt/scene/stop_condition.hpp"
#include "amrrt/speed_planning/st_rrt.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt {

/// Most horizons MotionPlanner chains to reach the end of a path (MotionPlannerConfig::speed.segments = 0).
inline constexpr int kMaxSpeedSegments = 200;

/// Settings of every stage. The defaults plan the default scene (scenes/normal.yaml) in a few
/// tens of milliseconds; docs/scene-format.md ("planner") lists the same fields as YAML.
struct MotionPlannerConfig {
  /// Stage 1, AM-RRT*.
  struct PathPlanning {
    /// Iterations of AM-RRT*, in [1, 1e8], once a path into the goal region exists (without one it
    /// goes on until time_limit). The default gives a path near the reference optimum on the
    /// default scene; the optimizer does the rest.
    unsigned iterations = 2000;
    double time_limit = 1.0;  ///< seconds of wall time of the path stage, in (0, 86400]: caps the iterations
    std::uint32_t seed = 1;   ///< >= 1 (OMPL replaces 0 by 1)
    double range = 0.0;       ///< metres, >= 0; 0 keeps AM-RRT*'s default (0.2 x map extent)
    double goal_bias = 0.05;  ///< [0, 1]
    double rewire_factor = 1.1;  ///< >= 1
    /// AM-RRT*'s attractive potential and its descent (meanings, units and ranges in
    /// potential_params.hpp). The pipeline's defaults are default_potential(), not AM-RRT*'s own.
    PotentialParams potential = default_potential();

    /// PotentialParams{} with the paper's Local descent (VoronoiMode::Local) at attraction
    /// probability 0.1.
    static PotentialParams default_potential();
  };
  /// Stage 3, speed planning.
  struct SpeedPlanning {
    /// Limits, cost weights, iterations and seed of the s-t RRT. `st_rrt.limits` are the speed
    /// limits of the whole trajectory.
    StRrtConfig st_rrt;
    /// Seconds one s-t RRT plans ahead (the paper's planning horizon), > 0.
    double horizon = 5.0;
    /// Horizons chained (receding: each starts from the previous one's end state), >= 0.
    /// 0 chains as many as it takes to come to rest at the end of the path (at most
    /// kMaxSpeedSegments); 1 plans one horizon, as a replanning cycle does.
    int segments = 0;
    /// The danger distance d_danger to dynamic obstacles, metres, >= 0 (StSpaceConfig).
    double danger_distance = StSpaceConfig{}.danger_distance;
    double time_step = 0.05;     ///< s-t slice spacing, seconds, > 0
    double s_step = 0.05;        ///< s-t sample spacing, metres, > 0
    double sample_step = 0.1;    ///< trajectory sample spacing, seconds, > 0
    double path_spacing = 0.02;  ///< spacing of the optimized path's polyline, metres, > 0
  };

  PathPlanning path;
  /// Stage 2. `smoothing.lambda` is the paper's lambda (Eq. 11) in the optimizer's scale-free
  /// energy (dimensionless, default 0.25, see bspline_optimizer.hpp).
  BSplineOptimizerOptions smoothing;
  /// False skips stage 2 (the trajectory then follows the planner's polyline).
  bool optimize = true;
  SpeedPlanning speed;
  /// The car, when the robot is one (the scene's `vehicle:` block in load_motion_planner_config):
  /// its curvature limit tan(delta_max) / L becomes the
  /// optimizer's kappa_max unless `smoothing.max_curvature` is set.
  std::optional<KinematicBicycleParams> vehicle;

  /// @throws std::invalid_argument naming the first field out of its documented range.
  void validate() const;
};

/// Outcome of plan(). MotionPlan::message says more.
enum class MotionPlanStatus {
  Ok,            ///< a collision-free path within the vehicle's limits and a speed profile keeping d_danger
  InvalidStart,  ///< the start pose is in collision or out of bounds
  InvalidGoal,   ///< the goal pose is in collision or out of bounds
  NoPath,        ///< no path into the goal region (for a car: none within its curvature limit) in the budget
  NoSafeSpeed,   ///< a path exists, but the trajectory is the braking profile: NOT safe
  Failed,        ///< a stage failed on an unexpected error; no trajectory (message names the stage)
  Cancelled,     ///< MotionRequest::cancel was set; no trajectory
};
/// Name of a status, e.g. "ok", "no_path".
std::string to_string(MotionPlanStatus status);

/// Which curve the trajectory follows.
enum class PathSource {
  Spline,                ///< the optimized B-spline (stage 2 succeeded, within the limits)
  CurvatureBoundedArcs,  ///< a car's curvature-bounded Dubins path (stage 2 failed or was skipped)
  RawPolyline,           ///< the planner's polyline (a robot without a vehicle, already at the goal)
  /// The planner's polyline, its corners rounded by collision-free arcs (rounded_polyline.hpp; a robot
  /// without a vehicle; stage 2 failed or was skipped).
  RoundedPolyline,
};
/// Name of a path source, e.g. "spline".
std::string to_string(PathSource source);

/// One trajectory sample.
struct TrajectoryPoint {
  double t = 0.0;          ///< seconds
  double s = 0.0;          ///< metres of arc length along MotionPlan::optimized_path from its start
  double x = 0.0;          ///< metres
  double y = 0.0;          ///< metres
  double heading = 0.0;    ///< radians, the path's tangent direction (the direction of travel)
  double curvature = 0.0;  ///< 1/m, positive turning left: the followed curve's own curvature
  double v = 0.0;          ///< m/s along the path, >= 0
  double a = 0.0;          ///< m/s^2 along the path
  double dkappa = 0.0;     ///< 1/m^2, d curvature / ds of the followed curve
  /// Seconds since the plan's start time (MotionRequest::start_time; a replanning cycle's ego time).
  double relative_time = 0.0;
};

/// Time a stage took: wall clock and the planning thread's CPU clock (on a loaded machine the
/// CPU time is the time the stage actually ran).
struct StageTime {
  double wall_ms = 0.0;
  double cpu_ms = 0.0;
};

/// What plan() returns: the trajectory, and what the stages produced on the way (for pictures).
struct MotionPlan {
  MotionPlanStatus status = MotionPlanStatus::NoPath;
  /// What happened, in a sentence or two (why a stage failed, which fallback was taken).
  std::string message;
  std::vector<TrajectoryPoint> trajectory;  ///< empty unless the path stage succeeded

  StageTime path_planning_time;
  StageTime optimization_time;
  StageTime speed_planning_time;
  StageTime total_time;

  /// Stage 1: the AM-RRT* tree's edges, iterations run and nodes; its path (start to goal).
  std::vector<std::pair<Vec2, Vec2>> tree_edges;
  std::uint64_t planner_iterations = 0;
  /// States of MotionRequest::warm_start_path that stage 1 linked into its tree (0: none given or none
  /// valid).
  std::size_t warm_start_states = 0;
  /// Stage 1's polyline for the robot, or for a car's disk proxy (before the car's curvature-bounded
  /// path is fitted to it): what the next plan's MotionRequest::warm_start_path can reuse.
  std::vector<Vec2> guide_path;
  /// A car's guides that threaded a gap the car could not pass: each one's bottleneck (the point where
  /// its curvature-bounded path got stuck), blocked for the disk proxy before the guide was planned again
  /// (guide_path and the tree fields are those of the last guide found: a retry that found none leaves
  /// them). Empty when the first guide was followed.
  std::vector<Vec2> blocked_gaps;
  std::size_t tree_nodes = 0;
  /// Seconds AM-RRT*'s attraction graph (the Voronoi graph of the world) took to build in this plan, not
  /// interruptible inside Boost.Polygon; about 0 when MotionPlanner had it cached for the world.
  double attraction_seconds = 0.0;
  /// What that graph was built from: the setup gets half of stage 1's time and falls back to the
  /// obstacle centres, then to no graph (goal potential only), when the finer input does not fit
  /// (attraction_graph()). None also when the stop cut the setup before any graph was built, or stage 1
  /// did not run.
  VoronoiInput attraction_input = VoronoiInput::None;
  std::vector<Vec2> raw_path;
  double raw_path_length = 0.0;  ///< metres
  /// Stage 2: the control points of the optimized curve (empty when it returned its input)
  /// and the collision-free polyline the trajectory follows (the curve's verified chords, or
  /// the raw path).
  std::vector<Vec2> control_points;
  std::vector<Vec2> optimized_path;
  /// The followed curve's own curvature at each point of optimized_path (1/m; empty for a raw
  /// polyline, whose curvature the speed stage box-filters).
  std::vector<double> optimized_path_curvature;
  double optimized_path_length = 0.0;  ///< metres
  SmoothingOutcome smoothing_outcome = SmoothingOutcome::ReturnedInput;
  PathSource path_source = PathSource::RawPolyline;
  /// For a vehicle: the curvature limit its path is planned within (1/m): its kinematic
  /// kappa_max = tan(delta_max) / L, lowered to what the dynamic bicycle (the preset of its size,
  /// vehicle_model.hpp) reaches in a steady turn at 0.85 delta_max at the speed of its tightest
  /// turn under omega_max. max_curvature is the largest |curvature| of the followed curve
  /// (optimized_path_curvature), 0 for a raw polyline.
  std::optional<double> curvature_limit;
  double max_curvature = 0.0;
  /// For a vehicle: the largest distance (metres) between the followed curve and the rear axle
  /// of the 5-DOF dynamic bicycle (vehicle_model.hpp) driving it with the tracking controller of
  /// vehicle_planning.hpp (track_arc_path) at the trajectory's speed v(s) (at least a fifth of its top
  /// speed: the model is singular at rest); none when not checked or when a steady turn at that
  /// speed needs more than the steering limit.
  std::optional<double> tracking_error;
  /// Stage 3: the profile s(t) along optimized_path (the horizons chained) and the s-t RRT tree
  /// of the first horizon (empty when no moving obstacle reaches it: that horizon is then the
  /// time-optimal motion, see plan()).
  SpeedProfile speed_profile;
  int speed_segments = 0;  ///< horizons planned
  StRrtTree st_tree;
  /// MotionRequest::deadline stopped or skipped a stage (`cut` says which, message says how).
  bool deadline_cut = false;
  /// The stages the deadline (or, in stage 3, the cancel flag of plan_speed) stopped early:
  /// path: AM-RRT* or the car's guided Dubins path stopped before its iterations; optimization: the
  /// B-spline stage skipped or stopped (the trajectory follows the best verified curve so far or the
  /// stage-1 path, within the curvature limit); speed: the s-t RRT stopped (its best safe profile so
  /// far, or the braking profile with status NoSafeSpeed) or the chain of horizons ended early (the
  /// trajectory then ends moving, below the braking envelope).
  struct StageCuts {
    bool path = false;
    bool optimization = false;
    bool speed = false;
  } cut;
};

/// The robot's state when a speed replanning starts.
struct SpeedPlanStart {
  double t = 0.0;  ///< seconds (the time frame of the obstacles' trajectories)
  double s = 0.0;  ///< metres along the path
  double v = 0.0;  ///< m/s, in [0, v_max]
  double a = 0.0;  ///< m/s^2 (for the jerk cost)
};

/// The MotionPlannerConfig of a scene file: the defaults, overridden by the fields of its
/// top-level `planner:` block (absent: all defaults). The block is specified in
/// docs/scene-format.md ("planner"); the rest of the file is not checked here (load_scene does).
/// @throws InputError naming the file, the field (for example `planner.speed.v_max`) and the
/// line for unreadable files, invalid YAML, unknown or duplicate keys, wrong types, and values
/// out of their documented range.
MotionPlannerConfig load_motion_planner_config(const std::string& scene_path);

/// As load_motion_planner_config for YAML text in memory; `source_name` names it in errors.
MotionPlannerConfig parse_motion_planner_config(const std::string& yaml_text, const std::string& source_name);

/// One planning request in the world frame: where the robot is, where it should go, and what moves.
struct MotionRequest {
  Pose2 start;               ///< the robot's pose; a car leaves in its heading
  double start_time = 0.0;   ///< seconds, the time frame of the dynamic obstacles' trajectories
  double start_speed = 0.0;  ///< m/s, in [0, v_max]
  Pose2 goal;
  /// Metres, >= 0: the path ends within this distance of goal.position() (0: on it).
  double goal_tolerance = 0.0;
  /// True when the path must arrive in goal.heading (a car parking); otherwise the heading is free.
  bool goal_heading_constrained = false;
  std::vector<DynamicObstacle> dynamic_obstacles;
  double start_acceleration = 0.0;  ///< m/s^2, finite: the speed profile starts with it (jerk cost)
  /// 1/m, finite, positive turning left: the optimized B-spline leaves the start with this curvature
  /// (within the curvature limit) when the robot starts moving (start_speed > 0); other paths (a car's
  /// arcs when stage 2 fails, a rounded polyline) do not take it.
  double start_curvature = 0.0;
  /// Whole-call deadline: stage 1 stops at the earlier of it and path.time_limit, keeping `stage_reserve`
  /// of what remains for stages 2 and 3; stage 2 is skipped when less than half the reserve is left, its
  /// optimizer stopped at the deadline (a disk robot's: earlier by the estimated time of rounding the
  /// polyline's corners, run after a cut); stage 3 stops sampling at it (MotionPlan::cut says which stage
  /// was cut). Not interruptible: building one s-t space, one B-spline verification. None: no deadline.
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// Share of the time to the deadline kept for stages 2 and 3 when stage 1 starts, in [0, 1).
  double stage_reserve = 0.4;
  /// Polled by every stage; once true, plan() returns MotionPlanStatus::Cancelled (may be set
  /// from another thread; must outlive the call). Null: not cancellable.
  const std::atomic<bool>* cancel = nullptr;
  /// The clock `deadline` is read on; null: steady_clock::now (tests inject a counter). Stage
  /// times (StageTime) are always measured on the real clocks.
  std::function<std::chrono::steady_clock::time_point()> clock;
  /// Warm start of stage 1: positions of an earlier path from near the start to the goal (e.g. the
  /// previous plan's `guide_path`), each |coordinate| <= 1e6 m. AM-RRT* links those still valid and
  /// reachable from the start into its tree before it samples (AMRRTstar::setWarmStartPath), so a
  /// path that is still free gives a solution at once. Empty: none.
  std::vector<Vec2> warm_start_path;
};

/// The request of `scene`: its start, goal, goal tolerance, goal-heading constraint and dynamic
/// obstacles, from rest at t = 0 (what MotionPlanner::plan(scene) plans).
MotionRequest motion_request(const Scene& scene);

class MotionPlanner {
 public:
  /// @throws std::invalid_argument from config.validate().
  explicit MotionPlanner(MotionPlannerConfig config = {});
  ~MotionPlanner();
  MotionPlanner(MotionPlanner&&) noexcept;
  MotionPlanner& operator=(MotionPlanner&&) noexcept;

  const MotionPlannerConfig& config() const;

  /// Plans the scene: its world, start, goal, goal tolerance, goal-heading constraint and dynamic
  /// obstacles, from rest at t = 0.
  MotionPlan plan(const Scene& scene);

  /// Plans `request` in `world`, keeping d_danger from its dynamic obstacles along the way.
  ///
  /// A robot with a vehicle (config().vehicle, or a rectangle footprint: see vehicle_for) is a
  /// car: AM-RRT* plans a guide for a disk of half the car's width, plan_guided_dubins_path
  /// turns it into a curvature-bounded path for the real footprint that leaves in the start
  /// heading (and arrives in the goal heading when constrained), and the optimized B-spline
  /// replaces it only when it is verified collision-free for the oriented footprint and within
  /// kappa_max. A robot without a vehicle (a disk) turns on the spot: its curve's end headings
  /// are free. The world is reused between calls (its distance field is cached while the same
  /// world is passed).
  /// @throws std::invalid_argument for a null world, a non-finite input, a negative goal
  /// tolerance or a start speed outside [0, v_max]. Every other outcome is a status.
  MotionPlan plan(const std::shared_ptr<const CollisionWorld>& world, const MotionRequest& request);

  /// Builds now what plan() caches for `world` (the optimizer and its distance field; a car's
  /// guide world for half its width), so that the next plan(world, ...) does not pay for it; the
  /// distance field keeps what updating it for a changed world needs (the Replanner calls this).
  /// `stop` bounds the distance field's build: returns false when it cut it (nothing is cached then;
  /// the next plan() builds the field within its own deadline, or skips stage 2), true otherwise.
  /// @throws std::invalid_argument for a null world or optimizer options the world rejects.
  bool prepare(const std::shared_ptr<const CollisionWorld>& world, const StopCondition& stop = {});

  /// plan(world, request) with the goal heading free.
  MotionPlan plan(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start, const Pose2& goal,
                  double goal_tolerance, const std::vector<DynamicObstacle>& dynamic_obstacles,
                  double start_time = 0.0, double start_speed = 0.0);

  /// The vehicle plan() uses for `robot`: config().vehicle when set; otherwise, for a rectangle
  /// footprint, a kinematic bicycle of passenger-car proportions (wheelbase 0.6 x length,
  /// max steering 0.6 rad); none for a disk.
  std::optional<KinematicBicycleParams> vehicle_for(const Footprint& robot) const;

  /// Stage 3 alone, for replanning the speed along a path already planned (the robot's
  /// footprint `robot` at distance `start.s` along `path`): fills `plan`'s speed_profile,
  /// st_tree, speed_segments, trajectory (from start.t) and speed_planning_time, and sets its
  /// status to Ok or NoSafeSpeed (a horizon without a safe profile ends the chain with the
  /// braking profile). The chain ends at rest at the end of the path, or after
  /// config().speed.segments horizons, or when `stop` says so (plan.cut.speed, plan.message).
  /// @throws std::invalid_argument for a path of fewer than two distinct points or a start
  /// outside [0, path length] x [0, v_max].
  void plan_speed(const std::vector<Vec2>& path, const Footprint& robot, const SpeedPlanStart& start,
                  const std::vector<DynamicObstacle>& dynamic_obstacles, MotionPlan& plan,
                  const StopCondition& stop = {}) const;

  /// plan_speed along a curve sampled with its own curvature (1/m, one per point, e.g.
  /// MotionPlan::optimized_path_curvature): the yaw-rate limit and the trajectory's curvature
  /// are the curve's, not a box-filtered estimate. @throws std::invalid_argument also when the
  /// sizes differ.
  void plan_speed(const std::vector<Vec2>& path, const std::vector<double>& curvature, const Footprint& robot,
                  const SpeedPlanStart& start, const std::vector<DynamicObstacle>& dynamic_obstacles,
                  MotionPlan& plan, const StopCondition& stop = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amrrt
