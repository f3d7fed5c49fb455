#pragma once
// Boost.Polygon's Voronoi builder with three kinds of circle event in closed form (internal to
// voronoi_points.cpp). Boost's lazy arithmetic works on absolute coordinates, so most circles
// through a corner of the boundary miss its 64-ulp bound and are recomputed in exact arithmetic:
// those tangent to a segment elsewhere (the commonest vertex of a diagram of polygon rings) took
// half of voronoi_graph()'s instructions on the obstacle scene, the zero circles at the corners
// themselves another 9 %. A circle through a corner touches the corner's own edge there, which gives a
// formula without cancellation; its error is tracked with Boost's own robust types, and Boost forms the
// circle as before whenever the bound is missed or the case is another. The same holds for a circle
// through two corners tangent to the edge of one of them, the commonest exact case left (1.6 M
// instructions on obstacle), edges along an axis aside (see through_end).

#include <boost/polygon/voronoi.hpp>
#include <cstdint>

namespace amrrt::voronoi_detail {

namespace bpd = boost::polygon::detail;
using VoronoiTraits = bpd::voronoi_ctype_traits<int>;
using BoostPredicates = bpd::voronoi_predicates<VoronoiTraits>;

/// True when `point` is an end of segment `s`.
template <typename Site>
bool is_end(const Site& point, const Site& s) {
  return point.point0() == s.point0() || point.point0() == s.point1();
}

/// The circle through `point`, an end of both segments (a corner of a ring) that are not collinear,
/// tangent to the lines of both: the point itself (radius 0), exactly. False, `circle` untouched,
/// in any other case.
template <typename Site, typename Circle>
bool at_corner(const Site& point, const Site& site2, const Site& site3, Circle& circle) {
  if (!is_end(point, site2) || !is_end(point, site3)) return false;
  const auto far_end = [&point](const Site& s) {
    return s.point0() == point.point0() ? s.point1() : s.point0();
  };
  const auto u = far_end(site2), v = far_end(site3);
  if (BoostPredicates::robust_cross_product(std::int64_t{u.x()} - point.x(), std::int64_t{u.y()} - point.y(),
                                            std::int64_t{v.x()} - point.x(),
                                            std::int64_t{v.y()} - point.y()) == 0.0)
    return false;
  circle = Circle(point.x(), point.y(), point.x());
  return true;
}

/// x^2 + y^2 in doubles with its error bound (in epsilons, as Boost's robust types keep it).
inline bpd::robust_fpt<double> squared_length(std::int64_t x, std::int64_t y) {
  return {static_cast<double>(x) * static_cast<double>(x) + static_cast<double>(y) * static_cast<double>(y),
          2.0};
}

/// The circle of centre p + k (a_y, -a_x) and radius `radius` into `circle`, when Boost's bound holds
/// for each of its values (its error tracked from those of `k` and `radius`).
template <typename Site, typename Circle>
bool on_normal(const Site& p, const bpd::robust_fpt<double>& k, std::int64_t ax, std::int64_t ay,
               const bpd::robust_fpt<double>& radius, Circle& circle) {
  using Fpt = bpd::robust_fpt<double>;
  bpd::robust_dif<Fpt> x, y;
  x += Fpt(p.x());
  x += k * Fpt(static_cast<double>(ay));
  y += Fpt(p.y());
  y -= k * Fpt(static_cast<double>(ax));
  bpd::robust_dif<Fpt> lower_x = x;
  lower_x += radius;
  if (x.dif().ulp() > BoostPredicates::ULPS || y.dif().ulp() > BoostPredicates::ULPS ||
      lower_x.dif().ulp() > BoostPredicates::ULPS)
    return false;
  circle = Circle(x.dif().fpv(), y.dif().fpv(), lower_x.dif().fpv());
  return true;
}

/// The circle through `point`, an end of exactly one of the segments `site2` and `site3` (A, the
/// other B), tangent to the lines of both and right of both as directed, as Boost forms it. It
/// touches A at `point`, so its centre is c = p + k (a_y, -a_x), with a = A's direction, b = B's,
/// q = B's start: k = -cross(b, p - q) / (|a||b| - a.b), written (|a||b| + a.b) / cross(a, b)^2
/// when a.b > 0. False, `circle` untouched, in any other case or past Boost's error bound.
template <typename Site, typename Circle>
bool tangent_at_end(const Site& point, const Site& site2, const Site& site3, Circle& circle) {
  using Fpt = bpd::robust_fpt<double>;
  const bool on2 = is_end(point, site2);
  if (on2 == is_end(point, site3)) return false;
  const Site& a = on2 ? site2 : site3;
  const Site& b = on2 ? site3 : site2;
  const std::int64_t ax = std::int64_t{a.x1()} - a.x0(), ay = std::int64_t{a.y1()} - a.y0();
  const std::int64_t bx = std::int64_t{b.x1()} - b.x0(), by = std::int64_t{b.y1()} - b.y0();
  const Fpt side(BoostPredicates::robust_cross_product(bx, by, std::int64_t{point.x()} - b.x0(),
                                                       std::int64_t{point.y()} - b.y0()),
                 1.0);
  if (side.fpv() >= 0.0) return false;  // the point on B's line or left of it: Boost's general case
  const Fpt dot(BoostPredicates::robust_cross_product(ax, -ay, by, bx), 1.0);
  const Fpt a2 = squared_length(ax, ay), lengths = (a2 * squared_length(bx, by)).sqrt();
  Fpt k;
  if (dot.fpv() <= 0.0) {
    k = -side / (lengths - dot);
  } else {
    const Fpt cross(BoostPredicates::robust_cross_product(ax, ay, bx, by), 1.0);
    if (cross.fpv() == 0.0) return false;  // parallel and alike: no such circle
    k = -side * (lengths + dot) / (cross * cross);
  }
  return on_normal(point, k, ax, ay, k * a2.sqrt(), circle);
}

/// The circle through the points `p` and `q`, tangent to the line of segment `s` of which `p` is an
/// end, as Boost forms it: it touches the line at `p`, so its centre is c = p + k (a_y, -a_x), with
/// a = s's direction and d = q - p: k = |d|^2 / (2 cross(d, a)), a quotient of two roundings of exact
/// integers, no cancellation but in the sums for c. False, `circle` untouched, when `q` is on the line, `s`
/// is axis-aligned, or past Boost's error bound. Such a circle is a vertex of the graph only where a fourth
/// site is as near.
template <typename Site, typename Circle>
bool through_end(const Site& p, const Site& q, const Site& s, Circle& circle) {
  using Fpt = bpd::robust_fpt<double>;
  const std::int64_t ax = std::int64_t{s.x1()} - s.x0(), ay = std::int64_t{s.y1()} - s.y0();
  const std::int64_t dx = std::int64_t{q.x()} - p.x(), dy = std::int64_t{q.y()} - p.y();
  // An axis-aligned segment is left to Boost: on grid maps a fourth site is often as near (corners on
  // one circle), and the circle is then a graph vertex, whose position stays Boost's to the bit.
  if (ax == 0 || ay == 0) return false;
  const double across = BoostPredicates::robust_cross_product(dx, dy, ax, ay);
  if (across == 0.0) return false;
  const Fpt k = squared_length(dx, dy) / Fpt(2.0 * across, 1.0);
  const Fpt radius = k * squared_length(ax, ay).sqrt();
  return on_normal(p, k, ax, ay, across > 0.0 ? radius : -radius, circle);
}

/// Boost's lazy circle formation, with at_corner() and tangent_at_end() first for (point, segment,
/// segment) circles and through_end() for (point, point, segment) ones where a point ends the segment.
template <typename Site, typename Circle>
class CircleFormation : public BoostPredicates::lazy_circle_formation_functor<Site, Circle> {
  using Lazy = BoostPredicates::lazy_circle_formation_functor<Site, Circle>;

 public:
  void pss(const Site& point, const Site& site2, const Site& site3, int point_index, Circle& circle) {
    if (!at_corner(point, site2, site3, circle) && !tangent_at_end(point, site2, site3, circle))
      Lazy::pss(point, site2, site3, point_index, circle);
  }
  void pps(const Site& site1, const Site& site2, const Site& segment, int segment_index, Circle& circle) {
    const bool first = is_end(site1, segment);
    if (first == is_end(site2, segment) ||
        !(first ? through_end(site1, site2, segment, circle) : through_end(site2, site1, segment, circle)))
      Lazy::pps(site1, site2, segment, segment_index, circle);
  }
};

/// Boost's predicates with CircleFormation.
struct VoronoiPredicates : BoostPredicates {
  template <typename Site, typename Circle>
  using circle_formation_predicate = BoostPredicates::circle_formation_predicate<
      Site, Circle, BoostPredicates::circle_existence_predicate<Site>, CircleFormation<Site, Circle>>;
};

using VoronoiBuilder = boost::polygon::voronoi_builder<int, VoronoiTraits, VoronoiPredicates>;

}  // namespace amrrt::voronoi_detail
