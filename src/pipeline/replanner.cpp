#include "amrrt/pipeline/replanner.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <utility>

#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/pipeline/predicted_occupancy.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "followed_curve.hpp"
#include "replan_around.hpp"
#include "replan_paths.hpp"
#include "replanner_stops.hpp"

namespace amrrt {

namespace {

using replan::path_still_valid;
using replan::poses_free;
using replan::same_obstacles;
using replan::same_predictions;
using replan::same_shapes;
using replan::similar_shapes;
using replan::trim_path;

using Clock = std::chrono::steady_clock;

// Metres of path left that count as arrived (MotionPlanner's speed stage uses the same).
constexpr double kAtEnd = 1e-3;
// Seconds within which two trajectory times are one (t + latency is not exactly a sample time).
constexpr double kSameTime = 1e-9;
// Searches for a way around repeated for one occupancy that stands still when the failure may be by
// chance (Impl). (Retrying a moving occupancy's too, once, passed one more seed of 20 in the drive tests,
// but doubled the searches while following: amrrt_drive's cycle CPU p95 went from ~6 to 10-23 ms.)
constexpr int kStillRetries = 4;
// m/s at or below which the car counts as at rest (a held trajectory's speed is exactly 0).
constexpr double kAtRestSpeed = 1e-3;

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

MotionPlannerConfig cycle_config(const ReplannerConfig& config) {
  MotionPlannerConfig c = config.planner;
  c.speed.segments = config.speed_segments;
  // A cycle's one horizon draws all its samples: with the s-t RRT's convergence rule on, the drive on
  // drive_course overtook later or not at all (docs/speed-planning.md).
  c.speed.st_rrt.stall_iterations = 0;
  return c;
}

void check_goal(const ReplanGoal& g) {
  if (auto v = limits::range_violation(g.pose, "goal.pose"))
    throw std::invalid_argument("Replanner: " + v->field + ": " + v->message);
  if (!(g.tolerance >= 0.0 && g.tolerance <= limits::kMaxDistance))
    throw std::invalid_argument("Replanner: goal.tolerance must be in [0, 1e5] m");
}

// @throws std::invalid_argument for a non-finite or out-of-range ego state or prediction (naming the field).
void check_request(const ReplanRequest& request) {
  const EgoState& ego = request.ego;
  if (auto v = limits::range_violation(Pose2{ego.x, ego.y, ego.heading}, "ego"))
    throw std::invalid_argument("Replanner::cycle: request." + v->field + ": " + v->message);
  if (!limits::within(ego.t, limits::kMaxTime))
    throw std::invalid_argument("Replanner::cycle: request.ego.t must be finite, |t| <= 1e6 s");
  if (!(std::abs(ego.kappa) <= limits::kMaxCurvature))
    throw std::invalid_argument("Replanner::cycle: request.ego.kappa must be finite, |kappa| <= 1e5 1/m");
  if (!(ego.v >= 0.0 && ego.v <= kMaxSpeedLimit))
    throw std::invalid_argument("Replanner::cycle: request.ego.v must be in [0, 1e3] m/s");
  if (!(std::abs(ego.a) <= kMaxSpeedLimit))
    throw std::invalid_argument("Replanner::cycle: request.ego.a must be finite, |a| <= 1e3 m/s^2");
  for (std::size_t i = 0; i < request.predictions.size(); ++i)
    if (auto v = limits::range_violation(request.predictions[i], "predictions[" + std::to_string(i) + "]"))
      throw std::invalid_argument("Replanner::cycle: request." + v->field + ": " + v->message);
}

}  // namespace

struct Replanner::Impl {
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
  // (around_build_floor); then what the last search was measured to overrun by (see cycle). A search starts
  // only with this much left, the first one too.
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
    if (occupancy_world && occupancy_of == world && same_shapes(pieces, occupancy)) return occupancy_world;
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

  void set_goal(const ReplanGoal& g) {
    if (g.pose.x == goal.pose.x && g.pose.y == goal.pose.y && g.pose.heading == goal.pose.heading &&
        g.tolerance == goal.tolerance && g.heading_constrained == goal.heading_constrained)
      return;
    check_goal(g);
    goal = g;
    path_for_goal = false;
    guide.clear();
  }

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

