// MotionPlanner: the pipeline's trajectory properties, determinism, concurrent instances
// (run this executable under ThreadSanitizer too), failures, dynamic obstacles.
#include "amrrt/pipeline/motion_planner.hpp"

// The public header must not drag OMPL, FCL or NLopt into its users.
#if defined(OMPL_BASE_STATE_) || defined(OMPL_UTIL_RANDOM_NUMBERS_) || defined(OMPL_BASE_PLANNER_)
#error "motion_planner.hpp includes OMPL"
#endif
#if defined(FCL_CONFIG_H_) || defined(FCL_FCL_H_)
#error "motion_planner.hpp includes FCL"
#endif
#if defined(NLOPT_H) || defined(NLOPT_HPP)
#error "motion_planner.hpp includes NLopt"
#endif

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "amrrt/scene/scene_io.hpp"
#include "drivability_oracle.hpp"

namespace amrrt {
namespace {

Scene normal_scene() { return load_scene(std::string(AMRRT_SCENES_DIR) + "/normal.yaml"); }

// Fewer iterations than the default keep the test fast under the sanitizers; the properties
// checked do not depend on the budget.
MotionPlannerConfig small_config(std::uint32_t seed = 1) {
  MotionPlannerConfig c;
  c.path.iterations = 800;
  c.path.time_limit = 30.0;  // the iteration count decides, even on a slow sanitizer build
  c.path.seed = seed;
  return c;
}

TEST(MotionPlanner, NormalSceneGivesATimedCollisionFreeTrajectoryFromStartToGoal) {
  const Scene scene = normal_scene();
  const CollisionWorld world(scene);
  MotionPlanner planner(small_config());
  const MotionPlan plan = planner.plan(scene);
  ASSERT_EQ(plan.status, MotionPlanStatus::Ok) << to_string(plan.status);
  ASSERT_GE(plan.trajectory.size(), 10u);
  const SpeedLimits& limits = planner.config().speed.st_rrt.limits;
  const double dt = planner.config().speed.sample_step;

  const TrajectoryPoint& first = plan.trajectory.front();
  EXPECT_NEAR(first.t, 0.0, 1e-12);
  EXPECT_NEAR(first.x, scene.start.x, 1e-6);
  EXPECT_NEAR(first.y, scene.start.y, 1e-6);
  EXPECT_NEAR(first.v, 0.0, 1e-9);
  const TrajectoryPoint& last = plan.trajectory.back();
  EXPECT_LE(std::hypot(last.x - scene.goal.x, last.y - scene.goal.y), scene.goal_tolerance + 1e-6);
  EXPECT_NEAR(last.v, 0.0, 1e-6) << "the trajectory stops at the goal";

  double travelled = 0.0, integrated = 0.0;
  for (size_t i = 0; i < plan.trajectory.size(); ++i) {
    const TrajectoryPoint& p = plan.trajectory[i];
    EXPECT_TRUE(world.is_valid(Pose2{p.x, p.y, p.heading})) << "t = " << p.t;
    EXPECT_GE(p.v, 0.0);
    EXPECT_LE(p.v, limits.v_max + 1e-9);
    EXPECT_GE(p.a, limits.a_min - 1e-9);
    EXPECT_LE(p.a, limits.a_max + 1e-9);
    EXPECT_LE(p.v * std::abs(p.curvature), limits.omega_max + 1e-6) << "t = " << p.t;
    if (i == 0) continue;
    const TrajectoryPoint& q = plan.trajectory[i - 1];
    EXPECT_GT(p.t, q.t);
    EXPECT_LE(p.t - q.t, dt + 1e-9);
    travelled += std::hypot(p.x - q.x, p.y - q.y);
    integrated += 0.5 * (p.v + q.v) * (p.t - q.t);
    // Heading is the direction of travel wherever the robot moves a few centimetres.
    if (std::hypot(p.x - q.x, p.y - q.y) > 0.05) {
      EXPECT_LT(std::abs(wrap_angle(std::atan2(p.y - q.y, p.x - q.x) - p.heading)), 0.3) << "t = " << p.t;
    }
  }
  // Distance along the samples (chords) against the integral of v (trapezoid, a piecewise
  // constant): both approximate the path length with errors of a few centimetres.
  EXPECT_NEAR(travelled, integrated, 0.05 * plan.optimized_path_length);
  EXPECT_NEAR(integrated, plan.optimized_path_length, 0.05 * plan.optimized_path_length);

  // Intermediate results are consistent with each other.
  EXPECT_FALSE(plan.tree_edges.empty());
  EXPECT_GT(plan.tree_nodes, 1u);
  EXPECT_LE(plan.planner_iterations, 801u);
  ASSERT_GE(plan.raw_path.size(), 2u);
  EXPECT_NEAR((plan.raw_path.front() - scene.start.position()).norm(), 0.0, 1e-9);
  EXPECT_LE((plan.raw_path.back() - scene.goal.position()).norm(), scene.goal_tolerance + 1e-9);
  for (size_t i = 1; i < plan.optimized_path.size(); ++i)
    ASSERT_TRUE(
        world.is_motion_valid(Pose2{plan.optimized_path[i - 1].x(), plan.optimized_path[i - 1].y(), 0.0},
                              Pose2{plan.optimized_path[i].x(), plan.optimized_path[i].y(), 0.0}))
        << "optimized path segment " << i;
  EXPECT_NE(plan.smoothing_outcome, SmoothingOutcome::ReturnedInput);
  // The optimizer trades length for clearance (lambda), but not much of it.
  EXPECT_LT(plan.optimized_path_length, 1.1 * plan.raw_path_length);
  // Nothing moves: every horizon is the time-optimal motion, no s-t RRT runs.
  EXPECT_TRUE(plan.st_tree.nodes.empty());
  for (const StageTime& s : {plan.path_planning_time, plan.optimization_time, plan.speed_planning_time}) {
    EXPECT_GE(s.wall_ms, 0.0);
    EXPECT_GE(s.cpu_ms, 0.0);
    EXPECT_LE(s.wall_ms, plan.total_time.wall_ms + 1e-9);
  }
}

bool same_trajectory(const MotionPlan& a, const MotionPlan& b) {
  if (a.trajectory.size() != b.trajectory.size() || a.raw_path != b.raw_path) return false;
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const TrajectoryPoint &p = a.trajectory[i], &q = b.trajectory[i];
    if (p.t != q.t || p.x != q.x || p.y != q.y || p.v != q.v || p.a != q.a) return false;
  }
  return true;
}

TEST(MotionPlanner, SameSeedGivesTheSameTrajectoryAndAnotherSeedAnotherTree) {
  const Scene scene = normal_scene();
  MotionPlanner a(small_config(3)), b(small_config(3)), c(small_config(4));
  const MotionPlan pa = a.plan(scene), pb = b.plan(scene), pc = c.plan(scene);
  ASSERT_EQ(pa.status, MotionPlanStatus::Ok);
  EXPECT_TRUE(same_trajectory(pa, pb));
  EXPECT_TRUE(same_trajectory(pa, a.plan(scene))) << "replanning with one instance repeats itself";
  EXPECT_NE(pa.raw_path, pc.raw_path);
}

TEST(MotionPlanner, ConcurrentInstancesGiveTheSequentialResults) {
  const Scene scene = normal_scene();
  constexpr int kThreads = 4;
  std::vector<MotionPlan> sequential, concurrent(kThreads);
  for (int i = 0; i < kThreads; ++i) sequential.push_back(MotionPlanner(small_config(10 + i)).plan(scene));
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i)
    threads.emplace_back([&, i] {
      MotionPlanner planner(small_config(10 + i));
      concurrent[i] = planner.plan(scene);
    });
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) {
    ASSERT_EQ(concurrent[i].status, MotionPlanStatus::Ok) << "thread " << i;
    EXPECT_TRUE(same_trajectory(sequential[i], concurrent[i])) << "thread " << i;
  }
}

