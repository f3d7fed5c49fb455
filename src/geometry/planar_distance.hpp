#pragma once
// Exact planar distances of the 2-D geometry core (internal to the library): points, segments,
// convex polygons, disks and whole obstacle shapes.
// Exactness: closed form over the shapes themselves (no sampling, iteration or tolerance), so every
// result is the true value up to floating-point round-off (docs/architecture.md, "Exactness").
// Convex polygons are counter-clockwise vertex lists without repeated vertices.

#include <algorithm>
#include <cmath>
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

/// segment_convex_polygon_distance(a, b, ccw) > distance, the same answer for every input, but it stops
/// at the first vertex or edge that shows the segment is not farther: most segments asked about are not.
/// @pre distance >= 0.
bool segment_farther_than(const Vec2& a, const Vec2& b, const std::vector<Vec2>& ccw, double distance);

/// The edge lines of a counter-clockwise convex polygon: edge k (from vertex k to k + 1) has the
/// outward unit normal normals[k] and offset offsets[k] (normal . x <= offset over the polygon);
/// scale is the largest absolute vertex coordinate.
struct EdgeLines {
  std::vector<Vec2> normals;
  std::vector<double> offsets;
  double scale = 0.0;
};
EdgeLines edge_lines(const std::vector<Vec2>& ccw);

/// A segment [a, b] and a distance, with what separation tests against many polygons share: the
/// distance plus room for round-off (`need`, from the segment's coordinates; a polygon's own scale is
/// added per test) and the segment's unit normal and offset (normal . a; a zero normal for a point).
struct SegmentProbe {
  Vec2 a, b;
  double need = 0.0;
  Vec2 normal = Vec2::Zero();
  double offset = 0.0;
};
SegmentProbe segment_probe(const Vec2& a, const Vec2& b, double distance);

/// True when a line separates the probe's segment from the polygon by more than its distance plus
/// room for round-off (1e-9 of the coordinates' and the distance's magnitude, some million times the
/// round-off of either test): one of the polygon's edge lines with both segment ends beyond it, or
/// the segment's own line with every vertex beyond it. Then
/// segment_convex_polygon_distance(a, b, ccw) > distance too. False says nothing. A few
/// multiplications per edge, where the exact distance takes a few dozen.
inline bool segment_separated(const SegmentProbe& probe, const std::vector<Vec2>& ccw,
                              const EdgeLines& lines) {
  const double need = probe.need + 1e-9 * lines.scale;
  for (std::size_t k = 0, n = lines.normals.size(); k < n; ++k) {
    const Vec2& normal = lines.normals[k];
    if (normal.dot(probe.a) - lines.offsets[k] > need && normal.dot(probe.b) - lines.offsets[k] > need)
      return true;
  }
  if (probe.normal == Vec2::Zero()) return false;
  bool left = true, right = true;
  for (const Vec2& v : ccw) {
    const double side = probe.normal.dot(v) - probe.offset;
    left = left && side > need;
    right = right && side < -need;
    if (!left && !right) return false;
  }
  return true;
}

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
