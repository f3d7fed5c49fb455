#pragma once
// The sites of the generalized Voronoi diagram that voronoi_graph() builds (internal to
// voronoi_points.cpp): circles as inscribed polygons, the circle a boundary segment comes from, and
// the free space's boundary rings (which side of a site is free). Coordinates of the rings are in
// Boost.Polygon units (integers), circles in metres.

#include <algorithm>
#include <array>
#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "support/checked_int.hpp"

namespace amrrt::voronoi_detail {

namespace bp = boost::polygon;
using IntPoint = bp::point_data<int>;
using IntSegment = bp::segment_data<int>;

inline constexpr double kCircleChordError = 1e-2;    // metres, max gap between a circle and its polygon
inline constexpr double kMaxCircleChords = 1 << 12;  // chords of all circles together, when 1 cm needs more
inline constexpr double kOnCircleTolerance = 3e-4;   // metres, rounding slack for "lies on the circle"

/// Number of chords of the inscribed polygon that approximates a circle within `chord_error`.
inline int circle_chord_count(double radius, double chord_error) {
  if (radius <= chord_error) return 8;
  return std::max(8, detail::checked_int(std::ceil(M_PI / std::acos(1.0 - chord_error / radius)),
                                         "voronoi_sites: chords of a circle"));
}

/// kCircleChordError, or the error at which the world's circles need about kMaxCircleChords
/// chords in all if that is larger: a circle of radius r needs about pi sqrt(r / (2 e)) chords.
inline double chord_error_for(const CollisionWorld& world) {
  double sum_sqrt_radius = 0.0;
  for (const StaticObstacle& obstacle : world.obstacles())
    if (const auto* circle = std::get_if<Circle>(&obstacle.shape))
      sum_sqrt_radius += std::sqrt(circle->radius);
  const double budget_error = 0.5 * std::pow(M_PI * sum_sqrt_radius / kMaxCircleChords, 2.0);
  return std::max(kCircleChordError, budget_error);
}

inline std::vector<Vec2> circle_polygon(const Circle& c, double chord_error) {
  const int n = circle_chord_count(c.radius, chord_error);
  std::vector<Vec2> ring;
  ring.reserve(n);
  for (int i = 0; i < n; ++i) ring.push_back(c.center + c.radius * heading_vector(2.0 * M_PI * i / n));
  return ring;
}

/// Circle `c` with the band of distances from its centre in which the points of its inscribed
/// polygon lie (the chord distance to the radius, widened by the rounding slack).
struct CircleBand {
  Circle circle;
  double inner, outer;

  CircleBand(const Circle& c, double chord_error)
      : circle(c),
        inner(c.radius * std::cos(M_PI / circle_chord_count(c.radius, chord_error)) - kOnCircleTolerance),
        outer(c.radius + kOnCircleTolerance) {}

  /// True when the segment's end points and midpoint lie in the band.
  bool holds(const Vec2& a, const Vec2& b) const {
    const auto in = [this](const Vec2& p) {
      const double d = (p - circle.center).norm();
      return d >= inner && d <= outer;
    };
    return in(a) && in(b) && in(0.5 * (a + b));
  }
};

/// True when `ring` turns left at every corner and winds once around: strictly convex, so simple. Exact
/// (integer cross products) and linear: the rounded circles, boxes and convex polygons skip
/// is_simple_polygon()'s grid of edges.
inline bool strictly_convex(const std::vector<IntPoint>& ring) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  const auto edge = [&ring, n](std::size_t i) {
    const IntPoint &a = ring[i], &b = ring[(i + 1) % n];
    return std::array<std::int64_t, 2>{std::int64_t{b.x()} - a.x(), std::int64_t{b.y()} - a.y()};
  };
  // Left turns only: the edges' direction angle grows by less than a half turn at each corner, so
  // it passes from the lower half-plane [pi, 2 pi) into the upper one once per winding.
  const auto upper = [](const std::array<std::int64_t, 2>& e) { return e[1] > 0 || (e[1] == 0 && e[0] > 0); };
  std::size_t windings = 0;
  std::array<std::int64_t, 2> previous = edge(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<std::int64_t, 2> e = edge(i);
    if (!(bp::detail::voronoi_predicates<bp::detail::voronoi_ctype_traits<int>>::robust_cross_product(
              previous[0], previous[1], e[0], e[1]) > 0.0))
      return false;
    windings += !upper(previous) && upper(e) ? 1 : 0;
    previous = e;
  }
  return windings == 1;
}