TEST(MotionPlanner, ReportsAStartOrGoalInCollision) {
  Scene scene = normal_scene();
  MotionPlanner planner(small_config());
  Scene bad_start = scene;
  bad_start.start = Pose2{3.247, 2.753, 0.0};  // the hub's centre
  EXPECT_EQ(planner.plan(bad_start).status, MotionPlanStatus::InvalidStart);
  Scene bad_goal = scene;
  bad_goal.goal = Pose2{3.247, 2.753, 0.0};
  const MotionPlan plan = planner.plan(bad_goal);
  EXPECT_EQ(plan.status, MotionPlanStatus::InvalidGoal);
  EXPECT_TRUE(plan.trajectory.empty());
}

// A start already in the goal region is an answer, not OMPL's "transformation is not up to date".
TEST(MotionPlanner, AStartInTheGoalRegionIsAnAnswer) {
  for (const double tolerance : {0.0, 0.05}) {
    Scene scene = normal_scene();
    scene.goal = scene.start;
    scene.goal_tolerance = tolerance;
    const MotionPlan plan = MotionPlanner(small_config()).plan(scene);
    EXPECT_EQ(plan.status, MotionPlanStatus::Ok) << plan.message;
    ASSERT_EQ(plan.trajectory.size(), 1u);
    EXPECT_EQ(plan.trajectory[0].x, scene.start.x);
    EXPECT_EQ(plan.trajectory[0].v, 0.0);
  }
  Scene car = load_scene(std::string(AMRRT_SCENES_DIR) + "/car_two_lane.yaml");
  car.goal = car.start;
  car.goal.heading = car.start.heading + 0.1;
  car.goal_heading_constrained = true;
  const MotionPlan turn = MotionPlanner(load_motion_planner_config(car.source)).plan(car);
  EXPECT_EQ(turn.status, MotionPlanStatus::NoPath);
  EXPECT_FALSE(turn.message.empty());
  EXPECT_TRUE(turn.trajectory.empty());
}

