#include "geometry/planar_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace amrrt::geometry {
namespace {

Vec2 outward_normal(const std::vector<Vec2>& v, size_t i) {
  const Vec2 e = v[(i + 1) % v.size()] - v[i];
  return Vec2(e.y(), -e.x()).normalized();
}

/// Penetration depth (the shortest translation that separates them) of two counter-clockwise
/// convex polygons; zero or negative (minus a gap along some axis) when they do not overlap.
/// Their Minkowski difference is a convex polygon whose edge normals are those of `a` and the
/// reversed ones of `b`; the depth is the origin's distance to its boundary, the least support
/// value over those normals.
/// With `stop_at` set, returns as soon as the depth is known to be at most it (some axis gives at
/// most it): the value is then an axis's, not the least.
double convex_penetration_depth(const std::vector<Vec2>& a, const std::vector<Vec2>& b,
                                double stop_at = -std::numeric_limits<double>::infinity()) {
  double depth = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec2& n) {
    double max_a = -std::numeric_limits<double>::infinity(), min_b = std::numeric_limits<double>::infinity();
    for (const Vec2& p : a) max_a = std::max(max_a, p.dot(n));
    for (const Vec2& p : b) min_b = std::min(min_b, p.dot(n));
    depth = std::min(depth, max_a - min_b);
    return depth <= stop_at;
  };
  for (size_t i = 0; i < a.size(); ++i)
    if (consider(outward_normal(a, i))) return depth;
  for (size_t i = 0; i < b.size(); ++i)
    if (consider(-outward_normal(b, i))) return depth;
  return depth;
}

// Least squared distance from the vertices of `from` to the edges of `to` (point_segment_distance
// squared: its square root is the same value, taken once for all pairs by the caller).
double vertex_edge_squared_distance(const std::vector<Vec2>& from, const std::vector<Vec2>& to) {
  double d2 = std::numeric_limits<double>::infinity();
  const size_t n = to.size();
  for (size_t j = 0; j < n; ++j) {
    const Vec2& e0 = to[j];
    const Vec2 edge = to[j + 1 < n ? j + 1 : 0] - e0;
    const double len2 = edge.squaredNorm();
    for (const Vec2& p : from) {
      const double t = len2 > 0.0 ? std::clamp((p - e0).dot(edge) / len2, 0.0, 1.0) : 0.0;
      d2 = std::min(d2, (e0 + t * edge - p).squaredNorm());
    }
  }
  return d2;
}

// Squared distance from p to the box (0 inside).
double box_outside_squared_distance(const Box& box, const Vec2& p) {
  const Vec2 d = p - box.center;
  const double x = std::max(0.0, std::abs(d.dot(box.axis)) - box.half_length);
  const double y = std::max(0.0, std::abs(cross(box.axis, d)) - box.half_width);
  return x * x + y * y;
}

// Least squared distance from the corners of `from` to the box `to`.
double corners_squared_distance(const Box& from, const Box& to) {
  const Vec2 along = from.half_length * from.axis,
             across = from.half_width * Vec2(-from.axis.y(), from.axis.x());
  return std::min({box_outside_squared_distance(to, from.center + along + across),
                   box_outside_squared_distance(to, from.center + along - across),
                   box_outside_squared_distance(to, from.center - along + across),
                   box_outside_squared_distance(to, from.center - along - across)});
}

}  // namespace

double boxes_distance(const Box& a, const Box& b) {
  const Vec2 offset = b.center - a.center;
  const Vec2 a_side(-a.axis.y(), a.axis.x()), b_side(-b.axis.y(), b.axis.x());
  // The half extent of a box along a unit direction n.
  const auto reach = [](const Box& box, const Vec2& side, const Vec2& n) {
    return box.half_length * std::abs(box.axis.dot(n)) + box.half_width * std::abs(side.dot(n));
  };
  bool separated = false;
  for (const Vec2& n : {a.axis, a_side, b.axis, b_side})
    separated = separated || std::abs(offset.dot(n)) > reach(a, a_side, n) + reach(b, b_side, n);
  if (!separated) return 0.0;
  // Separated convex polygons: the least distance is from a corner of one to the other.
  return std::sqrt(std::min(corners_squared_distance(a, b), corners_squared_distance(b, a)));
}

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

