#include "amrrt/vehicle/steady_state.hpp"

#include <Eigen/Dense>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace amrrt {

Vec2 dynamic_steady_state(const DynamicBicycleParams& p, double vx, double steering) {
  if (!(vx > 0.0)) throw std::invalid_argument("dynamic_steady_state: vx must be > 0");
  // dynamic_derivative's v_y and omega rows are linear in (v_y, omega) for a fixed steering:
  // with c = cos(steering), a = L_f, b = L_r:
  //   m dv_y/dt = c F_f + F_r - m vx omega,   I_z domega/dt = a c F_f - b F_r,
  //   F_f = C_f (steering - (v_y + a omega) / vx),   F_r = -C_r (v_y - b omega) / vx.
  const double c = std::cos(steering), a = p.cg_to_front, b = p.cg_to_rear;
  const double cf = p.front_cornering_stiffness, cr = p.rear_cornering_stiffness;
  Eigen::Matrix2d A;
  A << -(c * cf + cr) / vx, -(c * cf * a - cr * b) / vx - p.mass * vx, -(a * c * cf - b * cr) / vx,
      -(a * a * c * cf + b * b * cr) / vx;
  const Eigen::Vector2d rhs(-c * cf * steering, -a * c * cf * steering);
  return A.partialPivLu().solve(rhs);
}

double dynamic_steady_state_curvature(const DynamicBicycleParams& p, double vx, double steering) {
  const Vec2 s = dynamic_steady_state(p, vx, steering);
  return s.y() / std::hypot(vx, s.x() - p.cg_to_rear * s.y());
}

Pose2 rear_axle_pose(const DynamicBicycleParams& p, const DynamicState& s) {
  return {s.x - p.cg_to_rear * std::cos(s.yaw), s.y - p.cg_to_rear * std::sin(s.yaw), s.yaw};
}

double rear_axle_course(const DynamicBicycleParams& p, double vx, const DynamicState& s) {
  return wrap_angle(s.yaw + std::atan2(s.vy - p.cg_to_rear * s.yaw_rate, vx));
}

DynamicState dynamic_state_at_rear_axle(const DynamicBicycleParams& p, double vx, const Pose2& course,
                                        double lateral_speed, double yaw_rate) {
  DynamicState d;
  d.vy = lateral_speed;
  d.yaw_rate = yaw_rate;
  d.yaw = wrap_angle(course.heading - std::atan2(lateral_speed - p.cg_to_rear * yaw_rate, vx));
  d.x = course.x + p.cg_to_rear * std::cos(d.yaw);
  d.y = course.y + p.cg_to_rear * std::sin(d.yaw);
  return d;
}

double dynamic_steady_state_steering(const DynamicBicycleParams& p, double vx, double curvature) {
  const double target = std::abs(curvature);
  double lo = 0.0, hi = p.max_steering;
  if (dynamic_steady_state_curvature(p, vx, hi) < target)
    throw std::invalid_argument("dynamic_steady_state_steering: curvature " + std::to_string(curvature) +
                                " 1/m needs more than the steering limit");
  // The steady curvature rises with the steering: TOMS 748 brackets the root to 1e-12 rad in a
  // handful of evaluations (bisection needs 40).
  const auto excess = [&](double steering) {
    return dynamic_steady_state_curvature(p, vx, steering) - target;
  };
  const double f_hi = excess(hi);
  if (f_hi == 0.0) return std::copysign(hi, curvature);
  std::uintmax_t iterations = 100;
  const auto bracket = boost::math::tools::toms748_solve(
      excess, lo, hi, -target, f_hi, [](double a, double b) { return b - a <= 1e-12; }, iterations);
  return std::copysign(0.5 * (bracket.first + bracket.second), curvature);
}

}  // namespace amrrt
