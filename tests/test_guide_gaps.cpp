// A car's guide through a gap the car cannot pass: MotionPlanner blocks the gap for the disk proxy and
// plans the guide again (MotionPlan::blocked_gaps), so the plan goes round the free side instead of
// answering no_path. Judged by the independent drivability oracle and the scene's own geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "amrrt/pipeline/logging.hpp"
#include "amrrt/pipeline/motion_planner.hpp"
#include "drivability_oracle.hpp"

namespace amrrt {
namespace {

const Circle kCone{Vec2(15.0, 2.5), 0.5};

// A 30 x 10 m corridor with a cone 2.0 m from its south wall; start and goal 2 m from that wall, so
// that the shortest way for the car's 0.9 m disk proxy is the gap south of the cone (0.9 m of
// detour against 1.9 m round its north side), where the 4.5 x 1.8 m car with kappa <= 0.253 1/m
// finds no curvature-bounded path.
// The 4.5 x 1.8 m car from `start` to `goal` (headings 0, tolerance 0.5 m) in a 30 m wide map.
Scene car_scene(const char* name, double height, const Vec2& start, const Vec2& goal) {
  Scene scene;
  scene.name = name;
  scene.bounds = Bounds2{Vec2(0.0, 0.0), Vec2(30.0, height)};
  scene.robot = Footprint::rectangle(4.5, 1.8, Vec2(1.35, 0.0));
  scene.start = Pose2{start.x(), start.y(), 0.0};
  scene.goal = Pose2{goal.x(), goal.y(), 0.0};
  scene.goal_tolerance = 0.5;
  return scene;
}

Scene cone_corridor() {
  Scene scene = car_scene("cone_corridor", 10.0, Vec2(3.0, 2.0), Vec2(25.0, 2.0));
  scene.obstacles = {{kCone, "cone"}};
  return scene;
}

MotionPlannerConfig car_config(std::uint32_t seed) {
  MotionPlannerConfig config;
  config.vehicle = KinematicBicycleParams{2.7, 0.6};
  config.path.seed = seed;
  config.speed.st_rrt.seed = seed;
  config.path.time_limit = 30.0;  // the iterations decide, not the clock
  config.speed.sample_step = 0.005;
  return config;
}

TEST(GuideGaps, AGuideThroughAGapTheCarCannotPassIsPlannedAgainRoundIt) {
  set_log_level(LogLevel::Warning);
  const Scene scene = cone_corridor();
  int replanned = 0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const MotionPlannerConfig config = car_config(seed);
    MotionPlanner planner(config);
    const MotionPlan plan = planner.plan(scene);
    ASSERT_EQ(plan.status, MotionPlanStatus::Ok) << "seed " << seed << ": " << plan.message;
    const oracle::DrivabilityReport report =
        oracle::check_motion(scene, plan.optimized_path, plan.trajectory, oracle::limits_of(config));
    EXPECT_TRUE(report.ok()) << "seed " << seed << ": " << report.summary();
    if (plan.blocked_gaps.empty()) continue;
    ++replanned;
    EXPECT_EQ(plan.tree_edges.size() + 1, plan.tree_nodes)
        << "seed " << seed << ": one tree, the last guide's";
    // The gap blocked lies between the wall and the cone, the guide planned again keeps the proxy's
    // radius from it, and the car passes the cone on its north side.
    const Vec2 gap = plan.blocked_gaps.front();
    EXPECT_NEAR(gap.x(), kCone.center.x(), kCone.radius + 1.0) << "seed " << seed;
    EXPECT_LT(gap.y(), kCone.center.y() - kCone.radius) << "seed " << seed;
    for (const TrajectoryPoint& p : plan.trajectory) {
      if (std::abs(p.x - kCone.center.x()) <= kCone.radius) {
        EXPECT_GT(p.y, kCone.center.y() + kCone.radius) << "seed " << seed;
      }
    }
  }
  // The scene exercises the re-planning: most seeds' first guide takes the gap.
  EXPECT_GE(replanned, 5);
}

// Two 10 x 20 m rooms joined only by a Z-shaped channel 2.5 m wide with two right-angle turns: the car's
// 0.9 m disk proxy passes it, the car (turning radius 3.95 m at the rear axle: its body sweeps a ring
// some 3 m wide in a turn) cannot. Blocking the channel's bottleneck leaves the proxy no way at all.
Scene z_channel_rooms() {
  Scene scene = car_scene("z_channel_rooms", 20.0, Vec2(4.0, 10.0), Vec2(25.0, 10.0));
  const auto box = [](double x0, double y0, double x1, double y1) {
    return StaticObstacle{OrientedBox{Vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1)), x1 - x0, y1 - y0, 0.0}, "wall"};
  };
  // The channel: x 10-15 at y 2-4.5, up x 12.5-15 to y 17.5, x 12.5-20 at y 15-17.5.
  scene.obstacles = {box(10.0, 0.0, 20.0, 2.0), box(10.0, 4.5, 12.5, 17.5), box(15.0, 2.0, 20.0, 15.0),
                     box(10.0, 17.5, 20.0, 20.0)};
  return scene;
}

bool same_point(const Vec2& a, const Vec2& b) { return (a - b).norm() <= 1e-9; }

TEST(GuideGaps, AFailedRetryLeavesThePlanDescribingTheGuideItKeeps) {
  set_log_level(LogLevel::Warning);
  const Scene scene = z_channel_rooms();
  int checked = 0;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    MotionPlannerConfig config = car_config(seed);
    config.path.iterations = 3000;
    MotionPlanner planner(config);
    const MotionPlan plan = planner.plan(scene);
    // No curvature-bounded path exists, and the retry round the blocked gap finds no guide.
    ASSERT_EQ(plan.status, MotionPlanStatus::NoPath) << "seed " << seed << ": " << plan.message;
    if (plan.blocked_gaps.empty() || plan.guide_path.empty()) continue;
    ++checked;
    // The guide returned is the first one, through the channel: every one of its legs is an edge of the
    // plan's tree (the failed search in the blocked world grew a different tree, in the start room only).
    ASSERT_GE(plan.guide_path.size(), 2u);
    for (std::size_t k = 1; k < plan.guide_path.size(); ++k) {
      const Vec2 a = plan.guide_path[k - 1], b = plan.guide_path[k];
      const bool in_tree = std::any_of(plan.tree_edges.begin(), plan.tree_edges.end(), [&](const auto& e) {
        return (same_point(e.first, a) && same_point(e.second, b)) ||
               (same_point(e.first, b) && same_point(e.second, a));
      });
      EXPECT_TRUE(in_tree) << "seed " << seed << ": guide leg " << k << " is no edge of the plan's tree";
    }
    // One tree, the guide's: a tree of n nodes has n - 1 edges (the failed search's were added to them).
    EXPECT_EQ(plan.tree_edges.size() + 1, plan.tree_nodes) << "seed " << seed;
    EXPECT_GE(plan.tree_nodes, plan.guide_path.size()) << "seed " << seed;
    EXPECT_GE(plan.guide_path.back().x(), 20.0) << "seed " << seed;  // it reaches the goal room
  }
  EXPECT_GE(checked, 2);
}

}  // namespace
}  // namespace amrrt
