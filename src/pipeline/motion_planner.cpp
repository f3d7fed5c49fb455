#include "amrrt/pipeline/motion_planner.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <mutex>
#include <stdexcept>
#include <string>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"

namespace amrrt {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// Wall and thread-CPU stopwatch for StageTime.
class Stopwatch {
 public:
  Stopwatch() : wall_(std::chrono::steady_clock::now()), cpu_(thread_cpu_ms()) {}
  StageTime elapsed() const {
    return {std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_).count(),
            thread_cpu_ms() - cpu_};
  }

 private:
  static double thread_cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
  }
  std::chrono::steady_clock::time_point wall_;
  double cpu_;
};

// OMPL seeds every ompl::RNG it constructs from one process-wide seed sequence; re-seeding that
// sequence and constructing all of a run's generators while holding this lock gives each run
// the same generator seeds whatever other instances do on other threads.
std::mutex& ompl_seed_mutex() {
  static std::mutex mutex;
  return mutex;
}

// ompl::RNG::setSeed re-seeds the sequence on every call but logs an error after the first
// (generators that already exist keep their seeds, which is what we want); silence it.
void reseed_ompl(std::uint32_t seed) {
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(level);
}

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument("MotionPlannerConfig." + field + ": must be " + rule);
}

bool finite_pose(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.heading);
}

double polyline_length(const std::vector<Vec2>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

PotentialParams potential_params(const MotionPlannerConfig::PathPlanning& c) {
  PotentialParams p;
  p.k_goal = c.k_goal;
  p.k_vor = c.k_vor;
  p.step_length = c.step_length;
  p.max_steps = c.max_steps;
  p.attraction_probability = c.attraction_probability;
  p.clearance_margin = c.clearance_margin;
  p.mode = c.local_voronoi ? PotentialParams::VoronoiMode::Local : PotentialParams::VoronoiMode::Literal;
  return p;
}

}  // namespace

std::string to_string(MotionPlanStatus status) {
  switch (status) {
    case MotionPlanStatus::Ok:
      return "ok";
    case MotionPlanStatus::InvalidStart:
      return "invalid_start";
    case MotionPlanStatus::InvalidGoal:
      return "invalid_goal";
    case MotionPlanStatus::NoPath:
      return "no_path";
    case MotionPlanStatus::NoSafeSpeed:
      return "no_safe_speed";
  }
  return "unknown";
}

