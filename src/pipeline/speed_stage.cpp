// Stage 3 of MotionPlanner: horizons of the s-t RRT (or the time-optimal motion where no moving
// obstacle reaches) chained along the followed curve, and the trajectory sampled from them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "amrrt/speed_planning/speed_envelope.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"
#include "motion_planner_impl.hpp"

namespace amrrt {

// The reference line of stage 3. A path sampled at most `spacing` metres apart is taken as
// the samples of a smooth curve (the optimized B-spline is resampled so): the circle through
// each sample's neighbours (at least half a spacing away) gives the curve's own curvature there,
// to O(spacing^2), so the yaw-rate limit holds on the curve rather than on a smoothed stand-in.
// A coarser polyline (the planner's raw path) keeps ReferenceLine's box filter.
ReferenceLine speed_reference_line(const std::vector<Vec2>& path, double spacing) {
  bool dense = path.size() >= 3;
  for (size_t i = 1; dense && i < path.size(); ++i) dense = (path[i] - path[i - 1]).norm() <= 1.01 * spacing;
  if (!dense) return ReferenceLine(path);
  const size_t n = path.size();
  std::vector<double> curvature(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const size_t middle = std::clamp<size_t>(i, 1, n - 2);  // the ends take their neighbour's circle
    size_t before = middle - 1, after = middle + 1;
    while (before > 0 && (path[middle] - path[before]).norm() < 0.5 * spacing) --before;
    while (after + 1 < n && (path[after] - path[middle]).norm() < 0.5 * spacing) ++after;
    const Vec2 a = path[middle] - path[before], b = path[after] - path[middle];
    const double chords = a.norm() * b.norm() * (path[after] - path[before]).norm();
    curvature[i] = chords > 0.0 ? 2.0 * cross(a, b) / chords : 0.0;
  }
  return ReferenceLine(path, curvature);
}

void MotionPlanner::plan_speed(const std::vector<Vec2>& path, const Footprint& robot,
                               const SpeedPlanStart& start,
                               const std::vector<DynamicObstacle>& dynamic_obstacles, MotionPlan& plan,
                               const StopCondition& stop) const {
  impl_->plan_speed_along(speed_reference_line(path, impl_->config.speed.path_spacing), robot, start,
                          dynamic_obstacles, plan, stop);
}

void MotionPlanner::plan_speed(const std::vector<Vec2>& path, const std::vector<double>& curvature,
                               const Footprint& robot, const SpeedPlanStart& start,
                               const std::vector<DynamicObstacle>& dynamic_obstacles, MotionPlan& plan,
                               const StopCondition& stop) const {
  if (curvature.size() != path.size())
    throw std::invalid_argument("MotionPlanner::plan_speed: one curvature per path point is needed");
  impl_->plan_speed_along(ReferenceLine(path, curvature), robot, start, dynamic_obstacles, plan, stop);
}

void MotionPlanner::Impl::plan_speed_along(const ReferenceLine& line, const Footprint& robot,
                                           const SpeedPlanStart& start,
                                           const std::vector<DynamicObstacle>& dynamic_obstacles,
                                           MotionPlan& plan, const StopCondition& stop) const {
  const Stopwatch clock;
  const MotionPlannerConfig::SpeedPlanning& c = config.speed;
  const SpeedLimits& limits = c.st_rrt.limits;
  if (!(start.s >= 0.0 && start.s <= line.length()) || !(start.v >= 0.0 && start.v <= limits.v_max) ||
      !std::isfinite(start.t) || !std::isfinite(start.a))
    throw std::invalid_argument(
        "MotionPlanner::plan_speed: start needs s in [0, path length], v in [0, v_max]");

  StSpaceConfig space_config;
  space_config.horizon = c.horizon;
  space_config.time_step = c.time_step;
  space_config.s_step = c.s_step;
  space_config.danger_distance = c.danger_distance;
  const int max_segments = c.segments > 0 ? c.segments : kMaxSpeedSegments;
  constexpr double kAtEnd = 1e-3;  // metres from the path's end that count as arrived
  std::vector<SpeedPiece> pieces;
  SpeedState state{start.t, start.s, start.v, start.a};
  bool safe = true;
  double cost = 0.0;
  plan.speed_segments = 0;
  const SpeedEnvelope envelope(line, limits);
  const SpeedEnvelope cruise(line, limits, 0.0, std::max(c.st_rrt.cost.expected_speed, 1e-3));
  // One copy of the path for all the horizons' s-t spaces, made when the first one is.
  std::shared_ptr<const ReferenceLine> shared_line;
  const auto space_line = [&]() -> const std::shared_ptr<const ReferenceLine>& {
    if (!shared_line) shared_line = std::make_shared<const ReferenceLine>(line);
    return shared_line;
  };
  // Each horizon starts where the previous one ended. Every edge of the s-t RRT keeps below the
  // braking envelope (speed_envelope.hpp), so every horizon ends in a state from which the rest
  // of the path can be driven within the limits; without moving obstacles each horizon has a safe profile.
  // A horizon that no moving obstacle reaches (none within d_danger of the path in it) takes the
  // time-optimal motion directly: the fastest profile within the limits, which the s-t RRT could
  // only approach; it passes the same envelope check.
  plan.cut.speed = false;
  const auto note = [&plan](const std::string& what) {
    plan.message = (plan.message.empty() ? "" : plan.message + "; ") + what;
  };
  const auto stopper = [&stop]() -> std::string {
    return stop.cancelled() ? "the cancel flag" : "the deadline";
  };
  while (plan.speed_segments < max_segments) {
    // The deadline ends the chain after a horizon: its end state lies below the braking envelope, so
    // the rest of the path can still be driven (or braked on) within the limits from there.
    if (plan.speed_segments > 0 && stop.should_stop()) {
      plan.cut.speed = true;
      note(stopper() + " ended the speed chain after " + std::to_string(plan.speed_segments) +
           " horizon(s): the trajectory ends moving at " + std::to_string(state.v) + " m/s");
      break;
    }
    space_config.t_begin = state.t;
    space_config.s_begin = std::max(0.0, std::min(state.s, line.length() - 0.5 * c.s_step));
    // The s-t space reaches as far as any motion within the limits gets in the horizon (one slice
    // more), plus the stopping distance (can_stop_safely) and the cost's comfort gap (piece_cost):
    // nothing the s-t RRT reads lies beyond, so the rest of the path need not be swept.
    const double span = c.horizon + c.time_step;
    space_config.s_end = std::min(
        line.length(),
        state.s + std::min(limits.v_max * span, state.v * span + 0.5 * limits.a_max * span * span) +
            limits.v_max * limits.v_max / (-2.0 * limits.a_min) + c.st_rrt.cost.comfort_gap + 2.0 * c.s_step);
    // Each slice only where the robot can be by then (the same reach, margins and stop).
    space_config.reach = StSpaceConfig::Reach{state.v, limits.v_max, limits.a_min, limits.a_max,
                                              c.st_rrt.cost.comfort_gap + 2.0 * c.s_step};
    std::optional<StObstacleSpace> space;
    if (!dynamic_obstacles.empty())
      space.emplace(space_line(), robot, std::vector<StaticObstacle>{}, dynamic_obstacles, space_config);
    const double horizon_end = space ? space->t_end() : state.t + c.horizon;
    SpeedProfile profile;
    if (!space || !space->has_obstacle_region()) {
      profile.pieces = horizon_fastest_motion(cruise, envelope, state, horizon_end);
      profile.status = SpeedStatus::Ok;
      double previous_a = state.a;
      for (const SpeedPiece& p : profile.pieces) {
        profile.cost += unobstructed_piece_cost(p, previous_a, c.st_rrt.cost, line.length());
        previous_a = p.a;
      }
    }
    if (profile.pieces.empty()) {
      if (!space)
        space.emplace(space_line(), robot, std::vector<StaticObstacle>{}, dynamic_obstacles, space_config);
      StRrtResult result = plan_speed_st_rrt(*space, state, c.st_rrt, envelope, cruise, stop);
      if (result.stopped) {
        plan.cut.speed = true;
        note(result.profile.status == SpeedStatus::Ok
                 ? stopper() + " cut the s-t RRT: its best profile so far"
                 : stopper() + " cut the s-t RRT before a safe profile: the braking profile");
      }
      if (plan.speed_segments == 0) plan.st_tree = std::move(result.tree);
      profile = std::move(result.profile);
    }
    ++plan.speed_segments;
    pieces.insert(pieces.end(), profile.pieces.begin(), profile.pieces.end());
    const double t_end = profile.t_end();
    const SpeedState end{t_end, profile.s_at(t_end), std::max(0.0, profile.v_at(t_end)), profile.a_at(t_end)};
    if (profile.status != SpeedStatus::Ok) {
      safe = false;
      plan.speed_profile.first_conflict_time = profile.first_conflict_time;
      break;
    }
    cost += profile.cost;
    const bool arrived = end.s >= line.length() - kAtEnd && end.v < 1e-9;
    const bool stuck = end.s - state.s < kAtEnd && end.v < 1e-9 && dynamic_obstacles.empty();
    state = end;
    if (arrived || stuck) break;
  }
  // The last horizon waits at the end of the path until it ends; profile and trajectory end on arrival.
  for (size_t i = 0; i < pieces.size(); ++i) {
    if (pieces[i].s0 >= line.length() - kAtEnd && std::abs(pieces[i].v0) < 1e-9 && pieces[i].a == 0.0 &&
        i > 0) {
      pieces.resize(i);
      break;
    }
  }
  plan.speed_profile.status = safe ? SpeedStatus::Ok : SpeedStatus::NoSafeProfile;
  plan.speed_profile.pieces = std::move(pieces);
  plan.speed_profile.samples = sample_pieces(plan.speed_profile.pieces, line, c.sample_step);
  // The horizons' costs (piece_cost summed over each horizon's profile, the wait at the end included);
  // NaN when a horizon found no safe profile.
  plan.speed_profile.cost = safe ? cost : std::numeric_limits<double>::quiet_NaN();

  plan.trajectory.clear();
  // dkappa/ds by central differences over one path spacing (one-sided at the ends).
  const double h = c.path_spacing;
  const auto dkappa_at = [&line, h](double s) {
    const double lo = std::max(0.0, s - h), hi = std::min(line.length(), s + h);
    return hi > lo ? (line.curvature_at(hi) - line.curvature_at(lo)) / (hi - lo) : 0.0;
  };
  for (const SpeedSample& x : plan.speed_profile.samples)
    plan.trajectory.push_back({x.t, x.s, x.pose.x, x.pose.y, x.pose.heading, line.curvature_at(x.s),
                               std::max(0.0, x.v), x.a, dkappa_at(x.s), x.t - start.t});
  plan.status = safe ? MotionPlanStatus::Ok : MotionPlanStatus::NoSafeSpeed;
  plan.speed_planning_time = clock.elapsed();
}

}  // namespace amrrt
