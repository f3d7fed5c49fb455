#pragma once
// Replanner's private parts: its state between cycles (replanner.cpp) and a cycle's steps
// (replanner_cycle.cpp).
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/pipeline/predicted_occupancy.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "replan_paths.hpp"
#include "replanner_stops.hpp"

namespace amrrt {

struct Replanner::Impl {
  using Clock = std::chrono::steady_clock;
  // Metres of path left that count as arrived (MotionPlanner's speed stage uses the same).
  static constexpr double kAtEnd = 1e-3;
  // Seconds within which two trajectory times are one (t + latency is not exactly a sample time).
  static constexpr double kSameTime = 1e-9;
  // Searches for a way around repeated for one occupancy that stands still when the failure may be by
  // chance (failed_by_chance). (Retrying a moving occupancy's too, once, passed one more seed of 20 in
  // the drive tests, but doubled the searches while following: amrrt_drive's cycle CPU p95 went from ~6
  // to 10-23 ms.)
  static constexpr int kStillRetries = 4;
  // m/s at or below which the car counts as at rest (a held trajectory's speed is exactly 0).
  static constexpr double kAtRestSpeed = 1e-3;

  static double thread_cpu_ms();
  static MotionPlannerConfig cycle_config(const ReplannerConfig& config);

  ReplannerConfig config;
  MotionPlanner planner;
  std::shared_ptr<const CollisionWorld> world;
  ReplanGoal goal;
  // The previous cycle's result and what it was planned for.
  std::vector<TrajectoryPoint> trajectory;
  std::vector<Vec2> path;
  std::vector<double> path_curvature;
  double path_s0 = 0.0;  // the trajectory's s at path.front() (<= 0)
  // Arc length of path.front() along the path as a full plan gave it (a reused path is cut at the front
  // each cycle): a frame that stays put while the path is reused.
  double path_arc0 = 0.0;
  bool trajectory_safe = false;              // its status was Ok
  std::vector<DynamicObstacle> predictions;  // what it was planned against
  bool path_checked_in_world = false;        // the path was planned or re-checked in the current world
  bool path_for_goal = false;                // the path leads to the current goal
  // The last full plan's stage-1 guide to the current goal: the next full plan's warm start.
  std::vector<Vec2> guide;
  // The path stage's world with the slow obstacles' predicted occupancy (cached while it is unchanged),
  // its planner (its own distance field cache), and the retry key of the last search that found no way
  // around.
  MotionPlanner around_planner;
  std::vector<StaticObstacle> occupancy;
  std::shared_ptr<const CollisionWorld> occupancy_world, occupancy_of;
  std::optional<std::vector<StaticObstacle>> failed_occupancy;  // retry_key when no way around was found
  // That failure may be the seed's or the clock's, not the map's (AM-RRT* found a guide the car could not
  // follow, or the deadline cut the search): when the slow obstacles stand still (a stopped car's
  // occupancy never changes; a moving one's is searched anew once it moves on), it is retried in the next
  // cycles, each time with the next path seed, kStillRetries times at most.
  bool failed_by_chance = false;
  int around_retries = 0;
  int around_reseeds = 0;         // seeds used so far: each retry takes the next one
  bool failed_in_motion = false;  // that failure was first met while moving
  // Seconds (on the request's clock) the last search for a way around took, its world's build included:
  // a cycle with a fallback starts the next search only when that much is left before the deadline
  // (lowered by a tenth at every skip, so that one slow search does not stop them for good).
  double around_seconds = 0.0;
  // Seconds a search for a way around cannot be interrupted in: before the first search, building its
  // world (static obstacles plus occupancy) and, for a car, that world's disk proxy for the guide, estimated
  // from the static world's build (around_world_seconds, CPU) plus its Voronoi graph's build in a full plan
  // (around_build_floor); then what the last search was measured to overrun by (see search_way_around). A
  // search starts only with this much left, the first one too.
  double around_floor = 0.0, around_build_floor = 0.0, around_world_seconds = 0.0;
  // Where (arc length in the path_arc0 frame) the car stops behind an obstacle standing still so that it
  // can still pull out past it (replan::pull_out_stop), once chosen along the reused path.
  std::optional<double> pull_out_stop_arc;

