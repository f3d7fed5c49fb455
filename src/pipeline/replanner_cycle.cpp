// Replanner::cycle and its steps: the stitch, the previous path's reuse (its speed replanned, stopping
// behind an obstacle standing still), the search for a way around slow obstacles, the full replan in the
// static world, and the result each ends with.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "followed_curve.hpp"
#include "replan_around.hpp"
#include "replanner_impl.hpp"

namespace amrrt {

namespace {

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

ReplanResult Replanner::Impl::cycle(const ReplanRequest& request) {
  const auto wall_start = Clock::now();
  const double cpu_start = thread_cpu_ms();
  check_request(request);
  if (request.goal) set_goal(*request.goal);
  Cycle cy(request, wall_start, cpu_start, config.cycle_budget, path_s0, path_arc0);
  if (cy.cancelled()) return fall_back(cy, ReplanStatus::Cancelled, "cancelled before planning");
  if (cy.now() >= cy.deadline)
    return fall_back(cy, ReplanStatus::DeadlineExceeded,
                     "the deadline had passed: the previous trajectory from the ego time on");
  // 1. The stitch state: the previous trajectory at t + latency, unless the ego left it.
  stitch_step(cy);
  sample_slow_obstacles(cy);
  // 2. The previous path from the stitch point, when it is still valid in the static world: its speed
  // replanned when the slow obstacles do not block it.
  if (auto done = take_previous_path(cy)) return *done;
  if (auto done = reuse_previous_path(cy)) return *done;
  if (auto cut = out_of_time(cy)) return *cut;
  // 3. The whole pipeline from the stitch state: a) behind the slow obstacles along the previous path
  // (follow, or stop) as the fallback, b) around them, c) in the static world.
  if (auto done = follow_slow_obstacles(cy)) return *done;
  if (auto done = way_around_step(cy)) return *done;
  if (cy.follow) {
    cy.result = *cy.follow;
    return finish(cy, ReplanStatus::Ok, cy.result.message + cy.around_note);
  }
  if (auto cut = out_of_time(cy)) return *cut;
  return replan_in_static_world(cy);
}

Replanner::Impl::Cycle::Cycle(const ReplanRequest& r, Clock::time_point wall, double cpu, double budget,
                              double s0, double arc0)
    : request(r),
      wall_start(wall),
      cpu_start(cpu),
      deadline(r.deadline ? *r.deadline
                          : now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(budget))),
      stop{deadline, r.cancel, r.clock},
      composed_path_s0(s0),
      composed_path_arc0(arc0) {}

void Replanner::Impl::Cycle::compose(const std::vector<TrajectoryPoint>& planned,
                                     const std::vector<Vec2>& new_path,
                                     const std::vector<double>& new_curvature, double path_start_s,
                                     double path_start_arc) {
  result.trajectory.clear();
  for (TrajectoryPoint p : prefix) {
    p.s -= stitch.s;
    result.trajectory.push_back(p);
  }
  for (const TrajectoryPoint& p : planned)
    if (p.t >= stitch.t && (result.trajectory.empty() || p.t > result.trajectory.back().t + kSameTime))
      result.trajectory.push_back(p);
  for (TrajectoryPoint& p : result.trajectory) p.relative_time = p.t - request.ego.t;
  result.path = new_path;
  result.path_curvature = new_curvature;
  composed_path_s0 = path_start_s;
  composed_path_arc0 = path_start_arc;
}

void Replanner::Impl::stitch_step(Cycle& cy) const {
  Stitch stitched = stitch_onto_previous(cy.request.ego);
  cy.prefix = std::move(stitched.prefix);
  cy.stitch = stitched.point;
  const std::string why_ego = std::move(stitched.why_ego);
  cy.ended_at_rest = stitched.ended_at_rest;
  cy.result.stitch_mode = stitched.mode;
  cy.result.stitch_time = cy.stitch.t;
  cy.from = cy.result.stitch_mode == StitchMode::Previous
                ? "stitched at t + " + std::to_string(cy.stitch.t - cy.request.ego.t) + " s"
                : "planned from the ego state: " + why_ego;
}

// Slow obstacles' predicted occupancy: what the path stage avoids them by (none: nothing blocks).
void Replanner::Impl::sample_slow_obstacles(Cycle& cy) {
  const TrajectoryPoint& stitch = cy.stitch;
  const ReplanRequest& request = cy.request;
  cy.pieces =
      occupancy_pieces(request.predictions, stitch.t, Pose2{stitch.x, stitch.y, stitch.heading}, cy.sampled);
  cy.key = retry_key(request.predictions, stitch.t);
  cy.failed_here = failed_occupancy &&
                   replan::similar_shapes(cy.key, *failed_occupancy, config.slow_obstacles.retry_tolerance);
  const bool still =
      cy.failed_here && failed_by_chance && slow_ones_stand_still(request.predictions, stitch.t);
  // A failure while moving does not tell about the start at rest (stopped where it can pull out): the
  // retries start again there, once.
  if (still && failed_in_motion && stitch.v <= kAtRestSpeed) {
    around_retries = 0;
    failed_in_motion = false;
  }
  cy.retry = still && around_retries < kStillRetries;
  cy.tried = cy.failed_here && !cy.retry;
}

// The previous path from the stitch point, when it is still valid in the static world (cy.rest); a result
// when it has nothing left to plan along.
std::optional<ReplanResult> Replanner::Impl::take_previous_path(Cycle& cy) {
  const TrajectoryPoint& stitch = cy.stitch;
  if (cy.result.stitch_mode == StitchMode::Previous && path_for_goal && !path.empty()) {
    std::vector<Vec2> points;
    std::vector<double> curvature;
    // The rest starts at the previous path's sample at or before the stitch point, `offset` behind it.
    const double offset = replan::trim_path(path, path_curvature, stitch.s - path_s0, points, curvature);
    const double trimmed_arc0 = path_arc0 + (stitch.s - path_s0) - offset;
    double rest_length = -offset;
    for (std::size_t i = 1; i < points.size(); ++i) rest_length += (points[i] - points[i - 1]).norm();
    // Closer to the end than one s-t sample, the speed stage has nothing left to plan: the previous
    // trajectory's stop at the end of the path is kept (or, at rest, the end is held).
    const double final_approach = std::max(kAtEnd, config.planner.speed.s_step);
    if (points.size() >= 2 && rest_length > final_approach &&
        (path_checked_in_world || replan::path_still_valid(*world, points, stitch.heading))) {
      path_checked_in_world = true;
      cy.rest.emplace(std::move(points), std::move(curvature));
      cy.rest_offset = offset;
      cy.rest_arc0 = trimmed_arc0;
    } else if (rest_length <= final_approach && (cy.ended_at_rest || stitch.v <= 1e-9)) {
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
      cy.compose(kept, points, curvature, -offset, trimmed_arc0);
      if (stitch.v <= 1e-9)
        return finish(cy, ReplanStatus::Ok, cy.from + "; at the end of the path, at rest");
      const bool safe = trajectory_safe && replan::same_predictions(cy.request.predictions, predictions);
      return finish(cy, safe ? ReplanStatus::Ok : ReplanStatus::NoSafeSpeed,
                    cy.from + "; the previous trajectory's stop at the end of the path kept" +
                        (safe ? "" : " (not re-checked against the new predictions)"));
    }
  }
  // The rest is free of the static obstacles: the pieces alone decide whether they block it.
  cy.rest_blocked = cy.rest && !cy.pieces.empty() &&
                    !replan::poses_free(CollisionWorld(world->bounds(), world->robot(), cy.pieces),
                                        cy.rest->first, stitch.heading);
  return std::nullopt;
}

// The speed stage along the rest when the slow obstacles do not block it.
std::optional<ReplanResult> Replanner::Impl::reuse_previous_path(Cycle& cy) {
  try {
    const bool reused =
        cy.rest && !cy.rest_blocked && speed_along_rest(cy, "; previous path reused, speed replanned");
    if (cy.cancelled())
      return fall_back(cy, ReplanStatus::Cancelled, cy.from + "; cancelled in speed planning");
    if (reused) return finish(cy, ReplanStatus::Ok, cy.result.message);
  } catch (const std::exception& e) {
    return fall_back(cy, ReplanStatus::Failed,
                     std::string("speed planning along the previous path failed: ") + e.what());
  }
  return std::nullopt;
}

// The speed stage along the previous path: true when safe (result holds it); otherwise its
// braking profile is kept as the fallback of the full replans.
bool Replanner::Impl::speed_along_rest(Cycle& cy, const std::string& note) {
  const TrajectoryPoint& stitch = cy.stitch;
  const auto& rest = cy.rest;
  ReplanResult& result = cy.result;
  result.path_reused = true;
  result.message = cy.from + note;
  SpeedRoute route;
  route.speed_predictions = &cy.request.predictions;
  route.along = &rest->first;
  route.along_curvature = &rest->second;
  if (stop_for_standing_obstacle(cy, route)) return true;
  MotionPlan speed;
  plan_speed_along(cy, route, speed);
  // Without a safe profile to that stop (moving obstacles in the way, or a start above its braking
  // envelope), the whole rest as before.
  if (route.along != &rest->first && speed.status != MotionPlanStatus::Ok && !cy.stop.should_stop()) {
    route.along = &rest->first;
    route.along_curvature = &rest->second;
    plan_speed_along(cy, route, speed);
    result.message += " (no safe profile to it: planned along the whole path)";
  }
  for (TrajectoryPoint& p : speed.trajectory) p.s -= cy.rest_offset;  // from the stitch point, as documented
  if (speed.cut.speed) {
    result.cut.speed = result.deadline_cut = true;
    result.message += " (" + speed.message + ")";
  }
  const bool ok = speed.status == MotionPlanStatus::Ok;
  std::vector<TrajectoryPoint> kept;  // the previous profile, from the stitch point on (s along the rest)
  // (Not past a stop planned behind an obstacle standing still: the previous profile may predate it.)
  if (ok && keeps_previous_profile(speed.trajectory, stitch, cy.request.predictions) &&
      (route.along == &rest->first || trajectory.back().s - stitch.s <= speed.trajectory.back().s + kAtEnd)) {
    kept = previous_from(stitch);
  }
  // At rest, a profile that gets less than min_restart_distance far (it stops again a little ahead, or
  // crawls) is a creep: the car holds instead, when standing is safe.
  const std::vector<TrajectoryPoint>& chosen = kept.empty() ? speed.trajectory : kept;
  if (ok && stitch.v <= kAtRestSpeed && !chosen.empty() && chosen.back().s < config.min_restart_distance &&
      standing_safe_at_stitch(cy))
    return hold(cy, "the profile would get " + std::to_string(chosen.back().s) + " m far");
  if (!kept.empty()) {
    cy.compose(kept, rest->first, rest->second, -cy.rest_offset, cy.rest_arc0);
    result.message += "; the previous speed profile kept (the new one gets less far)";
    return true;
  }
  cy.compose(speed.trajectory, rest->first, rest->second, -cy.rest_offset, cy.rest_arc0);
  if (speed.status == MotionPlanStatus::Ok) return true;
  result.status = ReplanStatus::NoSafeSpeed;
  result.message += ", but it has no safe speed profile (braking)";
  cy.braking = result;
  result = ReplanResult{};
  result.cut = cy.braking->cut;
  result.deadline_cut = cy.braking->deadline_cut;
  result.stitch_mode = StitchMode::Previous;
  result.stitch_time = stitch.t;
  return false;
}

// An obstacle standing still over the horizon (a stopped car) ends the way: no motion within the
// horizon gets past it, so the speed stage plans along the rest only up to where it blocks (`route`), and
// its time-optimal motion there is one smooth stop at the safe gap. (Along the whole rest the s-t RRT's
// stops land anywhere short of it, and each restart creeps on.) True when the car holds at that stop.
bool Replanner::Impl::stop_for_standing_obstacle(Cycle& cy, SpeedRoute& route) {
  const TrajectoryPoint& stitch = cy.stitch;
  const ReplanRequest& request = cy.request;
  const SpeedLimits& speed_limits = config.planner.speed.st_rrt.limits;
  const auto& rest = cy.rest;
  const double rest_offset = cy.rest_offset, rest_arc0 = cy.rest_arc0;
  const MotionPlannerConfig::SpeedPlanning& c = config.planner.speed;
  const double span = c.horizon + c.time_step;
  const double reach = speed_limits.v_max * span +
                       speed_limits.v_max * speed_limits.v_max / (-2.0 * speed_limits.a_min) +
                       c.st_rrt.cost.comfort_gap + 2.0 * c.s_step;
  const ReferenceLine line =
      rest->second.empty() ? ReferenceLine(rest->first) : ReferenceLine(rest->first, rest->second);
  const auto blocked =
      replan::standing_obstacle_stop(line, world->bounds(), world->robot(), rest_offset, rest_offset + reach,
                                     stitch.t, request.predictions, c.horizon, c.danger_distance, rest_arc0);
  if (!blocked) pull_out_stop_arc.reset();
  if (!blocked) return false;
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
      cy.result.message += "; room kept to pull out (" + std::to_string(*blocked - stop_at) + " m)";
      route.moved_back =
          replan::standing_ones_moved(request.predictions, stitch.t, c.horizon,
                                      (stop_at - *blocked) * heading_vector(line.pose_at(*blocked).heading));
      route.speed_predictions = &route.moved_back;
    }
  }
  // Short of the s-t space's own margin there (half an s-step and the sample it stands for).
  const double stop_s = stop_at - 2.0 * c.s_step;
  if (stop_s - rest_offset <= std::max(kAtEnd, c.s_step)) {
    if (stitch.v <= kAtRestSpeed && standing_safe_at_stitch(cy))
      return hold(cy, "at the stop behind an obstacle standing still");
    // Still moving, nearer to it than one s-t sample: the s-t space has no stop that near, and along the
    // whole rest the speed stage brakes anywhere short of it and each cycle creeps on from the speed
    // left. The previous trajectory's stop there is kept until the car is at rest (then held).
    if (stitch.v > kAtRestSpeed && keeps_previous_stop(cy, stop_s - rest_offset)) {
      cy.compose(previous_from(stitch), rest->first, rest->second, -rest_offset, rest_arc0);
      cy.result.message += "; the previous trajectory's stop behind an obstacle standing still kept";
      return true;
    }
  } else {
    replan::path_until(rest->first, rest->second, stop_s, route.until_stop, route.until_stop_curvature);
    route.along = &route.until_stop;
    route.along_curvature = &route.until_stop_curvature;
    cy.result.message += "; speed planned to a stop " + std::to_string(stop_s - rest_offset) +
                         " m ahead, behind an obstacle standing still";
  }
  return false;
}

