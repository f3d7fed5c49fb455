#pragma once
/// @file
/// The physical range every scene value must lie in (docs/scene-format.md, "Ranges"). Values far
/// beyond any robot's world are typos or attacks, and they break the numerics downstream (FCL's
/// broadphase crashes near 1e155 m, grid and sample indices overflow an int): the loaders,
/// validate_scene(), CollisionWorld and StObstacleSpace reject them, naming the field.

#include <optional>
#include <string>

#include "amrrt/scene/scene.hpp"

namespace amrrt::limits {

/// Largest |x| or |y| of any point: bounds, poses, obstacle centres and vertices, metres. 100 km
/// spans any robot's map, and keeps every obstacle point (a centre plus a size) within the
/// +-214 km that the Voronoi builder's 32-bit integer coordinates (0.1 mm units) can hold.
inline constexpr double kMaxCoordinate = 1e5;
/// Range of every size (radius, length, width, wheelbase, map resolution), metres.
inline constexpr double kMinSize = 1e-6;
inline constexpr double kMaxSize = 1e5;
/// Largest goal tolerance and |center_offset| component, metres.
inline constexpr double kMaxDistance = 1e5;
/// Largest |curvature| of a start or ego state, 1/m: a turn of radius 10 um, far tighter than any
/// robot's (a larger value is a typo or an attack).
inline constexpr double kMaxCurvature = 1e5;
/// Largest |heading|, radians.
inline constexpr double kMaxAngle = 1e6;
/// Largest |t| of any time (trajectory start times, waypoint times), seconds.
inline constexpr double kMaxTime = 1e6;
/// Largest |component| of a velocity and largest speed, metres per second.
inline constexpr double kMaxSpeed = 1e3;

/// True when `value` is finite and |value| <= `max`.
inline bool within(double value, double max) { return value >= -max && value <= max; }

/// The first value out of range: its field path (`field` extended, e.g. "obstacles[2].center[0]")
/// and what is wrong.
struct RangeViolation {
  std::string field;
  std::string message;
};

/// A size in [kMinSize, kMaxSize] m.
std::optional<RangeViolation> size_violation(double value, const std::string& field);
/// |value| <= kMaxDistance m.
std::optional<RangeViolation> distance_violation(double value, const std::string& field);
/// |value| <= kMaxSpeed m/s.
std::optional<RangeViolation> speed_violation(double value, const std::string& field);
/// Both corners within kMaxCoordinate ("FIELD.min[0]" ...).
std::optional<RangeViolation> range_violation(const Bounds2& bounds, const std::string& field);
/// Position within kMaxCoordinate, heading within kMaxAngle ("FIELD.x", "FIELD.heading").
std::optional<RangeViolation> range_violation(const Pose2& pose, const std::string& field);
/// Sizes and offset of a footprint ("FIELD.radius", "FIELD.center_offset[1]").
std::optional<RangeViolation> range_violation(const Footprint& footprint, const std::string& field);
/// An obstacle's centre or vertices, sizes and heading ("FIELD.center[0]", "FIELD.vertices[3][1]").
std::optional<RangeViolation> range_violation(const Shape& shape, const std::string& field);
/// Footprint, poses, times and velocity of a moving obstacle ("FIELD.trajectory.velocity[0]").
std::optional<RangeViolation> range_violation(const DynamicObstacle& obstacle, const std::string& field);

}  // namespace amrrt::limits
