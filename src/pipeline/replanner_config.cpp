// ReplannerConfig's checks and the sampling of slow obstacles it sets, and the names of ReplanStatus.
#include <cmath>
#include <stdexcept>
#include <string>

#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "support/enum_names.hpp"

namespace amrrt {

namespace {

void require_field(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument("ReplannerConfig." + field + ": must be " + rule);
}

}  // namespace

std::string to_string(ReplanStatus status) {
  // In the enumerators' declaration order (support::enum_name).
  static constexpr const char* kNames[] = {"ok",      "no_safe_speed", "deadline_exceeded", "cancelled",
                                           "no_path", "invalid_start", "invalid_goal",      "failed"};
  return support::enum_name(kNames, status);
}

OccupancyOptions ReplannerConfig::SlowObstacles::occupancy(
    const MotionPlannerConfig::SpeedPlanning& speed) const {
  OccupancyOptions options;
  options.horizon = speed.horizon;
  options.step = occupancy_step;
  options.max_speed = max_speed;
  options.inflation = speed.danger_distance + occupancy_margin;
  return options;
}

void ReplannerConfig::SlowObstacles::validate(double speed_horizon) const {
  require_field(max_speed >= 0.0 && max_speed <= kMaxSpeedLimit, "slow_obstacles.max_speed",
                "in [0, 1e3] m/s");
  require_field(
      std::isfinite(occupancy_step) && occupancy_step > 0.0 && speed_horizon / occupancy_step <= 1e4,
      "slow_obstacles.occupancy_step", "> 0 s, at most 1e4 steps per speed horizon");
  require_field(std::isfinite(occupancy_margin) && occupancy_margin >= 0.0, "slow_obstacles.occupancy_margin",
                "finite and >= 0");
  require_field(std::isfinite(around_budget) && around_budget > 0.0 && around_budget <= kMaxPathTimeLimit,
                "slow_obstacles.around_budget", "in (0, 86400] s");
  require_field(std::isfinite(retry_tolerance) && retry_tolerance >= 0.0, "slow_obstacles.retry_tolerance",
                "finite and >= 0");
  require_field(around_lateral_range >= 0.0 && around_lateral_range <= 100.0,
                "slow_obstacles.around_lateral_range", "in [0, 100] m");
}

void ReplannerConfig::validate() const {
  planner.validate();
  require_field(speed_segments >= 1 && speed_segments <= kMaxSpeedSegments, "speed_segments", "in [1, 200]");
  require_field(std::isfinite(latency) && latency >= 0.0 && latency <= kMaxSpeedHorizon, "latency",
                "in [0, 1e4] s");
  require_field(std::isfinite(max_position_deviation) && max_position_deviation >= 0.0,
                "max_position_deviation", "finite and >= 0");
  require_field(std::isfinite(max_heading_deviation) && max_heading_deviation >= 0.0, "max_heading_deviation",
                "finite and >= 0");
  require_field(std::isfinite(max_speed_deviation) && max_speed_deviation >= 0.0, "max_speed_deviation",
                "finite and >= 0");
  require_field(std::isfinite(cycle_budget) && cycle_budget > 0.0 && cycle_budget <= kMaxPathTimeLimit,
                "cycle_budget", "in (0, 86400] s");
  slow_obstacles.validate(planner.speed.horizon);
  require_field(std::isfinite(min_restart_distance) && min_restart_distance >= 0.0, "min_restart_distance",
                "finite and >= 0");
}

}  // namespace amrrt
