#pragma once
/// @file
/// Steering-constrained planning (paper section 3.2, Table 2, Fig. 3), without OMPL: the
/// vehicle options, the planning turning radius, the tracking controller that drives the dynamic
/// bicycle along an arc path, and a planned path driven end to end. The OMPL glue (tree state,
/// motion validator, planner factory) is vehicle_ompl.hpp.
///
/// Kinematic model: the rear axle follows the Dubins edge exactly with delta = atan(L kappa),
/// and the planning radius is L / tan(delta_max). Each edge is checked against the
/// CollisionWorld exactly-conservatively: its arcs are split into chords of turn theta, and
/// each chord is checked with margin R theta^2 / 8 (proof at first_invalid_arc_length in the
/// source and in docs/vehicle-planning.md).
///
/// Dynamic model (5-DOF, Eq. 5-6): the tree state (x, y, heading) is the reference pose: (x, y) the
/// rear axle, as for the kinematic model, and heading the direction of its velocity (yaw + rear slip
/// angle), which is what the Dubins edge prescribes; the CG of Eq. 5 sits L_r ahead of it. Why the
/// rear axle and not the CG: the CG's velocity turns by its side-slip angle beta (about
/// L_r kappa, 0.2 rad in the tightest turns of the 1:10 car) within a few centimetres whenever
/// the steering changes, so its track has a curvature spike at every curvature change of the
/// reference, beyond tan(delta_max)/L; the rear axle's velocity deviates from the body axis only
/// by the rear tyre's slip angle (a few hundredths of a radian).
///
/// Tracking (track_arc_path): the dynamic bicycle at constant v_x follows an arc path under a
/// controller with feed-forward (the model's steady-state steering for the reference curvature)
/// and feedback on the lateral error and on the heading error of the yaw plus that steady turn's
/// rear slip angle; the steering command saturates at +-delta_max.
///
/// The driven track's curvature is reported, not limited: the model's steering has no rate
/// limit, so at every curvature step of the Dubins reference (arc to line, left to right) the
/// rear axle swings briefly and its track curves more than its steady turns
/// (docs/vehicle-planning.md gives the measured figures).
///
/// Units: metres, seconds, radians. World frame of geometry.hpp. No OMPL.

#include <functional>
#include <vector>

#include "amrrt/path_planning/arc_path.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/vehicle/steady_state.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt {

/// Which model the edges of the tree follow.
enum class VehicleModelKind { Kinematic, Dynamic };

/// The vehicle, its speed, and the tolerances of edge checking and tracking.
struct VehiclePlanningOptions {
  VehicleModelKind model = VehicleModelKind::Kinematic;
  KinematicBicycleParams kinematic;                                  ///< used when model is Kinematic
  DynamicBicycleParams dynamic = DynamicBicycleParams::scale_car();  ///< used when model is Dynamic
  double speed = 1.0;  ///< m/s, > 0: the constant (longitudinal) speed
  /// Largest chord margin, metres (> 0): arcs are split so that R theta^2 / 8 stays below it.
  double max_chord_margin = 0.002;
  /// Dynamic: fraction of delta_max whose steady-state turn sets the planning radius, (0, 1].
  double planning_steering_fraction = 0.85;
  double simulation_step = 0.01;  ///< Dynamic: RK4 step, seconds, > 0
  /// Dynamic, with a speed profile (the speed_at overload of track_arc_path), >= 0: when > 0, each
  /// RK4 step is also at most this many tyre time constants m vx / (C_f + C_r) at that step's
  /// speed vx (RK4 on the tyre dynamics is stable below about 2.8), so that fast stretches take
  /// longer steps than the slowest one needs; 0: every step is simulation_step.
  double tyre_step_share = 0.0;
  double lateral_gain = 5.0;  ///< Dynamic: steering per metre of lateral error, rad/m, >= 0
  double heading_gain = 1.0;  ///< Dynamic: steering per radian of heading error, >= 0
  /// Dynamic: largest distance between the simulated rear axle and the reference, metres (> 0).
  double max_tracking_error = 0.03;

