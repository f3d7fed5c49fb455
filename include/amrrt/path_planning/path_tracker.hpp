#pragma once
/// @file
/// The one path tracker: the steering law that drives the dynamic bicycle (vehicle_model.hpp) along an
/// ArcPath, one control step at a time. track_arc_path (vehicle_planning.hpp) simulates it for the
/// planner's tracking checks; a simulated or real car calls it at its own control rate (amrrt_drive).
///
/// Law (rear axle tracked): feed-forward, the model's steady-state steering for the curvature of the
/// reference piece at the current speed; feedback, -lateral_gain x the rear axle's signed lateral error
/// (positive left of the reference) - heading_gain x (yaw + that steady turn's rear slip angle - the
/// reference heading). The yaw, not the course: the course moves with the slip while a turn builds up.
/// Units: metres, radians, m/s. World frame. No OMPL in this header.

#include <cstddef>
#include <optional>
#include <vector>

#include "amrrt/path_planning/arc_path.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt {

/// Tracks one reference; keeps the last projection, so that successive calls follow the car along it.
class ArcPathTracker {
 public:
  /// Where the tracked point is relative to the reference.
  struct Projection {
    double s = 0.0;              ///< metres along the reference, in [0, length]
    Pose2 reference;             ///< the reference pose at s
    double distance = 0.0;       ///< metres from the tracked point to it
    double lateral_error = 0.0;  ///< metres, positive when the point is left of the reference
  };

  /// @param lateral_gain rad/m, >= 0; @param heading_gain rad/rad, >= 0.
  /// @throws std::invalid_argument for an empty reference or a negative or non-finite gain.
  ArcPathTracker(const DynamicBicycleParams& car, ArcPath reference, double lateral_gain,
                 double heading_gain);

  const ArcPath& reference() const { return reference_; }
  double length() const { return length_; }
  /// The last projection (the reference's start before the first call of project()).
  const Projection& projection() const { return at_; }

  /// Projects `point` (the rear axle) on the reference: three Gauss-Newton steps along the tangent from
  /// the last projection (the start at first), clamped to [0, length]. Call once per control step.
  const Projection& project(const Vec2& point);
  /// The steering demand (radians, before saturation at +-max_steering) for a car of this `yaw` at
  /// longitudinal speed vx (m/s, > 0), at the last projection; none when the piece's steady turn would
  /// need more than max_steering at vx. The steady turn is solved again only for a new piece or a speed
  /// 1 % away from the last solve's (the feedback takes up the difference).
  std::optional<double> steering_demand(double yaw, double vx);

 private:
  DynamicBicycleParams car_;
  ArcPath reference_;
  std::vector<double> piece_starts_;
  std::vector<double> start_cos_, start_sin_;  // of each piece's start heading (pose_at runs 4x a step)
  mutable std::size_t last_piece_ = 0;         // piece_at starts its search here
  double length_ = 0.0;
  double lateral_gain_, heading_gain_;
  Projection at_;
  Vec2 at_tangent_ = Vec2::Zero();  // the unit tangent at at_.s, once project() has run
  bool projected_ = false;
  std::size_t turn_piece_;  // the piece and speed of the last steady-turn solve
  double turn_speed_ = 0.0, feed_forward_ = 0.0, steady_slip_ = 0.0;

  std::size_t piece_at(double s) const;
  Pose2 pose_at(double s, Vec2& tangent) const;
  Vec2 position_at(double s, Vec2& tangent, double* heading) const;
};

}  // namespace amrrt
