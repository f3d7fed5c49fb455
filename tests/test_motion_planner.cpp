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

#include <cmath>
#include <thread>
#include <vector>

#include "amrrt/scene/scene_io.hpp"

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

TEST(MotionPlanner, RejectsAnInvalidConfig) {
  MotionPlannerConfig c;
  c.path.iterations = 0;
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
  c = {};
  c.path.attraction_probability = 1.0;
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
  c = {};
  c.speed.st_rrt.limits.a_min = 0.5;
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
  c = {};
  c.vehicle = KinematicBicycleParams{2.7, 2.0};
  EXPECT_THROW(MotionPlanner{c}, std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
