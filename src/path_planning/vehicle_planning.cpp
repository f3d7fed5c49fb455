#include "amrrt/path_planning/vehicle_planning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/path_planning/arc_path_check.hpp"
#include "amrrt/path_planning/path_tracker.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

namespace {

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("VehiclePlanningOptions." + field + " " + what);
}

}  // namespace

void VehiclePlanningOptions::validate() const {
  // The vehicle's own ranges (vehicle_model.hpp), for both models.
  auto violation = limits::range_violation(kinematic, "kinematic");
  if (!violation) violation = limits::range_violation(dynamic, "dynamic");
  if (violation) require(false, violation->field, violation->message);
  require(speed >= limits::kMinVehicleSpeed && speed <= limits::kMaxSpeed, "speed",
          "must be in [1e-3, 1e3] m/s");
  require(max_chord_margin > 0.0 && std::isfinite(max_chord_margin), "max_chord_margin", "must be > 0");
  require(planning_steering_fraction > 0.0 && planning_steering_fraction <= 1.0, "planning_steering_fraction",
          "must be in (0, 1]");
  require(simulation_step > 0.0 && std::isfinite(simulation_step), "simulation_step", "must be > 0");
  require(tyre_step_share >= 0.0 && std::isfinite(tyre_step_share), "tyre_step_share", "must be >= 0");
  require(lateral_gain >= 0.0 && std::isfinite(lateral_gain), "lateral_gain", "must be >= 0");
  require(heading_gain >= 0.0 && std::isfinite(heading_gain), "heading_gain", "must be >= 0");
  require(max_tracking_error > 0.0 && std::isfinite(max_tracking_error), "max_tracking_error", "must be > 0");
}

double planning_turning_radius(const VehiclePlanningOptions& options) {
  options.validate();
  if (options.model == VehicleModelKind::Kinematic) return options.kinematic.min_turning_radius();
  const double steering = options.planning_steering_fraction * options.dynamic.max_steering;
  return 1.0 / dynamic_steady_state_curvature(options.dynamic, options.speed, steering);
}

TrackedDrive track_arc_path(const VehiclePlanningOptions& options, const ArcPath& reference,
                            const DynamicState& start) {
  const double vx = options.speed;
  const double reachable = dynamic_steady_state_curvature(options.dynamic, vx, options.dynamic.max_steering);
  for (const ArcSegment& piece : reference)
    if (std::abs(piece.curvature) > reachable) {  // even the steady turn would need more than delta_max
      TrackedDrive drive;
      drive.track.push_back(start);
      drive.poses.push_back(rear_axle_pose(options.dynamic, start));
      drive.steering_exceeded = true;
      return drive;
    }
  return track_arc_path(
      options, reference, start, [vx](double) { return vx; }, vx);
}

