#include "amrrt/pipeline/motion_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amrrt/path_optimization/rounded_polyline.hpp"
#include "amrrt/path_planning/guided_dubins_path.hpp"
#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "followed_curve.hpp"
#include "motion_planner_impl.hpp"

namespace amrrt {

namespace {

// A time limit is capped here (seconds), so that the deadline's arithmetic cannot overflow.
constexpr double kLongestBudget = 1e6;
// The car's guide proxy: a disk of this share of the room that half the car's width leaves.
constexpr double kProxyShrink = 0.999;
// Relative slack on kappa_max for a sampled curve (round-off of the sampled curvature).
constexpr double kCurvatureTolerance = 1e-6;
// A rectangle footprint without a vehicle: a kinematic bicycle of passenger-car proportions.
constexpr double kAssumedWheelbaseShare = 0.6;
constexpr double kAssumedMaxSteering = 0.6;

// Checks timed for the corner rounding's estimate (a few microseconds on a large grid).
constexpr std::size_t kTimedRoundingChecks = 8;

// The time stage 2 keeps after the optimizer for round_corners on `points` (run when no spline is kept):
// every first arc's checks at their measured cost, at most half the reserve. An upper bound in practice
// (an arc that is not free is left at its first colliding check, and a halved one has fewer samples):
// 2.0-2.4 times the rounding's time on the 4096^2 checkerboard (docs/reliability.md).
std::chrono::steady_clock::duration rounding_allowance(const CollisionWorld& world,
                                                       const std::vector<Vec2>& points, double spacing,
                                                       const StopCondition& clock,
                                                       std::chrono::steady_clock::duration reserve) {
  const double seconds = estimate_rounding(world, points, spacing, clock, kTimedRoundingChecks).seconds();
  const double most = 0.5 * std::chrono::duration<double>(reserve).count();
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::min(seconds, most)));
}

double polyline_length(const std::vector<Vec2>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

}  // namespace

MotionPlanner::MotionPlanner(MotionPlannerConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = std::move(config);
  impl_->smoothing = impl_->config.smoothing;
}
MotionPlanner::~MotionPlanner() = default;
MotionPlanner::MotionPlanner(MotionPlanner&&) noexcept = default;
MotionPlanner& MotionPlanner::operator=(MotionPlanner&&) noexcept = default;

const MotionPlannerConfig& MotionPlanner::config() const { return impl_->config; }

std::optional<KinematicBicycleParams> MotionPlanner::vehicle_for(const Footprint& robot) const {
  if (impl_->config.vehicle) return impl_->config.vehicle;
  if (robot.is_disk()) return std::nullopt;
  return KinematicBicycleParams{kAssumedWheelbaseShare * robot.length, kAssumedMaxSteering};
}

MotionRequest motion_request(const Scene& scene) {
  MotionRequest request;
  request.start = scene.start;
  request.goal = scene.goal;
  request.goal_tolerance = scene.goal_tolerance;
  request.goal_heading_constrained = scene.goal_heading_constrained;
  request.dynamic_obstacles = scene.dynamic_obstacles;
  return request;
}

MotionPlan MotionPlanner::plan(const Scene& scene) {
  return plan(std::make_shared<const CollisionWorld>(scene), motion_request(scene));
}

MotionPlan MotionPlanner::plan(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start,
                               const Pose2& goal, double goal_tolerance,
                               const std::vector<DynamicObstacle>& dynamic_obstacles, double start_time,
                               double start_speed) {
  MotionRequest request;
  request.start = start;
  request.start_time = start_time;
  request.start_speed = start_speed;
  request.goal = goal;
  request.goal_tolerance = goal_tolerance;
  request.dynamic_obstacles = dynamic_obstacles;
  return plan(world, request);
}

