#include "amrrt/pipeline/motion_planner.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "amrrt/path_optimization/rounded_polyline.hpp"
#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/guided_dubins_path.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/speed_envelope.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"
#include "attraction_cache.hpp"

namespace amrrt {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// OMPL's goal threshold for a goal tolerance of 0 (its test is distance < threshold).
constexpr double kExactGoalThreshold = 1e-9;
// A time limit is capped here (seconds), so that the deadline's arithmetic cannot overflow.
constexpr double kLongestBudget = 1e6;
// The car's guide proxy: a disk of this share of the room that half the car's width leaves.
constexpr double kProxyShrink = 0.999;
// Relative slack on kappa_max for a sampled curve (round-off of the sampled curvature).
constexpr double kCurvatureTolerance = 1e-6;
// A rectangle footprint without a vehicle: a kinematic bicycle of passenger-car proportions.
constexpr double kAssumedWheelbaseShare = 0.6;
constexpr double kAssumedMaxSteering = 0.6;
// Largest turn of the optimized path's polyline at a vertex, radians (sample_spline).
constexpr double kMaxSampleTurn = 0.02;
// Length of the constant-curvature pieces the tracking check drives, metres.
constexpr double kTrackingPiece = 0.25;
// Share of the steering range a car's planned curvature may use (vehicle_planning.hpp uses the same).
constexpr double kPlanningSteeringShare = 0.85;
// The tracking check drives at least this share of the trajectory's top speed (the dynamic
// bicycle is singular at rest).
constexpr double kTrackingMinSpeedShare = 0.2;
// RK4 step of the tracking check in tyre time constants m v / (C_f + C_r) (docs/pipeline.md: the
// tracking error against 0.5 of them).
constexpr double kTrackingTyreSteps = 0.5;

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

}  // namespace

std::string to_string(PathSource source) {
  switch (source) {
    case PathSource::Spline:
      return "spline";
    case PathSource::CurvatureBoundedArcs:
      return "curvature-bounded arcs";
    case PathSource::RawPolyline:
      return "raw polyline";
    case PathSource::RoundedPolyline:
      return "rounded polyline";
  }
  return "unknown";
}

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
    case MotionPlanStatus::Failed:
      return "failed";
    case MotionPlanStatus::Cancelled:
      return "cancelled";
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
  if (vehicle)
    if (const auto violation = limits::range_violation(*vehicle, "vehicle"))
      throw std::invalid_argument("MotionPlannerConfig." + violation->field + ": " + violation->message);
}

struct MotionPlanner::Impl {
  MotionPlannerConfig config;
  BSplineOptimizerOptions smoothing;  // config.smoothing, with the vehicle's curvature limit applied per plan
  std::shared_ptr<const CollisionWorld> cached_world;
  std::optional<double> cached_curvature_limit;
  std::unique_ptr<BSplineOptimizer> optimizer;
  // The disk proxy of a car for the guide (same obstacles), cached per world and radius.
  std::shared_ptr<const CollisionWorld> proxy_of;
  double proxy_radius = 0.0;
  std::shared_ptr<const CollisionWorld> proxy_world;
  mutable detail::AttractionCache attraction;  // AM-RRT*'s Voronoi graph, per world

  const BSplineOptimizer& optimizer_for(const std::shared_ptr<const CollisionWorld>& world,
                                        std::optional<double> curvature_limit) {
    if (world != cached_world || !optimizer || curvature_limit != cached_curvature_limit) {
      BSplineOptimizerOptions options = smoothing;
      if (!options.max_curvature) options.max_curvature = curvature_limit;
      optimizer = std::make_unique<BSplineOptimizer>(world, options);
      cached_world = world;
      cached_curvature_limit = curvature_limit;
    }
    return *optimizer;
  }

  std::shared_ptr<const CollisionWorld> disk_proxy(const std::shared_ptr<const CollisionWorld>& world,
                                                   double radius) {
    if (world != proxy_of || radius != proxy_radius || !proxy_world) {
      proxy_world = std::make_shared<const CollisionWorld>(world->bounds(), Footprint::disk(radius),
                                                           world->obstacles(), world->occupancy());
      proxy_of = world;
      proxy_radius = radius;
    }
    return proxy_world;
  }