  Impl(ReplannerConfig c, std::shared_ptr<const CollisionWorld> w, const ReplanGoal& g)
      : config(std::move(c)),
        planner(cycle_config(config)),
        world(std::move(w)),
        goal(g),
        around_planner(cycle_config(config)) {}

  // The predicted occupancy of the slow obstacles at t, less the samples the footprint at `start`
  // overlaps (the car already close behind one: the speed stage keeps its distance). `sampled` is
  // the occupancy before that.
  std::vector<StaticObstacle> occupancy_pieces(const std::vector<DynamicObstacle>& predictions, double t,
                                               const Pose2& start,
                                               std::vector<StaticObstacle>& sampled) const {
    sampled.clear();
    if (!config.slow_obstacles.avoid) return {};
    sampled = predicted_occupancy(predictions, t, occupancy_options());
    std::vector<StaticObstacle> kept;
    for (const StaticObstacle& piece : sampled)
      if (CollisionWorld(world->bounds(), world->robot(), {piece}).is_valid(start)) kept.push_back(piece);
    return kept;
  }
  // The static world (its grid layer too) with `pieces` as obstacles, cached while they are unchanged:
  // the path stage's world around slow obstacles. Built only for that search (a large map's world is
  // not cheap to build: tens of ms for thousands of boxes).
  std::shared_ptr<const CollisionWorld> occupied_world(const std::vector<StaticObstacle>& pieces) {
    if (occupancy_world && occupancy_of == world && replan::same_shapes(pieces, occupancy))
      return occupancy_world;
    std::vector<StaticObstacle> all = world->obstacles();
    all.insert(all.end(), pieces.begin(), pieces.end());
    occupancy_world = std::make_shared<const CollisionWorld>(changed_world(*world, all));
    occupancy_of = world;
    occupancy = pieces;
    return occupancy_world;
  }

  // `from` with `obstacles`: updated from it, or built from scratch (ReplannerConfig::update_worlds).
  CollisionWorld changed_world(const CollisionWorld& from,
                               const std::vector<StaticObstacle>& obstacles) const {
    if (config.update_worlds) return from.with_obstacles(obstacles);
    return CollisionWorld(from.bounds(), from.robot(), obstacles, from.occupancy());
  }

  void set_around_floor(double world_build_ms) {
    const bool car = config.planner.vehicle.has_value() || !world->robot().is_disk();
    around_world_seconds = 1e-3 * world_build_ms * (car ? 2.0 : 1.0);
    around_build_floor = around_floor = around_world_seconds;
    around_seconds = around_floor;
  }

  bool standing_is_safe(const Pose2& pose, double t, const std::vector<DynamicObstacle>& now) const {
    return replan::standing_is_safe(world->bounds(), world->robot(), pose, t, now,
                                    config.planner.speed.horizon, config.planner.speed.danger_distance);
  }

  // True when every prediction slow enough for the path stage (SlowObstacles::max_speed) stands still
  // over the horizon (replan::kStandingStill).
  bool slow_ones_stand_still(const std::vector<DynamicObstacle>& now, double t) const {
    const double horizon = config.planner.speed.horizon;
    return std::all_of(now.begin(), now.end(), [&](const DynamicObstacle& o) {
      const double moved = replan::predicted_motion(o, t, horizon);
      return moved <= replan::kStandingStill || moved > config.slow_obstacles.max_speed * horizon;
    });
  }

  OccupancyOptions occupancy_options() const { return config.slow_obstacles.occupancy(config.planner.speed); }

