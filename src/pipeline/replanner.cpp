// Replanner's setup, its world's updates, and where a cycle stitches onto the previous trajectory;
// the cycle itself is in replanner_cycle.cpp.
#include "amrrt/pipeline/replanner.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <utility>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "followed_curve.hpp"
#include "replanner_impl.hpp"

namespace amrrt {

namespace {

void check_goal(const ReplanGoal& g) {
  if (auto v = limits::range_violation(g.pose, "goal.pose"))
    throw std::invalid_argument("Replanner: " + v->field + ": " + v->message);
  if (!(g.tolerance >= 0.0 && g.tolerance <= limits::kMaxDistance))
    throw std::invalid_argument("Replanner: goal.tolerance must be in [0, 1e5] m");
}

}  // namespace

double Replanner::Impl::thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

MotionPlannerConfig Replanner::Impl::cycle_config(const ReplannerConfig& config) {
  MotionPlannerConfig c = config.planner;
  c.speed.segments = config.speed_segments;
  // A cycle's one horizon draws all its samples: with the s-t RRT's convergence rule on, the drive on
  // drive_course overtook later or not at all (docs/speed-planning.md).
  c.speed.st_rrt.stall_iterations = 0;
  return c;
}

void Replanner::Impl::set_goal(const ReplanGoal& g) {
  if (g.pose.x == goal.pose.x && g.pose.y == goal.pose.y && g.pose.heading == goal.pose.heading &&
      g.tolerance == goal.tolerance && g.heading_constrained == goal.heading_constrained)
    return;
  check_goal(g);
  goal = g;
  path_for_goal = false;
  guide.clear();
}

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
  const double cpu_start = Impl::thread_cpu_ms();
  auto world = std::make_shared<const CollisionWorld>(bounds, robot, obstacles, std::move(occupancy));
  const double build_ms = Impl::thread_cpu_ms() - cpu_start;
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
  if (replan::same_obstacles(obstacles, impl_->world->obstacles())) return true;
  const double cpu_start = Impl::thread_cpu_ms();
  auto world = std::make_shared<const CollisionWorld>(impl_->changed_world(*impl_->world, obstacles));
  const double build_ms = Impl::thread_cpu_ms() - cpu_start;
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

}  // namespace amrrt