  // A sampling speed planner's profiles differ from cycle to cycle; replacing a safe profile by
  // one that gets less far makes a receding-horizon drive crawl. The previous profile is kept when
  // it was safe, against the same predictions, still covers half a horizon after the stitch, and
  // gets at least as far by its end as `planned` does.
  bool keeps_previous_profile(const std::vector<TrajectoryPoint>& planned, const TrajectoryPoint& stitch,
                              const std::vector<DynamicObstacle>& now) const {
    if (!trajectory_safe || planned.empty() || trajectory.empty() || !same_predictions(now, predictions))
      return false;
    const double end = trajectory.back().t;
    if (end - stitch.t < 0.5 * config.planner.speed.horizon) return false;
    const double new_s = end <= planned.back().t ? trajectory_point_at(planned, end).s : planned.back().s;
    return trajectory.back().s - stitch.s >= new_s;
  }
};

Replanner::Replanner(ReplannerConfig config, const Bounds2& bounds, const Footprint& robot,
                     const std::vector<StaticObstacle>& obstacles, const ReplanGoal& goal,
                     std::shared_ptr<const OccupancyGrid> occupancy)
    : Replanner(std::move(
          create(std::move(config), bounds, robot, obstacles, goal, std::move(occupancy), StopCondition{})
              .replanner->impl_)) {}

Replanner::Replanner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ReplannerSetup Replanner::create(ReplannerConfig config, const Bounds2& bounds, const Footprint& robot,
                                 const std::vector<StaticObstacle>& obstacles, const ReplanGoal& goal,
                                 std::shared_ptr<const OccupancyGrid> occupancy, const StopCondition& stop) {
  config.validate();
  check_goal(goal);
  ReplannerSetup setup;
  const auto stopped = [&stop](const char* where) {
    return std::string(stop.cancelled() ? "cancelled" : "the setup's deadline passed") + where;
  };
  if (stop.should_stop()) {
    setup.message = stopped(" before the collision world's build: no replanner");
    return setup;
  }
  const double cpu_start = thread_cpu_ms();
  auto world = std::make_shared<const CollisionWorld>(bounds, robot, obstacles, std::move(occupancy));
  const double build_ms = thread_cpu_ms() - cpu_start;
  if (stop.should_stop()) {
    setup.message = stopped(" in the collision world's build: no replanner");
    return setup;
  }
  Replanner replanner(std::make_unique<Impl>(std::move(config), std::move(world), goal));
  replanner.impl_->set_around_floor(build_ms);
  const bool prepared = replanner.impl_->planner.prepare(replanner.impl_->world, stop);
  if (stop.cancelled()) {
    setup.message = "cancelled in the distance field's build: no replanner";
    return setup;
  }
  setup.status = prepared ? ReplannerSetupStatus::Ready : ReplannerSetupStatus::FieldCut;
  if (!prepared)
    setup.message = "the setup's deadline cut the distance field's build: the first full plan builds it";
  setup.replanner.emplace(std::move(replanner));
  return setup;
}

ReplannerSetup Replanner::create(ReplannerConfig config, const Scene& scene, const StopCondition& stop) {
  return create(std::move(config), scene.bounds, scene.robot, scene.obstacles,
                ReplanGoal{scene.goal, scene.goal_tolerance, scene.goal_heading_constrained}, scene.occupancy,
                stop);
}

Replanner::Replanner(ReplannerConfig config, const Scene& scene)
    : Replanner(std::move(config), scene.bounds, scene.robot, scene.obstacles,
                ReplanGoal{scene.goal, scene.goal_tolerance, scene.goal_heading_constrained},
                scene.occupancy) {}

Replanner::~Replanner() = default;
Replanner::Replanner(Replanner&&) noexcept = default;
Replanner& Replanner::operator=(Replanner&&) noexcept = default;

const ReplannerConfig& Replanner::config() const { return impl_->config; }
const std::shared_ptr<const CollisionWorld>& Replanner::world() const { return impl_->world; }
const ReplanGoal& Replanner::goal() const { return impl_->goal; }
const std::vector<TrajectoryPoint>& Replanner::previous_trajectory() const { return impl_->trajectory; }

bool Replanner::set_obstacles(const std::vector<StaticObstacle>& obstacles, const StopCondition& stop) {
  if (same_obstacles(obstacles, impl_->world->obstacles())) return true;
  const double cpu_start = thread_cpu_ms();
  auto world = std::make_shared<const CollisionWorld>(impl_->changed_world(*impl_->world, obstacles));
  const double build_ms = thread_cpu_ms() - cpu_start;
  const bool prepared = impl_->planner.prepare(world, stop);
  impl_->world = std::move(world);
  impl_->path_checked_in_world = false;
  impl_->set_around_floor(build_ms);
  return prepared;
}

void Replanner::reset() {
  impl_->trajectory.clear();
  impl_->path.clear();
  impl_->path_curvature.clear();
  impl_->guide.clear();
}

ReplanResult Replanner::cycle(const ReplanRequest& request) { return impl_->cycle(request); }

Replanner::Impl::Stitch Replanner::Impl::stitch_onto_previous(const EgoState& ego) const {
  const SpeedLimits& speed_limits = config.planner.speed.st_rrt.limits;
  Stitch out;
  TrajectoryPoint& stitch = out.point;
  stitch = TrajectoryPoint{
      ego.t, 0.0, ego.x, ego.y, ego.heading, ego.kappa, std::min(ego.v, speed_limits.v_max), ego.a, 0.0, 0.0};
  std::string& why_ego = out.why_ego;
  why_ego = "no previous trajectory";
  // A trajectory that ended at rest goes on holding its last point.
  out.ended_at_rest = !trajectory.empty() && trajectory.back().v <= 1e-9;
  if (!trajectory.empty() && ego.t >= trajectory.front().t &&
      (ego.t <= trajectory.back().t || out.ended_at_rest)) {
    const TrajectoryPoint matched = trajectory_point_at(trajectory, ego.t);
    const double position_error = std::hypot(ego.x - matched.x, ego.y - matched.y);
    const double heading_error = std::abs(wrap_angle(ego.heading - matched.heading));
    const double speed_error = std::abs(ego.v - matched.v);
    if (position_error <= config.max_position_deviation && heading_error <= config.max_heading_deviation &&
        speed_error <= config.max_speed_deviation) {
      out.mode = StitchMode::Previous;
      const double stitch_time = std::max(ego.t, std::min(ego.t + config.latency, trajectory.back().t));
      stitch = trajectory_point_at(trajectory, stitch_time);
      out.prefix.push_back(matched);
      for (const TrajectoryPoint& p : trajectory)
        if (p.t > ego.t + kSameTime && p.t < stitch_time - kSameTime) out.prefix.push_back(p);
    } else {
      why_ego = "the ego deviates from the previous trajectory (" + std::to_string(position_error) + " m, " +
                std::to_string(heading_error) + " rad, " + std::to_string(speed_error) + " m/s)";
    }
  } else if (!trajectory.empty()) {
    why_ego = "the ego time is outside the previous trajectory";
  }
  return out;
}

ReplanResult Replanner::Impl::cycle(const ReplanRequest& request) {
  const auto wall_start = Clock::now();
  const double cpu_start = thread_cpu_ms();
  const EgoState& ego = request.ego;
  const SpeedLimits& speed_limits = config.planner.speed.st_rrt.limits;
  check_request(request);
  if (request.goal) set_goal(*request.goal);

  const auto now = [&request] { return request.clock ? request.clock() : Clock::now(); };
  const Clock::time_point deadline = request.deadline
                                         ? *request.deadline
                                         : now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(config.cycle_budget));
  const StopCondition stop{deadline, request.cancel, request.clock};
  const auto cancelled = [&stop] { return stop.cancelled(); };