void Replanner::Impl::plan_speed_along(const Cycle& cy, const SpeedRoute& route, MotionPlan& speed) {
  const TrajectoryPoint& stitch = cy.stitch;
  const SpeedLimits& speed_limits = config.planner.speed.st_rrt.limits;
  const SpeedPlanStart start{stitch.t, cy.rest_offset, std::clamp(stitch.v, 0.0, speed_limits.v_max),
                             stitch.a};
  speed = MotionPlan{};
  if (route.along_curvature->empty())
    planner.plan_speed(*route.along, world->robot(), start, *route.speed_predictions, speed, cy.stop);
  else
    planner.plan_speed(*route.along, *route.along_curvature, world->robot(), start, *route.speed_predictions,
                       speed, cy.stop);
}

bool Replanner::Impl::standing_safe_at_stitch(const Cycle& cy) const {
  return standing_is_safe(Pose2{cy.stitch.x, cy.stitch.y, cy.stitch.heading}, cy.stitch.t,
                          cy.request.predictions);
}

// The stitch point held for a horizon along the rest.
bool Replanner::Impl::hold(Cycle& cy, const std::string& why) const {
  std::vector<TrajectoryPoint> held{cy.stitch, cy.stitch};
  for (TrajectoryPoint& p : held) p.v = p.a = p.s = 0.0;
  held.back().t += config.planner.speed.horizon;
  cy.compose(held, cy.rest->first, cy.rest->second, -cy.rest_offset, cy.rest_arc0);
  cy.result.message += "; held at rest (" + why + ")";
  return true;
}

