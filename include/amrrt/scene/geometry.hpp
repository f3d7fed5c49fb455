#pragma once
/// @file
/// Planar geometry value types shared by every stage: points, poses, bounds and the
/// obstacle shapes a scene is made of, with the exact predicates the parsers and the
/// reference shortest path need.
///
/// Units: metres for lengths, radians for angles. Frame: the scene's world frame,
/// x to the right, y up, headings counter-clockwise from +x.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <variant>
#include <vector>

namespace amrrt {

/// A point or vector in the world frame, metres.
using Vec2 = Eigen::Vector2d;

/// z-component of the cross product a x b.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Angle wrapped to [-pi, pi).
inline double wrap_angle(double angle_rad) {
  const double two_pi = 2.0 * M_PI;
  double a = std::fmod(angle_rad + M_PI, two_pi);
  if (a < 0.0) a += two_pi;
  return a - M_PI;
}

/// Unit vector at the given heading (radians).
inline Vec2 heading_vector(double heading_rad) { return {std::cos(heading_rad), std::sin(heading_rad)}; }

/// A planar pose: position in metres, heading in radians (counter-clockwise from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;

  Vec2 position() const { return {x, y}; }
  /// Maps a point given in this pose's body frame (x forward, y left) to the world frame.
  Vec2 to_world(const Vec2& body) const {
    const double c = std::cos(heading), s = std::sin(heading);
    return {x + c * body.x() - s * body.y(), y + s * body.x() + c * body.y()};
  }
};

/// Axis-aligned rectangle [min, max], metres.
struct Bounds2 {
  Vec2 min = Vec2::Zero();
  Vec2 max = Vec2::Zero();

  double width() const { return max.x() - min.x(); }
  double height() const { return max.y() - min.y(); }
  bool contains(const Vec2& p) const {
    return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
  }
};

/// A disk obstacle.
struct Circle {
  Vec2 center = Vec2::Zero();
  double radius = 0.0;  ///< metres, > 0
};

// GCC 12 at -O2 and above reports its members "may be used uninitialized" when a Shape holding
// another alternative is moved (a false positive of its analysis of std::variant storage);
// the diagnostic is located here, so it is silenced here for every user of the header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
/// A rectangle of `length` along its heading and `width` across it, centred at `center`.
struct OrientedBox {
  Vec2 center = Vec2::Zero();
  double length = 0.0;   ///< metres along the heading, > 0
  double width = 0.0;    ///< metres across the heading, > 0
  double heading = 0.0;  ///< radians

  /// Corners in counter-clockwise order.
  std::array<Vec2, 4> corners() const {
    const Vec2 u = heading_vector(heading) * (0.5 * length);
    const Vec2 v = heading_vector(heading + 0.5 * M_PI) * (0.5 * width);
    return {center - u - v, center + u - v, center + u + v, center - u + v};
  }
};
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

/// A simple polygon (convex or not), vertices in either orientation, not repeating the first.
struct Polygon {
  std::vector<Vec2> vertices;
};

/// The shape of a static obstacle.
using Shape = std::variant<Circle, OrientedBox, Polygon>;

/// Twice the signed area: positive for counter-clockwise vertex order.
inline double signed_area2(const std::vector<Vec2>& v) {
  double a = 0.0;
  for (size_t i = 0, n = v.size(); i < n; ++i) a += cross(v[i], v[(i + 1) % n]);
  return a;
}

/// Orientation of the triple: > 0 left turn, < 0 right turn, 0 collinear.
inline double orient(const Vec2& a, const Vec2& b, const Vec2& c) { return cross(b - a, c - a); }

/// True when the closed segments [a, b] and [c, d] share at least one point.
inline bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = orient(c, d, a), d2 = orient(c, d, b), d3 = orient(a, b, c), d4 = orient(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on_segment = [](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on [p, q], given collinear
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on_segment(c, d, a)) || (d2 == 0 && on_segment(c, d, b)) ||
         (d3 == 0 && on_segment(a, b, c)) || (d4 == 0 && on_segment(a, b, d));
}

