// Stage 3 inside the whole pipeline, checked on the returned trajectory by independent oracles:
// finite differences of the trajectory samples for the acceleration, the circle through nearby
// sample positions for the curvature, and the time-optimal profile along the same path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/speed_envelope.hpp"
#include "amrrt/speed_planning/speed_scenarios.hpp"
#include "speed_test_support.hpp"

namespace amrrt {
namespace {

// Signed curvature of the circle through a, b, c.
double circle_curvature(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, w = c - b;
  const double chords = u.norm() * w.norm() * (c - a).norm();
  return chords > 0.0 ? 2.0 * cross(u, w) / chords : 0.0;
}

// The curvature of the curve through `points` at each point, from the circle through the points k
// samples before and after it, k the fewest that reach `reach` metres on both sides (0 where there
// are none). The same count on both sides keeps the arcs nearly equal: the circle's error is
// (h_after - h_before) / 3 * dkappa/ds, and a stencil of one sample on one side and two on the
// other (spacing near `reach`) gave 3 % at kappa' ~ 0.9 /m^2 where the curve itself was in limits.
std::vector<double> curvature_from_positions(const std::vector<Vec2>& points, double reach) {
  std::vector<double> kappa(points.size(), 0.0);
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t k = 1; k <= i && i + k < points.size(); ++k) {
      if ((points[i] - points[i - k]).norm() < reach || (points[i + k] - points[i]).norm() < reach) continue;
      kappa[i] = circle_curvature(points[i - k], points[i], points[i + k]);
      break;
    }
  }
  return kappa;
}

// The points where the path reverses direction (consecutive chords more than 90 degrees apart):
// cusps, where no circle fits and finite differences of positions mean nothing.
std::vector<Vec2> cusps(const std::vector<Vec2>& path) {
  std::vector<Vec2> found;
  for (size_t i = 1; i + 1 < path.size(); ++i)
    if ((path[i] - path[i - 1]).dot(path[i + 1] - path[i]) < 0.0) found.push_back(path[i]);
  return found;
}

struct SceneRun {
  bool planned = false;  // a path was found (stage 1 may fail in its iteration budget)
  int cusp_samples = 0;  // samples within 0.25 m of a cusp of the path (a stage-2 defect), not checked
  double duration = 0.0;
  double time_optimal = 0.0;
  double max_yaw_rate = 0.0;  // v |kappa| with kappa from the positions
  double cpu_ms = 0.0;
};

SceneRun run(const std::string& name, unsigned seed) {
  const std::string file = std::string(AMRRT_SCENES_DIR) + "/" + name + ".yaml";
  const Scene scene = load_scene(file);
  MotionPlannerConfig config = load_motion_planner_config(file);
  config.path.seed = seed;
  config.path.time_limit = 30.0;  // the iteration count decides, even on a slow sanitizer build
  MotionPlanner planner(config);
  const MotionPlan plan = planner.plan(scene);
  const std::string where = name + " seed " + std::to_string(seed);
  SceneRun r;
  EXPECT_NE(plan.status, MotionPlanStatus::NoSafeSpeed) << where;
  if (plan.status == MotionPlanStatus::NoPath) return r;
  EXPECT_EQ(plan.status, MotionPlanStatus::Ok) << where << ": " << to_string(plan.status);
  r.planned = true;
  if (plan.trajectory.size() < 2) {
    ADD_FAILURE() << where << ": no trajectory";
    return r;
  }
  const SpeedLimits& limits = config.speed.st_rrt.limits;
  const auto& x = plan.trajectory;
  // Arrival at rest at the end of the optimized path, where the trajectory ends.
  EXPECT_NEAR((Vec2(x.back().x, x.back().y) - plan.optimized_path.back()).norm(), 0.0, 1e-3) << where;
  EXPECT_NEAR(x.back().v, 0.0, 1e-9) << where;
  std::vector<Vec2> positions;
  for (const TrajectoryPoint& p : x) positions.emplace_back(p.x, p.y);
  const std::vector<double> kappa = curvature_from_positions(positions, 0.1);
  const std::vector<Vec2> path_cusps = cusps(plan.optimized_path);
  int violations = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i].v < -1e-9 || x[i].v > limits.v_max + 1e-9) ++violations;
    if (x[i].v * std::abs(x[i].curvature) > limits.omega_max + 1e-9) ++violations;
    const bool near_cusp = std::any_of(path_cusps.begin(), path_cusps.end(), [&](const Vec2& c) {
      return (positions[i] - c).norm() < 0.25;  // the circle's reach, and more
    });
    if (near_cusp)
      ++r.cusp_samples;
    else
      r.max_yaw_rate = std::max(r.max_yaw_rate, x[i].v * std::abs(kappa[i]));
    if (i + 1 < x.size()) {
      const double a = (x[i + 1].v - x[i].v) / (x[i + 1].t - x[i].t);
      if (a < limits.a_min - 1e-9 || a > limits.a_max + 1e-9) ++violations;
      if (!(x[i + 1].t > x[i].t)) ++violations;
    }
  }
  EXPECT_EQ(violations, 0) << where;
  // The yaw rate on the curve itself: within 2 % (the circle through samples 0.1 m apart and the
  // 2 cm chords between them differ from the curve by about that).
  EXPECT_LE(r.max_yaw_rate, 1.02 * limits.omega_max) << where;
  // Time-optimal along the same path under the same limits, speeds capped at the expected speed.
  const ReferenceLine line(plan.optimized_path, curvature_from_positions(plan.optimized_path, 0.01));
  r.duration = x.back().t - x.front().t;
  r.time_optimal =
      time_optimal_profile(line, limits, 0.0, 0.0, config.speed.st_rrt.cost.expected_speed).t_end();
  EXPECT_LE(r.duration, 1.15 * r.time_optimal) << where;
  r.cpu_ms = plan.speed_planning_time.cpu_ms;
  return r;
}