std::optional<ReplanResult> Replanner::Impl::out_of_time(Cycle& cy) {
  if (cy.cancelled()) return fall_back(cy, ReplanStatus::Cancelled, cy.from + "; cancelled between stages");
  if (cy.now() < cy.deadline) return std::nullopt;
  cy.result.deadline_cut = true;
  return cy.braking ? keep_braking(cy, "the deadline stopped a full replan")
                    : fall_back(cy, ReplanStatus::DeadlineExceeded,
                                cy.from + "; the deadline passed before a new plan");
}

// a) Behind the slow obstacles along the previous path (follow, or stop): the fallback, first.
std::optional<ReplanResult> Replanner::Impl::follow_slow_obstacles(Cycle& cy) {
  try {
    if (cy.rest && cy.rest_blocked && speed_along_rest(cy, "; previous path reused behind a slow obstacle")) {
      cy.follow = cy.result;
      cy.result = ReplanResult{};
      cy.result.stitch_mode = StitchMode::Previous;
      cy.result.stitch_time = cy.stitch.t;
    }
    if (cy.cancelled())
      return fall_back(cy, ReplanStatus::Cancelled, cy.from + "; cancelled in speed planning");
  } catch (const std::exception& e) {
    return fall_back(cy, ReplanStatus::Failed,
                     std::string("speed planning along the previous path failed: ") + e.what());
  }
  return std::nullopt;
}

