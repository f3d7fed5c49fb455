// MotionPlannerConfig's range checks and the names of MotionPlanner's enums.
#include <cmath>
#include <stdexcept>
#include <string>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "motion_planner_impl.hpp"
#include "support/enum_names.hpp"

namespace amrrt {

namespace {

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument("MotionPlannerConfig." + field + ": must be " + rule);
}

}  // namespace

PotentialParams MotionPlannerConfig::PathPlanning::default_potential() {
  PotentialParams p;
  p.attraction_probability = 0.1;
  p.mode = PotentialParams::VoronoiMode::Local;
  // OMPL's informed sampler for the pipeline: see docs/benchmarks.md, "Own ellipse sampling by default".
  p.planar_ellipse_sampling = false;
  return p;
}

std::string to_string(PathSource source) {
  // In the enumerators' declaration order (support::enum_name).
  static const char* const kNames[] = {"spline", "curvature-bounded arcs", "raw polyline",
                                       "rounded polyline"};
  return support::enum_name(kNames, source);
}

std::string to_string(MotionPlanStatus status) {
  static const char* const kNames[] = {"ok",     "invalid_start", "invalid_goal", "no_path", "no_safe_speed",
                                       "failed", "cancelled"};
  return support::enum_name(kNames, status);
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
    path.potential.validate();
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
  require(speed.st_rrt.stall_iterations >= 0 && speed.st_rrt.stall_iterations <= kMaxSpeedIterations,
          "speed.stall_iterations", "in [0, 1e4]");
  require(speed.st_rrt.stall_tolerance >= 0.0 && speed.st_rrt.stall_tolerance < 1.0, "speed.stall_tolerance",
          "in [0, 1)");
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

}  // namespace amrrt