TEST(MotionPlanner, KeepsTheDangerDistanceFromACrossingObstacle) {
  Scene scene;
  scene.name = "crossing";
  scene.bounds = Bounds2{Vec2(0, 0), Vec2(12, 6)};
  scene.robot = Footprint::disk(0.2);
  scene.start = Pose2{1.0, 3.0, 0.0};
  scene.goal = Pose2{11.0, 3.0, 0.0};
  scene.goal_tolerance = 0.1;
  DynamicObstacle crossing;
  crossing.name = "crossing";
  crossing.footprint = Footprint::disk(0.3);
  crossing.trajectory.start = Pose2{5.0, 0.0, M_PI / 2};  // crosses y = 3 at t = 3 s
  crossing.trajectory.velocity = Vec2(0.0, 1.0);
  scene.dynamic_obstacles.push_back(crossing);
  MotionPlannerConfig config = small_config();
  MotionPlanner planner(config);
  const MotionPlan plan = planner.plan(scene);
  ASSERT_EQ(plan.status, MotionPlanStatus::Ok);
  EXPECT_FALSE(plan.st_tree.nodes.empty());  // the crossing reaches the first horizon: the s-t RRT plans it
  const double danger = config.speed.danger_distance;
  double closest = 1e9;
  for (const TrajectoryPoint& p : plan.trajectory) {
    const Vec2 o = crossing.trajectory.pose_at(p.t).position();
    closest = std::min(closest, std::hypot(p.x - o.x(), p.y - o.y()) - 0.2 - 0.3);
  }
  EXPECT_GE(closest, danger - 1e-6);
  // Without the obstacle the robot would be at x = 5 near t = 2.6 s (2.5 m/s after
  // accelerating): it must have waited or slowed, so it arrives later than without it.
  Scene free_scene = scene;
  free_scene.dynamic_obstacles.clear();
  const MotionPlan free_plan = planner.plan(free_scene);
  ASSERT_EQ(free_plan.status, MotionPlanStatus::Ok);
  EXPECT_GT(plan.trajectory.back().t, free_plan.trajectory.back().t - 1e-9);
}

