#include "amrrt/path_optimization/obstacle_distance_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "amrrt/scene/grid_map.hpp"
#include "scene/obstacle_changes.hpp"

namespace amrrt {
namespace {

// Catmull-Rom weights of the four nodes around a cell (at -1, 0, 1, 2) for local t in [0, 1].
std::array<double, 4> catmull_rom(double t) {
  const double t2 = t * t, t3 = t2 * t;
  return {0.5 * (-t3 + 2.0 * t2 - t), 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0), 0.5 * (-3.0 * t3 + 4.0 * t2 + t),
          0.5 * (t3 - t2)};
}
std::array<double, 4> catmull_rom_derivative(double t) {
  const double t2 = t * t;
  return {0.5 * (-3.0 * t2 + 4.0 * t - 1.0), 0.5 * (9.0 * t2 - 10.0 * t), 0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
          0.5 * (3.0 * t2 - 2.0 * t)};
}

// "Far" in squared block units for the transform (finite: the envelope arithmetic subtracts it).
constexpr double kFar = 1e20;
// Nodes per side of the blocks the distance transform runs on (step 2 of the constructor).
constexpr int kBlockNodes = 4;

/// Polls a StopCondition (none: never stops) once per kPollWork units of work (nodes, cells or edges
/// visited), so that the clock is read rarely; throws ObstacleDistanceField::Stopped once it says stop.
class Poller {
 public:
  explicit Poller(const StopCondition* stop = nullptr) : stop_(stop) {}
  void add(std::size_t units) {
    work_ += units;
    if (work_ < kPollWork) return;
    work_ = 0;
    if (stop_ && stop_->should_stop()) throw ObstacleDistanceField::Stopped();
  }