// b) Around them (a lane decision), when they block the way, within around_budget when (a) gave a
// fallback, else within half the time left; tried again only once their sampled occupancy (retry_key)
// moves by more than slow_obstacles.retry_tolerance.
std::optional<ReplanResult> Replanner::Impl::way_around_step(Cycle& cy) {
  const auto seconds_left = [&] { return std::chrono::duration<double>(cy.deadline - cy.now()).count(); };
  // Without the fallback the search is skipped only when not even its world can be built in time.
  const bool search_due = !cy.pieces.empty() && !cy.tried && (!cy.rest || cy.rest_blocked) && !cy.cancelled();
  if (search_due && (cy.follow ? around_seconds : around_floor) > seconds_left()) {
    cy.around_note = "; no time to search for a way around the slow obstacles (it takes " +
                     std::to_string(1e3 * (cy.follow ? around_seconds : around_floor)) +
                     " ms: the last search, or at least building its world)";
    around_seconds = std::max(around_floor, 0.9 * around_seconds);
    ReplanResult& cut = cy.follow ? *cy.follow : cy.result;
    cut.deadline_cut = cut.cut.path = true;
  } else if (search_due) {
    return search_way_around(cy);
  }
  return std::nullopt;
}

// The search of (b): first the nudge along the previous path; the full search only when it finds no way
// around. A result when either found one (or was cancelled).
std::optional<ReplanResult> Replanner::Impl::search_way_around(Cycle& cy) {
  const TrajectoryPoint& stitch = cy.stitch;
  const ReplanRequest& request = cy.request;
  const Clock::time_point deadline = cy.deadline;
  const auto at = cy.now();
  const auto budget = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config.slow_obstacles.around_budget));
  const std::shared_ptr<const CollisionWorld> blocked_world = occupied_world(cy.pieces);
  const auto after_build = cy.now();
  const auto until = after_build + (cy.follow ? std::min(budget, (deadline - after_build) / 2)
                                              : (deadline - after_build) / 2);
  if (cy.rest && config.slow_obstacles.around_lateral_range > 0.0) {
    replan::LocalAroundOptions local;
    local.lateral_range = config.slow_obstacles.around_lateral_range;
    local.deadline = after_build + (until - after_build) / 2;
    local.clock = request.clock;
    const replan::AroundInput along{*blocked_world, cy.pieces, cy.rest->first, cy.rest->second,
                                    cy.rest_offset};
    MotionPlan nudge =
        replan::plan_local_way_around(planner, along, stitch, request.predictions, guide, local,
                                      StopCondition{until, request.cancel, request.clock});
    if (nudge.status == MotionPlanStatus::Ok) {
      around_seconds = std::max(around_floor, std::chrono::duration<double>(cy.now() - at).count());
      return take(cy, std::move(nudge), "; way around slow obstacles along the previous path");
    }
    cy.around_note = "; " + nudge.message;
  }
  if (cy.retry) {
    MotionPlannerConfig reseeded = cycle_config(config);
    ++around_retries;
    reseeded.path.seed += static_cast<std::uint32_t>(++around_reseeds);
    around_planner = MotionPlanner(reseeded);
  }
  MotionPlan around = full_plan(cy, around_planner, blocked_world, until);
  const auto end = cy.now();
  note_attraction(around);
  // What this search could not be stopped in: its world's build and how far it ran past its own
  // deadline (AM-RRT*'s Voronoi graph of that world, one uninterruptible Boost.Polygon call). A
  // property of the map, so it does not decay as around_seconds does; measured again at every search.
  around_floor = std::max(std::chrono::duration<double>(after_build - at).count() +
                              std::max(0.0, std::chrono::duration<double>(end - until).count()),
                          around_build_floor);
  around_seconds = std::max(around_floor, std::chrono::duration<double>(end - at).count());
  if (around.status == MotionPlanStatus::Ok)
    return take(cy, std::move(around), "; full replan around slow obstacles");
  if (around.status == MotionPlanStatus::Cancelled)
    return fall_back(cy, ReplanStatus::Cancelled, cy.from + "; cancelled");
  // A way around that exists but is too sharp at this speed is tried again next cycle.
  if (around.status != MotionPlanStatus::NoSafeSpeed) {
    if (!cy.failed_here) around_retries = 0;
    failed_occupancy = cy.key;
    failed_by_chance = !around.guide_path.empty() || around.deadline_cut;
    if (!cy.failed_here) failed_in_motion = stitch.v > kAtRestSpeed;
  }
  cy.around_note +=
      "; no way around the slow obstacles (" + to_string(around.status) + ": " + around.message + ")";
  return std::nullopt;
}