TEST(MotionPlanner, PlanSpeedAloneReplansFromAMovingState) {
  MotionPlanner planner(small_config());
  const std::vector<Vec2> road{Vec2(0, 0), Vec2(20, 0)};
  MotionPlan plan;
  planner.plan_speed(road, Footprint::disk(0.2), SpeedPlanStart{5.0, 2.0, 1.5, 0.0}, {}, plan);
  ASSERT_EQ(plan.status, MotionPlanStatus::Ok);
  EXPECT_NEAR(plan.trajectory.front().t, 5.0, 1e-12);
  EXPECT_NEAR(plan.trajectory.front().x, 2.0, 1e-9);
  EXPECT_NEAR(plan.trajectory.front().v, 1.5, 1e-9);
  EXPECT_NEAR(plan.trajectory.back().x, 20.0, 0.05);
  EXPECT_NEAR(plan.trajectory.back().v, 0.0, 1e-6);
  EXPECT_THROW(planner.plan_speed(road, Footprint::disk(0.2), SpeedPlanStart{0.0, 25.0, 0.0, 0.0}, {}, plan),
               std::invalid_argument);
  EXPECT_THROW(planner.plan_speed(road, Footprint::disk(0.2), SpeedPlanStart{0.0, 1.0, 9.0, 0.0}, {}, plan),
               std::invalid_argument);
}

// Warm start: the previous plan's guide is still free, so stage 1 has a path before its first
// sample; with an obstacle put on it, the still-valid part is kept and the result avoids the obstacle
// (judged by the independent oracle on the changed scene).
TEST(MotionPlanner, WarmStartFromThePreviousGuideSolvesAtOnceAndDropsWhatIsBlocked) {
  Scene scene = normal_scene();
  MotionPlannerConfig config = small_config();
  config.path.iterations = 1;        // stop as soon as a path exists
  config.speed.sample_step = 0.005;  // the oracle's v between samples (see test_pipeline_drivable)
  const oracle::Limits limits = oracle::limits_of(config);
  MotionPlanner planner(config);
  const MotionPlan cold = planner.plan(scene);
  ASSERT_EQ(cold.status, MotionPlanStatus::Ok) << cold.message;
  ASSERT_GE(cold.guide_path.size(), 2u);
  EXPECT_EQ(cold.warm_start_states, 0u);

  MotionRequest request = motion_request(scene);
  request.warm_start_path = cold.guide_path;
  const MotionPlan warm = planner.plan(std::make_shared<const CollisionWorld>(scene), request);
  ASSERT_EQ(warm.status, MotionPlanStatus::Ok) << warm.message;
  EXPECT_GE(warm.warm_start_states, cold.guide_path.size() - 2);  // the start itself is not linked again
  EXPECT_LE(warm.planner_iterations, 1u);
  EXPECT_LT(warm.planner_iterations, cold.planner_iterations);
  const oracle::DrivabilityReport report =
      oracle::check_motion(scene, warm.optimized_path, warm.trajectory, limits);
  EXPECT_TRUE(report.ok()) << report.summary();

  // A disk on the middle of the old guide: the plan goes around it.
  const Vec2 middle = cold.guide_path[cold.guide_path.size() / 2];
  scene.obstacles.push_back({Circle{middle, 0.3}, "new"});
  const MotionPlan around = planner.plan(std::make_shared<const CollisionWorld>(scene), request);
  ASSERT_EQ(around.status, MotionPlanStatus::Ok) << around.message;
  EXPECT_LT(around.warm_start_states, cold.guide_path.size());
  const oracle::DrivabilityReport blocked =
      oracle::check_motion(scene, around.optimized_path, around.trajectory, limits);
  EXPECT_TRUE(blocked.ok()) << blocked.summary();

  // Each position is range-checked, the field named.
  request.warm_start_path = {{1.0, 1.0}, {std::nan(""), 2.0}};
  try {
    planner.plan(std::make_shared<const CollisionWorld>(scene), request);
    ADD_FAILURE() << "a NaN warm-start position was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("request.warm_start_path[1].x"), std::string::npos) << e.what();
  }
}

