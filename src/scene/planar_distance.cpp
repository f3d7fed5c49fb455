#include "planar_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace amrrt::detail {
namespace {

/// Penetration depth (the shortest translation that separates them) of two counter-clockwise
/// convex polygons; zero or negative (minus a gap along some axis) when they do not overlap.
/// Their Minkowski difference is a convex polygon whose edge normals are those of `a` and the
/// reversed ones of `b`; the depth is the origin's distance to its boundary, the least support
/// value over those normals. Exact.
double convex_penetration_depth(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double depth = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec2& n) {
    double max_a = -std::numeric_limits<double>::infinity(), min_b = std::numeric_limits<double>::infinity();
    for (const Vec2& p : a) max_a = std::max(max_a, p.dot(n));
    for (const Vec2& p : b) min_b = std::min(min_b, p.dot(n));
    depth = std::min(depth, max_a - min_b);
  };
  auto outward_normal = [](const std::vector<Vec2>& v, size_t i) {
    const Vec2 e = v[(i + 1) % v.size()] - v[i];
    return Vec2(e.y(), -e.x()).normalized();
  };
  for (size_t i = 0; i < a.size(); ++i) consider(outward_normal(a, i));
  for (size_t i = 0; i < b.size(); ++i) consider(-outward_normal(b, i));
  return depth;
}

}  // namespace

/// Signed distance from p to a counter-clockwise convex polygon: negative inside.
double convex_polygon_signed_distance(const std::vector<Vec2>& ccw, const Vec2& p) {
  double nearest = std::numeric_limits<double>::infinity();
  bool inside = true;
  for (size_t i = 0, n = ccw.size(); i < n; ++i) {
    const Vec2& a = ccw[i];
    const Vec2& b = ccw[(i + 1) % n];
    nearest = std::min(nearest, point_segment_distance(p, a, b));
    if (orient(a, b, p) < 0.0) inside = false;
  }
  return inside ? -nearest : nearest;
}

/// Distance from the segment [a, b] to a counter-clockwise convex polygon (zero when they meet).
double segment_convex_polygon_distance(const Vec2& a, const Vec2& b, const std::vector<Vec2>& ccw) {
  bool a_inside = true;
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = ccw.size(); i < n; ++i) {
    const Vec2& p = ccw[i];
    const Vec2& q = ccw[(i + 1) % n];
    if (segments_intersect(a, b, p, q)) return 0.0;
    if (orient(p, q, a) < 0.0) a_inside = false;
    d = std::min({d, point_segment_distance(a, p, q), point_segment_distance(b, p, q),
                  point_segment_distance(p, a, b)});
  }
  return a_inside ? 0.0 : d;
}

/// Signed distance between two counter-clockwise convex polygons: minus the penetration depth
/// when they overlap (the separating-axis test over all edge normals decides, exactly), else
/// the least vertex-to-edge distance, which is exact for separated convex polygons.
double convex_polygons_signed_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  const double depth = convex_penetration_depth(a, b);
  if (depth > 0.0) return -depth;
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j)
      d = std::min({d, point_segment_distance(a[i], b[j], b[(j + 1) % b.size()]),
                    point_segment_distance(b[j], a[i], a[(i + 1) % a.size()])});
  return d;
}

}  // namespace amrrt::detail