/// The circles in a uniform grid of about one circle per cell (each listed in every cell its
/// bounding box meets), to find the circle a boundary segment comes from in constant time.
class CircleIndex {
 public:
  explicit CircleIndex(const std::vector<CircleBand>& circles) : circles_(circles) {
    if (circles.empty()) return;
    lo_ = circles.front().circle.center, hi_ = lo_;
    for (const CircleBand& c : circles) {
      lo_ = lo_.cwiseMin(c.circle.center - Vec2::Constant(c.outer));
      hi_ = hi_.cwiseMax(c.circle.center + Vec2::Constant(c.outer));
    }
    const Vec2 size = hi_ - lo_;
    const double n = static_cast<double>(circles.size()), cell = std::sqrt(size.x() * size.y() / n);
    nx_ = static_cast<int>(std::clamp(std::ceil(size.x() / cell), 1.0, n));
    ny_ = static_cast<int>(std::clamp(std::ceil(size.y() / cell), 1.0, n));
    inverse_ = Vec2(nx_ / size.x(), ny_ / size.y());
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
    for (std::size_t k = 0; k < circles.size(); ++k) {
      const Vec2 reach = Vec2::Constant(circles[k].outer);
      const Vec2& centre = circles[k].circle.center;
      for (int y = row(centre.y() - reach.y()); y <= row(centre.y() + reach.y()); ++y)
        for (int x = column(centre.x() - reach.x()); x <= column(centre.x() + reach.x()); ++x)
          cells_[static_cast<std::size_t>(y) * nx_ + x].push_back(static_cast<int>(k));
    }
  }

  /// Index of a circle whose band holds the segment, or -1. A segment on a circle's polygon has
  /// its midpoint inside that circle's bounding box.
  int circle_of(const Vec2& a, const Vec2& b) const {
    if (cells_.empty()) return -1;
    const Vec2 mid = 0.5 * (a + b);
    for (int k : cells_[static_cast<std::size_t>(row(mid.y())) * nx_ + column(mid.x())])
      if (circles_[k].holds(a, b)) return k;
    return -1;
  }

 private:
  int column(double x) const {
    return std::clamp(static_cast<int>((x - lo_.x()) * inverse_.x()), 0, nx_ - 1);
  }
  int row(double y) const { return std::clamp(static_cast<int>((y - lo_.y()) * inverse_.y()), 0, ny_ - 1); }

  const std::vector<CircleBand>& circles_;
  Vec2 lo_ = Vec2::Zero(), hi_ = Vec2::Zero(), inverse_ = Vec2::Ones();
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;
};

/// The free space's boundary rings as consecutive runs of the segment list, each with the side
/// free space is on, to tell in constant time on which side of its nearest site a point lies.
/// Coordinates in Boost.Polygon units.
class BoundaryRings {
 public:
  void add_ring(std::size_t first, std::size_t end, bool free_on_left) {
    for (std::size_t s = first; s < end; ++s) {
      previous_.push_back(s == first ? end - 1 : s - 1);
      next_.push_back(s + 1 == end ? first : s + 1);
      free_on_left_.push_back(free_on_left);
      chord_.push_back(kNone);
    }
  }
  /// Segment `s`, inside an obstacle, runs from the start of ring segment `chord` inwards.
  void add_spoke(std::size_t chord) {
    previous_.push_back(previous_[chord]);
    next_.push_back(chord);
    free_on_left_.push_back(false);
    chord_.push_back(chord);
  }
  /// Distance from `p` to the site of `cell` (a segment or one of its end points).
  static double site_distance(const std::vector<IntSegment>& segments, const bp::voronoi_cell<double>& cell,
                              const bp::voronoi_vertex<double>& p) {
    const IntSegment& s = segments[cell.source_index()];
    const Vec2 q(p.x(), p.y()), a = point(s.low()), b = point(s.high());
    if (cell.contains_point())
      return (q - (cell.source_category() == bp::SOURCE_CATEGORY_SEGMENT_START_POINT ? a : b)).norm();
    return point_segment_distance(q, a, b);
  }
  /// True when `p`, nearest to the site of `cell`, lies on the free side of the boundary there.
  bool on_free_side(const std::vector<IntSegment>& segments, const bp::voronoi_cell<double>& cell,
                    const bp::voronoi_vertex<double>& p) const {
    std::size_t s = cell.source_index();
    bool start = cell.source_category() == bp::SOURCE_CATEGORY_SEGMENT_START_POINT;
    if (chord_[s] != kNone) {
      // A spoke: its points are inside the obstacle, but for its outer end (a corner of the ring).
      if (!cell.contains_point() || !start) return false;
      s = chord_[s];
    }
    const double sign = free_on_left_[s] ? 1.0 : -1.0;
    const Vec2 q(p.x(), p.y());
    const auto left_of = [&](std::size_t k) {
      const Vec2 a = point(segments[k].low()), b = point(segments[k].high());
      return sign * cross(b - a, q - a) > 0.0;
    };
    if (!cell.contains_point()) return left_of(s);
    // Nearest to a corner: its normal cone lies outside the free space where the boundary turns
    // towards the free side (a convex corner of the free space), inside where it turns away.
    const std::size_t in = start ? previous_[s] : s, out = start ? s : next_[s];
    const Vec2 u = point(segments[in].low()), v = point(segments[in].high()), w = point(segments[out].high());
    const double turn = sign * cross(v - u, w - v);
    if (turn == 0.0) return left_of(s);
    return turn < 0.0;
  }
  std::size_t previous(std::size_t s) const { return previous_[s]; }
  std::size_t next(std::size_t s) const { return next_[s]; }

 private:
  static Vec2 point(const IntPoint& p) { return {static_cast<double>(p.x()), static_cast<double>(p.y())}; }
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> previous_, next_, chord_;
  std::vector<bool> free_on_left_;
};

}  // namespace amrrt::voronoi_detail
