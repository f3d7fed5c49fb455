#pragma once
// Exact planar distances between points, segments and convex polygons, shared by the collision
// world's obstacle pieces and its grid layer (internal to the library).

#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt::detail {

/// Signed distance from p to a counter-clockwise convex polygon: negative inside.
double convex_polygon_signed_distance(const std::vector<Vec2>& ccw, const Vec2& p);

/// Distance from the segment [a, b] to a counter-clockwise convex polygon (zero when they meet).
double segment_convex_polygon_distance(const Vec2& a, const Vec2& b, const std::vector<Vec2>& ccw);

/// Signed distance between two counter-clockwise convex polygons: minus the penetration depth
/// (the shortest separating translation) when they overlap, else their distance. Exact.
double convex_polygons_signed_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

}  // namespace amrrt::detail