 private:
  static constexpr std::size_t kPollWork = 1 << 14;
  const StopCondition* stop_;
  std::size_t work_ = 0;
};

/// The one-dimensional squared Euclidean distance transform of Felzenszwalb and Huttenlocher
/// ("Distance transforms of sampled functions", 2012): d[q] = min_p (q - p)^2 + f[p], in O(n)
/// by the lower envelope of the parabolas rooted at each p. `v` and `z` are scratch (n, n + 1).
void distance_transform_1d(const double* f, int n, double* d, std::vector<int>& v, std::vector<double>& z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Where the parabola rooted at q starts to lie below the one rooted at p.
  const auto meet = [f](int p, int q) {
    return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s = meet(v[k], q);
    while (s <= z[k]) s = meet(v[--k], q);
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

/// Exact signed distance from p to a circle or an oriented box (negative inside), as
/// CollisionWorld::point_clearance computes it for one obstacle.
double signed_distance(const Shape& shape, const Vec2& p) {
  if (const auto* c = std::get_if<Circle>(&shape)) return (p - c->center).norm() - c->radius;
  const auto& box = std::get<OrientedBox>(shape);
  const Vec2 d = p - box.center;
  const Vec2 u = heading_vector(box.heading);
  const Vec2 local(std::abs(d.dot(u)), std::abs(cross(u, d)));
  const Vec2 q = local - Vec2(0.5 * box.length, 0.5 * box.width);
  return q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0);
}

/// v.assign(n, value), polled as it goes: the first touch of a map-sized array (page faults) takes
/// a large share of a build (0.4 s CPU for 134 MB on the 4096^2 checkerboard).
template <class T>
void assign_polled(std::vector<T>& v, std::size_t n, T value, Poller& poll) {
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  v.clear();
  v.reserve(n);
  while (v.size() < n) {
    const std::size_t k = std::min(kChunk, n - v.size());
    v.insert(v.end(), k, value);
    poll.add(k);
  }
}

/// Node classes of the rasterization: each node owns the square of one cell centred on it.
struct Raster {
  int nx = 0, ny = 0;
  Vec2 origin = Vec2::Zero();
  double h = 1.0;
  std::vector<char> boundary;  // the node's square meets an obstacle's boundary
  std::vector<char> inside;    // the node lies inside an obstacle (closed)
  Poller* poll = nullptr;      // polled as the raster is drawn; null: never stops

  void tick(std::size_t units) {
    if (poll) poll->add(units);
  }

  size_t index(int i, int j) const { return static_cast<size_t>(j) * nx + i; }
  // Node index ranges whose squares meet [lo, hi] along an axis (clamped in floating point).
  std::pair<int, int> span(double lo, double hi, double origin_axis, int count) const {
    const double slack = 1e-9 * h;
    const double a = std::ceil((lo - origin_axis) / h - 0.5 - slack / h);
    const double b = std::floor((hi - origin_axis) / h + 0.5 + slack / h);
    return {static_cast<int>(std::clamp(a, 0.0, static_cast<double>(count))),
            static_cast<int>(std::clamp(b, -1.0, static_cast<double>(count - 1)))};
  }
  Vec2 node(int i, int j) const { return origin + h * Vec2(i, j); }

  // Marks the nodes whose squares the segment [a, b] meets: per row of squares, the segment's
  // part in the row's slab.
  void mark_segment(const Vec2& a, const Vec2& b) {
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

  // Marks the boundary of a simple polygon and the nodes inside it (even-odd crossings per node row).
  void add_polygon(const std::vector<Vec2>& v) {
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

  void add_circle(const Circle& c) {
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

  // Every occupied cell of a grid layer is an obstacle of its own: its four edges are boundary,
  // nodes strictly inside it are inside. Only the cells meeting [lo, hi] (metres; default: all).
  void add_grid(const OccupancyGrid& g, const Vec2& lo_m = Vec2::Constant(-kFar),
                const Vec2& hi_m = Vec2::Constant(kFar)) {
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
};

/// The nodes o + h k (k in [0, count)) that lie in [a, b], as an index range (empty when first > last),
/// clamped in floating point before the int cast.
std::pair<int, int> node_range(double a, double b, double o, double h, int count) {
  return {static_cast<int>(std::clamp(std::ceil((a - o) / h), 0.0, double(count))),
          static_cast<int>(std::clamp(std::floor((b - o) / h), -1.0, double(count - 1)))};
}

/// Nodes [i0, i1] x [j0, j1] (empty when i1 < i0 or j1 < j0).
struct NodeWindow {
  int i0 = 0, j0 = 0, i1 = std::numeric_limits<int>::max(), j1 = std::numeric_limits<int>::max();
};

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

/// The bounding box of a shape, metres.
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

/// Lowers `nearest` to the shape's exact signed distance over the nodes of `clip` within `band` of it
/// (circles and boxes: over the nodes of its bounding box grown by the band).
void splat_shape(const Shape& shape, double band, const Vec2& origin, double h, int nx, int ny,
                 std::vector<double>& nearest, const NodeWindow& clip, Poller* poll = nullptr) {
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
      best = std::min(best, signed_distance(shape, p));
    }
}

/// The exact squared transform of the boundary blocks (rows then columns): each block's squared
/// distance, in blocks, to the nearest block flagged boundary (kFar without one).
void block_transform(const std::vector<char>& boundary, int bx, int by, std::vector<double>& blocks,
                     Poller* poll = nullptr) {
  blocks.resize(boundary.size());
  for (size_t k = 0; k < boundary.size(); ++k) blocks[k] = boundary[k] ? 0.0 : kFar;
  const int n = std::max(bx, by);
  std::vector<double> f(static_cast<size_t>(n)), out(static_cast<size_t>(n)), z(static_cast<size_t>(n) + 1);
  std::vector<int> v(static_cast<size_t>(n));
  for (int j = 0; j < by; ++j) {
    double* row = &blocks[static_cast<size_t>(j) * bx];
    std::copy(row, row + bx, f.begin());
    distance_transform_1d(f.data(), bx, row, v, z);
    if (poll) poll->add(static_cast<std::size_t>(bx));
  }
  for (int i = 0; i < bx; ++i) {
    for (int j = 0; j < by; ++j) f[static_cast<size_t>(j)] = blocks[static_cast<size_t>(j) * bx + i];
    distance_transform_1d(f.data(), by, out.data(), v, z);
    for (int j = 0; j < by; ++j) blocks[static_cast<size_t>(j) * bx + i] = out[static_cast<size_t>(j)];
    if (poll) poll->add(static_cast<std::size_t>(by));
  }
}

/// Least signed distance from p to the grid layer's cells, exact when it is at most `reach` (otherwise
/// some larger value, or infinity). The cells are searched in rings of growing Chebyshev distance k
/// about p's cell (clamped to the grid); every cell of ring k is at least (k - 1) resolutions from p,
/// so the search ends once that exceeds the least distance so far or `reach`.
double grid_nearest(const OccupancyGrid& grid, const Vec2& p, double reach) {
  double best = std::numeric_limits<double>::infinity();
  const double r = grid.resolution;
  const auto cell = [&](double v, double o, int count) {
    return static_cast<int>(std::clamp(std::floor((v - o) / r), 0.0, static_cast<double>(count - 1)));
  };
  const int cx = cell(p.x(), grid.origin.x(), grid.width), cy = cell(p.y(), grid.origin.y(), grid.height);
  const auto take = [&](int x, int y) {
    if (!grid.is_occupied(x, y)) return;
    const Vec2 q = (p - grid.origin - r * Vec2(x + 0.5, y + 0.5)).cwiseAbs() - Vec2::Constant(0.5 * r);
    best = std::min(best, q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0));
  };
  const int rings = std::max({cx, cy, grid.width - 1 - cx, grid.height - 1 - cy});
  for (int k = 0; k <= rings; ++k) {
    if (k > 0 && (k - 1) * r > std::min(best, reach)) break;
    const int x0 = std::max(0, cx - k), x1 = std::min(grid.width - 1, cx + k);
    for (const int y : {cy - k, cy + k}) {  // the ring's top and bottom rows
      if (y < 0 || y >= grid.height || (k == 0 && y != cy)) continue;
      for (int x = x0; x <= x1; ++x) take(x, y);
      if (k == 0) break;
    }
    for (int y = std::max(0, cy - k + 1); y <= std::min(grid.height - 1, cy + k - 1); ++y) {  // its sides
      if (cx - k >= 0) take(cx - k, y);
      if (cx + k < grid.width) take(cx + k, y);
    }
  }
  return best;
}

}  // namespace

/// Step 3 of the constructor for one node (see there): its value from what steps 1 and 2 found.
struct ObstacleDistanceField::NodeValue {
  Vec2 origin;
  double h, band;
  Bounds2 bounds;
  int bx;
  const std::vector<double>& blocks;
  const OccupancyGrid* grid;
  // Every obstacle boundary point lies in a boundary block, within half a block diagonal
  // H / sqrt(2) of its centre (H = kBlockNodes h), and every boundary block holds one; a node lies
  // within (kBlockNodes - 1) h / sqrt(2) of its own block's centre. So the block distance D (times H)
  // is within kBlockError = (2 kBlockNodes - 1) h / sqrt(2) of the node's distance to the nearest
  // boundary.
  double block_error = (2 * kBlockNodes - 1) * h / std::sqrt(2.0);
  double block_size = kBlockNodes * h;
  double beyond_band = std::nextafter(band, std::numeric_limits<double>::infinity());

  // The block distance D in metres (infinity without a boundary block).
  double block_metres(double block) const {
    return block >= kFar ? std::numeric_limits<double>::infinity() : std::sqrt(block) * block_size;
  }

  // The value of node (i, j) whose least splatted distance is `nearest`; `exact` says whether it was
  // sampled exactly.
  double operator()(int i, int j, double nearest, bool inside, bool& exact) const {
    const Vec2 p = origin + h * Vec2(i, j);
    const double walls = std::min(
        {p.x() - bounds.min.x(), p.y() - bounds.min.y(), bounds.max.x() - p.x(), bounds.max.y() - p.y()});
    return (*this)(p, walls,
                   block_metres(blocks[static_cast<size_t>(j / kBlockNodes) * bx + i / kBlockNodes]), nearest,
                   inside, exact);
  }

  // The same at node position p, with its wall distance and block distance D (metres) given.
  double operator()(const Vec2& p, double walls, double boundary, double nearest, bool inside,
                    bool& exact) const {
    const bool near = boundary - block_error <= band;
    double value = std::min(walls, nearest);
    if (grid && near) value = std::min(value, grid_nearest(*grid, p, boundary + block_error));
    exact = value <= band || std::abs(walls) <= band;
    if (exact) return value;
    // Beyond the band (the exact value is), so is the value: the bound still holds. Outside
    // the obstacles the least distance found is an upper bound of the clearance, so the
    // smaller of it and D is as close as D (and exact where a distance that near was found).
    const double estimate = inside ? boundary : std::min(boundary, value);
    const double far = std::max(estimate, beyond_band);
    return std::min(walls, inside ? -far : far);
  }
};

ObstacleDistanceField::ObstacleDistanceField(const CollisionWorld& world, double resolution_m, double band_m,
                                             bool updatable, const StopCondition& stop)
    : resolution_(resolution_m), band_(band_m), bounds_(world.bounds()), updatable_(updatable) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    throw std::invalid_argument("ObstacleDistanceField: resolution must be positive and finite");
  if (!(band_m > 0.0)) throw std::invalid_argument("ObstacleDistanceField: band must be positive");
  constexpr int kPadding = 2;
  const Bounds2& b = world.bounds();
  const double cells_x = std::ceil(b.width() / resolution_m), cells_y = std::ceil(b.height() / resolution_m);
  if ((cells_x + 2 * kPadding + 1) * (cells_y + 2 * kPadding + 1) > 4e7)
    throw std::invalid_argument("ObstacleDistanceField: resolution too fine for the bounds (over 4e7 nodes)");
  nx_ = static_cast<int>(cells_x) + 2 * kPadding + 1;
  ny_ = static_cast<int>(cells_y) + 2 * kPadding + 1;
  origin_ = b.min - Vec2::Constant(kPadding * resolution_m);
  const size_t nodes = static_cast<size_t>(nx_) * ny_;
  Poller poll(&stop);
  if (stop.should_stop()) throw Stopped();

  // 1. Rasterize the obstacles: boundary squares and inside nodes, in time linear in their area.
  Raster raster;
  raster.nx = nx_;
  raster.ny = ny_;
  raster.origin = origin_;
  raster.h = resolution_m;
  assign_polled(raster.boundary, nodes, char{0}, poll);
  assign_polled(raster.inside, nodes, char{0}, poll);
  raster.poll = &poll;
  for (const StaticObstacle& obstacle : world.obstacles()) rasterize(raster, obstacle.shape);
  if (world.occupancy()) raster.add_grid(*world.occupancy());
  raster.poll = nullptr;
  // Boundaries beyond the grid are not rasterized: inside an obstacle reaching past the grid's
  // outer ring the ring stands in for them (the depth is then capped at the distance to the ring).
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; i += (j == 0 || j == ny_ - 1 || i == nx_ - 1) ? 1 : nx_ - 1)
      if (raster.inside[raster.index(i, j)]) raster.boundary[raster.index(i, j)] = 1;

  // 2. Distance to the nearest boundary square, on blocks of kBlockNodes x kBlockNodes nodes: a block
  // is boundary when one of its squares is, and the exact squared transform of the boundary blocks
  // (rows then columns) gives each block's distance, in blocks, to the nearest boundary block. Only
  // nodes beyond the band take it (the band's values are exact), so a transform of every node would
  // buy precision nobody reads at kBlockNodes^2 times the cost.
  bx_ = (nx_ + kBlockNodes - 1) / kBlockNodes;
  by_ = (ny_ + kBlockNodes - 1) / kBlockNodes;
  std::vector<char> block_boundary(static_cast<size_t>(bx_) * by_, 0);
  for (int j = 0; j < ny_; ++j) {
    const char* row = &raster.boundary[raster.index(0, j)];
    char* flags = &block_boundary[static_cast<size_t>(j / kBlockNodes) * bx_];
    static_assert(kBlockNodes == sizeof(std::uint32_t), "a block's row is read as one word");
    int c = 0;
    for (; (c + 1) * kBlockNodes <= nx_; ++c) {  // the whole blocks' rows, a word each
      std::uint32_t word;
      std::memcpy(&word, row + c * kBlockNodes, sizeof word);
      flags[c] |= word != 0;
    }
    for (int i = c * kBlockNodes; i < nx_; ++i) flags[c] |= row[i];
  }
  std::vector<double> blocks;
  block_transform(block_boundary, bx_, by_, blocks, &poll);

  // 3. Nodes within the band get exact values: for circles and boxes by splatting each one's
  // closed-form signed distance over the nodes of its bounding box grown by the band (any obstacle
  // nearer than the band is then among those taken), for grid layer cells by the cells within
  // D + kBlockError of the node (the nearest one is among them), and for polygons by splatting each
  // edge's distance over its nodes within the band (signed by the polygon's own raster). A value so
  // found within the band is exact (every obstacle that near was taken). The rest take +-D (the
  // sign from the inside raster), kept beyond the band, or the exact wall distance when smaller.
  // The least signed distance found so far per node: in values_ itself unless it is kept for updates.
  std::vector<double>& nearest = updatable ? nearest_ : values_;
  assign_polled(nearest, nodes, std::numeric_limits<double>::infinity(), poll);
  for (const StaticObstacle& obstacle : world.obstacles())
    splat_shape(obstacle.shape, band_m, origin_, resolution_m, nx_, ny_, nearest, NodeWindow{}, &poll);
  if (updatable) {
    assign_polled(values_, nodes, 0.0, poll);
    assign_polled(exact_, nodes, char{0}, poll);
  }
  const NodeValue value{origin_, resolution_m, band_m, b, bx_, blocks, world.occupancy().get()};
  std::vector<double> block_row(static_cast<size_t>(bx_));  // D in metres along the row's blocks
  for (int j = 0; j < ny_; ++j) {
    poll.add(static_cast<std::size_t>(nx_));
    if (j % kBlockNodes == 0)
      for (int c = 0; c < bx_; ++c)
        block_row[static_cast<size_t>(c)] =
            value.block_metres(blocks[static_cast<size_t>(j / kBlockNodes) * bx_ + c]);
    const double y = origin_.y() + resolution_m * j;
    const double walls_y = std::min(y - b.min.y(), b.max.y() - y);
    for (int i = 0; i < nx_; ++i) {
      const size_t k = static_cast<size_t>(j) * nx_ + i;
      const double x = origin_.x() + resolution_m * i;
      const double walls = std::min({x - b.min.x(), walls_y, b.max.x() - x});
      bool exact = false;
      values_[k] = value(Vec2(x, y), walls, block_row[static_cast<size_t>(i / kBlockNodes)], nearest[k],
                         raster.inside[k], exact);
      exact_nodes_ += exact;
      if (updatable) exact_[k] = exact;
    }
  }
  updated_nodes_ = nodes;
  if (updatable) {
    boundary_ = std::move(raster.boundary);
    inside_ = std::move(raster.inside);
    block_boundary_ = std::move(block_boundary);
    blocks_ = std::move(blocks);
  }
}

void ObstacleDistanceField::update(const CollisionWorld& from, const CollisionWorld& to) {
  const auto rebuild = [&] { *this = ObstacleDistanceField(to, resolution_, band_, true); };
  const Bounds2& b = to.bounds();
  if (!updatable_ || !std::isfinite(band_) || b.min != bounds_.min || b.max != bounds_.max ||
      from.occupancy() != to.occupancy())
    return rebuild();
  const detail::ObstacleChanges changes = detail::obstacle_changes(from.obstacles(), to.obstacles());
  std::vector<std::pair<Vec2, Vec2>> boxes;
  for (const std::size_t k : changes.removed) boxes.push_back(shape_box(from.obstacles()[k].shape));
  for (const std::size_t k : changes.added) boxes.push_back(shape_box(to.obstacles()[k].shape));
  updated_nodes_ = 0;
  if (boxes.empty()) return;
  const double h = resolution_;
  const auto window = [&](const Vec2& lo, const Vec2& hi) {
    const auto [i0, i1] = node_range(lo.x(), hi.x(), origin_.x(), h, nx_);
    const auto [j0, j1] = node_range(lo.y(), hi.y(), origin_.y(), h, ny_);
    return NodeWindow{i0, j0, i1, j1};
  };
  const auto area = [](const NodeWindow& w) {
    return w.i1 < w.i0 || w.j1 < w.j0 ? 0.0 : double(w.i1 - w.i0 + 1) * double(w.j1 - w.j0 + 1);
  };
  // The nodes whose raster (the squares a changed obstacle meets, the nodes inside it) and whose
  // splatted distances (within the band of one) may change: their boxes grown by a cell, and by the
  // band and a cell.
  std::vector<NodeWindow> raster_windows, splat_windows;
  double covered = 0.0;
  for (const auto& [lo, hi] : boxes) {
    const Vec2 cell = Vec2::Constant(h), reach = Vec2::Constant(band_ + h);
    raster_windows.push_back(window(lo - cell, hi + cell));
    splat_windows.push_back(window(lo - reach, hi + reach));
    covered += area(splat_windows.back());
  }
  // Past half the nodes a build is as cheap.
  if (covered > 0.5 * static_cast<double>(values_.size())) return rebuild();
  const auto metres = [&](const NodeWindow& w, double grow) {
    return Bounds2{origin_ + h * Vec2(w.i0, w.j0) - Vec2::Constant(grow),
                   origin_ + h * Vec2(w.i1, w.j1) + Vec2::Constant(grow)};
  };

  // 1. The raster in the windows, from every obstacle meeting them (writes outside a window repeat
  // what an unchanged obstacle already wrote there).
  Raster raster;
  raster.nx = nx_;
  raster.ny = ny_;
  raster.origin = origin_;
  raster.h = h;
  raster.boundary = std::move(boundary_);
  raster.inside = std::move(inside_);
  std::vector<char> taken(to.obstacles().size(), 0);
  for (const NodeWindow& w : raster_windows)
    for (int j = w.j0; j <= w.j1; ++j)
      for (int i = w.i0; i <= w.i1; ++i)
        raster.boundary[raster.index(i, j)] = raster.inside[raster.index(i, j)] = 0;
  for (const NodeWindow& w : raster_windows) {
    if (area(w) == 0.0) continue;
    const Bounds2 reach = metres(w, h);
    for (const std::size_t k : to.obstacles_meeting(reach))
      if (!taken[k]) {
        taken[k] = 1;
        rasterize(raster, to.obstacles()[k].shape);
      }
    if (to.occupancy()) raster.add_grid(*to.occupancy(), reach.min, reach.max);
    for (int j = w.j0; j <= w.j1; ++j)
      for (int i = w.i0; i <= w.i1; ++i)
        if ((i == 0 || j == 0 || i == nx_ - 1 || j == ny_ - 1) && raster.inside[raster.index(i, j)])
          raster.boundary[raster.index(i, j)] = 1;
  }
  // 2. The boundary blocks the windows meet, and the block transform again (a pass over the blocks).
  for (const NodeWindow& w : raster_windows)
    for (int bj = w.j0 / kBlockNodes; w.j1 >= w.j0 && bj <= w.j1 / kBlockNodes; ++bj)
      for (int bi = w.i0 / kBlockNodes; w.i1 >= w.i0 && bi <= w.i1 / kBlockNodes; ++bi) {
        char flag = 0;
        for (int j = bj * kBlockNodes; j < std::min(ny_, (bj + 1) * kBlockNodes) && !flag; ++j)
          for (int i = bi * kBlockNodes; i < std::min(nx_, (bi + 1) * kBlockNodes); ++i)
            flag |= raster.boundary[raster.index(i, j)];
        block_boundary_[static_cast<size_t>(bj) * bx_ + bi] = flag;
      }
  std::vector<double> blocks;
  block_transform(block_boundary_, bx_, by_, blocks);
  // 3. The splatted distances in the windows, from every obstacle within the band of them.
  for (const NodeWindow& w : splat_windows)
    for (int j = w.j0; j <= w.j1; ++j)
      std::fill(nearest_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(j) * nx_ + w.i0),
                nearest_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(j) * nx_ + w.i1 + 1),
                std::numeric_limits<double>::infinity());
  for (const NodeWindow& w : splat_windows) {
    if (area(w) == 0.0) continue;
    for (const std::size_t k : to.obstacles_meeting(metres(w, band_ + h)))
      splat_shape(to.obstacles()[k].shape, band_, origin_, h, nx_, ny_, nearest_, w);
  }
  // 4. The values of the nodes in the windows and in the blocks whose distance changed.
  const NodeValue value{origin_, h, band_, bounds_, bx_, blocks, to.occupancy().get()};
  const auto recompute = [&](int i, int j) {
    const size_t k = static_cast<size_t>(j) * nx_ + i;
    bool exact = false;
    values_[k] = value(i, j, nearest_[k], raster.inside[k], exact);
    exact_nodes_ = exact_nodes_ - exact_[k] + exact;
    exact_[k] = exact;
    ++updated_nodes_;
  };
  for (const std::vector<NodeWindow>* windows : {&raster_windows, &splat_windows})
    for (const NodeWindow& w : *windows)
      for (int j = w.j0; j <= w.j1; ++j)
        for (int i = w.i0; i <= w.i1; ++i) recompute(i, j);
  for (int bj = 0; bj < by_; ++bj)
    for (int bi = 0; bi < bx_; ++bi) {
      const size_t c = static_cast<size_t>(bj) * bx_ + bi;
      if (blocks[c] == blocks_[c]) continue;
      for (int j = bj * kBlockNodes; j < std::min(ny_, (bj + 1) * kBlockNodes); ++j)
        for (int i = bi * kBlockNodes; i < std::min(nx_, (bi + 1) * kBlockNodes); ++i) recompute(i, j);
    }
  blocks_ = std::move(blocks);
  boundary_ = std::move(raster.boundary);
  inside_ = std::move(raster.inside);
}

