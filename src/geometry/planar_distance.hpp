#pragma once
// Exact planar distances of the 2-D geometry core (internal to the library): points, segments,
// convex polygons, disks and whole obstacle shapes.
// Exactness: closed form over the shapes themselves (no sampling, iteration or tolerance), so every
// result is the true value up to floating-point round-off (docs/architecture.md, "Exactness").
// Convex polygons are counter-clockwise vertex lists without repeated vertices.

#include <optional>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt::geometry {

/// One convex part of a shape: a disk, or a counter-clockwise convex polygon.
struct ConvexPart {
  std::optional<Circle> circle;  ///< set for a disk
  std::vector<Vec2> polygon;     ///< counter-clockwise, when not a disk
};

/// Signed distance from p to a convex polygon: negative inside (minus the distance to the boundary).
double convex_polygon_signed_distance(const std::vector<Vec2>& ccw, const Vec2& p);

/// Distance from the segment [a, b] to a convex polygon (zero when they meet).
double segment_convex_polygon_distance(const Vec2& a, const Vec2& b, const std::vector<Vec2>& ccw);

/// Signed distance between two convex polygons: minus the penetration depth (the shortest
/// separating translation) when they overlap, else their distance.
double convex_polygons_signed_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

/// True when some edge normal strictly separates the two convex polygons, that is when they do
/// not touch (the boolean form of convex_polygons_signed_distance(a, b) > 0, without distances).
bool convex_polygons_separated(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

/// Signed distance between a part and a disk / a convex polygon / another part (negative: minus
/// the penetration depth). The polygon overloads keep the argument order of
/// convex_polygons_signed_distance(polygon, part polygon).
double signed_distance(const ConvexPart& part, const Circle& disk);
double signed_distance(const std::vector<Vec2>& ccw, const ConvexPart& part);
double signed_distance(const ConvexPart& a, const ConvexPart& b);

/// A rectangle by its centre, the unit vector along its length and its half length and half width
/// (> 0), world frame, metres.
struct Box {
  Vec2 center = Vec2::Zero();
  Vec2 axis = Vec2::UnitX();
  double half_length = 0.0, half_width = 0.0;
};

/// Distance between two rectangles, 0 when they touch or overlap: max(0,
/// convex_polygons_signed_distance) of their corner polygons, by the separating-axis test on their
/// four axes and the corners' distances to the other box.
double boxes_distance(const Box& a, const Box& b);

/// Signed distance from p to an obstacle shape of any kind (a simple polygon need not be convex):
/// negative inside.
double shape_signed_distance(const Shape& shape, const Vec2& p);

}  // namespace amrrt::geometry