TEST(SpeedPipeline, StaticScenesArriveWithinTheLimitsNearTimeOptimal) {
  for (const std::string name : {"simple", "normal", "obstacle", "hard", "bug"}) {
    std::vector<double> ratios, yaw, cpu;
    int cusps = 0;
    for (unsigned seed = 1; seed <= 10; ++seed) {
      const SceneRun r = run(name, seed);
      if (!r.planned) continue;
      ratios.push_back(r.duration / r.time_optimal);
      yaw.push_back(r.max_yaw_rate);
      cpu.push_back(r.cpu_ms);
      cusps += r.cusp_samples;
    }
    ASSERT_GE(ratios.size(), 8u) << name << ": stage 1 found too few paths";
    auto median = [](std::vector<double> x) {
      std::sort(x.begin(), x.end());
      return 0.5 * (x[(x.size() - 1) / 2] + x[x.size() / 2]);
    };
    std::printf(
        "%-8s %zu/10 planned; duration / time-optimal median %.3f max %.3f; max v|kappa| %.3f (%d samples at "
        "cusps); stage 3 CPU median %.1f ms\n",
        name.c_str(), ratios.size(), median(ratios), *std::max_element(ratios.begin(), ratios.end()),
        *std::max_element(yaw.begin(), yaw.end()), cusps, median(cpu));
  }
}

// The Fig. 5 speed scenes through stage 3 alone: the horizons chained along the scene's road from
// 2.5 m/s until the robot is at rest at its end, d_danger kept from the moving obstacles at every
// 0.01 s (exact geometry), the limits by finite differences. Static obstacles are the path's
// business in the pipeline, so they are left out here.
TEST(SpeedPipeline, SpeedScenesChainToTheEndSafely) {
  for (const std::string name : {"speed_free", "speed_follow", "speed_crossing", "speed_static"}) {
    const std::string file = std::string(AMRRT_SCENES_DIR) + "/" + name + ".yaml";
    const Scene scene = load_scene(file);
    SpeedScenario sc = speed_scenario_from_scene(scene, 2.5);
    sc.obstacles.clear();
    const MotionPlannerConfig config = load_motion_planner_config(file);
    const MotionPlanner planner(config);
    MotionPlan plan;
    planner.plan_speed({scene.start.position(), scene.goal.position()}, scene.robot, {0.0, 0.0, 2.5, 0.0},
                       scene.dynamic_obstacles, plan);
    ASSERT_EQ(plan.status, MotionPlanStatus::Ok) << name;
    const SpeedProfile& profile = plan.speed_profile;
    // The checker walks 0.01 s steps up to the time given: the last one at or before arrival.
    const double t_checked = 0.01 * std::floor(profile.t_end() / 0.01);
    const auto check = speed_test::check_profile(profile, sc, config.speed.st_rrt.limits, t_checked);
    EXPECT_EQ(check.limit_violations, 0) << name << ": " << check.first_problem;
    EXPECT_GE(check.min_distance, config.speed.danger_distance) << name;
    EXPECT_NEAR(profile.s_at(profile.t_end()), sc.path.length(), 1e-3) << name;
    EXPECT_NEAR(plan.trajectory.back().v, 0.0, 1e-9) << name;
    EXPECT_TRUE(std::isfinite(profile.cost) && profile.cost > 0.0) << name;
  }
}

}  // namespace
}  // namespace amrrt
