#include "followed_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/vehicle/steady_state.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

namespace {

// The dynamic bicycle that drives a car of this wheelbase in the tracking check: the preset of
// its size class with the car's steering limit.
DynamicBicycleParams tracking_model(const KinematicBicycleParams& car) {
  DynamicBicycleParams p =
      car.wheelbase >= 1.0 ? DynamicBicycleParams::passenger_car() : DynamicBicycleParams::scale_car();
  p.max_steering = car.max_steering;
  return p;
}

// The curve up to arc length `length` (all of it when it is shorter), its last point interpolated.
SampledCurve curve_prefix(const SampledCurve& curve, double length) {
  SampledCurve prefix;
  double s = 0.0;
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    const double step = i == 0 ? 0.0 : (curve.points[i] - curve.points[i - 1]).norm();
    if (i > 0 && s + step > length) {
      const double t = step > 0.0 ? std::clamp((length - s) / step, 0.0, 1.0) : 0.0;
      if (t > 0.0) {
        prefix.points.push_back(curve.points[i - 1] + t * (curve.points[i] - curve.points[i - 1]));
        if (!curve.curvature.empty())
          prefix.curvature.push_back(curve.curvature[i - 1] +
                                     t * (curve.curvature[i] - curve.curvature[i - 1]));
      }
      break;
    }
    s += step;
    prefix.points.push_back(curve.points[i]);
    if (!curve.curvature.empty()) prefix.curvature.push_back(curve.curvature[i]);
  }
  return prefix;
}

}  // namespace

// Every `spacing` metres of arc, and closer in tight turns, so that the polyline turns by at most
// kMaxSampleTurn per vertex: its segments' directions then stay within half of that of the curve's
// tangent (a disk robot's spline may turn on a 0.1 m radius, 0.2 rad per 2 cm).
SampledCurve sample_spline(const BSpline2d& spline, double spacing) {
  constexpr double kMaxSampleTurn = 0.02;  // largest turn of the polyline at a vertex, radians
  SampledCurve out;
  const std::vector<double> u = spline.arc_length_parameters(spacing);
  for (size_t i = 0; i < u.size(); ++i) {
    const double kappa = spline.curvature(u[i]);
    if (i > 0) {
      const double turn = std::max(std::abs(kappa), std::abs(out.curvature.back())) *
                          (spline.position(u[i]) - out.points.back()).norm();
      const int pieces =
          detail::checked_int(std::ceil(turn / kMaxSampleTurn - 1e-9), "followed_curve: pieces");
      for (int k = 1; k < pieces; ++k) {
        const double v = u[i - 1] + (u[i] - u[i - 1]) * k / pieces;
        out.points.push_back(spline.position(v));
        out.curvature.push_back(spline.curvature(v));
      }
    }
    out.points.push_back(spline.position(u[i]));
    out.curvature.push_back(kappa);
  }
  return out;
}

SampledCurve sample_arcs(const ArcPath& path, double spacing) {
  SampledCurve out;
  for (const ArcSegment& piece : path) {
    if (piece.length <= 0.0) continue;
    const int steps =
        std::max(1, detail::checked_int(std::ceil(piece.length / spacing), "followed_curve: steps"));
    if (out.points.empty()) {
      out.points.push_back(piece.start.position());
      out.curvature.push_back(piece.curvature);
    }
    for (int i = 1; i <= steps; ++i) {
      out.points.push_back(piece.pose_at(piece.length * i / steps).position());
      out.curvature.push_back(piece.curvature);
    }
  }
  return out;
}

double max_abs(const std::vector<double>& values) {
  double m = 0.0;
  for (const double v : values) m = std::max(m, std::abs(v));
  return m;
}