TrackedDrive track_arc_path(const VehiclePlanningOptions& options, const ArcPath& reference,
                            const DynamicState& start, const std::function<double(double)>& speed_at,
                            double min_speed) {
  if (!(min_speed > 0.0) || !std::isfinite(min_speed))
    throw std::invalid_argument(
        "track_arc_path: min_speed must be positive and finite (the model is singular "
        "at rest), got " +
        std::to_string(min_speed));
  const DynamicBicycleParams& p = options.dynamic;
  const double tyre_time_per_speed = p.mass / (p.front_cornering_stiffness + p.rear_cornering_stiffness);
  const auto step_at = [&](double vx) {
    return options.tyre_step_share > 0.0
               ? std::min(options.simulation_step, options.tyre_step_share * tyre_time_per_speed * vx)
               : options.simulation_step;
  };
  const double dt = step_at(min_speed);  // the shortest step
  TrackedDrive drive;
  drive.track.push_back(start);
  drive.poses.push_back(rear_axle_pose(p, start));
  const double length = arc_path_length(reference);
  if (reference.empty() || length <= 0.0) return drive;
  ArcPathTracker tracker(p, reference, options.lateral_gain, options.heading_gain);

  // Generous step budget: the CG moves at least min_speed per second along its heading.
  // A min_speed so small that the budget is no count (min_speed dt underflows) is an error naming it.
  const std::size_t max_steps =
      detail::checked_size(std::ceil(3.0 * length / (min_speed * dt)) + 100.0,
                           "track_arc_path: the step budget 3 length / (min_speed dt) for this min_speed");
  // The steps a drive on the reference at speed_at takes (a long drive's vectors grow to megabytes).
  double expected_steps = 0.0;
  double piece_start = 0.0;
  for (const ArcSegment& piece : reference) {
    const double vx = std::max(min_speed, speed_at(piece_start));
    expected_steps += piece.length / (vx * step_at(vx));
    piece_start += piece.length;
  }
  const std::size_t reserved =
      static_cast<std::size_t>(std::min(static_cast<double>(max_steps), 1.1 * expected_steps)) + 2;
  drive.track.reserve(reserved);
  drive.poses.reserve(reserved);
  drive.steering.reserve(reserved);
  DynamicState state = start;
  // The tracked point's course after the last step and the speed it was taken at: the next step's
  // course before it when the speed is the same (speed_at is piecewise constant along a trajectory).
  double course = 0.0, course_speed = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t step = 0;; ++step) {
    const ArcPathTracker::Projection& at = tracker.project(drive.poses.back().position());
    drive.max_tracking_error = std::max(drive.max_tracking_error, at.distance);
    if (drive.max_tracking_error > options.max_tracking_error) {
      drive.error_exceeded = true;
      break;
    }
    if (at.s >= length || step >= max_steps) {
      if (at.s < length) drive.error_exceeded = true;  // never reached the end
      break;
    }
    const double vx = std::max(min_speed, speed_at(at.s));
    const std::optional<double> demand = tracker.steering_demand(state.yaw, vx);
    if (!demand) {
      drive.steering_exceeded = true;  // even the steady turn would need more than delta_max
      break;
    }
    drive.max_abs_steering = std::max(drive.max_abs_steering, std::abs(*demand));
    // The actuator saturates at delta_max; the tracking-error bound decides whether that was acceptable.
    const double steering = std::clamp(*demand, -p.max_steering, p.max_steering);
    drive.steering.push_back(steering);
    const double course_before = vx == course_speed ? course : rear_axle_course(p, vx, state);
    state = dynamic_step(p, state, vx, steering, step_at(vx));
    drive.track.push_back(state);
    drive.poses.push_back(rear_axle_pose(p, state));
    // Curvature of the tracked point's path over the step: course change over distance.
    const double moved =
        (drive.poses.back().position() - drive.poses[drive.poses.size() - 2].position()).norm();
    course = rear_axle_course(p, vx, state);
    course_speed = vx;
    const double turned = std::abs(wrap_angle(course - course_before));
    drive.max_curvature = std::max(drive.max_curvature, moved > 0.0 ? turned / moved : 0.0);
  }
  return drive;
}

DrivenPath drive_path(const CollisionWorld& world, const VehiclePlanningOptions& options,
                      const std::vector<Pose2>& states) {
  options.validate();
  DrivenPath out;
  const double radius = planning_turning_radius(options);
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    const ArcPath edge = dubins_arc_path(states[i], states[i + 1], radius);
    out.reference.insert(out.reference.end(), edge.begin(), edge.end());
  }
  if (options.model == VehicleModelKind::Kinematic) {
    double max_curvature = 0.0;
    for (const ArcSegment& piece : out.reference)
      max_curvature = std::max(max_curvature, std::abs(piece.curvature));
    out.max_abs_steering = std::atan(options.kinematic.wheelbase * max_curvature);
    out.feasible = out.max_abs_steering <= options.kinematic.max_steering * (1.0 + 1e-9);
    out.poses = out.reference.empty()
                    ? states
                    : sample_arc_path(out.reference, options.speed * options.simulation_step);
    out.collision_free = check_arc_path(world, out.reference, options.max_chord_margin);
  } else {
    DynamicState start;
    if (!states.empty())
      start = dynamic_state_at_rear_axle(options.dynamic, options.speed, states.front(), 0.0, 0.0);
    const TrackedDrive tracked = track_arc_path(options, out.reference, start);
    out.poses = tracked.poses;
    out.max_abs_steering = tracked.max_abs_steering;
    out.max_tracking_error = tracked.max_tracking_error;
    out.feasible = tracked.feasible();
    out.collision_free = check_pose_polyline(world, out.poses, options.max_chord_margin);
  }
  for (const Pose2& pose : out.poses) out.positions.push_back(pose.position());
  return out;
}

}  // namespace amrrt