bool segment_farther_than(const Vec2& a, const Vec2& b, const std::vector<Vec2>& ccw, double distance) {
  // The distance is the least of the values segment_convex_polygon_distance takes the minimum of (0
  // for a crossing or for a inside): it exceeds `distance` only if each of them does, and any one not
  // above it (a crossing: distance >= 0) settles the answer, so they are taken in any order. First
  // the vertices' distances to the segment: in a planner's blocked queries a vertex is nearly always
  // what comes within the distance.
  for (const Vec2& p : ccw)
    if (!(point_segment_distance(p, a, b) > distance)) return false;
  bool a_inside = true;
  for (size_t i = 0, n = ccw.size(); i < n; ++i) {
    const Vec2& p = ccw[i];
    const Vec2& q = ccw[(i + 1) % n];
    if (!(point_segment_distance(a, p, q) > distance && point_segment_distance(b, p, q) > distance))
      return false;
    if (segments_intersect(a, b, p, q)) return false;
    if (orient(p, q, a) < 0.0) a_inside = false;
  }
  return !a_inside;
}

EdgeLines edge_lines(const std::vector<Vec2>& ccw) {
  EdgeLines lines;
  for (std::size_t k = 0; k < ccw.size(); ++k) {
    lines.normals.push_back(outward_normal(ccw, k));
    lines.offsets.push_back(lines.normals.back().dot(ccw[k]));
    lines.scale = std::max({lines.scale, std::abs(ccw[k].x()), std::abs(ccw[k].y())});
  }
  return lines;
}

SegmentProbe segment_probe(const Vec2& a, const Vec2& b, double distance) {
  SegmentProbe probe;
  probe.a = a;
  probe.b = b;
  const double magnitude = 1.0 + std::max({std::abs(a.x()), std::abs(a.y()), std::abs(b.x()), std::abs(b.y()),
                                           std::abs(distance)});
  probe.need = distance + 1e-9 * magnitude;
  if (a != b) {
    const Vec2 e = b - a;
    probe.normal = Vec2(e.y(), -e.x()).normalized();
    probe.offset = probe.normal.dot(a);
  }
  return probe;
}

// The separating-axis test over all edge normals decides overlap; for separated convex polygons
// the least vertex-to-edge distance (either way round) is their distance.
double convex_polygons_signed_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  // Only an overlap needs the least depth; a separating axis (depth <= 0) decides the rest.
  const double depth = convex_penetration_depth(a, b, 0.0);
  if (depth > 0.0) return -depth;
  return std::sqrt(std::min(vertex_edge_squared_distance(a, b), vertex_edge_squared_distance(b, a)));
}

bool convex_polygons_separated(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  return convex_penetration_depth(a, b) < 0.0;
}

double signed_distance(const ConvexPart& part, const Circle& disk) {
  if (part.circle) return (part.circle->center - disk.center).norm() - disk.radius - part.circle->radius;
  return convex_polygon_signed_distance(part.polygon, disk.center) - disk.radius;
}

double signed_distance(const std::vector<Vec2>& ccw, const ConvexPart& part) {
  if (part.circle) return convex_polygon_signed_distance(ccw, part.circle->center) - part.circle->radius;
  return convex_polygons_signed_distance(ccw, part.polygon);
}

double signed_distance(const ConvexPart& a, const ConvexPart& b) {
  if (a.circle) return signed_distance(b, *a.circle);
  return signed_distance(a.polygon, b);
}

double shape_signed_distance(const Shape& shape, const Vec2& p) {
  if (const auto* circle = std::get_if<Circle>(&shape)) return (p - circle->center).norm() - circle->radius;
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    // Box frame: the classic rectangle SDF.
    const Vec2 d = p - box->center;
    const Vec2 u = heading_vector(box->heading);
    const Vec2 local(std::abs(d.dot(u)), std::abs(cross(u, d)));
    const Vec2 q = local - Vec2(0.5 * box->length, 0.5 * box->width);
    return q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0);
  }
  const auto& v = std::get<Polygon>(shape).vertices;
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = v.size(); i < n; ++i)
    nearest = std::min(nearest, point_segment_distance(p, v[i], v[(i + 1) % n]));
  return polygon_contains(v, p) ? -nearest : nearest;
}

}  // namespace amrrt::geometry