  ReplanResult result;
  double composed_path_s0 = path_s0;  // the trajectory's s at result.path.front()
  double composed_path_arc0 = path_arc0;
  const auto finish = [&](ReplanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    if (!result.trajectory.empty()) {
      trajectory = result.trajectory;
      path = result.path;
      path_curvature = result.path_curvature;
      path_s0 = composed_path_s0;
      path_arc0 = composed_path_arc0;
      trajectory_safe = status == ReplanStatus::Ok;
      predictions = request.predictions;
    }
    result.total_time = {std::chrono::duration<double, std::milli>(Clock::now() - wall_start).count(),
                         thread_cpu_ms() - cpu_start};
    return result;
  };
  // The fallback of a cut cycle: the previous trajectory from the ego time on, along the previous path.
  const auto fall_back = [&](ReplanStatus status, std::string message) {
    result.trajectory = remainder(ego.t);
    result.path = path;
    result.path_curvature = path_curvature;
    result.stitch_mode = StitchMode::Previous;
    result.stitch_time = ego.t;
    return finish(status, std::move(message));
  };
  if (cancelled()) return fall_back(ReplanStatus::Cancelled, "cancelled before planning");
  if (now() >= deadline)
    return fall_back(ReplanStatus::DeadlineExceeded,
                     "the deadline had passed: the previous trajectory from the ego time on");

