#include "path_optimization/field_raster.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "geometry/planar_distance.hpp"

namespace amrrt::detail {

void Raster::mark_segment(const Vec2& a, const Vec2& b) {
  const auto [j0, j1] = span(std::min(a.y(), b.y()), std::max(a.y(), b.y()), origin.y(), ny);
  tick(static_cast<std::size_t>(std::max(1, j1 - j0 + 1)));
  for (int j = j0; j <= j1; ++j) {
    const double y_lo = origin.y() + (j - 0.5) * h, y_hi = y_lo + h;
    double t0 = 0.0, t1 = 1.0;
    const double dy = b.y() - a.y();
    if (dy != 0.0) {
      const double ta = (y_lo - a.y()) / dy, tb = (y_hi - a.y()) / dy;
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    if (t0 > t1) t0 = t1 = std::clamp(t0, 0.0, 1.0);  // grazing the slab: its nearest end
    const double xa = a.x() + t0 * (b.x() - a.x()), xb = a.x() + t1 * (b.x() - a.x());
    const auto [i0, i1] = span(std::min(xa, xb), std::max(xa, xb), origin.x(), nx);
    for (int i = i0; i <= i1; ++i) boundary[index(i, j)] = 1;
    tick(static_cast<std::size_t>(std::max(0, i1 - i0 + 1)));
  }
}

void Raster::add_polygon(const std::vector<Vec2>& v) {
  double y_lo = v[0].y(), y_hi = v[0].y();
  for (size_t k = 0; k < v.size(); ++k) {
    mark_segment(v[k], v[(k + 1) % v.size()]);
    y_lo = std::min(y_lo, v[k].y());
    y_hi = std::max(y_hi, v[k].y());
  }
  const int j0 = static_cast<int>(std::clamp(std::ceil((y_lo - origin.y()) / h), 0.0, double(ny)));
  const int j1 = static_cast<int>(std::clamp(std::floor((y_hi - origin.y()) / h), -1.0, double(ny - 1)));
  if (j1 < j0) return;
  std::vector<std::vector<double>> crossings(static_cast<size_t>(j1 - j0 + 1));
  for (size_t k = 0; k < v.size(); ++k) {
    const Vec2& a = v[k];
    const Vec2& b = v[(k + 1) % v.size()];
    if (a.y() == b.y()) continue;
    // Half-open in y, so a vertex on a row counts once.
    const double lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
    const int r0 =
        std::max(j0, static_cast<int>(std::clamp(std::ceil((lo - origin.y()) / h), 0.0, double(ny))));
    const int r1 = std::min(
        j1, static_cast<int>(std::clamp(std::ceil((hi - origin.y()) / h) - 1, -1.0, double(ny - 1))));
    tick(static_cast<std::size_t>(std::max(1, r1 - r0 + 1)));
    for (int j = r0; j <= r1; ++j) {
      const double y = origin.y() + j * h;
      if (y < lo || y >= hi) continue;
      crossings[static_cast<size_t>(j - j0)].push_back(a.x() +
                                                       (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
    }
  }
  for (int j = j0; j <= j1; ++j) {
    std::vector<double>& xs = crossings[static_cast<size_t>(j - j0)];
    std::sort(xs.begin(), xs.end());
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int i0 = static_cast<int>(std::clamp(std::ceil((xs[k] - origin.x()) / h), 0.0, double(nx)));
      const int i1 =
          static_cast<int>(std::clamp(std::floor((xs[k + 1] - origin.x()) / h), -1.0, double(nx - 1)));
      if (i0 <= i1)
        std::fill(inside.begin() + static_cast<std::ptrdiff_t>(index(i0, j)),
                  inside.begin() + static_cast<std::ptrdiff_t>(index(i1, j)) + 1, char{1});
      tick(static_cast<std::size_t>(std::max(0, i1 - i0 + 1)));
    }
  }
}

void Raster::add_circle(const Circle& c) {
  const auto [i0, i1] = span(c.center.x() - c.radius, c.center.x() + c.radius, origin.x(), nx);
  const auto [j0, j1] = span(c.center.y() - c.radius, c.center.y() + c.radius, origin.y(), ny);
  tick(1 + static_cast<std::size_t>(std::max(0, i1 - i0 + 1)) *
               static_cast<std::size_t>(std::max(0, j1 - j0 + 1)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const Vec2 p = node(i, j);
      // The square meets the circle when its nearest point is inside and its farthest outside.
      const Vec2 d = (p - c.center).cwiseAbs();
      const double nearest = (d - Vec2::Constant(0.5 * h)).cwiseMax(Vec2::Zero()).norm();
      const double farthest = (d + Vec2::Constant(0.5 * h)).norm();
      if (nearest <= c.radius * (1.0 + 1e-12) && farthest >= c.radius * (1.0 - 1e-12))
        boundary[index(i, j)] = 1;
      if (d.norm() <= c.radius) inside[index(i, j)] = 1;
    }
}

void Raster::add_grid(const OccupancyGrid& g, const Vec2& lo_m, const Vec2& hi_m) {
  const auto cell = [&g](double v, double o, int count) {
    return static_cast<int>(
        std::clamp(std::floor((v - o) / g.resolution), 0.0, static_cast<double>(count - 1)));
  };
  const int x0 = cell(lo_m.x(), g.origin.x(), g.width), x1 = cell(hi_m.x(), g.origin.x(), g.width);
  const int y0 = cell(lo_m.y(), g.origin.y(), g.height), y1 = cell(hi_m.y(), g.origin.y(), g.height);
  for (int y = y0; y <= y1; ++y) {
    tick(static_cast<std::size_t>(x1 - x0 + 1));
    for (int x = x0; x <= x1; ++x) {
      if (!g.is_occupied(x, y)) continue;
      const Vec2 lo = g.origin + g.resolution * Vec2(x, y), hi = lo + Vec2::Constant(g.resolution);
      const auto [i0, i1] = span(lo.x(), hi.x(), origin.x(), nx);
      const auto [j0, j1] = span(lo.y(), hi.y(), origin.y(), ny);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const Vec2 p = node(i, j);
          const bool square_inside = p.x() - 0.5 * h > lo.x() && p.x() + 0.5 * h < hi.x() &&
                                     p.y() - 0.5 * h > lo.y() && p.y() + 0.5 * h < hi.y();
          if (!square_inside) boundary[index(i, j)] = 1;
          if (p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y())
            inside[index(i, j)] = 1;
        }
    }
  }
}

namespace {

/// Lowers `nearest` (row-major over the nx x ny nodes at origin + h (i, j)) to the signed distance
/// of a simple polygon wherever that is within `band`: each edge's exact distance over the nodes of
/// its bounding box grown by the band, negative at the nodes the polygon's own raster has inside.
/// Linear in the band's area along the boundary, not in nodes x vertices. The distances are taken
/// in strips of kStripRows node rows, so that their scratch array stays small on a map-sized polygon.
/// Only the nodes of `clip` are lowered (the polygon's own raster, which signs them, is still taken over
/// its whole grown box, so that its nodes are those of an unclipped splat).
void splat_polygon(const std::vector<Vec2>& v, double band, const Vec2& origin, double h, int nx, int ny,
                   std::vector<double>& nearest, const NodeWindow& clip, Poller* poll) {
  constexpr int kStripRows = 32;
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const auto range = [h](double a, double b, double o, int count) { return node_range(a, b, o, h, count); };
  const auto [i0, i1] = range(lo.x() - band, hi.x() + band, origin.x(), nx);
  const auto [j0, j1] = range(lo.y() - band, hi.y() + band, origin.y(), ny);
  if (i1 < i0 || j1 < j0) return;
  Raster local;  // the polygon alone, over its grown bounding box
  local.nx = i1 - i0 + 1;
  local.ny = j1 - j0 + 1;
  local.origin = origin + h * Vec2(i0, j0);
  local.h = h;
  const size_t count = static_cast<size_t>(local.nx) * local.ny;
  local.boundary.assign(count, 0);
  local.inside.assign(count, 0);
  local.poll = poll;
  local.add_polygon(v);
  // The clip in local node indices.
  const int ci0 = std::max(0, clip.i0 - i0), ci1 = std::min(local.nx - 1, clip.i1 - i0);
  const int cj0 = std::max(0, clip.j0 - j0), cj1 = std::min(local.ny - 1, clip.j1 - j0);
  if (ci1 < ci0 || cj1 < cj0) return;
  const double reach = band + 1e-9 * h;  // the band, with slack for the rounding of the row ranges
  std::vector<double> distance;
  for (int first = cj0; first <= cj1; first += kStripRows) {
    const int last = std::min(cj1 + 1, first + kStripRows) - 1;
    distance.assign(static_cast<size_t>(last - first + 1) * local.nx,
                    std::numeric_limits<double>::infinity());
    for (size_t e = 0; e < v.size(); ++e) {
      const Vec2& a = v[e];
      const Vec2& b = v[(e + 1) % v.size()];
      const auto [a0, a1] =
          range(std::min(a.x(), b.x()) - band, std::max(a.x(), b.x()) + band, local.origin.x(), local.nx);
      const auto [b0, b1] =
          range(std::min(a.y(), b.y()) - band, std::max(a.y(), b.y()) + band, local.origin.y(), local.ny);
      for (int j = std::max(b0, first); j <= std::min(b1, last); ++j) {
        // The nodes of row j within the band of the edge lie within the band (in x) of the part of
        // the edge within the band (in y) of the row: a superset of the capsule's chord, so that a
        // long slanted edge costs its length times the band, not its bounding box.
        const double y = local.origin.y() + j * h, dy = b.y() - a.y();
        double t0 = 0.0, t1 = 1.0;
        if (dy != 0.0) {
          const double ta = (y - reach - a.y()) / dy, tb = (y + reach - a.y()) / dy;
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
          if (t0 > t1) continue;
        }
        const double xa = a.x() + t0 * (b.x() - a.x()), xb = a.x() + t1 * (b.x() - a.x());
        const auto [r0, r1] =
            range(std::min(xa, xb) - reach, std::max(xa, xb) + reach, local.origin.x(), local.nx);
        const int lo_i = std::max({a0, ci0, r0}), hi_i = std::min({a1, ci1, r1});
        if (poll) poll->add(static_cast<std::size_t>(std::max(1, hi_i - lo_i + 1)));
        for (int i = lo_i; i <= hi_i; ++i) {
          double& d = distance[static_cast<size_t>(j - first) * local.nx + i];
          d = std::min(d, point_segment_distance(local.node(i, j), a, b));
        }
      }
    }
    if (poll) poll->add(v.size() + distance.size());
    for (int j = first; j <= last; ++j)
      for (int i = ci0; i <= ci1; ++i) {
        const double d = distance[static_cast<size_t>(j - first) * local.nx + i];
        if (d > band) continue;
        double& best = nearest[static_cast<size_t>(j + j0) * nx + static_cast<size_t>(i + i0)];
        best = std::min(best, local.inside[local.index(i, j)] ? -d : d);
      }
  }
}

}  // namespace

std::pair<Vec2, Vec2> shape_box(const Shape& shape) {
  if (const auto* c = std::get_if<Circle>(&shape))
    return {c->center - Vec2::Constant(c->radius), c->center + Vec2::Constant(c->radius)};
  const std::vector<Vec2> v = shape_vertices(shape);
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

void rasterize(Raster& raster, const Shape& shape) {
  raster.tick(1);
  if (const auto* circle = std::get_if<Circle>(&shape))
    raster.add_circle(*circle);
  else
    raster.add_polygon(shape_vertices(shape));
}

void splat_shape(const Shape& shape, double band, const Vec2& origin, double h, int nx, int ny,
                 std::vector<double>& nearest, const NodeWindow& clip, Poller* poll) {
  if (const auto* polygon = std::get_if<Polygon>(&shape)) {
    splat_polygon(polygon->vertices, band, origin, h, nx, ny, nearest, clip, poll);
    return;
  }
  const Vec2 reach = std::visit(
      [](const auto& s) -> Vec2 {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Circle>) return Vec2::Constant(s.radius);
        if constexpr (std::is_same_v<T, OrientedBox>) {
          const Vec2 u = heading_vector(s.heading);
          return Vec2(0.5 * (s.length * std::abs(u.x()) + s.width * std::abs(u.y())),
                      0.5 * (s.length * std::abs(u.y()) + s.width * std::abs(u.x())));
        }
        return Vec2::Zero();
      },
      shape);
  const Vec2 center = std::holds_alternative<Circle>(shape) ? std::get<Circle>(shape).center
                                                            : std::get<OrientedBox>(shape).center;
  const auto [i0, i1] =
      node_range(center.x() - reach.x() - band, center.x() + reach.x() + band, origin.x(), h, nx);
  const auto [j0, j1] =
      node_range(center.y() - reach.y() - band, center.y() + reach.y() + band, origin.y(), h, ny);
  if (poll) poll->add(1 + static_cast<std::size_t>(std::max(0, i1 - i0 + 1)) * std::max(0, j1 - j0 + 1));
  for (int j = std::max(j0, clip.j0); j <= std::min(j1, clip.j1); ++j)
    for (int i = std::max(i0, clip.i0); i <= std::min(i1, clip.i1); ++i) {
      const Vec2 p = origin + h * Vec2(i, j);
      double& best = nearest[static_cast<size_t>(j) * nx + i];
      best = std::min(best, geometry::shape_signed_distance(shape, p));
    }
}

}  // namespace amrrt::detail