  /// The steering limit of the chosen model, radians.
  double max_steering() const {
    return model == VehicleModelKind::Kinematic ? kinematic.max_steering : dynamic.max_steering;
  }
  /// @throws std::invalid_argument naming the first out-of-range field.
  void validate() const;
};

/// The Dubins turning radius the planner uses, metres: L / tan(delta_max) for the kinematic
/// model; 1 / dynamic_steady_state_curvature(fraction x delta_max) for the dynamic one.
/// @throws std::invalid_argument for invalid options (VehiclePlanningOptions::validate).
double planning_turning_radius(const VehiclePlanningOptions& options);

/// The dynamic bicycle driven along a reference by the tracking controller of the file comment.
struct TrackedDrive {
  std::vector<DynamicState> track;  ///< RK4 samples, first = the start state
  std::vector<Pose2> poses;         ///< rear-axle poses of `track` (heading = yaw): what is collision-checked
  std::vector<double> steering;     ///< commanded steering before each step, radians
  double max_abs_steering = 0.0;    ///< radians, largest demand before saturation at delta_max
  double max_tracking_error = 0.0;  ///< metres, largest |rear axle - nearest reference point|
  bool steering_exceeded = false;   ///< a piece's steady turn would need more than delta_max
  bool error_exceeded = false;      ///< max_tracking_error above the options' bound
  /// 1/m, largest curvature of the rear axle's path over one step (course change / distance);
  /// reported, not limited (see the file comment).
  double max_curvature = 0.0;
  bool feasible() const { return !steering_exceeded && !error_exceeded; }
};

/// Drives the dynamic bicycle (options.dynamic at options.speed) along `reference` from `start`,
/// steered by ArcPathTracker (path_tracker.hpp) with options' gains, until the rear axle's projection reaches
/// the reference's end, with steps of options.simulation_step. The last sample is the first one whose
/// projection reaches the end.
/// @pre options.validate() passes (planning_turning_radius and the validator check it).
TrackedDrive track_arc_path(const VehiclePlanningOptions& options, const ArcPath& reference,
                            const DynamicState& start);

/// As track_arc_path, but the longitudinal speed follows `speed_at(s)` (m/s, s the projection's
/// arc length on the reference), held at least `min_speed` (> 0: the model is singular at rest);
/// the feed-forward steering is the steady turn at the current speed; steps as
/// options.tyre_step_share says.
/// @pre options.validate() passes; speed_at is finite along the reference.
/// @throws std::invalid_argument naming min_speed unless it is positive and finite; std::length_error
///         naming the step budget when min_speed is so small that 3 length / (min_speed dt) is no count.
TrackedDrive track_arc_path(const VehiclePlanningOptions& options, const ArcPath& reference,
                            const DynamicState& start, const std::function<double(double)>& speed_at,
                            double min_speed);

/// A planned path as the vehicle drives it, end to end: the dynamic model is simulated continuously
/// from the start at rest laterally along the concatenated reference, independently of the tree's
/// carried states.
struct DrivenPath {
  ArcPath reference;                ///< the Dubins edges concatenated
  std::vector<Pose2> poses;         ///< the driven rear axle: kinematic: the reference sampled every
                                    ///< speed x simulation_step; dynamic: the RK4 track (heading = yaw)
  std::vector<Vec2> positions;      ///< positions of `poses`
  double max_abs_steering = 0.0;    ///< radians, largest command (kinematic: atan(L |kappa|))
  double max_tracking_error = 0.0;  ///< metres (0 for the kinematic model)
  bool feasible = false;            ///< steering and tracking within the limits
  bool collision_free = false;      ///< check_pose_polyline / check_arc_path on what was driven
};

/// Drives the path of tree states `states` (start first, in the space of
/// make_vehicle_space_information) with the chosen model and checks it.
/// @throws std::invalid_argument for invalid options.
DrivenPath drive_path(const CollisionWorld& world, const VehiclePlanningOptions& options,
                      const std::vector<Pose2>& states);

}  // namespace amrrt
