// The Replanner in closed loop on every scene file in scenes/: a vehicle that drives exactly what each
// 10 Hz cycle returns (the ego state at the next cycle is the trajectory's state 0.1 s later), with the
// scene's moving obstacles as both the predictions and the truth. Every cycle's new plan (its first
// kJudgedSeconds from the stitch time) is judged by the independent oracle (drivability_oracle.hpp:
// footprint against static and moving obstacles, curvature, yaw rate, acceleration, speed, heading,
// cusps); the new plan must start where the previous trajectory is at the stitch time; the vehicle
// must reach the goal. The deadline is set far away so that the iteration budgets decide, not the
// machine's load. One summary line per run goes to stdout.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "amrrt/pipeline/replanner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "drivability_oracle.hpp"

#ifndef AMRRT_REPLAN_SEEDS
#define AMRRT_REPLAN_SEEDS 3
#endif

namespace amrrt {
namespace {

namespace fs = std::filesystem;

constexpr double kCycle = 0.1;          // s between cycles
constexpr double kJudgedSeconds = 1.5;  // s of each new plan judged (the next cycles replace the rest)
constexpr int kMaxCycles = 1500;        // 150 s of driving

// Every scene file directly in the scenes folder but the 60 x 54 m office map (its first plan alone
// costs ~2 s CPU; it is in the replanning benchmark), sorted. Under the sanitizers (a cycle costs ~50x
// more) only the short drives: AMRRT_REPLAN_SCENES lists them.
std::vector<std::string> scene_files() {
  std::vector<std::string> files;
#ifdef AMRRT_REPLAN_SCENES
  const std::string only = AMRRT_REPLAN_SCENES;
#endif
  for (const fs::directory_entry& entry : fs::directory_iterator(AMRRT_SCENES_DIR)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".yaml" ||
        entry.path().filename() == "office.yaml")
      continue;
#ifdef AMRRT_REPLAN_SCENES
    if (("," + only + ",").find("," + entry.path().stem().string() + ",") == std::string::npos) continue;
#endif
    files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The vehicle drives the trajectory through the library's trajectory_point_at (linear between
// samples; test_replanner.cpp checks it against its own interpolation), as a vehicle stack would.
TrajectoryPoint state_at(const std::vector<TrajectoryPoint>& trajectory, double t) {
  return trajectory_point_at(trajectory, t);
}

// Signed curvature of the circle through three points in travel order, 1/m (0 when two coincide).
double circle_curvature(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double product = (b - a).norm() * (c - b).norm() * (c - a).norm();
  return product > 0.0 ? 2.0 * ((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x()) / product : 0.0;
}

// The curvature of the curve through `points` (travel order, on the curve) at arc length `s` along
// them, from the points alone: the circles through points i-1, i, i+1 at two vertices i = `near` and
// near -+ 2 (towards the inside of the polyline) read the curvature there; a line through both is
// read at s (`spread`: how much the two differ, the curvature's own change over the stencil, which bounds
// what 2 cm samples can resolve). None without the points for it.
std::optional<double> curvature_from_points(const std::vector<Vec2>& points, double s, int near, int step,
                                            double& spread) {
  const int far = near + 2 * step;
  const int n = static_cast<int>(points.size());
  if (std::min(near, far) < 1 || std::max(near, far) > n - 2) return std::nullopt;
  std::vector<double> arc{0.0};
  for (int i = 1; i < n; ++i) arc.push_back(arc.back() + (points[i] - points[i - 1]).norm());
  const double k1 = circle_curvature(points[near - 1], points[near], points[near + 1]);
  const double k2 = circle_curvature(points[far - 1], points[far], points[far + 1]);
  if (!(std::abs(arc[far] - arc[near]) > 0.0)) return std::nullopt;
  spread = std::abs(k2 - k1);
  return k1 + (k2 - k1) * (s - arc[near]) / (arc[far] - arc[near]);
}

// Arc length along a polyline of its point nearest to p, metres, and the last vertex at or before it.
std::pair<double, int> locate(const std::vector<Vec2>& line, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity(), at = 0.0, walked = 0.0;
  int vertex = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Vec2 d = line[i] - line[i - 1];
    const double length = d.norm();
    const double f = length > 0.0 ? std::clamp((p - line[i - 1]).dot(d) / (length * length), 0.0, 1.0) : 0.0;
    const double distance = (line[i - 1] + f * d - p).norm();
    if (distance < best) {
      best = distance;
      at = walked + f * length;
      vertex = f >= 1.0 ? static_cast<int>(i) : static_cast<int>(i) - 1;
    }
    walked += length;
  }
  return {at, vertex};
}

// Stated tolerance on the curvature at the stitch after a full replan onto a B-spline, 1/m, plus three
// times the curvature's own change over the oracle's stencils on either side (a curve that bends within
// centimetres of the stitch cannot be told from a jump by points 2 cm apart; the linear extrapolation
// misses a bend that is not linear: speed_follow's disk robot bends from -0.34 to -0.45 1/m within 2 cm). The
// oracle reads it from the followed paths' own points (on the curve): the previous path's before the stitch
// point and the new path's after it (docs/pipeline.md gives what it measured).
constexpr double kCurvatureTolerance = 0.005;
constexpr double kSpreadFactor = 3.0;

struct RunTally {
  int cycles = 0, ok = 0, no_safe_speed = 0, other_status = 0, judged = 0, violations = 0, jumps = 0;
  double max_position_jump = 0.0, max_heading_jump = 0.0, max_speed_jump = 0.0;
  double max_accel_jump = 0.0, max_kappa_jump = 0.0;
  // Curvature at the stitch by finite differences: after full replans (checked), on reused paths (the
  // oracle's own error: the curve is the same on both sides).
  int kappa_checked = 0;
  double max_replan_kappa_jump = 0.0, max_reused_kappa_jump = 0.0, max_kappa_spread = 0.0;
  std::vector<double> cpu_ms;
  std::string first_problem;
  bool reached = false;
  double reached_at = 0.0;
  void problem(const std::string& what) {
    if (first_problem.empty()) first_problem = what;
  }
};

class ReplanDrivable : public testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(ReplanDrivable, EveryCycleIsDrivableAndTheGoalIsReached) {
  const auto& [path, seed] = GetParam();
  const Scene scene = load_scene(path);
  ReplannerConfig config;
  config.planner = load_motion_planner_config(path);
  config.planner.path.seed = static_cast<std::uint32_t>(seed);
  config.planner.speed.st_rrt.seed = static_cast<std::uint32_t>(seed);
  config.planner.path.time_limit = 30.0;
  // Dense samples: the oracle takes v^2 as linear in s between samples (see test_pipeline_drivable.cpp).
  config.planner.speed.sample_step = 0.005;
  // The iteration budgets decide, not the machine's load: with a search for a way around cut short
  // by its wall-clock budget, the path is the raw polyline, which this test would (rightly) fail for
  // a moving disk robot (corners; see docs/pipeline.md).
  config.cycle_budget = 30.0;
  config.slow_obstacles.around_budget = 10.0;
  const oracle::Limits limits = oracle::limits_of(config.planner);
  const bool moving = !scene.dynamic_obstacles.empty();

  Replanner replanner(config, scene);
  EgoState ego{scene.start.x, scene.start.y, scene.start.heading, 0.0, 0.0, 0.0, 0.0};
  std::vector<TrajectoryPoint> previous;
  std::vector<Vec2> previous_path;  // the followed path up to the previous trajectory's
  bool previous_on_spline = false;  // it is an optimized B-spline
  RunTally tally;
  for (int k = 0; k < kMaxCycles; ++k) {
    ReplanRequest request;
    request.ego = ego;
    request.predictions = scene.dynamic_obstacles;
    const ReplanResult result = replanner.cycle(request);
    ++tally.cycles;
    tally.cpu_ms.push_back(result.total_time.cpu_ms);
    const std::string at = "t = " + std::to_string(ego.t) + ": ";
    if (result.status == ReplanStatus::Ok) {
      ++tally.ok;
    } else if (result.status == ReplanStatus::NoSafeSpeed) {
      ++tally.no_safe_speed;
    } else {
      ++tally.other_status;
      tally.problem(at + "status " + to_string(result.status) + ": " + result.message);
    }
    if (result.trajectory.empty()) {
      tally.problem(at + "empty trajectory");
      break;
    }
    const bool new_plan = result.status == ReplanStatus::Ok || result.status == ReplanStatus::NoSafeSpeed;
    if (new_plan) {
      // The new plan: the samples from the stitch time on, the first kJudgedSeconds of them.
      std::vector<TrajectoryPoint> plan;
      for (const TrajectoryPoint& p : result.trajectory)
        if (p.t >= result.stitch_time - 1e-9 && p.t <= result.stitch_time + kJudgedSeconds) plan.push_back(p);
      if (result.stitch_mode == StitchMode::Previous && !previous.empty() && !plan.empty()) {
        const TrajectoryPoint before = state_at(previous, result.stitch_time);
        const TrajectoryPoint& first = plan.front();
        const double dp = std::hypot(first.x - before.x, first.y - before.y);
        const double dh = std::abs(std::remainder(first.heading - before.heading, 2.0 * M_PI));
        const double dv = std::abs(first.v - before.v);
        tally.max_position_jump = std::max(tally.max_position_jump, dp);
        tally.max_heading_jump = std::max(tally.max_heading_jump, dh);
        tally.max_speed_jump = std::max(tally.max_speed_jump, dv);
        tally.max_accel_jump = std::max(tally.max_accel_jump, std::abs(first.a - before.a));
        tally.max_kappa_jump = std::max(tally.max_kappa_jump, std::abs(first.curvature - before.curvature));
        // Stated tolerances: 1 cm, 0.01 rad, 0.05 m/s (the previous trajectory is sampled every 5 ms).
        if (dp > 0.01 || dh > 0.01 || dv > 0.05) {
          ++tally.jumps;
          tally.problem(at + "stitch jump: " + std::to_string(dp) + " m, " + std::to_string(dh) + " rad, " +
                        std::to_string(dv) + " m/s");
        }
        // Curvature, from the paths' points only: the previous path's up to the stitch point against the
        // new path's from it. Both B-splines (C2 curves): a car's arcs or a disk's rounded corners change
        // curvature stepwise by design.
        const bool full_replan = result.full_plan && !result.path_reused;
        const bool on_spline =
            full_replan ? result.full_plan->path_source == PathSource::Spline : previous_on_spline;
        if (before.v > 1e-3 && previous_on_spline && on_spline && !previous_path.empty()) {
          const Vec2 stitch_point(before.x, before.y);
          const auto [s_before, k_before] = locate(previous_path, stitch_point);
          const auto [s_after, k_after] = locate(result.path, stitch_point);
          // Behind: vertices at and before the stitch point; ahead: from the vertex after it.
          double spread_before = 0.0, spread_after = 0.0;
          const std::optional<double> kb =
              curvature_from_points(previous_path, s_before, k_before - 1, -1, spread_before);
          const std::optional<double> ka =
              curvature_from_points(result.path, s_after, k_after + 1, 1, spread_after);
          if (kb && ka) {
            const double dk = std::abs(*ka - *kb);
            const double tolerance = kCurvatureTolerance + kSpreadFactor * (spread_before + spread_after);
            if (full_replan) {
              ++tally.kappa_checked;
              tally.max_replan_kappa_jump = std::max(tally.max_replan_kappa_jump, dk);
              tally.max_kappa_spread = std::max(tally.max_kappa_spread, spread_before + spread_after);
              if (dk > tolerance) {
                ++tally.jumps;
                tally.problem(at + "curvature jump at the stitch after a full replan: " + std::to_string(dk) +
                              " 1/m (" + std::to_string(*kb) + " -> " + std::to_string(*ka) + ", tolerance " +
                              std::to_string(tolerance) + ")");
              }
            } else {
              tally.max_reused_kappa_jump = std::max(tally.max_reused_kappa_jump, dk);
            }
          }
        }
      }
      double path_length = 0.0;
      for (std::size_t i = 1; i < result.path.size(); ++i)
        path_length += (result.path[i] - result.path[i - 1]).norm();
      if (plan.size() >= 2 && path_length > 1e-6) {
        ++tally.judged;
        oracle::CheckOptions options;
        options.dynamic_obstacles = result.status == ReplanStatus::Ok;  // braking needs only the static part
        options.end = false;
        const oracle::DrivabilityReport r = oracle::check_motion(scene, result.path, plan, limits, options);
        if (!r.ok()) {
          ++tally.violations;
          tally.problem(at + r.summary());
        }
      }
    }
    if (new_plan && result.full_plan && !result.path_reused)
      previous_on_spline = result.full_plan->path_source == PathSource::Spline;
    previous = result.trajectory;
    // The followed path so far: a few vertices of the earlier paths before this one's first point (a
    // reused path starts at the vertex at or before the stitch point), then this one.
    if (!result.path.empty()) {
      std::vector<Vec2> path;
      if (!previous_path.empty()) {
        const int k = locate(previous_path, result.path.front()).second;
        for (int i = std::max(0, k - 20); i <= k; ++i) path.push_back(previous_path[i]);
        if ((path.back() - result.path.front()).norm() < 1e-9) path.pop_back();
      }
      path.insert(path.end(), result.path.begin(), result.path.end());
      previous_path = std::move(path);
    }
    const double goal_distance = std::hypot(ego.x - scene.goal.x, ego.y - scene.goal.y);
    if (goal_distance <= scene.goal_tolerance + oracle::kEndTolerance && ego.v < 1e-3 && k > 0) {
      tally.reached = true;
      tally.reached_at = ego.t;
      break;
    }
    const TrajectoryPoint next = state_at(result.trajectory, ego.t + kCycle);
    ego = EgoState{next.x, next.y, next.heading, next.curvature, next.v, next.a, ego.t + kCycle};
  }

  std::vector<double> cpu = tally.cpu_ms;
  std::sort(cpu.begin(), cpu.end());
  std::printf(
      "replan %s seed %d: cycles %d ok %d no_safe_speed %d other %d | judged %d violations %d stitch jumps "
      "%d "
      "(max %.2g m %.2g rad %.2g m/s; a %.2g m/s^2 kappa %.2g 1/m; finite differences: %d full replans "
      "kappa %.2g 1/m (stencil spread %.2g), reused %.2g 1/m) | reached %s at t = %.1f s | cpu ms "
      "median "
      "%.2f p95 %.2f max %.1f\n",
      scene.name.c_str(), seed, tally.cycles, tally.ok, tally.no_safe_speed, tally.other_status, tally.judged,
      tally.violations, tally.jumps, tally.max_position_jump, tally.max_heading_jump, tally.max_speed_jump,
      tally.max_accel_jump, tally.max_kappa_jump, tally.kappa_checked, tally.max_replan_kappa_jump,
      tally.max_kappa_spread, tally.max_reused_kappa_jump, tally.reached ? "yes" : "no", tally.reached_at,
      cpu[cpu.size() / 2], cpu[cpu.size() * 95 / 100], cpu.back());

  EXPECT_TRUE(tally.reached) << "goal not reached in " << tally.cycles << " cycles; " << tally.first_problem;
  EXPECT_EQ(tally.violations, 0) << tally.first_problem;
  EXPECT_EQ(tally.jumps, 0) << tally.first_problem;
  EXPECT_EQ(tally.other_status, 0) << tally.first_problem;
  if (!moving) {
    EXPECT_EQ(tally.no_safe_speed, 0) << "nothing moves in " << scene.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ReplanDrivable,
                         testing::Combine(testing::ValuesIn(scene_files()),
                                          testing::Range(1, AMRRT_REPLAN_SEEDS + 1)),
                         [](const testing::TestParamInfo<std::tuple<std::string, int>>& info) {
                           return fs::path(std::get<0>(info.param)).stem().string() + "_seed" +
                                  std::to_string(std::get<1>(info.param));
                         });

}  // namespace
}  // namespace amrrt