  // Stage 3 along `line` (MotionPlanner::plan_speed's contract).
  void plan_speed_along(const ReferenceLine& line, const Footprint& robot, const SpeedPlanStart& start,
                        const std::vector<DynamicObstacle>& dynamic_obstacles, MotionPlan& plan,
                        const StopCondition& stop) const;

  // AM-RRT* in R^2 for `world`'s disk robot (a car's proxy) from start to the goal region; the
  // polyline, or empty. `stop` (its deadline: the stage's) caps it on top of the configured iterations.
  std::vector<Vec2> plan_polyline(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start,
                                  const Pose2& goal, double goal_tolerance, const StopCondition& stop,
                                  MotionPlan& plan) const;
};

std::vector<Vec2> MotionPlanner::Impl::plan_polyline(const std::shared_ptr<const CollisionWorld>& world,
                                                     const Pose2& start, const Pose2& goal,
                                                     double goal_tolerance, const StopCondition& stop,
                                                     MotionPlan& plan) const {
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
    // OMPL's goal test is strict (distance < threshold): a tolerance of 0 means "on the goal",
    // which the goal-biased samples reach exactly.
    goal_region->setThreshold(std::max(goal_tolerance, kExactGoalThreshold));
    pdef->setGoal(goal_region);
    planner = std::make_shared<AMRRTstar>(si, attraction.source_for(world));
    if (config.path.range > 0.0) planner->setRange(config.path.range);
    planner->setGoalBias(config.path.goal_bias);
    planner->setRewireFactor(config.path.rewire_factor);
    planner->setPotentialParams(potential_params(config.path));
    planner->setProblemDefinition(pdef);
    planner->setup();  // creates the last of the run's generators (the sampler's)
  }
  // The iteration budget once a path into the goal region exists; until then the time limit.
  const AMRRTstar* tree = planner.get();
  const std::uint64_t budget = config.path.iterations;
  const ob::PlannerTerminationCondition ptc([tree, budget, &stop] {
    return stop.should_stop() ||
           (tree->iterations() >= budget && std::isfinite(tree->best_cost()));
  });
  const ob::PlannerStatus status = planner->solve(ptc);

  plan.planner_iterations = planner->iterations();
  plan.attraction_seconds = planner->setup_time();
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
  std::vector<Vec2> polyline;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return polyline;
  const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  for (const ob::State* state : path->getStates()) {
    const Vec2 p = to_pose(space, state).position();
    if (polyline.empty() || (p - polyline.back()).norm() > 1e-9) polyline.push_back(p);
  }
  return polyline;
}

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

MotionPlan MotionPlanner::plan(const Scene& scene) {
  MotionRequest request;
  request.start = scene.start;
  request.goal = scene.goal;
  request.goal_tolerance = scene.goal_tolerance;
  request.goal_heading_constrained = scene.goal_heading_constrained;
  request.dynamic_obstacles = scene.dynamic_obstacles;
  return plan(std::make_shared<const CollisionWorld>(scene), request);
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

namespace {

// The followed curve as points with their own curvature.
struct SampledCurve {
  std::vector<Vec2> points;
  std::vector<double> curvature;  // empty for a raw polyline
};

// Every `spacing` metres of arc, and closer in tight turns, so that the polyline turns by at most
// kMaxSampleTurn per vertex: its segments' directions then stay within half of that of the curve's
// tangent (a disk robot's spline may turn on a 0.1 m radius, 0.2 rad per 2 cm).
SampledCurve sample_spline(const BSpline2d& spline, double spacing) {
  SampledCurve out;
  const std::vector<double> u = spline.arc_length_parameters(spacing);
  for (size_t i = 0; i < u.size(); ++i) {
    const double kappa = spline.curvature(u[i]);
    if (i > 0) {
      const double turn = std::max(std::abs(kappa), std::abs(out.curvature.back())) *
                          (spline.position(u[i]) - out.points.back()).norm();
      const int pieces = static_cast<int>(std::ceil(turn / kMaxSampleTurn - 1e-9));
      for (int k = 1; k < pieces; ++k) {
        const double v = u[i - 1] + (u[i] - u[i - 1]) * k / pieces;
        out.points.push_back(spline.position(v));
        out.curvature.push_back(spline.curvature(v));
      }
    }
    out.points.push_back(spline.position(u[i]));
    out.curvature.push_back(kappa);
  }
  return out;
}

SampledCurve sample_arcs(const ArcPath& path, double spacing) {
  SampledCurve out;
  for (const ArcSegment& piece : path) {
    if (piece.length <= 0.0) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil(piece.length / spacing)));
    if (out.points.empty()) {
      out.points.push_back(piece.start.position());
      out.curvature.push_back(piece.curvature);
    }
    for (int i = 1; i <= steps; ++i) {
      out.points.push_back(piece.pose_at(piece.length * i / steps).position());
      out.curvature.push_back(piece.curvature);
    }
  }
  return out;
}