  // 1. The stitch state: the previous trajectory at t + latency, unless the ego left it.
  Stitch stitched = stitch_onto_previous(ego);
  std::vector<TrajectoryPoint> prefix = std::move(stitched.prefix);
  const TrajectoryPoint stitch = stitched.point;
  const std::string why_ego = std::move(stitched.why_ego);
  const bool ended_at_rest = stitched.ended_at_rest;
  result.stitch_mode = stitched.mode;
  result.stitch_time = stitch.t;
  // The new plan's points follow the prefix, with s from the stitch point and time relative to the ego's.
  // path_start_s: the new plan's s at new_path.front() (< 0 when the path starts behind the stitch point).
  const auto compose = [&](const std::vector<TrajectoryPoint>& planned, const std::vector<Vec2>& new_path,
                           const std::vector<double>& new_curvature, double path_start_s = 0.0,
                           double path_start_arc = 0.0) {
    result.trajectory.clear();
    for (TrajectoryPoint p : prefix) {
      p.s -= stitch.s;
      result.trajectory.push_back(p);
    }
    for (const TrajectoryPoint& p : planned)
      if (p.t >= stitch.t && (result.trajectory.empty() || p.t > result.trajectory.back().t + kSameTime))
        result.trajectory.push_back(p);
    for (TrajectoryPoint& p : result.trajectory) p.relative_time = p.t - ego.t;
    result.path = new_path;
    result.path_curvature = new_curvature;
    composed_path_s0 = path_start_s;
    composed_path_arc0 = path_start_arc;
  };
  const std::string from = result.stitch_mode == StitchMode::Previous
                               ? "stitched at t + " + std::to_string(stitch.t - ego.t) + " s"
                               : "planned from the ego state: " + why_ego;

  // Slow obstacles' predicted occupancy: what the path stage avoids them by (none: nothing blocks).
  std::vector<StaticObstacle> sampled;
  const std::vector<StaticObstacle> pieces =
      occupancy_pieces(request.predictions, stitch.t, Pose2{stitch.x, stitch.y, stitch.heading}, sampled);
  const std::vector<StaticObstacle> key = retry_key(request.predictions, stitch.t);
  const bool failed_here =
      failed_occupancy && similar_shapes(key, *failed_occupancy, config.slow_obstacles.retry_tolerance);
  const bool still = failed_here && failed_by_chance && slow_ones_stand_still(request.predictions, stitch.t);
  // A failure while moving does not tell about the start at rest (stopped where it can pull out): the
  // retries start again there, once.
  if (still && failed_in_motion && stitch.v <= kAtRestSpeed) {
    around_retries = 0;
    failed_in_motion = false;
  }
  const bool retry = still && around_retries < kStillRetries;
  const bool tried = failed_here && !retry;

