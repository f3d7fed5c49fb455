// MotionPlanner under budgets too small for its setup: the AM-RRT* setup, MotionPlanner::prepare's
// distance field and the field built inside stage 2 each end with a status and say what was cut;
// nothing throws. No wall clock: the deadlines are on a fake clock that advances a fixed tick per
// read, so where a stage is cut depends on the work polled, not on the machine's speed or load.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <random>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/grid_map.hpp"

namespace amrrt {
namespace {

using Clock = std::chrono::steady_clock;

// A clock reading 0, tick, 2 tick, ... on its successive reads.
std::function<Clock::time_point()> ticking_clock(std::chrono::microseconds tick) {
  return [tick, reads = std::make_shared<long>(0)] { return Clock::time_point{} + tick * (*reads)++; };
}

// The request's deadline `seconds` after the start of a clock ticking `tick` per read.
void set_deadline(MotionRequest& request, double seconds,
                  std::chrono::microseconds tick = std::chrono::microseconds(10)) {
  request.clock = ticking_clock(tick);
  request.deadline = Clock::time_point{} +
                     std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

bool has_trajectory_status(MotionPlanStatus s) {
  return s == MotionPlanStatus::Ok || s == MotionPlanStatus::NoSafeSpeed;
}

// A 51.2 x 51.2 m map of random 4 x 4 cell blocks (0.1 m cells), merged into boxes as a ROS map is.
std::shared_ptr<const CollisionWorld> large_grid_world() {
  OccupancyGrid grid;
  grid.width = grid.height = 512;
  grid.resolution = 0.1;
  grid.occupied.assign(512 * 512, 0);
  std::mt19937_64 rng(43);
  std::bernoulli_distribution block(0.12);
  for (int by = 0; by < 128; ++by)
    for (int bx = 0; bx < 128; ++bx) {
      const bool corner = (bx < 8 && by < 8) || (bx > 119 && by > 119);  // start and goal stay free
      if (corner || !block(rng)) continue;
      for (int k = 0; k < 16; ++k)
        grid.occupied[static_cast<size_t>(4 * by + k / 4) * 512 + 4 * bx + k % 4] = 1;
    }
  std::vector<StaticObstacle> obstacles;
  for (const OrientedBox& box : merge_occupied_cells(grid)) obstacles.push_back({box, "map"});
  return std::make_shared<const CollisionWorld>(grid.extent(), Footprint::disk(0.25), obstacles);
}

MotionPlan plan_with_deadline(const std::shared_ptr<const CollisionWorld>& world, double seconds) {
  MotionPlannerConfig config;
  config.path.iterations = 100'000'000u;
  config.path.time_limit = seconds;
  MotionPlanner planner(config);
  MotionRequest request;
  request.start = {1.0, 1.0, 0.0};
  request.goal = {50.0, 50.0, 0.0};
  request.goal_tolerance = 0.5;
  set_deadline(request, seconds);
  MotionPlan plan;
  EXPECT_NO_THROW(plan = planner.plan(world, request));
  return plan;
}

TEST(FieldBudget, TinyPathBudgetOnALargeGridMapEndsWithAStatusAndSaysWhatWasCut) {
  const auto world = large_grid_world();
  ASSERT_GT(world->obstacles().size(), 1000u);
  // path.time_limit 1 ms, the whole call's deadline 1 ms too: it binds stage 1 (0.6 ms).
  const MotionPlan plan = plan_with_deadline(world, 1e-3);
  EXPECT_TRUE(has_trajectory_status(plan.status) || plan.status == MotionPlanStatus::NoPath)
      << to_string(plan.status) << ": " << plan.message;
  EXPECT_TRUE(plan.cut.path);
  EXPECT_TRUE(plan.deadline_cut);
  EXPECT_EQ(plan.trajectory.empty(), plan.status == MotionPlanStatus::NoPath);
}

TEST(FieldBudget, ASetupCutBeforeAnyGraphReportsNoAttractionInput) {
  const auto world = large_grid_world();
  // Stage 1 gets 0.6 us, the setup half of it: the first reading of the 10 us clock is past it, so no
  // graph is built and AM-RRT* never samples (the tree holds the start only).
  const MotionPlan plan = plan_with_deadline(world, 1e-6);
  EXPECT_EQ(plan.status, MotionPlanStatus::NoPath) << plan.message;
  EXPECT_EQ(plan.planner_iterations, 0u);
  EXPECT_LE(plan.tree_nodes, 1u);
  EXPECT_EQ(plan.attraction_input, VoronoiInput::None);
  EXPECT_TRUE(plan.cut.path);
}

TEST(FieldBudget, ASmallSetupShareOnALargeGridMapFallsBackToACoarserAttraction) {
  const auto world = large_grid_world();
  // Stage 1 gets 30 ms (3000 reads of 10 us), the setup half of it: the boundary graph's cost estimate over
  // 1500 boxes (2e-5 s per vertex) exceeds four times its share, so the setup builds a coarser input
  // and AM-RRT* samples with it until the deadline.
  const MotionPlan plan = plan_with_deadline(world, 0.05);
  EXPECT_TRUE(has_trajectory_status(plan.status) || plan.status == MotionPlanStatus::NoPath)
      << to_string(plan.status) << ": " << plan.message;
  EXPECT_NE(plan.attraction_input, VoronoiInput::Boundaries);
  EXPECT_GT(plan.planner_iterations, 0u);
  EXPECT_TRUE(plan.cut.path);
}

// An open 100 x 100 m map: its distance field has 4e6 nodes, polled some 250 times as it is built.
std::shared_ptr<const CollisionWorld> open_world() {
  return std::make_shared<const CollisionWorld>(Bounds2{{0, 0}, {100, 100}}, Footprint::disk(0.25),
                                                std::vector<StaticObstacle>{{Circle{{50, 50}, 1.0}, "disk"}});
}

TEST(FieldBudget, ADeadlineCutsTheFieldInsideStageTwoAndTheTrajectoryFollowsThePath) {
  const auto world = open_world();
  MotionPlannerConfig config;
  config.path.iterations = 100'000'000u;  // stage 1 samples until its deadline
  MotionPlanner planner(config);          // not prepared: stage 2 would build the field
  MotionRequest request;
  request.start = {5.0, 5.0, 0.0};
  request.goal = {8.0, 5.0, 0.0};
  request.goal_tolerance = 0.2;
  request.stage_reserve = 0.02;  // 392 reads of 100 us for a 3 m straight path, 8 for stages 2 and 3
  set_deadline(request, 0.04, std::chrono::microseconds(100));
  MotionPlan plan;
  ASSERT_NO_THROW(plan = planner.plan(world, request));
  ASSERT_TRUE(has_trajectory_status(plan.status)) << to_string(plan.status) << ": " << plan.message;
  EXPECT_TRUE(plan.cut.optimization);
  EXPECT_TRUE(plan.deadline_cut);
  EXPECT_NE(plan.path_source, PathSource::Spline);
  EXPECT_FALSE(plan.optimized_path.empty());
  EXPECT_NE(plan.message.find("cut"), std::string::npos) << plan.message;
}

TEST(FieldBudget, PrepareUnderAnExpiredBudgetCachesNothingAndPlanStillSmooths) {
  const auto world = std::make_shared<const CollisionWorld>(
      Bounds2{{0, 0}, {20, 15}}, Footprint::disk(0.25),
      std::vector<StaticObstacle>{{Circle{{10, 7.5}, 2.0}, "disk"}, {Circle{{4, 11}, 1.0}, "disk"}});
  MotionPlannerConfig config;
  config.path.iterations = 1500;
  MotionPlanner planner(config);
  // A fake clock past the deadline from its first read; and a set cancel flag.
  StopCondition expired;
  expired.deadline = Clock::time_point{};
  expired.clock = [] { return Clock::time_point{} + std::chrono::seconds(1); };
  bool prepared = true;
  ASSERT_NO_THROW(prepared = planner.prepare(world, expired));
  EXPECT_FALSE(prepared);
  std::atomic<bool> cancel{true};
  StopCondition cancelled;
  cancelled.cancel = &cancel;
  ASSERT_NO_THROW(prepared = planner.prepare(world, cancelled));
  EXPECT_FALSE(prepared);
  // Nothing half-built was cached: the plan builds the field and smooths.
  MotionRequest request;
  request.start = {1.0, 1.0, 0.0};
  request.goal = {19.0, 14.0, 0.0};
  request.goal_tolerance = 0.3;
  const MotionPlan plan = planner.plan(world, request);
  ASSERT_TRUE(has_trajectory_status(plan.status)) << plan.message;
  EXPECT_EQ(plan.path_source, PathSource::Spline) << plan.message;
  EXPECT_FALSE(plan.cut.optimization);
  EXPECT_TRUE(planner.prepare(world));
}

}  // namespace
}  // namespace amrrt