  // What a failed search for a way around is keyed on: the occupancy sampled from the first sample
  // time at or after t on. Predictions that start at t (re-estimated each cycle) hold their first
  // pose before it, so the sample at or before t moves with t; the later ones stay within a step.
  std::vector<StaticObstacle> retry_key(const std::vector<DynamicObstacle>& predictions, double t) const {
    if (!config.slow_obstacles.avoid) return {};
    const double step = config.slow_obstacles.occupancy_step;
    return predicted_occupancy(predictions, std::ceil(t / step) * step, occupancy_options());
  }

  void set_goal(const ReplanGoal& g);

  // The previous trajectory from time t on (its first point interpolated at t), relative to t.
  std::vector<TrajectoryPoint> remainder(double t) const {
    std::vector<TrajectoryPoint> out;
    if (trajectory.empty() || t > trajectory.back().t) return out;
    out.push_back(trajectory_point_at(trajectory, t));
    for (const TrajectoryPoint& p : trajectory)
      if (p.t > t + kSameTime) out.push_back(p);
    for (TrajectoryPoint& p : out) p.relative_time = p.t - t;
    return out;
  }

  // Where a cycle plans from (its step 1): the previous trajectory at t + latency, its points from the ego
  // time to there the prefix of the new one; or the ego state (why_ego says why).
  struct Stitch {
    TrajectoryPoint point;
    std::vector<TrajectoryPoint> prefix;
    StitchMode mode = StitchMode::Ego;
    std::string why_ego;
    bool ended_at_rest = false;  // the previous trajectory ended at rest (it goes on holding its last point)
  };
  Stitch stitch_onto_previous(const EgoState& ego) const;

  ReplanResult cycle(const ReplanRequest& request);

  // One cycle's state, shared by its steps (replanner_cycle.cpp), in the order the steps set it.
  struct Cycle {
    Cycle(const ReplanRequest& r, Clock::time_point wall, double cpu, double budget, double s0, double arc0);
    Clock::time_point now() const { return request.clock ? request.clock() : Clock::now(); }
    bool cancelled() const { return stop.cancelled(); }
    // The new plan's points follow the prefix, with s from the stitch point and time relative to the ego's.
    // path_start_s: the new plan's s at new_path.front() (< 0 when the path starts behind the stitch point).
    void compose(const std::vector<TrajectoryPoint>& planned, const std::vector<Vec2>& new_path,
                 const std::vector<double>& new_curvature, double path_start_s = 0.0,
                 double path_start_arc = 0.0);

    const ReplanRequest& request;
    Clock::time_point wall_start;
    double cpu_start;
    Clock::time_point deadline;
    StopCondition stop;
    ReplanResult result;
    double composed_path_s0;  // the trajectory's s at result.path.front()
    double composed_path_arc0;
    // 1. The stitch state and the previous trajectory's points before it; `from` says which.
    std::vector<TrajectoryPoint> prefix;
    TrajectoryPoint stitch;
    bool ended_at_rest = false;
    std::string from;
    // Slow obstacles' predicted occupancy (occupancy_pieces, retry_key) and whether a search around them
    // is retried (retry) or was tried for it already (tried).
    std::vector<StaticObstacle> sampled, pieces, key;
    bool failed_here = false, retry = false, tried = false;
    // 2. The previous path from the stitch point (rest_offset behind it), when still valid.
    std::optional<std::pair<std::vector<Vec2>, std::vector<double>>> rest;
    double rest_offset = 0.0, rest_arc0 = 0.0;
    bool rest_blocked = false;  // the pieces block it
    // The speed stage's braking profile along the rest: the fallback of the full replans.
    std::optional<ReplanResult> braking;
    // 3a. Following (or stopping behind) the slow obstacles along the rest: the fallback of 3b.
    std::optional<ReplanResult> follow;
    std::string around_note;  // 3b's outcome when it found no way around
  };
  // What the speed stage along the rest plans along and against (speed_along_rest): the rest, or the rest
  // up to a stop behind an obstacle standing still, with the standing obstacles moved back to match.
  struct SpeedRoute {
    std::vector<DynamicObstacle> moved_back;
    const std::vector<DynamicObstacle>* speed_predictions = nullptr;
    const std::vector<Vec2>* along = nullptr;
    const std::vector<double>* along_curvature = nullptr;
    std::vector<Vec2> until_stop;
    std::vector<double> until_stop_curvature;
  };

