#pragma once
// MotionPlanner's private parts, shared by the files that implement its stages:
// motion_planner.cpp (the call and its checks), path_stage.cpp (stage 1), speed_stage.cpp
// (stage 3), followed_curve.cpp (the curve a stage hands to the next, the tracking check).
#include <chrono>
#include <ctime>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "amrrt/path_planning/guided_dubins_path.hpp"
#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/speed_planning/reference_line.hpp"

namespace amrrt {

namespace detail {
class AttractionCache;  // attraction_cache.hpp (includes OMPL: only path_stage.cpp needs it)
}

// OMPL's goal threshold for a goal tolerance of 0 (its test is distance < threshold).
inline constexpr double kExactGoalThreshold = 1e-9;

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

// The reference line of stage 3 for a path without curvature: the samples' own circles when it is
// sampled at most `spacing` apart, ReferenceLine's box filter for a coarser polyline.
ReferenceLine speed_reference_line(const std::vector<Vec2>& path, double spacing);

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
  // AM-RRT*'s Voronoi graph, per world; made by the first plan_polyline.
  mutable std::shared_ptr<detail::AttractionCache> attraction;

  // The optimizer of `world`, cached; a new one's distance field is built under `stop` (with what
  // updates need when `updatable`). @throws ObstacleDistanceField::Stopped when `stop` cut the build
  // (the cache is then unchanged).
  const BSplineOptimizer& optimizer_for(const std::shared_ptr<const CollisionWorld>& world,
                                        std::optional<double> curvature_limit, const StopCondition& stop = {},
                                        bool updatable = false) {
    if (world != cached_world && optimizer && curvature_limit == cached_curvature_limit &&
        world->shares_parts(*cached_world)) {
      optimizer->set_world(world);  // the distance field updated where the obstacles differ
      cached_world = world;
    } else if (world != cached_world || !optimizer || curvature_limit != cached_curvature_limit) {
      BSplineOptimizerOptions options = smoothing;
      if (!options.max_curvature) options.max_curvature = curvature_limit;
      optimizer = std::make_unique<BSplineOptimizer>(world, options, stop, updatable);
      cached_world = world;
      cached_curvature_limit = curvature_limit;
    }
    return *optimizer;
  }

  std::shared_ptr<const CollisionWorld> disk_proxy(const std::shared_ptr<const CollisionWorld>& world,
                                                   double radius) {
    if (proxy_world && world != proxy_of && radius == proxy_radius && world->shares_parts(*proxy_of)) {
      // Updated from the previous proxy where the obstacles differ (CollisionWorld::with_obstacles).
      proxy_world = std::make_shared<const CollisionWorld>(proxy_world->with_obstacles(world->obstacles()));
      proxy_of = world;
    } else if (world != proxy_of || radius != proxy_radius || !proxy_world) {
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
  // `warm_start` (positions) is linked into the tree first where still valid. The attraction graph is
  // `attraction_world`'s (null: `world`'s). give_up_after > 0: no path into the goal region after
  // that many iterations ends the search (0: only `stop` ends a search without one).
  std::vector<Vec2> plan_polyline(const std::shared_ptr<const CollisionWorld>& world, const Pose2& start,
                                  const Pose2& goal, double goal_tolerance,
                                  const std::vector<Vec2>& warm_start, const StopCondition& stop,
                                  MotionPlan& plan,
                                  const std::shared_ptr<const CollisionWorld>& attraction_world = {},
                                  std::uint64_t give_up_after = 0) const;

  // A car's guide planned again around the gaps it threads that the car cannot pass. While `guided`
  // (the car's path along plan.guide_path by `along`) failed at a bottleneck and `stop` allows, a disk
  // filling the free room there (its point clearance in `world`) is added to the proxy world
  // `proxy_world`, the guide is planned again in it for `request` and followed by `along`; at most
  // kGapRetries disks. A retry gives up after kGapRetryIterations x the first guide's iterations
  // without a path (a blocked gap may have been the only way). plan.raw_path, guide_path and
  // blocked_gaps follow. Returns the last result.
  GuidedDubinsResult guide_around_gaps(
      const std::shared_ptr<const CollisionWorld>& world,
      const std::shared_ptr<const CollisionWorld>& proxy_world, const MotionRequest& request,
      const StopCondition& stop, const std::function<GuidedDubinsResult(const std::vector<Vec2>&)>& along,
      GuidedDubinsResult guided, MotionPlan& plan) const;
};

}  // namespace amrrt