bool MotionPlanner::prepare(const std::shared_ptr<const CollisionWorld>& world, const StopCondition& stop) {
  if (!world) throw std::invalid_argument("MotionPlanner::prepare: world must not be null");
  const std::optional<KinematicBicycleParams> vehicle = vehicle_for(world->robot());
  const std::optional<double> curvature_limit =
      vehicle ? std::optional<double>(planning_curvature_limit(*vehicle, impl_->config.speed.st_rrt.limits))
              : std::nullopt;
  if (vehicle && !world->robot().is_disk())
    impl_->disk_proxy(world, kProxyShrink * 0.5 * world->robot().width);
  if (impl_->config.optimize) {
    try {
      impl_->optimizer_for(world, curvature_limit, stop, true);
      impl_->optimizer->keep_field_updatable(stop);
    } catch (const ObstacleDistanceField::Stopped&) {
      return false;
    }
  }
  return true;
}

MotionPlan MotionPlanner::plan(const std::shared_ptr<const CollisionWorld>& world,
                               const MotionRequest& request) {
  if (!world) throw std::invalid_argument("MotionPlanner::plan: world must not be null");
  const SpeedLimits& speed_limits = impl_->config.speed.st_rrt.limits;
  const auto reject = [](const std::optional<limits::RangeViolation>& v) {
    if (v) throw std::invalid_argument("MotionPlanner::plan: request." + v->field + ": " + v->message);
  };
  reject(limits::range_violation(request.start, "start"));
  reject(limits::range_violation(request.goal, "goal"));
  if (!limits::within(request.start_time, limits::kMaxTime))
    throw std::invalid_argument("MotionPlanner::plan: request.start_time must be finite, |t| <= 1e6 s");
  if (!(request.start_speed >= 0.0 && request.start_speed <= speed_limits.v_max))
    throw std::invalid_argument("MotionPlanner::plan: request.start_speed must be in [0, v_max]");
  if (!(request.goal_tolerance >= 0.0 && request.goal_tolerance <= limits::kMaxDistance))
    throw std::invalid_argument("MotionPlanner::plan: request.goal_tolerance must be in [0, 1e5] m");
  if (!(std::abs(request.start_acceleration) <= kMaxSpeedLimit))
    throw std::invalid_argument(
        "MotionPlanner::plan: request.start_acceleration must be finite, |a| <= 1e3 m/s^2");
  if (!(std::abs(request.start_curvature) <= limits::kMaxCurvature))
    throw std::invalid_argument(
        "MotionPlanner::plan: request.start_curvature must be finite, |kappa| <= 1e5 1/m");
  if (!(request.stage_reserve >= 0.0 && request.stage_reserve < 1.0))
    throw std::invalid_argument("MotionPlanner::plan: request.stage_reserve must be in [0, 1)");
  for (std::size_t i = 0; i < request.warm_start_path.size(); ++i) {
    const Vec2& p = request.warm_start_path[i];
    reject(limits::range_violation(Pose2{p.x(), p.y(), 0.0}, "warm_start_path[" + std::to_string(i) + "]"));
  }
  for (std::size_t i = 0; i < request.dynamic_obstacles.size(); ++i)
    reject(limits::range_violation(request.dynamic_obstacles[i],
                                   "dynamic_obstacles[" + std::to_string(i) + "]"));
  const Stopwatch total;
  MotionPlan plan;
  const std::optional<KinematicBicycleParams> vehicle = vehicle_for(world->robot());
  if (vehicle) plan.curvature_limit = planning_curvature_limit(*vehicle, speed_limits);
  const auto finish = [&](MotionPlanStatus status, std::string message) {
    plan.status = status;
    plan.message = std::move(message);
    plan.total_time = total.elapsed();
    return plan;
  };
  const auto cancelled = [&request] {
    return request.cancel && request.cancel->load(std::memory_order_relaxed);
  };
  if (cancelled()) return finish(MotionPlanStatus::Cancelled, "cancelled before planning");
  if (!world->is_valid(request.start))
    return finish(MotionPlanStatus::InvalidStart, "the start pose collides");
  if (!world->is_valid(request.goal)) return finish(MotionPlanStatus::InvalidGoal, "the goal pose collides");
  // Already in the goal region: nothing to plan (AM-RRT*'s informed set is empty then).
  const bool heading_reached = !request.goal_heading_constrained || !vehicle ||
                               std::abs(wrap_angle(request.goal.heading - request.start.heading)) <= 1e-9;
  if ((request.goal.position() - request.start.position()).norm() <=
      std::max(request.goal_tolerance, kExactGoalThreshold)) {
    if (!heading_reached)
      return finish(MotionPlanStatus::NoPath,
                    "the start is on the goal but a car cannot turn there on the spot");
    if (request.start_speed > 0.0)
      return finish(MotionPlanStatus::NoPath,
                    "the start is in the goal region, but moving: no path to stop along");
    plan.path_source = vehicle ? PathSource::CurvatureBoundedArcs : PathSource::RawPolyline;
    plan.trajectory.push_back(TrajectoryPoint{request.start_time, 0.0, request.start.x, request.start.y,
                                              request.start.heading, 0.0, 0.0, 0.0, 0.0, 0.0});
    return finish(MotionPlanStatus::Ok,
                  "the start is in the goal region: the trajectory is the start, at rest");
  }

  // Stage 1: the path. A car's is a curvature-bounded path along a guide planned for its disk proxy.
  std::string stage = "path planning";
  ArcPath arcs;
  try {
    const Stopwatch path_clock;
    const StopCondition call_stop{request.deadline, request.cancel, request.clock};
    const auto path_start = call_stop.now();
    auto deadline =
        path_start +
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(std::min(impl_->config.path.time_limit, kLongestBudget)));
    // The whole-call deadline keeps stage_reserve of what is left for stages 2 and 3.
    std::chrono::steady_clock::duration reserve{0};
    bool deadline_bounds_path = false;
    if (request.deadline) {
      const auto left = std::max(*request.deadline - path_start, std::chrono::steady_clock::duration{0});
      reserve = std::chrono::duration_cast<std::chrono::steady_clock::duration>(left * request.stage_reserve);
      deadline_bounds_path = *request.deadline - reserve < deadline;
      deadline = std::min(deadline, *request.deadline - reserve);
    }
    std::shared_ptr<const CollisionWorld> guide_world = world;
    if (vehicle && !world->robot().is_disk()) {
      // Half the car's width, but no more than the start and goal leave room for.
      const double radius =
          std::min({0.5 * world->robot().width, world->point_clearance(request.start.position()),
                    world->point_clearance(request.goal.position())});
      if (radius <= 0.0)
        return finish(MotionPlanStatus::InvalidStart, "no room for the car's guide at start or goal");
      guide_world = impl_->disk_proxy(world, kProxyShrink * radius);
    }
    const StopCondition path_stop{deadline, request.cancel, request.clock};
    plan.raw_path = impl_->plan_polyline(guide_world, request.start, request.goal, request.goal_tolerance,
                                         request.warm_start_path, path_stop, plan);
    plan.guide_path = plan.raw_path;
    if (cancelled()) {
      plan.raw_path.clear();
      plan.path_planning_time = path_clock.elapsed();
      return finish(MotionPlanStatus::Cancelled, "cancelled in path planning");
    }
    plan.cut.path = deadline_bounds_path && call_stop.now() >= deadline;
    plan.deadline_cut = plan.cut.path;
    if (plan.raw_path.empty()) {
      plan.path_planning_time = path_clock.elapsed();
      return finish(MotionPlanStatus::NoPath, "AM-RRT* found no path into the goal region within its budget");
    }
    if (vehicle) {
      GuidedDubinsOptions options;
      options.max_curvature = *plan.curvature_limit;
      options.deadline = deadline;
      options.clock = request.clock;
      const auto along = [&](const std::vector<Vec2>& guide) {
        const Vec2 goal_position = request.goal_tolerance > 0.0 ? guide.back() : request.goal.position();
        GuidedDubinsResult guided = plan_guided_dubins_path(
            *world, guide, request.start, goal_position,
            request.goal_heading_constrained ? std::optional<double>(request.goal.heading) : std::nullopt,
            options);
        // A free goal heading near the guide's end may leave no room (a bay entered at an angle):
        // the goal pose itself, which was checked free, is the fallback.
        if (!guided.found && !guided.timed_out && !request.goal_heading_constrained)
          guided = plan_guided_dubins_path(*world, guide, request.start, request.goal.position(),
                                           request.goal.heading, options);
        return guided;
      };
      GuidedDubinsResult guided = along(plan.raw_path);
      if (!guided.found && !guided.timed_out)
        guided = impl_->guide_around_gaps(world, guide_world, request, path_stop, along, guided, plan);
      plan.path_planning_time = path_clock.elapsed();
      if (cancelled()) return finish(MotionPlanStatus::Cancelled, "cancelled in path planning");
      if (guided.timed_out && deadline_bounds_path) plan.deadline_cut = plan.cut.path = true;
      if (!guided.found)
        return finish(MotionPlanStatus::NoPath,
                      "AM-RRT* found a guide, but " + guided.message + " within kappa_max");
      arcs = guided.path;
      const SampledCurve coarse = sample_arcs(arcs, impl_->smoothing.control_point_spacing);
      plan.raw_path = coarse.points;
    }
    plan.raw_path_length = polyline_length(plan.raw_path);
    plan.path_planning_time = path_clock.elapsed();

    // Stage 2: the B-spline, kept only when verified and within kappa_max.
    stage = "path optimization";
    const Stopwatch optimization_clock;
    const double spacing = impl_->config.speed.path_spacing;
    SampledCurve curve;
    if (vehicle) {
      curve = sample_arcs(arcs, spacing);
      plan.path_source = PathSource::CurvatureBoundedArcs;
    } else {
      curve.points = plan.raw_path;
      plan.path_source = PathSource::RawPolyline;
    }
    std::string fallback_reason = "the B-spline stage is off";
    // Stage 2 runs only while at least half the reserve is left before the deadline.
    const bool optimize_in_time = !request.deadline || *request.deadline - call_stop.now() >= reserve / 2;
    if (impl_->config.optimize && !optimize_in_time) {
      fallback_reason = "the B-spline stage was cut by the deadline";
      plan.deadline_cut = plan.cut.optimization = true;
    }
    if (impl_->config.optimize && optimize_in_time) {
      // A disk robot at rest may turn on the spot; a moving one leaves along its heading (no kink).
      const std::optional<double> start_heading =
          vehicle || request.start_speed > 0.0 ? std::optional<double>(request.start.heading) : std::nullopt;
      const std::optional<double> goal_heading = vehicle && request.goal_heading_constrained
                                                     ? std::optional<double>(request.goal.heading)
                                                     : std::nullopt;
      // Without a spline, the polyline's corners are rounded (below) on this stage's time: the
      // optimizer ends earlier by that fallback's estimated cost.
      StopCondition optimize_stop = call_stop;
      if (request.deadline && !vehicle && curve.points.size() >= 3)
        optimize_stop = call_stop.until(
            *request.deadline - rounding_allowance(*world, curve.points, spacing, call_stop, reserve));
      BSplineOptimizationResult smoothed;
      bool field_cut = false;
      try {
        smoothed = impl_->optimizer_for(world, plan.curvature_limit, optimize_stop)
                       .optimize(plan.raw_path, start_heading, goal_heading, optimize_stop,
                                 request.start_speed > 0.0 && start_heading
                                     ? std::optional<double>(request.start_curvature)
                                     : std::nullopt);
      } catch (const std::invalid_argument& e) {  // an input the optimizer cannot take: keep the path
        fallback_reason = e.what();
      } catch (const ObstacleDistanceField::Stopped&) {  // the deadline cut the field's build
        smoothed.outcome = SmoothingOutcome::TimeLimitReached;
        smoothed.time_limit_reached = field_cut = true;
        fallback_reason = "the deadline cut the distance field's build";
      }
      plan.smoothing_outcome = smoothed.outcome;
      if (smoothed.spline) {
        const auto& cp = smoothed.spline->control_points();
        plan.control_points.assign(cp.begin(), cp.end());
        SampledCurve smooth = sample_spline(*smoothed.spline, spacing);
        const double peak = max_abs(smooth.curvature);
        if (plan.curvature_limit && peak > *plan.curvature_limit * (1.0 + kCurvatureTolerance)) {
          fallback_reason = "the verified B-spline exceeds kappa_max (" + std::to_string(peak) + " 1/m)";
        } else {
          curve = std::move(smooth);
          plan.path_source = PathSource::Spline;
        }
      } else if (smoothed.attempts > 0) {
        fallback_reason = "the B-spline stage ended " + to_string(smoothed.outcome);
      }
      if (smoothed.time_limit_reached && optimize_stop.expired()) {
        plan.deadline_cut = plan.cut.optimization = true;
        if (plan.path_source != PathSource::Spline && !field_cut)
          fallback_reason = "the deadline cut the B-spline stage";
      }
    }
    // A polyline's corners would break the yaw-rate limit at any speed: rounded by free arcs.
    if (plan.path_source == PathSource::RawPolyline && curve.points.size() >= 3) {
      RoundedPolyline rounded = round_corners(*world, curve.points, spacing);
      curve.points = std::move(rounded.points);
      curve.curvature = std::move(rounded.curvature);
      plan.path_source = PathSource::RoundedPolyline;
      if (rounded.sharp_corners > 0)
        fallback_reason +=
            "; " + std::to_string(rounded.sharp_corners) + " corner(s) with no free arc (crawled through)";
    }
    if (plan.path_source != PathSource::Spline)
      plan.message = "followed the " + to_string(plan.path_source) + ": " + fallback_reason;
    plan.optimized_path = curve.points;
    plan.optimized_path_curvature = curve.curvature;
    plan.optimized_path_length = polyline_length(plan.optimized_path);
    plan.max_curvature = max_abs(curve.curvature);
    plan.optimization_time = optimization_clock.elapsed();

    if (cancelled()) {
      plan.optimization_time = optimization_clock.elapsed();
      return finish(MotionPlanStatus::Cancelled, "cancelled after path optimization");
    }
    // Stage 3: the speed along the followed curve.
    stage = "speed planning";
    const ReferenceLine line = curve.curvature.empty()
                                   ? speed_reference_line(curve.points, impl_->config.speed.path_spacing)
                                   : ReferenceLine(curve.points, curve.curvature);
    impl_->plan_speed_along(
        line, world->robot(),
        SpeedPlanStart{request.start_time, 0.0, request.start_speed, request.start_acceleration},
        request.dynamic_obstacles, plan, call_stop);
    if (cancelled()) {
      plan.trajectory.clear();
      return finish(MotionPlanStatus::Cancelled, "cancelled in speed planning");
    }
    if (plan.cut.speed) plan.deadline_cut = true;
    // The tracking check is a diagnosis, not a part of the trajectory: the deadline skips it.
    if (vehicle && !plan.trajectory.empty() && !call_stop.expired()) {
      stage = "the tracking check";
      plan.tracking_error = tracking_error(curve, *vehicle, plan.trajectory);
    }
  } catch (const std::exception& e) {
    plan.trajectory.clear();
    return finish(MotionPlanStatus::Failed, stage + " failed: " + e.what());
  }
  const MotionPlanStatus status = plan.status;
  std::string message = plan.message;
  if (status == MotionPlanStatus::NoSafeSpeed)
    message = (message.empty() ? "" : message + "; ") +
              "no safe speed profile: the trajectory is the braking profile";
  return finish(status, message);
}

}  // namespace amrrt
