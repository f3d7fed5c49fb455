#include "amrrt/scene/input_limits.hpp"

#include <sstream>

namespace amrrt::limits {
namespace {

using Violation = std::optional<RangeViolation>;

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Violation bounded(double value, double max, const std::string& field, const char* unit) {
  if (within(value, max)) return std::nullopt;
  return RangeViolation{field, "is out of range: " + text(value) + " " + unit + " exceeds +-" + text(max) +
                                   " " + unit + " (the documented physical range)"};
}

Violation coordinate(const Vec2& p, const std::string& field) {
  if (auto v = bounded(p.x(), kMaxCoordinate, field + "[0]", "m")) return v;
  return bounded(p.y(), kMaxCoordinate, field + "[1]", "m");
}

}  // namespace

Violation size_violation(double value, const std::string& field) {
  if (value >= kMinSize && value <= kMaxSize) return std::nullopt;
  return RangeViolation{field, "is out of range: " + text(value) + " m is not in [" + text(kMinSize) + ", " +
                                   text(kMaxSize) + "] m (the documented physical range)"};
}

Violation distance_violation(double value, const std::string& field) {
  return bounded(value, kMaxDistance, field, "m");
}

Violation speed_violation(double value, const std::string& field) {
  return bounded(value, kMaxSpeed, field, "m/s");
}

Violation range_violation(const Bounds2& bounds, const std::string& field) {
  if (auto v = coordinate(bounds.min, field + ".min")) return v;
  return coordinate(bounds.max, field + ".max");
}

Violation range_violation(const Pose2& pose, const std::string& field) {
  if (auto v = bounded(pose.x, kMaxCoordinate, field + ".x", "m")) return v;
  if (auto v = bounded(pose.y, kMaxCoordinate, field + ".y", "m")) return v;
  return bounded(pose.heading, kMaxAngle, field + ".heading", "rad");
}

Violation range_violation(const Footprint& footprint, const std::string& field) {
  if (footprint.is_disk()) return size_violation(footprint.radius, field + ".radius");
  if (auto v = size_violation(footprint.length, field + ".length")) return v;
  if (auto v = size_violation(footprint.width, field + ".width")) return v;
  if (auto v = distance_violation(footprint.center_offset.x(), field + ".center_offset[0]")) return v;
  return distance_violation(footprint.center_offset.y(), field + ".center_offset[1]");
}

Violation range_violation(const Shape& shape, const std::string& field) {
  if (const auto* circle = std::get_if<Circle>(&shape)) {
    if (auto v = coordinate(circle->center, field + ".center")) return v;
    return size_violation(circle->radius, field + ".radius");
  }
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    if (auto v = coordinate(box->center, field + ".center")) return v;
    if (auto v = size_violation(box->length, field + ".length")) return v;
    if (auto v = size_violation(box->width, field + ".width")) return v;
    return bounded(box->heading, kMaxAngle, field + ".heading", "rad");
  }
  const auto& vertices = std::get<Polygon>(shape).vertices;
  for (size_t k = 0; k < vertices.size(); ++k)
    if (auto v = coordinate(vertices[k], field + ".vertices[" + std::to_string(k) + "]")) return v;
  return std::nullopt;
}

Violation range_violation(const DynamicObstacle& obstacle, const std::string& field) {
  if (auto v = range_violation(obstacle.footprint, field + ".footprint")) return v;
  const Trajectory& t = obstacle.trajectory;
  const std::string tf = field + ".trajectory";
  if (t.kind == Trajectory::Kind::ConstantVelocity) {
    if (auto v = bounded(t.start_time, kMaxTime, tf + ".start_time", "s")) return v;
    if (auto v = range_violation(t.start, tf + ".start")) return v;
    if (auto v = speed_violation(t.velocity.x(), tf + ".velocity[0]")) return v;
    return speed_violation(t.velocity.y(), tf + ".velocity[1]");
  }
  for (size_t k = 0; k < t.waypoints.size(); ++k) {
    const std::string wf = tf + ".points[" + std::to_string(k) + "]";
    if (auto v = bounded(t.waypoints[k].t, kMaxTime, wf + ".t", "s")) return v;
    if (auto v = range_violation(t.waypoints[k].pose, wf)) return v;
  }
  return std::nullopt;
}

}  // namespace amrrt::limits
