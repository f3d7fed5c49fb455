#pragma once
/// @file
/// Vehicle models the planner, the smoother and the drive simulation share: the kinematic
/// bicycle and the 5-DOF dynamic bicycle of the paper's Eq. 5-6 (Pepy, Lambert and Mounier,
/// "Path planning using a dynamic vehicle model", 2006), integrated with classic RK4 at a
/// fixed step.
///
/// Units: metres, seconds, radians, kilograms, newtons. Frames: world frame x right, y up;
/// body frame x forward, y left. The kinematic model's reference point is the rear axle; the
/// dynamic model's is the centre of gravity.

#include <optional>
#include <string>

#include "amrrt/scene/geometry.hpp"
#include "amrrt/scene/input_limits.hpp"

namespace amrrt {

/// Kinematic bicycle: wheelbase and steering limit.
struct KinematicBicycleParams {
  double wheelbase = 0.33;           ///< metres, > 0 (axle to axle)
  double max_steering = M_PI / 4.0;  ///< radians, in (0, pi/2)

  /// Smallest turning radius of the rear axle, metres: L / tan(delta_max).
  double min_turning_radius() const { return wheelbase / std::tan(max_steering); }
  /// Largest path curvature, 1/metres: tan(delta_max) / L.
  double max_curvature() const { return std::tan(max_steering) / wheelbase; }
};

/// The 5-DOF dynamic bicycle of Eq. 5-6 with linear tyres and constant longitudinal speed.
struct DynamicBicycleParams {
  double mass = 3.74;                       ///< kg, > 0
  double yaw_inertia = 0.04712;             ///< I_z, kg m^2, > 0
  double cg_to_front = 0.15875;             ///< L_f, metres, > 0
  double cg_to_rear = 0.17145;              ///< L_r, metres, > 0
  double front_cornering_stiffness = 94.3;  ///< C_f, N/rad, > 0
  double rear_cornering_stiffness = 101.0;  ///< C_r, N/rad, > 0
  double max_steering = M_PI / 4.0;         ///< radians, in (0, pi/2)

  double wheelbase() const { return cg_to_front + cg_to_rear; }
  /// Understeer gradient K = m/L (L_r/C_f - L_f/C_r), s^2/m (> 0: understeer).
  double understeer_gradient() const {
    return mass / wheelbase() *
           (cg_to_rear / front_cornering_stiffness - cg_to_front / rear_cornering_stiffness);
  }
  /// Linear steady-state yaw-rate gain omega/delta at longitudinal speed v_x (1/s): v_x / (L + K v_x^2).
  double steady_state_yaw_rate_gain(double vx) const {
    return vx / (wheelbase() + understeer_gradient() * vx * vx);
  }

  /// A 1:10-scale car (F1TENTH): m, I_z, L_f, L_r from the F1TENTH gym's single-track parameters
  /// (O'Kelly et al., 2020); cornering stiffness C = C_s * mu * m * g * (share of static axle load)
  /// with C_sf 4.718, C_sr 5.4562, mu 1.0489, g 9.81.
  static DynamicBicycleParams scale_car();
  /// A compact passenger car: m 1462 kg, I_z 2500 kg m^2, L_f 1.08 m, L_r 1.62 m,
  /// C_f 192 kN/rad, C_r 203 kN/rad, steering limit 0.6 rad (textbook-scale values for a C-segment car, not
  /// one measured vehicle).
  static DynamicBicycleParams passenger_car();
};

/// A scene's vehicle: which model, its parameters and the constant (longitudinal) speed, as read
/// from the `vehicle:` block of a scene file (scene_io.hpp, docs/scene-format.md).
struct VehicleConfig {
  enum class Model { Kinematic, Dynamic };
  Model model = Model::Kinematic;
  KinematicBicycleParams kinematic;                                  ///< used when model is Kinematic
  DynamicBicycleParams dynamic = DynamicBicycleParams::scale_car();  ///< used when model is Dynamic
  double speed = 1.0;                                                ///< m/s, > 0
};

/// Documented ranges of vehicle parameters (beyond them the models' numerics or step counts break),
/// besides the sizes of input_limits.hpp (wheelbase and axle distances in [kMinSize, kMaxSize] m).
namespace limits {
inline constexpr double kMaxMass = 1e6;                ///< kg (a loaded truck is 4e4)
inline constexpr double kMaxYawInertia = 1e8;          ///< kg m^2
inline constexpr double kMaxCorneringStiffness = 1e8;  ///< N/rad (a truck axle is ~1e6)
inline constexpr double kMinVehicleSpeed = 1e-3;       ///< m/s: slower, tracking step counts overflow

/// The first parameter out of range ("FIELD.wheelbase", "FIELD.max_steering" in (0, pi/2) rad).
std::optional<RangeViolation> range_violation(const KinematicBicycleParams& params, const std::string& field);
/// "FIELD.mass" (0, kMaxMass], "FIELD.yaw_inertia", "FIELD.cg_to_front" ... "FIELD.max_steering".
std::optional<RangeViolation> range_violation(const DynamicBicycleParams& params, const std::string& field);
/// The model's parameters ("FIELD.wheelbase" for a kinematic car, "FIELD.mass" for a dynamic one:
/// only the chosen model is checked, as in the scene file) and "FIELD.speed" in
/// [kMinVehicleSpeed, kMaxSpeed] m/s.
std::optional<RangeViolation> range_violation(const VehicleConfig& config, const std::string& field);
}  // namespace limits

/// Checks a VehicleConfig built in code against the ranges above.
/// @throws std::invalid_argument "vehicle.FIELD ..." naming the first value out of range.
void validate(const VehicleConfig& config);

/// State of the kinematic bicycle: rear-axle pose.
using KinematicState = Pose2;

/// State of Eq. 5: CG position, yaw, lateral speed (body frame), yaw rate.
struct DynamicState {
  double x = 0.0;         ///< metres
  double y = 0.0;         ///< metres
  double yaw = 0.0;       ///< radians
  double vy = 0.0;        ///< m/s, body-frame lateral speed
  double yaw_rate = 0.0;  ///< rad/s
  Pose2 pose() const { return {x, y, yaw}; }
};

/// Time derivative of the kinematic bicycle at speed v (m/s, may be negative) and steering delta (rad).
Pose2 kinematic_derivative(const KinematicBicycleParams& p, const KinematicState& s, double v,
                           double steering);
/// One RK4 step of dt seconds; steering is clamped to +-max_steering.
KinematicState kinematic_step(const KinematicBicycleParams& p, const KinematicState& s, double v,
                              double steering, double dt);

/// Time derivative of Eq. 6 at constant longitudinal speed vx (m/s, > 0) and front steering angle (rad).
/// Tyre forces are linear in the slip angle: F_yf = C_f (delta - (v_y + L_f omega)/v_x),
/// F_yr = C_r (-(v_y - L_r omega)/v_x); longitudinal forces balance resistances (v_x constant).
DynamicState dynamic_derivative(const DynamicBicycleParams& p, const DynamicState& s, double vx,
                                double steering);
/// One RK4 step of dt seconds; steering is clamped to +-max_steering.
/// @throws std::invalid_argument if vx <= 0 (the linear tyre model divides by it).
DynamicState dynamic_step(const DynamicBicycleParams& p, const DynamicState& s, double vx, double steering,
                          double dt);

}  // namespace amrrt