  // 2. The previous path from the stitch point, when it is still valid in the static world.
  std::optional<std::pair<std::vector<Vec2>, std::vector<double>>> rest;
  double rest_offset = 0.0, rest_arc0 = 0.0;
  if (result.stitch_mode == StitchMode::Previous && path_for_goal && !path.empty()) {
    std::vector<Vec2> points;
    std::vector<double> curvature;
    // The rest starts at the previous path's sample at or before the stitch point, `offset` behind it.
    const double offset = trim_path(path, path_curvature, stitch.s - path_s0, points, curvature);
    const double trimmed_arc0 = path_arc0 + (stitch.s - path_s0) - offset;
    double rest_length = -offset;
    for (std::size_t i = 1; i < points.size(); ++i) rest_length += (points[i] - points[i - 1]).norm();
    // Closer to the end than one s-t sample, the speed stage has nothing left to plan: the previous
    // trajectory's stop at the end of the path is kept (or, at rest, the end is held).
    const double final_approach = std::max(kAtEnd, config.planner.speed.s_step);
    if (points.size() >= 2 && rest_length > final_approach &&
        (path_checked_in_world || path_still_valid(*world, points, stitch.heading))) {
      path_checked_in_world = true;
      rest.emplace(std::move(points), std::move(curvature));
      rest_offset = offset;
      rest_arc0 = trimmed_arc0;
    } else if (rest_length <= final_approach && (ended_at_rest || stitch.v <= 1e-9)) {
      std::vector<TrajectoryPoint> kept{stitch};
      if (stitch.v <= 1e-9) {  // held for a horizon, so that the trajectory covers the next cycles
        kept.front().v = kept.front().a = 0.0;
        kept.push_back(kept.front());
        kept.back().t += config.planner.speed.horizon;
      } else {
        for (const TrajectoryPoint& p : trajectory)
          if (p.t > stitch.t + kSameTime) kept.push_back(p);
      }
      for (TrajectoryPoint& p : kept) p.s -= stitch.s;
      if (points.size() < 2) points = {Vec2(stitch.x, stitch.y)}, curvature.clear();
      compose(kept, points, curvature, -offset, trimmed_arc0);
      if (stitch.v <= 1e-9) return finish(ReplanStatus::Ok, from + "; at the end of the path, at rest");
      const bool safe = trajectory_safe && same_predictions(request.predictions, predictions);
      return finish(safe ? ReplanStatus::Ok : ReplanStatus::NoSafeSpeed,
                    from + "; the previous trajectory's stop at the end of the path kept" +
                        (safe ? "" : " (not re-checked against the new predictions)"));
    }
  }
  // The rest is free of the static obstacles: the pieces alone decide whether they block it.
  const bool rest_blocked =
      rest && !pieces.empty() &&
      !poses_free(CollisionWorld(world->bounds(), world->robot(), pieces), rest->first, stitch.heading);
  // The speed stage along the previous path: true when safe (result holds it); otherwise its
  // braking profile is kept as the fallback of the full replans.
  std::optional<ReplanResult> braking;
  const auto speed_along_rest = [&](const std::string& note) {
    result.path_reused = true;
    result.message = from + note;
    const auto standing_safe_here = [&] {
      return standing_is_safe(Pose2{stitch.x, stitch.y, stitch.heading}, stitch.t, request.predictions);
    };
    const auto hold = [&](const std::string& why) {
      std::vector<TrajectoryPoint> held{stitch, stitch};
      for (TrajectoryPoint& p : held) p.v = p.a = p.s = 0.0;
      held.back().t += config.planner.speed.horizon;
      compose(held, rest->first, rest->second, -rest_offset, rest_arc0);
      result.message += "; held at rest (" + why + ")";
      return true;
    };
    // An obstacle standing still over the horizon (a stopped car) ends the way: no motion within the
    // horizon gets past it, so the speed stage plans along the rest only up to where it blocks, and its
    // time-optimal motion there is one smooth stop at the safe gap. (Along the whole rest the s-t RRT's
    // stops land anywhere short of it, and each restart creeps on.)
    std::vector<DynamicObstacle> moved_back;
    const std::vector<DynamicObstacle>* speed_predictions = &request.predictions;
    const std::vector<Vec2>* along = &rest->first;
    const std::vector<double>* along_curvature = &rest->second;
    std::vector<Vec2> until_stop;
    std::vector<double> until_stop_curvature;
    {
      const MotionPlannerConfig::SpeedPlanning& c = config.planner.speed;
      const double span = c.horizon + c.time_step;
      const double reach = speed_limits.v_max * span +
                           speed_limits.v_max * speed_limits.v_max / (-2.0 * speed_limits.a_min) +
                           c.st_rrt.cost.comfort_gap + 2.0 * c.s_step;
      const ReferenceLine line =
          rest->second.empty() ? ReferenceLine(rest->first) : ReferenceLine(rest->first, rest->second);
      const auto blocked = replan::standing_obstacle_stop(line, world->bounds(), world->robot(), rest_offset,
                                                          rest_offset + reach, stitch.t, request.predictions,
                                                          c.horizon, c.danger_distance, rest_arc0);
      if (!blocked) pull_out_stop_arc.reset();
      if (blocked) {
        // A car that may pull out past them stops where it still can (reverse is not available), or as
        // soon as it comfortably can when it is past that point (pull_out_stop: none for a closed lane).
        // The speed stage sees the standing obstacles moved back to match, so that it stops there as it
        // would at the gap (a stop at the end of the planned path alone is overshot: the time-optimal
        // profile brakes at the limit and the tracking lags).
        double stop_at = *blocked;
        const auto room =
            config.planner.vehicle
                ? replan::pull_out_stop(line, *world, *blocked, stitch.t, request.predictions, c.horizon,
                                        c.danger_distance,
                                        planning_curvature_limit(*config.planner.vehicle, speed_limits))
                : std::nullopt;
        if (!room) pull_out_stop_arc.reset();
        if (room) {
          // Kept from the cycle that chose it: a stop as soon as the car can (when it is past the room, at
          // half its deceleration) planned anew each cycle would recede.
          const double braking = stitch.v * stitch.v / (-speed_limits.a_min);
          if (!pull_out_stop_arc)
            pull_out_stop_arc = rest_arc0 + std::max(*room, rest_offset + braking + 4.0 * c.s_step);
          stop_at = std::min(*blocked, *pull_out_stop_arc - rest_arc0);
          if (stop_at < *blocked) {
            result.message += "; room kept to pull out (" + std::to_string(*blocked - stop_at) + " m)";
            moved_back = replan::standing_ones_moved(
                request.predictions, stitch.t, c.horizon,
                (stop_at - *blocked) * heading_vector(line.pose_at(*blocked).heading));
            speed_predictions = &moved_back;
          }
        }
        // Short of the s-t space's own margin there (half an s-step and the sample it stands for).
        const double stop_s = stop_at - 2.0 * c.s_step;
        if (stop_s - rest_offset <= std::max(kAtEnd, c.s_step)) {
          if (stitch.v <= kAtRestSpeed && standing_safe_here())
            return hold("at the stop behind an obstacle standing still");
        } else {
          replan::path_until(rest->first, rest->second, stop_s, until_stop, until_stop_curvature);
          along = &until_stop;
          along_curvature = &until_stop_curvature;
          result.message += "; speed planned to a stop " + std::to_string(stop_s - rest_offset) +
                            " m ahead, behind an obstacle standing still";
        }
      }
    }
    MotionPlan speed;
    const SpeedPlanStart start{stitch.t, rest_offset, std::clamp(stitch.v, 0.0, speed_limits.v_max),
                               stitch.a};
    const auto plan_along = [&] {
      speed = MotionPlan{};
      if (along_curvature->empty())
        planner.plan_speed(*along, world->robot(), start, *speed_predictions, speed, stop);
      else
        planner.plan_speed(*along, *along_curvature, world->robot(), start, *speed_predictions, speed, stop);
    };
    plan_along();
    // Without a safe profile to that stop (moving obstacles in the way, or a start above its braking
    // envelope), the whole rest as before.
    if (along != &rest->first && speed.status != MotionPlanStatus::Ok && !stop.should_stop()) {
      along = &rest->first;
      along_curvature = &rest->second;
      plan_along();
      result.message += " (no safe profile to it: planned along the whole path)";
    }
    for (TrajectoryPoint& p : speed.trajectory) p.s -= rest_offset;  // from the stitch point, as documented
    if (speed.cut.speed) {
      result.cut.speed = result.deadline_cut = true;
      result.message += " (" + speed.message + ")";
    }
    const bool ok = speed.status == MotionPlanStatus::Ok;
    std::vector<TrajectoryPoint> kept;  // the previous profile, from the stitch point on (s along the rest)
    // (Not past a stop planned behind an obstacle standing still: the previous profile may predate it.)
    if (ok && keeps_previous_profile(speed.trajectory, stitch, request.predictions) &&
        (along == &rest->first || trajectory.back().s - stitch.s <= speed.trajectory.back().s + kAtEnd)) {
      kept.push_back(stitch);
      for (const TrajectoryPoint& p : trajectory)
        if (p.t > stitch.t + kSameTime) kept.push_back(p);
      for (TrajectoryPoint& p : kept) p.s -= stitch.s;
    }
    // At rest, a profile that gets less than min_restart_distance far (it stops again a little ahead, or
    // crawls) is a creep: the car holds instead, when standing is safe.
    const std::vector<TrajectoryPoint>& chosen = kept.empty() ? speed.trajectory : kept;
    if (ok && stitch.v <= kAtRestSpeed && !chosen.empty() && chosen.back().s < config.min_restart_distance &&
        standing_safe_here())
      return hold("the profile would get " + std::to_string(chosen.back().s) + " m far");
    if (!kept.empty()) {
      compose(kept, rest->first, rest->second, -rest_offset, rest_arc0);
      result.message += "; the previous speed profile kept (the new one gets less far)";
      return true;
    }
    compose(speed.trajectory, rest->first, rest->second, -rest_offset, rest_arc0);
    if (speed.status == MotionPlanStatus::Ok) return true;
    result.status = ReplanStatus::NoSafeSpeed;
    result.message += ", but it has no safe speed profile (braking)";
    braking = result;
    result = ReplanResult{};
    result.cut = braking->cut;
    result.deadline_cut = braking->deadline_cut;
    result.stitch_mode = StitchMode::Previous;
    result.stitch_time = stitch.t;
    return false;
  };
  try {
    const bool reused = rest && !rest_blocked && speed_along_rest("; previous path reused, speed replanned");
    if (cancelled()) return fall_back(ReplanStatus::Cancelled, from + "; cancelled in speed planning");
    if (reused) return finish(ReplanStatus::Ok, result.message);
  } catch (const std::exception& e) {
    return fall_back(ReplanStatus::Failed,
                     std::string("speed planning along the previous path failed: ") + e.what());
  }
  const auto keep_braking = [&](const std::string& why) {
    result = *braking;
    result.message += "; " + why;
    return finish(ReplanStatus::NoSafeSpeed, result.message);
  };
  const auto out_of_time = [&]() -> std::optional<ReplanResult> {
    if (cancelled()) return fall_back(ReplanStatus::Cancelled, from + "; cancelled between stages");
    if (now() < deadline) return std::nullopt;
    result.deadline_cut = true;
    return braking
               ? keep_braking("the deadline stopped a full replan")
               : fall_back(ReplanStatus::DeadlineExceeded, from + "; the deadline passed before a new plan");
  };
  if (auto cut = out_of_time()) return *cut;