  // The steps of cycle, in its order (replanner_cycle.cpp).
  void stitch_step(Cycle& cy) const;
  void sample_slow_obstacles(Cycle& cy);
  std::optional<ReplanResult> take_previous_path(Cycle& cy);
  std::optional<ReplanResult> reuse_previous_path(Cycle& cy);
  bool speed_along_rest(Cycle& cy, const std::string& note);
  bool stop_for_standing_obstacle(Cycle& cy, SpeedRoute& route);
  void plan_speed_along(const Cycle& cy, const SpeedRoute& route, MotionPlan& speed);
  bool standing_safe_at_stitch(const Cycle& cy) const;
  bool hold(Cycle& cy, const std::string& why) const;
  std::optional<ReplanResult> out_of_time(Cycle& cy);
  std::optional<ReplanResult> follow_slow_obstacles(Cycle& cy);
  std::optional<ReplanResult> way_around_step(Cycle& cy);
  std::optional<ReplanResult> search_way_around(Cycle& cy);
  ReplanResult replan_in_static_world(Cycle& cy);
  // What the steps end with.
  MotionPlan full_plan(const Cycle& cy, MotionPlanner& with, const std::shared_ptr<const CollisionWorld>& in,
                       Clock::time_point until) const;
  void note_attraction(const MotionPlan& plan);
  ReplanResult take(Cycle& cy, MotionPlan plan, const std::string& note);
  ReplanResult keep_braking(Cycle& cy, const std::string& why);
  ReplanResult finish(Cycle& cy, ReplanStatus status, std::string message);
  ReplanResult fall_back(Cycle& cy, ReplanStatus status, std::string message);

  // The previous trajectory from the stitch point on, s from it.
  std::vector<TrajectoryPoint> previous_from(const TrajectoryPoint& stitch) const {
    std::vector<TrajectoryPoint> kept{stitch};
    for (const TrajectoryPoint& p : trajectory)
      if (p.t > stitch.t + kSameTime) kept.push_back(p);
    for (TrajectoryPoint& p : kept) p.s -= stitch.s;
    return kept;
  }

  // The previous trajectory ends at rest within `stop_ahead` metres of the stitch point, and was safe
  // against the same predictions.
  bool keeps_previous_stop(const Cycle& cy, double stop_ahead) const {
    return cy.ended_at_rest && trajectory_safe && !trajectory.empty() &&
           trajectory.back().s - cy.stitch.s <= stop_ahead + kAtEnd &&
           replan::same_predictions(cy.request.predictions, predictions);
  }

  // A sampling speed planner's profiles differ from cycle to cycle; replacing a safe profile by
  // one that gets less far makes a receding-horizon drive crawl. The previous profile is kept when
  // it was safe, against the same predictions, still covers half a horizon after the stitch, and
  // gets at least as far by its end as `planned` does.
  bool keeps_previous_profile(const std::vector<TrajectoryPoint>& planned, const TrajectoryPoint& stitch,
                              const std::vector<DynamicObstacle>& now) const {
    if (!trajectory_safe || planned.empty() || trajectory.empty() ||
        !replan::same_predictions(now, predictions))
      return false;
    const double end = trajectory.back().t;
    if (end - stitch.t < 0.5 * config.planner.speed.horizon) return false;
    const double new_s = end <= planned.back().t ? trajectory_point_at(planned, end).s : planned.back().s;
    return trajectory.back().s - stitch.s >= new_s;
  }
};

}  // namespace amrrt
