#include "amrrt/vehicle/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace amrrt {

DynamicBicycleParams DynamicBicycleParams::scale_car() {
  DynamicBicycleParams p;
  const double g = 9.81, mu = 1.0489;
  const double front_load_share = p.cg_to_rear / p.wheelbase();
  p.front_cornering_stiffness = 4.718 * mu * p.mass * g * front_load_share;
  p.rear_cornering_stiffness = 5.4562 * mu * p.mass * g * (1.0 - front_load_share);
  return p;
}

DynamicBicycleParams DynamicBicycleParams::passenger_car() {
  DynamicBicycleParams p;
  // Pairs of one quantity: kg and kg m^2; metres; N/rad.
  p.mass = 1462.0, p.yaw_inertia = 2500.0;
  p.cg_to_front = 1.08, p.cg_to_rear = 1.62;
  p.front_cornering_stiffness = 192000.0, p.rear_cornering_stiffness = 203000.0;
  p.max_steering = 0.6;
  return p;
}

namespace {

// s + h * d for each state type.
Pose2 axpy(const Pose2& s, double h, const Pose2& d) {
  return {s.x + h * d.x, s.y + h * d.y, s.heading + h * d.heading};
}
DynamicState axpy(const DynamicState& s, double h, const DynamicState& d) {
  return {s.x + h * d.x, s.y + h * d.y, s.yaw + h * d.yaw, s.vy + h * d.vy, s.yaw_rate + h * d.yaw_rate};
}

// Classic fourth-order Runge-Kutta step of dt seconds for ds/dt = f(s).
template <class State, class Derivative>
State rk4(const State& s, double dt, const Derivative& f) {
  const State k1 = f(s);
  const State k2 = f(axpy(s, 0.5 * dt, k1));
  const State k3 = f(axpy(s, 0.5 * dt, k2));
  const State k4 = f(axpy(s, dt, k3));
  return axpy(axpy(axpy(axpy(s, dt / 6.0, k1), dt / 3.0, k2), dt / 3.0, k3), dt / 6.0, k4);
}

}  // namespace

Pose2 kinematic_derivative(const KinematicBicycleParams& p, const KinematicState& s, double v,
                           double steering) {
  return {v * std::cos(s.heading), v * std::sin(s.heading), v * std::tan(steering) / p.wheelbase};
}

KinematicState kinematic_step(const KinematicBicycleParams& p, const KinematicState& s, double v,
                              double steering, double dt) {
  const double delta = std::clamp(steering, -p.max_steering, p.max_steering);
  KinematicState out =
      rk4(s, dt, [&](const KinematicState& x) { return kinematic_derivative(p, x, v, delta); });
  out.heading = wrap_angle(out.heading);
  return out;
}

DynamicState dynamic_derivative(const DynamicBicycleParams& p, const DynamicState& s, double vx,
                                double steering) {
  const double slip_front = steering - (s.vy + p.cg_to_front * s.yaw_rate) / vx;
  const double slip_rear = -(s.vy - p.cg_to_rear * s.yaw_rate) / vx;
  const double fy_front = p.front_cornering_stiffness * slip_front;
  const double fy_rear = p.rear_cornering_stiffness * slip_rear;
  const double c = std::cos(steering), sn = std::sin(s.yaw), cy = std::cos(s.yaw);
  DynamicState d;
  d.x = vx * cy - s.vy * sn;
  d.y = vx * sn + s.vy * cy;
  d.yaw = s.yaw_rate;
  d.vy = (fy_front * c + fy_rear) / p.mass - vx * s.yaw_rate;
  d.yaw_rate = (p.cg_to_front * fy_front * c - p.cg_to_rear * fy_rear) / p.yaw_inertia;
  return d;
}

DynamicState dynamic_step(const DynamicBicycleParams& p, const DynamicState& s, double vx, double steering,
                          double dt) {
  if (!(vx > 0.0))
    throw std::invalid_argument("dynamic_step: longitudinal speed must be > 0, got " + std::to_string(vx));
  const double delta = std::clamp(steering, -p.max_steering, p.max_steering);
  DynamicState out = rk4(s, dt, [&](const DynamicState& x) { return dynamic_derivative(p, x, vx, delta); });
  out.yaw = wrap_angle(out.yaw);
  return out;
}

namespace limits {
namespace {

std::string number(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

// value in (0, max] (finite), with its unit in the message.
std::optional<RangeViolation> positive_at_most(double value, double max, const std::string& field,
                                               const std::string& unit) {
  if (value > 0.0 && value <= max) return std::nullopt;
  return RangeViolation{field, "is out of range: " + number(value) + " " + unit + " is not in (0, " +
                                   number(max) + "] " + unit + " (the documented physical range)"};
}

std::optional<RangeViolation> steering_violation(double value, const std::string& field) {
  if (value > 0.0 && value < M_PI / 2.0) return std::nullopt;
  return RangeViolation{field, "is out of range: " + number(value) + " rad is not in (0, pi/2) rad"};
}

}  // namespace

std::optional<RangeViolation> range_violation(const KinematicBicycleParams& params,
                                              const std::string& field) {
  if (auto v = size_violation(params.wheelbase, field + ".wheelbase")) return v;
  return steering_violation(params.max_steering, field + ".max_steering");
}

std::optional<RangeViolation> range_violation(const DynamicBicycleParams& params, const std::string& field) {
  if (auto v = positive_at_most(params.mass, kMaxMass, field + ".mass", "kg")) return v;
  if (auto v = positive_at_most(params.yaw_inertia, kMaxYawInertia, field + ".yaw_inertia", "kg m^2"))
    return v;
  if (auto v = size_violation(params.cg_to_front, field + ".cg_to_front")) return v;
  if (auto v = size_violation(params.cg_to_rear, field + ".cg_to_rear")) return v;
  if (auto v = positive_at_most(params.front_cornering_stiffness, kMaxCorneringStiffness,
                                field + ".front_cornering_stiffness", "N/rad"))
    return v;
  if (auto v = positive_at_most(params.rear_cornering_stiffness, kMaxCorneringStiffness,
                                field + ".rear_cornering_stiffness", "N/rad"))
    return v;
  return steering_violation(params.max_steering, field + ".max_steering");
}

std::optional<RangeViolation> range_violation(const VehicleConfig& config, const std::string& field) {
  if (config.model != VehicleConfig::Model::Kinematic && config.model != VehicleConfig::Model::Dynamic)
    return RangeViolation{field + ".model", "must be Kinematic or Dynamic"};
  if (auto v = config.model == VehicleConfig::Model::Kinematic ? range_violation(config.kinematic, field)
                                                               : range_violation(config.dynamic, field))
    return v;
  if (!(config.speed >= kMinVehicleSpeed))
    return RangeViolation{field + ".speed", "is out of range: " + number(config.speed) + " m/s is below " +
                                                number(kMinVehicleSpeed) + " m/s"};
  return speed_violation(config.speed, field + ".speed");
}

}  // namespace limits

void validate(const VehicleConfig& config) {
  if (const auto violation = limits::range_violation(config, "vehicle"))
    throw std::invalid_argument(violation->field + " " + violation->message);
}

}  // namespace amrrt