void MotionPlannerConfig::validate() const {
  require(path.iterations >= 1 && path.iterations <= kMaxPathIterations, "path.iterations", "in [1, 1e8]");
  require(std::isfinite(path.time_limit) && path.time_limit > 0.0 && path.time_limit <= kMaxPathTimeLimit,
          "path.time_limit", "in (0, 86400] s");
  require(path.seed >= 1, "path.seed", ">= 1");
  require(std::isfinite(path.range) && path.range >= 0.0, "path.range", "finite and >= 0");
  require(path.goal_bias >= 0.0 && path.goal_bias <= 1.0, "path.goal_bias", "in [0, 1]");
  require(std::isfinite(path.rewire_factor) && path.rewire_factor >= 1.0, "path.rewire_factor",
          "finite and >= 1");
  try {
    potential_params(path).validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("MotionPlannerConfig.path: ") + e.what());
  }
  // The optimizer checks its own options; build-time errors name BSplineOptimizerOptions fields.
  require(std::isfinite(speed.horizon) && speed.horizon > 0.0 && speed.horizon <= kMaxSpeedHorizon,
          "speed.horizon", "in (0, 1e4] s");
  require(speed.segments >= 0, "speed.segments", ">= 0");
  require(std::isfinite(speed.danger_distance) && speed.danger_distance >= 0.0, "speed.danger_distance",
          "finite and >= 0");
  require(std::isfinite(speed.time_step) && speed.time_step > 0.0, "speed.time_step", "finite and > 0");
  // Sizes of what the speed stage allocates, estimated here (kMaxStSlices, kMaxTrajectorySamples);
  // the s samples depend on the path's length and are checked by StObstacleSpace.
  require(speed.horizon / speed.time_step + 1.0 <= kMaxStSlices, "speed.time_step",
          "large enough that horizon / time_step <= 99999 slices");
  require(std::isfinite(speed.s_step) && speed.s_step >= kMinSpeedStep, "speed.s_step", ">= 1e-3 m");
  require(std::isfinite(speed.sample_step) && speed.sample_step >= kMinSpeedStep, "speed.sample_step",
          ">= 1e-3 s");
  const double segments = speed.segments > 0 ? speed.segments : kMaxSpeedSegments;
  require(segments * speed.horizon / speed.sample_step <= kMaxTrajectorySamples, "speed.sample_step",
          "large enough that segments (0 counts as 200) x horizon / sample_step <= 1e6 trajectory samples");
  require(std::isfinite(speed.path_spacing) && speed.path_spacing >= kMinSpeedStep, "speed.path_spacing",
          ">= 1e-3 m");
  require(speed.st_rrt.iterations >= 0 && speed.st_rrt.iterations <= kMaxSpeedIterations, "speed.iterations",
          "in [0, 1e4]");
  try {
    amrrt::validate(speed.st_rrt.limits, speed.st_rrt.cost);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("MotionPlannerConfig.speed: ") + e.what());
  }
  const SpeedLimits& limits = speed.st_rrt.limits;
  require(limits.v_max <= kMaxSpeedLimit, "speed.v_max", "<= 1e3 m/s");
  require(limits.a_min >= -kMaxSpeedLimit, "speed.a_min", ">= -1e3 m/s^2");
  require(limits.a_max <= kMaxSpeedLimit, "speed.a_max", "<= 1e3 m/s^2");
  require(std::isfinite(limits.omega_max) && limits.omega_max <= kMaxSpeedLimit, "speed.omega_max",
          "<= 1e3 rad/s");
  if (vehicle) {
    require(std::isfinite(vehicle->wheelbase) && vehicle->wheelbase > 0.0, "vehicle.wheelbase",
            "finite and > 0");
    require(vehicle->max_steering > 0.0 && vehicle->max_steering < M_PI / 2.0, "vehicle.max_steering",
            "in (0, pi/2)");
  }
}

struct MotionPlanner::Impl {
  MotionPlannerConfig config;
  BSplineOptimizerOptions smoothing;  // config.smoothing with the vehicle's curvature limit applied
  std::shared_ptr<const CollisionWorld> cached_world;
  std::unique_ptr<BSplineOptimizer> optimizer;

  const BSplineOptimizer& optimizer_for(const std::shared_ptr<const CollisionWorld>& world) {
    if (world != cached_world || !optimizer) {
      optimizer = std::make_unique<BSplineOptimizer>(world, smoothing);
      cached_world = world;
    }
    return *optimizer;
  }

  void plan_path(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start, const Pose2& goal,
                 double goal_tolerance, MotionPlan& plan) const;
};

void MotionPlanner::Impl::plan_path(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start,
                                    const Pose2& goal, double goal_tolerance, MotionPlan& plan) const {
  Scene problem;  // make_space_information reads the space's kind and bounds from a scene
  problem.bounds = world->bounds();
  problem.robot = world->robot();
  problem.start = start;
  problem.goal = goal;
  problem.goal_tolerance = goal_tolerance;

  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<AMRRTstar> planner;
  {
    std::lock_guard<std::mutex> lock(ompl_seed_mutex());
    reseed_ompl(config.path.seed);
    si = make_space_information(problem, world);
    const ob::StateSpace& space = *si->getStateSpace();
    pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start_state(si->getStateSpace()), goal_state(si->getStateSpace());
    from_pose(space, start, start_state.get());
    from_pose(space, goal, goal_state.get());
    pdef->addStartState(start_state);
    auto goal_region = std::make_shared<ob::GoalState>(si);
    goal_region->setState(goal_state);
    goal_region->setThreshold(goal_tolerance);
    pdef->setGoal(goal_region);
    planner = std::make_shared<AMRRTstar>(si, world);
    if (config.path.range > 0.0) planner->set_range(config.path.range);
    planner->set_goal_bias(config.path.goal_bias);
    planner->set_rewire_factor(config.path.rewire_factor);
    planner->set_potential_params(potential_params(config.path));
    planner->setProblemDefinition(pdef);
    planner->setup();  // creates the last of the run's generators (the sampler's)
  }
  ob::IterationTerminationCondition iteration_limit(config.path.iterations);
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      iteration_limit, ob::timedPlannerTerminationCondition(config.path.time_limit));
  const ob::PlannerStatus status = planner->solve(ptc);

  plan.planner_iterations = planner->iterations();
  const ob::StateSpace& space = *si->getStateSpace();
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  plan.tree_nodes = data.numVertices();
  std::vector<unsigned int> targets;
  for (unsigned int i = 0; i < data.numVertices(); ++i) {
    data.getEdges(i, targets);
    const Vec2 from = to_pose(space, data.getVertex(i).getState()).position();
    for (unsigned int j : targets)
      plan.tree_edges.emplace_back(from, to_pose(space, data.getVertex(j).getState()).position());
  }
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    plan.status = MotionPlanStatus::NoPath;
    return;
  }
  const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  for (const ob::State* state : path->getStates()) {
    const Vec2 p = to_pose(space, state).position();
    if (plan.raw_path.empty() || (p - plan.raw_path.back()).norm() > 1e-9) plan.raw_path.push_back(p);
  }
  plan.raw_path_length = polyline_length(plan.raw_path);
  plan.status = MotionPlanStatus::Ok;
}

