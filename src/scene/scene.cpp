#include "amrrt/scene/scene.hpp"

#include <algorithm>

namespace amrrt {

Pose2 Trajectory::pose_at(double t) const {
  if (kind == Kind::ConstantVelocity) {
    const double dt = std::max(0.0, t - start_time);
    return {start.x + velocity.x() * dt, start.y + velocity.y() * dt, start.heading};
  }
  if (waypoints.empty()) return {};
  if (t <= waypoints.front().t) return waypoints.front().pose;
  if (t >= waypoints.back().t) return waypoints.back().pose;
  const auto next = std::upper_bound(waypoints.begin(), waypoints.end(), t,
                                     [](double time, const Waypoint& w) { return time < w.t; });
  const Waypoint& b = *next;
  const Waypoint& a = *(next - 1);
  const double u = (t - a.t) / (b.t - a.t);
  return {a.pose.x + u * (b.pose.x - a.pose.x), a.pose.y + u * (b.pose.y - a.pose.y),
          wrap_angle(a.pose.heading + u * wrap_angle(b.pose.heading - a.pose.heading))};
}

}  // namespace amrrt