double max_abs(const std::vector<double>& values) {
  double m = 0.0;
  for (const double v : values) m = std::max(m, std::abs(v));
  return m;
}

// The dynamic bicycle that drives a car of this wheelbase in the tracking check: the preset of
// its size class with the car's steering limit.
DynamicBicycleParams tracking_model(const KinematicBicycleParams& car) {
  DynamicBicycleParams p =
      car.wheelbase >= 1.0 ? DynamicBicycleParams::passenger_car() : DynamicBicycleParams::scale_car();
  p.max_steering = car.max_steering;
  return p;
}

// The curvature a car's path is planned within: its kinematic limit tan(delta_max) / L, and no
// more than the dynamic bicycle reaches in a steady turn at kPlanningSteeringShare x delta_max at
// the speed of its tightest turn under the yaw-rate limit (linear tyres reach less than tan; the
// rest of the steering range is left to the tracking controller's feedback).
double planning_curvature_limit(const KinematicBicycleParams& car, const SpeedLimits& limits) {
  const double kinematic = car.max_curvature();
  const double turn_speed = std::min(limits.v_max, limits.omega_max / kinematic);
  const DynamicBicycleParams model = tracking_model(car);
  return std::min(kinematic, dynamic_steady_state_curvature(model, turn_speed,
                                                            kPlanningSteeringShare * model.max_steering));
}

// Largest distance between `curve` and the rear axle of the dynamic bicycle driving it at the
// trajectory's speed v(s), or none when the drive is infeasible (a steady turn beyond the
// steering limit at that speed).
std::optional<double> tracking_error(const SampledCurve& curve, const KinematicBicycleParams& car,
                                     const std::vector<TrajectoryPoint>& trajectory) {
  if (curve.points.size() < 2 || trajectory.size() < 2) return 0.0;
  VehiclePlanningOptions options;
  options.model = VehicleModelKind::Dynamic;
  options.dynamic = tracking_model(car);
  options.max_tracking_error = std::numeric_limits<double>::infinity();
  // The controller's gain per metre of lateral error scales with the car (tuned for the 1:10 car).
  options.lateral_gain *= DynamicBicycleParams::scale_car().wheelbase() / options.dynamic.wheelbase();
  // The reference: one piece of the curve's own curvature per stretch of about kTrackingPiece metres.
  const ArcPath reference = arc_path_through(curve.points, curve.curvature, kTrackingPiece);
  // v(s) from the trajectory (its s is arc length along the same curve).
  const auto speed_at = [&trajectory](double s) {
    const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), s,
                                     [](const TrajectoryPoint& p, double value) { return p.s < value; });
    return it == trajectory.end() ? trajectory.back().v : it->v;
  };
  const double min_speed =
      kTrackingMinSpeedShare *
      std::max_element(trajectory.begin(), trajectory.end(),
                       [](const TrajectoryPoint& a, const TrajectoryPoint& b) { return a.v < b.v; })
          ->v;
  if (!(min_speed > 0.0)) return 0.0;  // it never moves
  // Steps of kTrackingTyreSteps tyre time constants at each step's own speed (RK4 is stable below 2.8).
  options.tyre_step_share = kTrackingTyreSteps;
  const DynamicState start =
      dynamic_state_at_rear_axle(options.dynamic, speed_at(0.0) > min_speed ? speed_at(0.0) : min_speed,
                                 reference.front().start, 0.0, 0.0);
  const TrackedDrive drive = track_arc_path(options, reference, start, speed_at, min_speed);
  if (drive.steering_exceeded) return std::nullopt;
  return drive.max_tracking_error;
}

}  // namespace