MotionPlanner::MotionPlanner(MotionPlannerConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = std::move(config);
  impl_->smoothing = impl_->config.smoothing;
  if (impl_->config.vehicle && !impl_->smoothing.max_curvature)
    impl_->smoothing.max_curvature = impl_->config.vehicle->max_curvature();
}
MotionPlanner::~MotionPlanner() = default;
MotionPlanner::MotionPlanner(MotionPlanner&&) noexcept = default;
MotionPlanner& MotionPlanner::operator=(MotionPlanner&&) noexcept = default;

const MotionPlannerConfig& MotionPlanner::config() const { return impl_->config; }

MotionPlan MotionPlanner::plan(const Scene& scene) {
  return plan(std::make_shared<const CollisionWorld>(scene), scene.start, scene.goal, scene.goal_tolerance,
              scene.dynamic_obstacles);
}

MotionPlan MotionPlanner::plan(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start,
                               const Pose2& goal, double goal_tolerance,
                               const std::vector<DynamicObstacle>& dynamic_obstacles, double start_time,
                               double start_speed) {
  if (!world) throw std::invalid_argument("MotionPlanner::plan: world must not be null");
  if (!finite_pose(start) || !finite_pose(goal) || !std::isfinite(start_time) || !std::isfinite(start_speed))
    throw std::invalid_argument("MotionPlanner::plan: start, goal, start time and speed must be finite");
  if (!(goal_tolerance > 0.0) || !std::isfinite(goal_tolerance))
    throw std::invalid_argument("MotionPlanner::plan: goal tolerance must be finite and > 0");
  const Stopwatch total;
  MotionPlan plan;
  if (!world->is_valid(start)) {
    plan.status = MotionPlanStatus::InvalidStart;
  } else if (!world->is_valid(goal)) {
    plan.status = MotionPlanStatus::InvalidGoal;
  } else {
    const Stopwatch path_clock;
    impl_->plan_path(world, start, goal, goal_tolerance, plan);
    plan.path_planning_time = path_clock.elapsed();
  }
  if (plan.status != MotionPlanStatus::Ok) {
    plan.total_time = total.elapsed();
    return plan;
  }

  const Stopwatch optimization_clock;
  plan.optimized_path = plan.raw_path;
  if (impl_->config.optimize) {
    const BSplineOptimizationResult smoothed =
        impl_->optimizer_for(world).optimize(plan.raw_path, start.heading, goal.heading);
    plan.smoothing_outcome = smoothed.outcome;
    if (smoothed.spline) {
      const auto& cp = smoothed.spline->control_points();
      plan.control_points.assign(cp.begin(), cp.end());
      // The verified curve itself, sampled densely: it is collision-free everywhere (verify()).
      const auto samples = smoothed.spline->resample(impl_->config.speed.path_spacing);
      plan.optimized_path.assign(samples.begin(), samples.end());
    }
  }
  plan.optimized_path_length = polyline_length(plan.optimized_path);
  plan.optimization_time = optimization_clock.elapsed();

  const double v0 = std::clamp(start_speed, 0.0, impl_->config.speed.st_rrt.limits.v_max);
  plan_speed(plan.optimized_path, world->robot(), SpeedPlanStart{start_time, 0.0, v0, 0.0}, dynamic_obstacles,
             plan);
  plan.total_time = total.elapsed();
  return plan;
}

