// A car's guide through a gap the car cannot pass: MotionPlanner blocks the gap for the disk proxy and
// plans the guide again (MotionPlan::blocked_gaps), so the plan goes round the free side instead of
// answering no_path. Judged by the independent drivability oracle and the scene's own geometry.
#include <gtest/gtest.h>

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
Scene cone_corridor() {
  Scene scene;
  scene.name = "cone_corridor";
  scene.bounds = Bounds2{Vec2(0.0, 0.0), Vec2(30.0, 10.0)};
  scene.robot = Footprint::rectangle(4.5, 1.8, Vec2(1.35, 0.0));
  scene.start = Pose2{3.0, 2.0, 0.0};
  scene.goal = Pose2{25.0, 2.0, 0.0};
  scene.goal_tolerance = 0.5;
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

}  // namespace
}  // namespace amrrt