TEST(MotionPlanner, AHostileStartCurvatureIsRejectedWithTheFieldNamed) {
  const Scene scene = normal_scene();
  MotionPlanner planner(small_config());
  for (const double kappa : {std::nan(""), std::numeric_limits<double>::infinity(), -1e6}) {
    MotionRequest request = motion_request(scene);
    request.start_speed = 0.5;
    request.start_curvature = kappa;
    try {
      planner.plan(std::make_shared<const CollisionWorld>(scene), request);
      ADD_FAILURE() << "start_curvature " << kappa << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("request.start_curvature"), std::string::npos) << e.what();
    }
  }
}

TEST(MotionPlanner, RejectsAnInvalidConfig) {
  MotionPlannerConfig c;
  c.path.iterations = 0;
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
  c = {};
  c.path.potential.attraction_probability = 1.0;
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
  c = {};
  c.speed.st_rrt.limits.a_min = 0.5;
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
  c = {};
  c.vehicle = KinematicBicycleParams{2.7, 2.0};
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
}

// Deadlines and cancellation on an injected clock: every reading advances it by 1 us, so where a
// stage is cut depends on how often the stages read it, not on the machine's speed (no wall-clock
// assertion; the same under the sanitizers).
class StageCutTest : public ::testing::Test {
 protected:
  using Clock = std::chrono::steady_clock;
  void SetUp() override {
    config = load_motion_planner_config(scene.source);
    config.path.iterations = 300;  // fast under the sanitizers
    config.path.time_limit = 86400.0;
    config.speed.segments = 2;
    request.start = scene.start;
    request.goal = scene.goal;
    request.goal_tolerance = scene.goal_tolerance;
    request.dynamic_obstacles = scene.dynamic_obstacles;
    request.clock = [this] {
      if (++readings == cancel_at) {
        std::thread canceller([this] { cancel = true; });  // set from another thread
        canceller.join();
      }
      return Clock::time_point{} + std::chrono::microseconds(readings);
    };
    request.deadline = Clock::time_point{} + std::chrono::hours(1);
  }
  // The plan with the deadline (or the cancel) at `share` of the readings an uncut plan takes.
  MotionPlan plan_at(MotionPlanner& planner, std::int64_t total, double share, bool by_cancel) {
    readings = 0;
    cancel = false;
    const auto at = static_cast<std::int64_t>(share * static_cast<double>(total));
    cancel_at = by_cancel ? at : -1;
    request.cancel = by_cancel ? &cancel : nullptr;
    request.deadline = Clock::time_point{} + std::chrono::microseconds(by_cancel ? 2 * total : at);
    return planner.plan(world, request);
  }
  // The fewest readings within which stage 1 is not cut when the whole deadline is its (stage_reserve
  // 0; bisection between a cut and an uncut plan): stage 2 starts about there.
  std::int64_t path_stage_readings(MotionPlanner& planner, std::int64_t total) {
    request.stage_reserve = 0.0;
    std::int64_t cut = 1, uncut = total;
    while (uncut - cut > 1) {
      const std::int64_t mid = (cut + uncut) / 2;
      (plan_at(planner, total, static_cast<double>(mid) / static_cast<double>(total), false).cut.path
           ? cut
           : uncut) = mid;
    }
    request.stage_reserve = MotionRequest{}.stage_reserve;
    return uncut;
  }
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/corridor_lead_car.yaml");
  const std::shared_ptr<const CollisionWorld> world = std::make_shared<const CollisionWorld>(scene);
  MotionPlannerConfig config;
  MotionRequest request;
  std::int64_t readings = 0, cancel_at = -1;
  std::atomic<bool> cancel{false};
  const std::vector<double> shares{0.05, 0.3, 0.6, 0.7, 0.8, 0.9, 0.95};
};

