#include "replan_around.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "amrrt/path_planning/guided_dubins_path.hpp"
#include "followed_curve.hpp"
#include "motion_planner_impl.hpp"

namespace amrrt::replan {

namespace {

// Lateral offsets per side of the lattice's first pass at most (its second pass doubles them, up to
// GuidedDubinsOptions' limit of 20): the lattice's cost grows with their square.
constexpr int kMaxLateralOffsets = 10;
// Metres between the poses that test the path against the occupancy (as poses_free: the test of whether
// the occupancy blocks a path, which the next cycle repeats on the result).
constexpr double kBlockProbe = 0.25;

double direction(const Vec2& d) { return std::atan2(d.y(), d.x()); }

// The tangent at vertex i as path_still_valid and poses_free take it (the chord through its neighbours).
double tangent_at(const std::vector<Vec2>& path, std::size_t i) {
  return direction(path[std::min(i + 1, path.size() - 1)] - path[i == 0 ? 0 : i - 1]);
}

}  // namespace

double s_curve_length(double offset, double max_curvature) {
  const double r = 1.0 / max_curvature;
  // Each arc turns by theta, with 2 r (1 - cos theta) = offset; past two quarter turns a straight across.
  if (offset >= 2.0 * r) return 2.0 * r;
  return 2.0 * r * std::sin(std::acos(1.0 - offset / (2.0 * r)));
}

LocalAround local_way_around(const AroundInput& in, const Pose2& start, double spacing,
                             const LocalAroundOptions& options) {
  if (!(std::isfinite(options.lateral_range) && options.lateral_range > 0.0))
    throw std::invalid_argument("local_way_around: lateral_range must be finite and > 0");
  if (!(std::isfinite(spacing) && spacing > 0.0))
    throw std::invalid_argument("local_way_around: spacing must be finite and > 0");
  const std::vector<Vec2>& path = in.path;
  const std::vector<double>& curvature = in.curvature;
  const double start_s = in.start_s;
  LocalAround out;
  if (path.size() < 2 || curvature.size() != path.size()) {
    out.message = "no previous path with its curvature to nudge";
    return out;
  }
  std::vector<double> arc(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) arc[i] = arc[i - 1] + (path[i] - path[i - 1]).norm();

  // The last pose from the start on that the occupancy alone blocks.
  const Footprint& robot = in.occupied.robot();
  const CollisionWorld alone(in.occupied.bounds(), robot, in.pieces);
  double last_blocked = -1.0;
  std::size_t segment = 1;
  for (double s = start_s;; s = std::min(s + kBlockProbe, arc.back())) {
    while (segment + 1 < path.size() && arc[segment] < s) ++segment;
    const double piece = arc[segment] - arc[segment - 1];
    const double u = piece > 0.0 ? std::clamp((s - arc[segment - 1]) / piece, 0.0, 1.0) : 0.0;
    const Vec2 p = path[segment - 1] + u * (path[segment] - path[segment - 1]);
    if (!alone.is_valid(Pose2{p.x(), p.y(), direction(path[segment] - path[segment - 1])})) last_blocked = s;
    if (s >= arc.back()) break;
  }
  if (last_blocked < 0.0) {
    out.message = "the occupancy does not block the previous path";
    return out;
  }

  // Rejoin once the car has passed the blocked stretch and had the room to swing back from the offset.
  const double length = robot.is_disk() ? 2.0 * robot.radius : robot.length;
  const double rejoin = last_blocked + s_curve_length(options.lateral_range, options.max_curvature) + length;
  const std::size_t j = static_cast<std::size_t>(
      std::min<std::ptrdiff_t>(std::lower_bound(arc.begin(), arc.end(), rejoin) - arc.begin(),
                               static_cast<std::ptrdiff_t>(path.size()) - 1));
  std::vector<Vec2> guide{start.position()};
  for (std::size_t i = 0; i <= j; ++i)
    if (arc[i] > start_s + 1e-6) guide.push_back(path[i]);
  if (guide.size() < 2) {
    out.message = "the previous path ends at the start";
    return out;
  }

  GuidedDubinsOptions lattice;
  lattice.max_curvature = options.max_curvature;
  const double quarter_width = 0.25 * (robot.is_disk() ? 2.0 * robot.radius : robot.width);
  lattice.lateral_offsets =
      std::clamp(static_cast<int>(std::ceil(options.lateral_range / quarter_width)), 1, kMaxLateralOffsets);
  lattice.lateral_step = options.lateral_range / lattice.lateral_offsets;
  lattice.deadline = options.deadline;
  lattice.clock = options.clock;
  const double rejoin_heading = tangent_at(path, j);
  const GuidedDubinsResult found =
      plan_guided_dubins_path(in.occupied, guide, start, path[j], rejoin_heading, lattice);
  if (!found.found) {
    out.timed_out = found.timed_out;
    out.message = found.message;
    return out;
  }
  // The arcs end on vertex j in its tangent: the path goes on from there with its own samples. (Past
  // last_blocked every probe is free: the rest needs no other check against the occupancy.)
  const SampledCurve arcs = sample_arcs(found.path, spacing);
  out.points.assign(arcs.points.begin(), arcs.points.end() - 1);
  out.curvature.assign(arcs.curvature.begin(), arcs.curvature.end() - 1);
  out.points.insert(out.points.end(), path.begin() + static_cast<std::ptrdiff_t>(j), path.end());
  out.curvature.insert(out.curvature.end(), curvature.begin() + static_cast<std::ptrdiff_t>(j),
                       curvature.end());
  out.rejoin_s = arc[j];
  out.length = found.length + arc.back() - arc[j];
  out.found = true;
  return out;
}

MotionPlan plan_local_way_around(const MotionPlanner& planner, const AroundInput& in,
                                 const TrajectoryPoint& start,
                                 const std::vector<DynamicObstacle>& predictions,
                                 const std::vector<Vec2>& guide, LocalAroundOptions options,
                                 const StopCondition& speed_stop) {
  const Stopwatch total, path_clock;
  MotionPlan plan;
  const std::optional<KinematicBicycleParams> vehicle = planner.vehicle_for(in.occupied.robot());
  if (!vehicle) {
    plan.message = "not a car: no curvature-bounded nudge";
    return plan;
  }
  // Never an exception out of a cycle: a failed nudge leaves the full search.
  try {
    const MotionPlannerConfig::SpeedPlanning& speed = planner.config().speed;
    plan.curvature_limit = options.max_curvature = planning_curvature_limit(*vehicle, speed.st_rrt.limits);
    const LocalAround around =
        local_way_around(in, Pose2{start.x, start.y, start.heading}, speed.path_spacing, options);
    plan.path_planning_time = path_clock.elapsed();
    if (!around.found) {
      plan.message = "no way around along the previous path: " + around.message;
      plan.deadline_cut = plan.cut.path = around.timed_out;
      plan.total_time = total.elapsed();
      return plan;
    }
    plan.guide_path = guide;
    plan.raw_path = around.points;
    plan.raw_path_length = plan.optimized_path_length = around.length;
    plan.optimized_path = around.points;
    plan.optimized_path_curvature = around.curvature;
    plan.max_curvature = max_abs(around.curvature);
    plan.path_source = PathSource::CurvatureBoundedArcs;
    planner.plan_speed(
        plan.optimized_path, plan.optimized_path_curvature, in.occupied.robot(),
        SpeedPlanStart{start.t, 0.0, std::clamp(start.v, 0.0, speed.st_rrt.limits.v_max), start.a},
        predictions, plan, speed_stop);
    if (plan.cut.speed) plan.deadline_cut = true;
    plan.message = "rejoins the previous path " + std::to_string(around.rejoin_s - in.start_s) + " m ahead" +
                   (plan.message.empty() ? "" : "; " + plan.message);
  } catch (const std::exception& e) {
    plan.trajectory.clear();
    plan.status = MotionPlanStatus::Failed;
    plan.message = std::string("the nudge along the previous path failed: ") + e.what();
  }
  plan.total_time = total.elapsed();
  return plan;
}

}  // namespace amrrt::replan