// c) In the static world.
ReplanResult Replanner::Impl::replan_in_static_world(Cycle& cy) {
  ReplanResult& result = cy.result;
  const std::string& from = cy.from;
  MotionPlan plan = full_plan(cy, planner, world, cy.deadline);
  note_attraction(plan);
  if (plan.status == MotionPlanStatus::Ok || (plan.status == MotionPlanStatus::NoSafeSpeed && !cy.braking))
    return take(cy, std::move(plan), cy.around_note + "; full replan");
  result.deadline_cut = plan.deadline_cut;
  result.cut = plan.cut;
  const std::string why = plan.message;
  const MotionPlanStatus status = plan.status;
  result.full_plan = std::move(plan);
  if (cy.braking && status != MotionPlanStatus::Cancelled)
    return keep_braking(cy, "a full replan ended " + to_string(status));
  switch (status) {
    case MotionPlanStatus::Cancelled:
      return fall_back(cy, ReplanStatus::Cancelled, from + "; " + why);
    case MotionPlanStatus::InvalidStart:
      return finish(cy, ReplanStatus::InvalidStart, from + "; " + why);
    case MotionPlanStatus::InvalidGoal:
      return finish(cy, ReplanStatus::InvalidGoal, from + "; " + why);
    case MotionPlanStatus::Failed:
      return finish(cy, ReplanStatus::Failed, from + "; " + why);
    default:
      break;
  }
  if (result.deadline_cut) return fall_back(cy, ReplanStatus::DeadlineExceeded, from + "; " + why);
  return fall_back(cy, ReplanStatus::NoPath, from + "; " + why);
}