void MotionPlanner::plan_speed(const std::vector<Vec2>& path, const Footprint& robot,
                               const SpeedPlanStart& start,
                               const std::vector<DynamicObstacle>& dynamic_obstacles,
                               MotionPlan& plan) const {
  const Stopwatch clock;
  const MotionPlannerConfig::SpeedPlanning& c = impl_->config.speed;
  const SpeedLimits& limits = c.st_rrt.limits;
  const ReferenceLine line(path);
  if (!(start.s >= 0.0 && start.s <= line.length()) || !(start.v >= 0.0 && start.v <= limits.v_max) ||
      !std::isfinite(start.t) || !std::isfinite(start.a))
    throw std::invalid_argument(
        "MotionPlanner::plan_speed: start needs s in [0, path length], v in [0, v_max]");

  StSpaceConfig space_config;
  space_config.horizon = c.horizon;
  space_config.time_step = c.time_step;
  space_config.s_end = line.length();
  space_config.s_step = c.s_step;
  space_config.danger_distance = c.danger_distance;
  const int max_segments = c.segments > 0 ? c.segments : kMaxSpeedSegments;
  constexpr double kAtEnd = 1e-3;  // metres from the path's end that count as arrived
  std::vector<SpeedPiece> pieces;
  SpeedState state{start.t, start.s, start.v, start.a};
  bool safe = true;
  plan.speed_segments = 0;
  while (plan.speed_segments < max_segments) {
    space_config.t_begin = state.t;
    space_config.s_begin = std::min(state.s, line.length() - 0.5 * c.s_step);
    const StObstacleSpace space(line, robot, {}, dynamic_obstacles, space_config);
    StRrtResult result = plan_speed_st_rrt(space, state, c.st_rrt);
    if (plan.speed_segments++ == 0) plan.st_tree = std::move(result.tree);
    const SpeedProfile& profile = result.profile;
    pieces.insert(pieces.end(), profile.pieces.begin(), profile.pieces.end());
    const double t_end = profile.t_end();
    const SpeedState end{t_end, profile.s_at(t_end), std::max(0.0, profile.v_at(t_end)), profile.a_at(t_end)};
    if (profile.status != SpeedStatus::Ok) {
      safe = false;
      plan.speed_profile.first_conflict_time = profile.first_conflict_time;
      break;
    }
    const bool arrived = end.s >= line.length() - kAtEnd && end.v < 1e-9;
    const bool stuck = end.s - state.s < kAtEnd && end.v < 1e-9 && dynamic_obstacles.empty();
    state = end;
    if (arrived || stuck) break;
  }
  plan.speed_profile.status = safe ? SpeedStatus::Ok : SpeedStatus::NoSafeProfile;
  plan.speed_profile.pieces = std::move(pieces);
  plan.speed_profile.samples = sample_pieces(plan.speed_profile.pieces, line, c.sample_step);
  plan.speed_profile.cost = 0.0;  // costs of separate horizons do not add up to one figure

  // The last horizon waits at the goal until it ends; the trajectory ends on arrival.
  plan.trajectory.clear();
  for (const SpeedSample& x : plan.speed_profile.samples) {
    const bool at_rest = x.v < 1e-9;
    plan.trajectory.push_back(
        {x.t, x.pose.x, x.pose.y, x.pose.heading, line.curvature_at(x.s), std::max(0.0, x.v), x.a});
    if (at_rest && x.s >= line.length() - kAtEnd) break;
  }
  plan.status = safe ? MotionPlanStatus::Ok : MotionPlanStatus::NoSafeSpeed;
  plan.speed_planning_time = clock.elapsed();
}

}  // namespace amrrt