  // 3. The whole pipeline from the stitch state, in `in` until `until`.
  const auto full_plan = [&](MotionPlanner& with, const std::shared_ptr<const CollisionWorld>& in,
                             Clock::time_point until) {
    MotionRequest full;
    full.start = Pose2{stitch.x, stitch.y, stitch.heading};
    full.start_time = stitch.t;
    full.start_speed = std::clamp(stitch.v, 0.0, speed_limits.v_max);
    full.start_acceleration = stitch.a;
    full.start_curvature = stitch.curvature;
    full.goal = goal.pose;
    full.goal_tolerance = goal.tolerance;
    full.goal_heading_constrained = goal.heading_constrained;
    full.dynamic_obstacles = request.predictions;
    full.deadline = until;
    full.cancel = request.cancel;
    full.clock = request.clock;
    full.warm_start_path = guide;
    return with.plan(in, full);
  };
  // A search for a way around builds the Voronoi graph of its own world, about as long as the static
  // world's took in a full plan (the first one builds it): part of what it cannot be stopped in.
  const auto note_attraction = [&](const MotionPlan& plan) {
    around_build_floor = std::max(around_build_floor, around_world_seconds + plan.attraction_seconds);
    around_floor = std::max(around_floor, around_build_floor);
  };
  const auto take = [&](MotionPlan plan, const std::string& note) {
    note_attraction(plan);
    pull_out_stop_arc.reset();
    guide = plan.guide_path;
    compose(plan.trajectory, plan.optimized_path, plan.optimized_path_curvature);
    path_checked_in_world = true;  // a path free of the occupancy is free of the static obstacles
    path_for_goal = true;
    result.deadline_cut = plan.deadline_cut;
    result.cut = plan.cut;
    const bool ok = plan.status == MotionPlanStatus::Ok;
    const std::string cut = plan.deadline_cut ? " (the deadline cut a stage: " + plan.message + ")" : "";
    result.full_plan = std::move(plan);
    return finish(ok ? ReplanStatus::Ok : ReplanStatus::NoSafeSpeed,
                  from + note + cut + (ok ? "" : ": no safe speed profile (braking)"));
  };
  // a) Behind the slow obstacles along the previous path (follow, or stop): the fallback, first.
  std::optional<ReplanResult> follow;
  try {
    if (rest && rest_blocked && speed_along_rest("; previous path reused behind a slow obstacle")) {
      follow = result;
      result = ReplanResult{};
      result.stitch_mode = StitchMode::Previous;
      result.stitch_time = stitch.t;
    }
    if (cancelled()) return fall_back(ReplanStatus::Cancelled, from + "; cancelled in speed planning");
  } catch (const std::exception& e) {
    return fall_back(ReplanStatus::Failed,
                     std::string("speed planning along the previous path failed: ") + e.what());
  }
  // b) Around them (a lane decision), when they block the way, within around_budget when (a) gave a
  // fallback, else within half the time left; tried again only once their sampled occupancy (retry_key)
  // moves by more than slow_obstacles.retry_tolerance.
  std::string around_note;
  const auto seconds_left = [&] { return std::chrono::duration<double>(deadline - now()).count(); };
  // Without the fallback the search is skipped only when not even its world can be built in time.
  const bool search_due = !pieces.empty() && !tried && (!rest || rest_blocked) && !cancelled();
  if (search_due && (follow ? around_seconds : around_floor) > seconds_left()) {
    around_note = "; no time to search for a way around the slow obstacles (it takes " +
                  std::to_string(1e3 * (follow ? around_seconds : around_floor)) +
                  " ms: the last search, or at least building its world)";
    around_seconds = std::max(around_floor, 0.9 * around_seconds);
    ReplanResult& cut = follow ? *follow : result;
    cut.deadline_cut = cut.cut.path = true;
  } else if (search_due) {
    const auto at = now();
    const auto budget = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config.slow_obstacles.around_budget));
    const std::shared_ptr<const CollisionWorld> blocked_world = occupied_world(pieces);
    const auto after_build = now();
    const auto until = after_build + (follow ? std::min(budget, (deadline - after_build) / 2)
                                             : (deadline - after_build) / 2);
    // First the nudge along the previous path; the full search only when it finds no way around.
    if (rest && config.slow_obstacles.around_lateral_range > 0.0) {
      replan::LocalAroundOptions local;
      local.lateral_range = config.slow_obstacles.around_lateral_range;
      local.deadline = after_build + (until - after_build) / 2;
      local.clock = request.clock;
      const replan::AroundInput along{*blocked_world, pieces, rest->first, rest->second, rest_offset};
      MotionPlan nudge =
          replan::plan_local_way_around(planner, along, stitch, request.predictions, guide, local,
                                        StopCondition{until, request.cancel, request.clock});
      if (nudge.status == MotionPlanStatus::Ok) {
        around_seconds = std::max(around_floor, std::chrono::duration<double>(now() - at).count());
        return take(std::move(nudge), "; way around slow obstacles along the previous path");
      }
      around_note = "; " + nudge.message;
    }
    if (retry) {
      MotionPlannerConfig reseeded = cycle_config(config);
      ++around_retries;
      reseeded.path.seed += static_cast<std::uint32_t>(++around_reseeds);
      around_planner = MotionPlanner(reseeded);
    }
    MotionPlan around = full_plan(around_planner, blocked_world, until);
    const auto end = now();
    note_attraction(around);
    // What this search could not be stopped in: its world's build and how far it ran past its own
    // deadline (AM-RRT*'s Voronoi graph of that world, one uninterruptible Boost.Polygon call). A
    // property of the map, so it does not decay as around_seconds does; measured again at every search.
    around_floor = std::max(std::chrono::duration<double>(after_build - at).count() +
                                std::max(0.0, std::chrono::duration<double>(end - until).count()),
                            around_build_floor);
    around_seconds = std::max(around_floor, std::chrono::duration<double>(end - at).count());
    if (around.status == MotionPlanStatus::Ok)
      return take(std::move(around), "; full replan around slow obstacles");
    if (around.status == MotionPlanStatus::Cancelled)
      return fall_back(ReplanStatus::Cancelled, from + "; cancelled");
    // A way around that exists but is too sharp at this speed is tried again next cycle.
    if (around.status != MotionPlanStatus::NoSafeSpeed) {
      if (!failed_here) around_retries = 0;
      failed_occupancy = key;
      failed_by_chance = !around.guide_path.empty() || around.deadline_cut;
      if (!failed_here) failed_in_motion = stitch.v > kAtRestSpeed;
    }
    around_note +=
        "; no way around the slow obstacles (" + to_string(around.status) + ": " + around.message + ")";
  }
  if (follow) {
    result = *follow;
    return finish(ReplanStatus::Ok, result.message + around_note);
  }
  if (auto cut = out_of_time()) return *cut;
  // c) In the static world.
  MotionPlan plan = full_plan(planner, world, deadline);
  note_attraction(plan);
  if (plan.status == MotionPlanStatus::Ok || (plan.status == MotionPlanStatus::NoSafeSpeed && !braking))
    return take(std::move(plan), around_note + "; full replan");
  result.deadline_cut = plan.deadline_cut;
  result.cut = plan.cut;
  const std::string why = plan.message;
  const MotionPlanStatus status = plan.status;
  result.full_plan = std::move(plan);
  if (braking && status != MotionPlanStatus::Cancelled)
    return keep_braking("a full replan ended " + to_string(status));
  switch (status) {
    case MotionPlanStatus::Cancelled:
      return fall_back(ReplanStatus::Cancelled, from + "; " + why);
    case MotionPlanStatus::InvalidStart:
      return finish(ReplanStatus::InvalidStart, from + "; " + why);
    case MotionPlanStatus::InvalidGoal:
      return finish(ReplanStatus::InvalidGoal, from + "; " + why);
    case MotionPlanStatus::Failed:
      return finish(ReplanStatus::Failed, from + "; " + why);
    default:
      break;
  }
  if (result.deadline_cut) return fall_back(ReplanStatus::DeadlineExceeded, from + "; " + why);
  return fall_back(ReplanStatus::NoPath, from + "; " + why);
}

}  // namespace amrrt