// The whole pipeline from the stitch state, in `in` until `until`.
MotionPlan Replanner::Impl::full_plan(const Cycle& cy, MotionPlanner& with,
                                      const std::shared_ptr<const CollisionWorld>& in,
                                      Clock::time_point until) const {
  const TrajectoryPoint& stitch = cy.stitch;
  const ReplanRequest& request = cy.request;
  MotionRequest full;
  full.start = Pose2{stitch.x, stitch.y, stitch.heading};
  full.start_time = stitch.t;
  full.start_speed = std::clamp(stitch.v, 0.0, config.planner.speed.st_rrt.limits.v_max);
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
}

// A search for a way around builds the Voronoi graph of its own world, about as long as the static
// world's took in a full plan (the first one builds it): part of what it cannot be stopped in.
void Replanner::Impl::note_attraction(const MotionPlan& plan) {
  around_build_floor = std::max(around_build_floor, around_world_seconds + plan.attraction_seconds);
  around_floor = std::max(around_floor, around_build_floor);
}

// A full plan's result.
ReplanResult Replanner::Impl::take(Cycle& cy, MotionPlan plan, const std::string& note) {
  ReplanResult& result = cy.result;
  note_attraction(plan);
  pull_out_stop_arc.reset();
  guide = plan.guide_path;
  cy.compose(plan.trajectory, plan.optimized_path, plan.optimized_path_curvature);
  path_checked_in_world = true;  // a path free of the occupancy is free of the static obstacles
  path_for_goal = true;
  result.deadline_cut = plan.deadline_cut;
  result.cut = plan.cut;
  const bool ok = plan.status == MotionPlanStatus::Ok;
  const std::string cut = plan.deadline_cut ? " (the deadline cut a stage: " + plan.message + ")" : "";
  result.full_plan = std::move(plan);
  return finish(cy, ok ? ReplanStatus::Ok : ReplanStatus::NoSafeSpeed,
                cy.from + note + cut + (ok ? "" : ": no safe speed profile (braking)"));
}

