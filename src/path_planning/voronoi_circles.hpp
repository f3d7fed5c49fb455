#pragma once
// Boost.Polygon's Voronoi builder with two kinds of circle event in closed form (internal to
// voronoi_points.cpp). Boost's lazy arithmetic works on absolute coordinates, so most circles
// through a corner of the boundary miss its 64-ulp bound and are recomputed in exact arithmetic:
// those tangent to a segment elsewhere (the commonest vertex of a diagram of polygon rings) took
// half of voronoi_graph()'s instructions on the obstacle scene, the zero circles at the corners
// themselves another 9 %. A circle through a corner touches the corner's own edge there, which gives a
// formula without cancellation; its error is tracked with Boost's own robust types, and Boost forms the
// circle as before whenever the bound is missed or the case is another.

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

/// The circle through `point`, an end of exactly one of the segments `site2` and `site3` (A, the
/// other B), tangent to the lines of both and right of both as directed, as Boost forms it. It
/// touches A at `point`, so its centre is c = p + k (a_y, -a_x), with a = A's direction, b = B's,
/// q = B's start: k = -cross(b, p - q) / (|a||b| - a.b), written (|a||b| + a.b) / cross(a, b)^2
/// when a.b > 0. False, `circle` untouched, in any other case or past Boost's error bound.
template <typename Site, typename Circle>
bool tangent_at_end(const Site& point, const Site& site2, const Site& site3, Circle& circle) {
  using Fpt = bpd::robust_fpt<double>;
  using Dif = bpd::robust_dif<Fpt>;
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
  const auto length2 = [](std::int64_t x, std::int64_t y) {
    return Fpt(
        static_cast<double>(x) * static_cast<double>(x) + static_cast<double>(y) * static_cast<double>(y),
        2.0);
  };
  const Fpt a2 = length2(ax, ay), lengths = (a2 * length2(bx, by)).sqrt();
  Fpt k;
  if (dot.fpv() <= 0.0) {
    k = -side / (lengths - dot);
  } else {
    const Fpt cross(BoostPredicates::robust_cross_product(ax, ay, bx, by), 1.0);
    if (cross.fpv() == 0.0) return false;  // parallel and alike: no such circle
    k = -side * (lengths + dot) / (cross * cross);
  }
  Dif x, y;
  x += Fpt(point.x());
  x += k * Fpt(static_cast<double>(ay));
  y += Fpt(point.y());
  y -= k * Fpt(static_cast<double>(ax));
  Dif lower_x = x;
  lower_x += k * a2.sqrt();
  if (x.dif().ulp() > BoostPredicates::ULPS || y.dif().ulp() > BoostPredicates::ULPS ||
      lower_x.dif().ulp() > BoostPredicates::ULPS)
    return false;
  circle = Circle(x.dif().fpv(), y.dif().fpv(), lower_x.dif().fpv());
  return true;
}

/// Boost's lazy circle formation, with at_corner() and tangent_at_end() first for (point, segment,
/// segment) circles.
template <typename Site, typename Circle>
class CircleFormation : public BoostPredicates::lazy_circle_formation_functor<Site, Circle> {
  using Lazy = BoostPredicates::lazy_circle_formation_functor<Site, Circle>;

 public:
  void pss(const Site& point, const Site& site2, const Site& site3, int point_index, Circle& circle) {
    if (!at_corner(point, site2, site3, circle) && !tangent_at_end(point, site2, site3, circle))
      Lazy::pss(point, site2, site3, point_index, circle);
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