void MotionPlanner::prepare(const std::shared_ptr<const CollisionWorld>& world) {
  if (!world) throw std::invalid_argument("MotionPlanner::prepare: world must not be null");
  const std::optional<KinematicBicycleParams> vehicle = vehicle_for(world->robot());
  const std::optional<double> curvature_limit =
      vehicle ? std::optional<double>(planning_curvature_limit(*vehicle, impl_->config.speed.st_rrt.limits))
              : std::nullopt;
  if (impl_->config.optimize) impl_->optimizer_for(world, curvature_limit);
  if (vehicle && !world->robot().is_disk())
    impl_->disk_proxy(world, kProxyShrink * 0.5 * world->robot().width);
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
  if (!(std::abs(request.start_curvature) <= limits::kMaxDistance))
    throw std::invalid_argument("MotionPlanner::plan: request.start_curvature must be finite, |kappa| <= 1e5 1/m");
  if (!(request.stage_reserve >= 0.0 && request.stage_reserve < 1.0))
    throw std::invalid_argument("MotionPlanner::plan: request.stage_reserve must be in [0, 1)");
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
                                         path_stop, plan);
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
      const Vec2 goal_position =
          request.goal_tolerance > 0.0 ? plan.raw_path.back() : request.goal.position();
      GuidedDubinsResult guided = plan_guided_dubins_path(
          *world, plan.raw_path, request.start, goal_position,
          request.goal_heading_constrained ? std::optional<double>(request.goal.heading) : std::nullopt,
          options);
      // A free goal heading near the guide's end may leave no room (a bay entered at an angle):
      // the goal pose itself, which was checked free, is the fallback.
      if (!guided.found && !guided.timed_out && !request.goal_heading_constrained)
        guided = plan_guided_dubins_path(*world, plan.raw_path, request.start, request.goal.position(),
                                         request.goal.heading, options);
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
    const bool optimize_in_time =
        !request.deadline || *request.deadline - call_stop.now() >= reserve / 2;
    if (impl_->config.optimize && !optimize_in_time) {
      fallback_reason = "the B-spline stage was cut by the deadline";
      plan.deadline_cut = plan.cut.optimization = true;
    }
    if (impl_->config.optimize && optimize_in_time) {
      // A disk robot at rest may turn on the spot; a moving one leaves along its heading (no kink).
      const std::optional<double> start_heading = vehicle || request.start_speed > 0.0
                                                      ? std::optional<double>(request.start.heading)
                                                      : std::nullopt;
      const std::optional<double> goal_heading = vehicle && request.goal_heading_constrained
                                                     ? std::optional<double>(request.goal.heading)
                                                     : std::nullopt;
      BSplineOptimizationResult smoothed;
      try {
        smoothed = impl_->optimizer_for(world, plan.curvature_limit)
                       .optimize(plan.raw_path, start_heading, goal_heading, call_stop,
                                 request.start_speed > 0.0 && start_heading
                                     ? std::optional<double>(request.start_curvature)
                                     : std::nullopt);
      } catch (const std::invalid_argument& e) {  // an input the optimizer cannot take: keep the path
        fallback_reason = e.what();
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
      if (smoothed.time_limit_reached && call_stop.expired()) {
        plan.deadline_cut = plan.cut.optimization = true;
        if (plan.path_source != PathSource::Spline) fallback_reason = "the deadline cut the B-spline stage";
      }
    }
    // A polyline's corners would break the yaw-rate limit at any speed: rounded by free arcs.
    if (plan.path_source == PathSource::RawPolyline && curve.points.size() >= 3) {
      RoundedPolyline rounded = round_corners(*world, curve.points, spacing);
      curve.points = std::move(rounded.points);
      curve.curvature = std::move(rounded.curvature);
      plan.path_source = PathSource::RoundedPolyline;
      if (rounded.sharp_corners > 0)
        fallback_reason += "; " + std::to_string(rounded.sharp_corners) + " corner(s) with no free arc (crawled through)";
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

void MotionPlanner::plan_speed(const std::vector<Vec2>& path, const Footprint& robot,
                               const SpeedPlanStart& start,
                               const std::vector<DynamicObstacle>& dynamic_obstacles,
                               MotionPlan& plan, const StopCondition& stop) const {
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
  const auto stopper = [&stop]() -> std::string { return stop.cancelled() ? "the cancel flag" : "the deadline"; };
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
      space.emplace(line, robot, std::vector<StaticObstacle>{}, dynamic_obstacles, space_config);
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
      if (!space) space.emplace(line, robot, std::vector<StaticObstacle>{}, dynamic_obstacles, space_config);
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