// The braking profile along the rest (speed_along_rest), when no full replan did better.
ReplanResult Replanner::Impl::keep_braking(Cycle& cy, const std::string& why) {
  cy.result = *cy.braking;
  cy.result.message += "; " + why;
  return finish(cy, ReplanStatus::NoSafeSpeed, cy.result.message);
}

// The cycle's result, kept as the previous one when it has a trajectory.
ReplanResult Replanner::Impl::finish(Cycle& cy, ReplanStatus status, std::string message) {
  ReplanResult& result = cy.result;
  result.status = status;
  result.message = std::move(message);
  if (!result.trajectory.empty()) {
    trajectory = result.trajectory;
    path = result.path;
    path_curvature = result.path_curvature;
    path_s0 = cy.composed_path_s0;
    path_arc0 = cy.composed_path_arc0;
    trajectory_safe = status == ReplanStatus::Ok;
    predictions = cy.request.predictions;
  }
  result.total_time = {std::chrono::duration<double, std::milli>(Clock::now() - cy.wall_start).count(),
                       thread_cpu_ms() - cy.cpu_start};
  return result;
}

// The fallback of a cut cycle: the previous trajectory from the ego time on, along the previous path.
ReplanResult Replanner::Impl::fall_back(Cycle& cy, ReplanStatus status, std::string message) {
  cy.result.trajectory = remainder(cy.request.ego.t);
  cy.result.path = path;
  cy.result.path_curvature = path_curvature;
  cy.result.stitch_mode = StitchMode::Previous;
  cy.result.stitch_time = cy.request.ego.t;
  return finish(cy, status, std::move(message));
}

}  // namespace amrrt