// The curvature a car's path is planned within: its kinematic limit tan(delta_max) / L, and no
// more than the dynamic bicycle reaches in a steady turn at kPlanningSteeringShare x delta_max at
// the speed of its tightest turn under the yaw-rate limit (linear tyres reach less than tan; the
// rest of the steering range is left to the tracking controller's feedback).
double planning_curvature_limit(const KinematicBicycleParams& car, const SpeedLimits& limits) {
  constexpr double kPlanningSteeringShare = 0.85;  // of the steering range (vehicle_planning.hpp: the same)
  const double kinematic = car.max_curvature();
  const double turn_speed = std::min(limits.v_max, limits.omega_max / kinematic);
  const DynamicBicycleParams model = tracking_model(car);
  return std::min(kinematic, dynamic_steady_state_curvature(model, turn_speed,
                                                            kPlanningSteeringShare * model.max_steering));
}

// Largest distance between `curve` and the rear axle of the dynamic bicycle driving it at the
// trajectory's speed v(s), or none when the drive is infeasible (a steady turn beyond the
// steering limit at that speed).
std::optional<double> tracking_error(const SampledCurve& curve, const KinematicBicycleParams& car,
                                     const std::vector<TrajectoryPoint>& trajectory, std::size_t* steps) {
  // Length of the reference's constant-curvature pieces, metres; the least speed driven, as a share of
  // the top speed (the dynamic bicycle is singular at rest); the RK4 step in tyre time constants
  // m v / (C_f + C_r) (docs/pipeline.md: the tracking error against 0.5 of them).
  constexpr double kTrackingPiece = 0.25, kTrackingMinSpeedShare = 0.2, kTrackingTyreSteps = 0.5;
  // A step is a share of the tyres' time constant, which shrinks with the speed, so a drive takes about
  // length / (share m / (C_f + C_r) v^2) steps: a floor on the least speed keeps a long crawl's check
  // (a trajectory whose top speed is a few cm/s) within this many steps instead of days of them.
  constexpr double kMaxTrackingSteps = 1e5;
  if (steps) *steps = 0;
  if (curve.points.size() < 2 || trajectory.size() < 2) return 0.0;
  // Only the part of the curve the trajectory drives (its s is arc length along the same curve).
  const SampledCurve driven = curve_prefix(curve, trajectory.back().s);
  if (driven.points.size() < 2) return 0.0;
  VehiclePlanningOptions options;
  options.model = VehicleModelKind::Dynamic;
  options.dynamic = tracking_model(car);
  options.max_tracking_error = std::numeric_limits<double>::infinity();
  // The controller's gain per metre of lateral error scales with the car (tuned for the 1:10 car).
  options.lateral_gain *= DynamicBicycleParams::scale_car().wheelbase() / options.dynamic.wheelbase();
  // The reference: one piece of the curve's own curvature per stretch of about kTrackingPiece metres.
  const ArcPath reference = arc_path_through(driven.points, driven.curvature, kTrackingPiece);
  const auto speed_at = [&trajectory](double s) {
    const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), s,
                                     [](const TrajectoryPoint& p, double value) { return p.s < value; });
    return it == trajectory.end() ? trajectory.back().v : it->v;
  };
  const double top_speed =
      std::max_element(trajectory.begin(), trajectory.end(),
                       [](const TrajectoryPoint& a, const TrajectoryPoint& b) { return a.v < b.v; })
          ->v;
  if (!(top_speed > 0.0)) return 0.0;  // it never moves
  const DynamicBicycleParams& p = options.dynamic;
  const double tyre_time_per_speed = p.mass / (p.front_cornering_stiffness + p.rear_cornering_stiffness);
  const double min_speed = std::max(
      kTrackingMinSpeedShare * top_speed,
      std::sqrt(arc_path_length(reference) / (kTrackingTyreSteps * tyre_time_per_speed * kMaxTrackingSteps)));
  // Steps of kTrackingTyreSteps tyre time constants at each step's own speed (RK4 is stable below 2.8).
  options.tyre_step_share = kTrackingTyreSteps;
  const DynamicState start =
      dynamic_state_at_rear_axle(options.dynamic, speed_at(0.0) > min_speed ? speed_at(0.0) : min_speed,
                                 reference.front().start, 0.0, 0.0);
  const TrackedDrive drive = track_arc_path(options, reference, start, speed_at, min_speed);
  if (steps) *steps = drive.steering.size();
  if (drive.steering_exceeded) return std::nullopt;
  return drive.max_tracking_error;
}

}  // namespace amrrt