double ObstacleDistanceField::distance(const Vec2& p, Vec2* gradient) const {
  // Cells whose four-node stencil lies inside the grid: local coordinates [1, n - 2].
  const Vec2 local = (p - origin_) / resolution_;
  const Vec2 clamped(std::clamp(local.x(), 1.0, nx_ - 2.0), std::clamp(local.y(), 1.0, ny_ - 2.0));
  const int cx = std::min(static_cast<int>(clamped.x()), nx_ - 3);
  const int cy = std::min(static_cast<int>(clamped.y()), ny_ - 3);
  const double tx = clamped.x() - cx, ty = clamped.y() - cy;
  const auto wx = catmull_rom(tx), wy = catmull_rom(ty);
  double value = 0.0;
  Vec2 grad = Vec2::Zero();
  if (gradient) {
    const auto dwx = catmull_rom_derivative(tx), dwy = catmull_rom_derivative(ty);
    for (int j = 0; j < 4; ++j) {
      const double* row = &values_[static_cast<size_t>(cy - 1 + j) * nx_ + (cx - 1)];
      const double along = wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3];
      const double slope = dwx[0] * row[0] + dwx[1] * row[1] + dwx[2] * row[2] + dwx[3] * row[3];
      value += wy[j] * along;
      grad.x() += wy[j] * slope;
      grad.y() += dwy[j] * along;
    }
    grad /= resolution_;
  } else {
    for (int j = 0; j < 4; ++j) {
      const double* row = &values_[static_cast<size_t>(cy - 1 + j) * nx_ + (cx - 1)];
      value += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
  }
  // Beyond the grid: the value at the nearest grid point minus the distance to it.
  const Vec2 outside = (local - clamped) * resolution_;
  const double beyond = outside.norm();
  if (beyond > 0.0) {
    value -= beyond;
    if (gradient) {
      if (local.x() != clamped.x()) grad.x() = 0.0;
      if (local.y() != clamped.y()) grad.y() = 0.0;
      grad -= outside / beyond;
    }
  }
  if (gradient) *gradient = grad;
  return value;
}

}  // namespace amrrt