TEST_F(StageCutTest, ADeadlineCutsEachStageAndTheResultStaysDrivableOrSaysWhyNot) {
  MotionPlanner planner(config);
  const MotionPlan full = planner.plan(world, request);
  ASSERT_EQ(full.status, MotionPlanStatus::Ok) << full.message;
  EXPECT_FALSE(full.deadline_cut);
  const std::int64_t total = readings;
  const oracle::Limits limits = oracle::limits_of(config);
  bool path_cut = false, optimization_cut = false, speed_cut = false;
  // The sweep, and deadlines just after stage 1 with all of it left to the path stage (stage 2 is cut).
  std::vector<std::pair<double, double>> deadlines;  // (share, stage_reserve)
  for (const double share : shares) deadlines.emplace_back(share, MotionRequest{}.stage_reserve);
  const std::int64_t path_readings = path_stage_readings(planner, total);
  for (const std::int64_t extra : {1, 3})
    deadlines.emplace_back(static_cast<double>(path_readings + extra) / static_cast<double>(total), 0.0);
  for (const auto& [share, reserve] : deadlines) {
    request.stage_reserve = reserve;
    const MotionPlan plan = plan_at(planner, total, share, false);
    SCOPED_TRACE("deadline at " + std::to_string(share) + " of the readings: " + to_string(plan.status) +
                 ": " + plan.message);
    EXPECT_EQ(plan.deadline_cut, plan.cut.path || plan.cut.optimization || plan.cut.speed);
    path_cut |= plan.cut.path;
    optimization_cut |= plan.cut.optimization;
    speed_cut |= plan.cut.speed;
    if (plan.status == MotionPlanStatus::NoPath) {
      EXPECT_TRUE(plan.cut.path);
      EXPECT_TRUE(plan.trajectory.empty());
      continue;
    }
    ASSERT_TRUE(plan.status == MotionPlanStatus::Ok || plan.status == MotionPlanStatus::NoSafeSpeed);
    // A cut optimizer's curve (stopped mid-solve, then verified) or the stage-1 path: within the limit.
    // Drivable: the independent oracle on the followed curve, the moving obstacles too unless the
    // status says the trajectory is the unsafe braking profile; a cut chain need not reach the goal.
    oracle::CheckOptions options;
    options.dynamic_obstacles = plan.status == MotionPlanStatus::Ok;
    options.end = false;
    const oracle::DrivabilityReport report =
        oracle::check_motion(scene, plan.optimized_path, plan.trajectory, limits, options);
    EXPECT_TRUE(report.ok()) << report.summary();
    EXPECT_LE(plan.max_curvature, *plan.curvature_limit * (1.0 + 1e-6));
  }
  EXPECT_TRUE(path_cut);
  EXPECT_TRUE(optimization_cut);
  EXPECT_TRUE(speed_cut);
}

TEST_F(StageCutTest, CancelFromAnotherThreadStopsTheOptimizerAndTheSpeedStage) {
  MotionPlanner planner(config);
  const MotionPlan full = planner.plan(world, request);
  ASSERT_EQ(full.status, MotionPlanStatus::Ok) << full.message;
  const std::int64_t total = readings;
  bool in_optimization = false, in_speed = false;
  std::vector<double> cancels = shares;
  const std::int64_t path_readings = path_stage_readings(planner, total);
  for (const std::int64_t extra : {1, 2, 3})
    cancels.push_back(static_cast<double>(path_readings + extra) / static_cast<double>(total));
  for (const double share : cancels) {
    const MotionPlan plan = plan_at(planner, total, share, true);
    SCOPED_TRACE("cancelled at " + std::to_string(share) + " of the readings: " + plan.message);
    ASSERT_EQ(plan.status, MotionPlanStatus::Cancelled);
    EXPECT_TRUE(plan.trajectory.empty());
    // Stopped inside the stage: the optimizer before its own end, the speed stage before the
    // uncut plan's horizons or s-t RRT tree were complete.
    if (plan.message == "cancelled after path optimization" &&
        plan.smoothing_outcome == SmoothingOutcome::TimeLimitReached)
      in_optimization = true;
    if (plan.message == "cancelled in speed planning" &&
        (plan.speed_segments < full.speed_segments || plan.st_tree.nodes.size() < full.st_tree.nodes.size()))
      in_speed = true;
  }
  EXPECT_TRUE(in_optimization);
  EXPECT_TRUE(in_speed);
}

}  // namespace
}  // namespace amrrt