/// True when no two non-adjacent edges meet, no adjacent edges overlap, and the area is non-zero.
/// Edges are only compared when they pass through a common cell of a grid of about one cell per
/// vertex (each edge is listed in every cell it comes within a rounding slack of), so the cost
/// is near linear unless many edges crowd the same cells.
inline bool is_simple_polygon(const std::vector<Vec2>& v) {
  const size_t n = v.size();
  if (n < 3 || std::abs(signed_area2(v)) <= 0.0) return false;
  for (size_t i = 0; i < n; ++i)
    if (!v[i].allFinite() || v[i] == v[(i + 1) % n]) return false;
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec2 size = hi - lo;  // both > 0: the area is non-zero
  const double count = static_cast<double>(n), cell = std::sqrt(size.x() * size.y() / count);
  const int nx = static_cast<int>(std::clamp(std::ceil(size.x() / cell), 1.0, count));
  const int ny = static_cast<int>(std::clamp(std::ceil(size.y() / cell), 1.0, count));
  const double cw = size.x() / nx, ch = size.y() / ny, slack = 1e-9 * (cw + ch);
  // Clamped in floating point before the cast: a far or non-finite value must not overflow an int.
  const auto cell_index = [](double at, int cells) {
    return at >= 0.0 ? (at < cells - 1 ? static_cast<int>(at) : cells - 1) : 0;
  };
  const auto column = [&](double x) { return cell_index(std::floor((x - lo.x()) / cw), nx); };
  const auto row = [&](double y) { return cell_index(std::floor((y - lo.y()) / ch), ny); };
  // Calls visit(cell) for the cells edge i passes (row by row: the edge clipped to the row's band).
  const auto for_each_cell = [&](size_t i, const auto& visit) {
    const Vec2 &a = v[i], &b = v[(i + 1) % n];
    for (int r = row(std::min(a.y(), b.y()) - slack); r <= row(std::max(a.y(), b.y()) + slack); ++r) {
      double t0 = 0.0, t1 = 1.0;
      if (a.y() != b.y()) {
        const double y0 = lo.y() + r * ch - slack, y1 = lo.y() + (r + 1) * ch + slack;
        const double ta = (y0 - a.y()) / (b.y() - a.y()), tb = (y1 - a.y()) / (b.y() - a.y());
        t0 = std::max(0.0, std::min(ta, tb));
        t1 = std::min(1.0, std::max(ta, tb));
        if (t0 > t1) continue;
      }
      const double x0 = a.x() + t0 * (b.x() - a.x()), x1 = a.x() + t1 * (b.x() - a.x());
      for (int c = column(std::min(x0, x1) - slack); c <= column(std::max(x0, x1) + slack); ++c)
        visit(static_cast<size_t>(r) * nx + c);
    }
  };
  std::vector<std::vector<size_t>> cells(static_cast<size_t>(nx) * ny);
  for (size_t i = 0; i < n; ++i) for_each_cell(i, [&](size_t c) { cells[c].push_back(i); });
  std::vector<size_t> compared_with(n, n);  // the last edge i that edge j was compared with
  for (size_t i = 0; i < n; ++i) {
    bool simple = true;
    for_each_cell(i, [&](size_t c) {
      for (size_t j : cells[c]) {
        if (j <= i || compared_with[j] == i || !simple) continue;
        compared_with[j] = i;
        const Vec2 &a = v[i], &b = v[(i + 1) % n], &cj = v[j], &d = v[(j + 1) % n];
        const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
        if (adjacent) {
          // Adjacent edges share one vertex; they are degenerate only if they fold back on each other.
          const Vec2& shared = (j == i + 1) ? b : a;
          const Vec2& p = (j == i + 1) ? a : b;
          const Vec2& q = (j == i + 1) ? d : cj;
          if (orient(p, shared, q) == 0.0 && (p - shared).dot(q - shared) > 0.0) simple = false;
        } else if (segments_intersect(a, b, cj, d)) {
          simple = false;
        }
      }
    });
    if (!simple) return false;
  }
  return true;
}

/// True for a convex polygon (no reflex vertex); collinear vertices are allowed.
inline bool is_convex_polygon(const std::vector<Vec2>& v) {
  const size_t n = v.size();
  if (n < 3) return false;
  const double sign = signed_area2(v) > 0 ? 1.0 : -1.0;
  for (size_t i = 0; i < n; ++i)
    if (sign * orient(v[i], v[(i + 1) % n], v[(i + 2) % n]) < 0.0) return false;
  return true;
}

/// Convex hull of `points` by Andrew's monotone chain: counter-clockwise, without collinear or
/// repeated vertices, starting at the lowest-x (then lowest-y) point. Fewer than 3 points come
/// back sorted, unchanged otherwise; all-collinear input gives its two extreme points.
inline std::vector<Vec2> convex_hull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (points.size() < 3) return points;
  std::vector<Vec2> hull(2 * points.size());
  size_t k = 0;
  for (const Vec2& p : points) {  // lower chain
    while (k >= 2 && orient(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && orient(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

/// Distance from point p to the closed segment [a, b].
inline double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Even-odd point-in-polygon test (points on the boundary may go either way).
inline bool polygon_contains(const std::vector<Vec2>& v, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, n = v.size(), j = n - 1; i < n; j = i++) {
    if ((v[i].y() > p.y()) != (v[j].y() > p.y()) &&
        p.x() < (v[j].x() - v[i].x()) * (p.y() - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x())
      inside = !inside;
  }
  return inside;
}

/// Vertices of a shape that is a polygon (box corners or polygon vertices); empty for a circle.
inline std::vector<Vec2> shape_vertices(const Shape& shape) {
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    const auto c = box->corners();
    return {c.begin(), c.end()};
  }
  if (const auto* poly = std::get_if<Polygon>(&shape)) return poly->vertices;
  return {};
}

}  // namespace amrrt
