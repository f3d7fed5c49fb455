#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <boost/polygon/polygon.hpp>
#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>
#include <vector>

#include "amrrt/scene/geometry.hpp"
#include "path_planning/voronoi_circles.hpp"
#include "path_planning/voronoi_sites.hpp"

namespace amrrt::voronoi_detail {
namespace {

namespace bp = boost::polygon;
using Site = bpd::site_event<int>;
using Circle = bpd::circle_event<double>;
using Segment = bp::segment_data<int>;

/// Signed distance of (x, y) from the line of the directed segment s, positive on its left, in long
/// double: an oracle apart from Boost's arithmetic and the closed form's.
long double signed_distance(const Site& s, long double x, long double y) {
  const long double dx = s.x1() - static_cast<long double>(s.x0()),
                    dy = s.y1() - static_cast<long double>(s.y0());
  return (dx * (y - s.y0()) - dy * (x - s.x0())) / std::hypot(dx, dy);
}

/// Distance in units in the last place between two doubles of the same sign.
double ulps_apart(double a, double b) {
  if (a == b) return 0.0;
  const double scale = std::max(std::abs(a), std::abs(b));
  return std::abs(a - b) / (std::nextafter(scale, INFINITY) - scale);
}

/// A corner `p` of segment A and a segment B elsewhere with p right of it, in a frame offset by up to
/// `offset` units, A and B up to `size` long; one in four directions is axis-aligned, as on a map.
struct Case {
  Site point, a, b;
};

/// A frame of random cases: offset and sizes in units, and the share of them the closed form must take.
struct Frame {
  int offset, size;
  double formed_at_least;  // Boost's lazy bound misses most of them
};

Case random_case(std::mt19937& rng, int offset, int size) {
  std::uniform_int_distribution<int> place(0, offset), span(-size, size), coin(0, 3);
  const auto direction = [&] {
    int x = 0, y = 0;
    while (x == 0 && y == 0) {
      x = span(rng), y = span(rng);
      if (coin(rng) == 0) (coin(rng) < 2 ? x : y) = 0;
    }
    return std::array<int, 2>{x, y};
  };
  while (true) {
    const int px = place(rng), py = place(rng);
    const auto [ax, ay] = direction();
    const Site a = coin(rng) < 2 ? Site(px, py, px + ax, py + ay) : Site(px - ax, py - ay, px, py);
    const auto [bx, by] = direction();
    const int qx = px + span(rng), qy = py + span(rng);
    Site b(qx, qy, qx + bx, qy + by);
    const long double side = signed_distance(b, px, py);
    if (side == 0.0L || Site(px, py) == Site(b.x0(), b.y0()) || Site(px, py) == Site(b.x1(), b.y1()))
      continue;
    if (side > 0.0L) b = Site(b.x1(), b.y1(), b.x0(), b.y0());
    return {Site(px, py), a, b};
  }
}

TEST(VoronoiCircles, TangentAtEndMatchesTheGeometryAndBoostsExactArithmetic) {
  std::mt19937 rng(20261221);
  BoostPredicates::mp_circle_formation_functor<Site, Circle> exact;
  // A 20 m map in 0.1 mm units, one at the far end of Boost's range, and one whose segments are
  // as long as its coordinates are large (circle centres near the origin lose relative accuracy).
  for (const Frame& frame :
       {Frame{200000, 20000, 0.9}, Frame{1 << 30, 1 << 16, 0.9}, Frame{1000, 1000, 0.75}}) {
    const int cases = 4000;
    int formed = 0;
    for (int i = 0; i < cases; ++i) {
      const Case c = random_case(rng, frame.offset, frame.size);
      const bool a_second = i % 2 == 0;  // A as site 2 or as site 3
      const Site& site2 = a_second ? c.a : c.b;
      const Site& site3 = a_second ? c.b : c.a;
      Circle circle;
      if (!tangent_at_end(c.point, site2, site3, circle)) continue;
      ++formed;
      // Through the corner, tangent to both lines, right of both.
      const long double x = circle.x(), y = circle.y(), r = circle.lower_x() - x;
      const long double tolerance = 1e-12L * (std::abs(x) + std::abs(y) + r);
      EXPECT_NEAR(std::hypot(x - c.point.x(), y - c.point.y()), r, tolerance);
      EXPECT_NEAR(signed_distance(c.a, x, y), -r, tolerance);
      EXPECT_NEAR(signed_distance(c.b, x, y), -r, tolerance);
      // Boost's exact circle, within Boost's bound of each coordinate.
      Circle reference;
      exact.pss(c.point, site2, site3, a_second ? 2 : 3, reference);
      EXPECT_LE(ulps_apart(circle.x(), reference.x()), BoostPredicates::ULPS) << frame.offset << " " << i;
      EXPECT_LE(ulps_apart(circle.y(), reference.y()), BoostPredicates::ULPS) << frame.offset << " " << i;
      EXPECT_LE(ulps_apart(circle.lower_x(), reference.lower_x()), BoostPredicates::ULPS)
          << frame.offset << " " << i;
    }
    EXPECT_GE(formed, frame.formed_at_least * cases) << frame.offset;
  }
}

TEST(VoronoiCircles, AtACornerTheCircleIsTheCornerAsInExactArithmetic) {
  std::mt19937 rng(14);
  std::uniform_int_distribution<int> coin(0, 1);
  BoostPredicates::mp_circle_formation_functor<Site, Circle> exact;
  // Boost's exact arithmetic gives the corner itself in a 20 m map (0.1 mm units), within its bound
  // near the end of its range.
  for (const auto& [offset, size, ulps] : std::vector<std::tuple<int, int, double>>{
           {200000, 20000, 0.0}, {1 << 30, 1 << 16, BoostPredicates::ULPS}}) {
    std::uniform_int_distribution<int> place(0, offset), span(-size, size);
    for (int i = 0; i < 2000; ++i) {
      const int px = i % 10 == 0 ? 0 : place(rng), py = place(rng);  // some on the axis, as on a wall
      const int ux = px + span(rng), uy = py + span(rng), vx = px + span(rng), vy = py + span(rng);
      if ((Site(ux, uy) == Site(px, py)) || (Site(vx, vy) == Site(px, py))) continue;
      const Site point(px, py);
      // Either direction of either edge.
      const Site site2 = coin(rng) ? Site(px, py, ux, uy) : Site(ux, uy, px, py);
      const Site site3 = coin(rng) ? Site(px, py, vx, vy) : Site(vx, vy, px, py);
      Circle circle;
      const bool collinear =
          static_cast<std::int64_t>(ux - px) * (vy - py) == static_cast<std::int64_t>(uy - py) * (vx - px);
      ASSERT_EQ(at_corner(point, site2, site3, circle), !collinear);
      if (collinear) continue;
      EXPECT_EQ(circle.x(), px);
      EXPECT_EQ(circle.y(), py);
      EXPECT_EQ(circle.lower_x(), px);
      Circle reference;
      exact.pss(point, site2, site3, 2, reference);
      EXPECT_LE(ulps_apart(circle.x(), reference.x()), ulps) << offset << " " << i;
      EXPECT_LE(ulps_apart(circle.y(), reference.y()), ulps) << offset << " " << i;
      EXPECT_LE(ulps_apart(circle.lower_x(), reference.lower_x()), ulps) << offset << " " << i;
    }
  }
  // Collinear edges (a straight run split in two, or folded back) are left to Boost.
  Circle circle(1.0, 2.0, 3.0);
  EXPECT_FALSE(at_corner(Site(5, 5), Site(0, 0, 5, 5), Site(5, 5, 9, 9), circle));
  EXPECT_FALSE(at_corner(Site(5, 5), Site(0, 0, 5, 5), Site(5, 5, 2, 2), circle));
  EXPECT_FALSE(at_corner(Site(5, 5), Site(0, 0, 5, 5), Site(6, 5, 9, 9), circle));
  EXPECT_EQ(circle.x(), 1.0);
}

TEST(VoronoiCircles, ThroughAnEndMatchesTheGeometryAndBoostsExactArithmetic) {
  std::mt19937 rng(20261222);
  std::uniform_int_distribution<int> coin(0, 3);
  BoostPredicates::mp_circle_formation_functor<Site, Circle> exact;
  for (const Frame& frame :
       {Frame{200000, 20000, 0.9}, Frame{1 << 30, 1 << 16, 0.9}, Frame{1000, 1000, 0.75}}) {
    std::uniform_int_distribution<int> place(0, frame.offset), span(-frame.size, frame.size);
    const int cases = 4000;
    int formed = 0, tried = 0;
    for (int i = 0; i < cases; ++i) {
      // p an end of s (either end), q anywhere off s's line; one in four axis-aligned.
      const int px = place(rng), py = place(rng);
      int ax = span(rng), ay = span(rng);
      if (coin(rng) == 0) (coin(rng) < 2 ? ax : ay) = 0;
      const int qx = px + span(rng), qy = py + span(rng);
      if ((ax == 0 && ay == 0) ||
          static_cast<std::int64_t>(qx - px) * ay == static_cast<std::int64_t>(qy - py) * ax)
        continue;
      const Site p(px, py), q(qx, qy);
      // Directed with q on its right, as Boost's builder forms such circles.
      if (static_cast<std::int64_t>(ax) * (qy - py) > static_cast<std::int64_t>(ay) * (qx - px))
        ax = -ax, ay = -ay;
      const Site s = coin(rng) < 2 ? Site(px, py, px + ax, py + ay) : Site(px - ax, py - ay, px, py);
      const bool p_first = i % 2 == 0;  // p as site 1 or as site 2
      Circle circle;
      if (ax == 0 || ay == 0) {  // left to Boost
        EXPECT_FALSE(through_end(p, q, s, circle));
        continue;
      }
      ++tried;
      if (!through_end(p, q, s, circle)) continue;
      ++formed;
      // Through both points, tangent to the line.
      const long double x = circle.x(), y = circle.y(), r = circle.lower_x() - x;
      const long double tolerance = 1e-12L * (std::abs(x) + std::abs(y) + r);
      EXPECT_NEAR(std::hypot(x - px, y - py), r, tolerance);
      EXPECT_NEAR(std::hypot(x - qx, y - qy), r, tolerance);
      EXPECT_NEAR(std::abs(signed_distance(s, x, y)), r, tolerance);
      // Boost's exact circle, within Boost's bound of each coordinate.
      Circle reference;
      exact.pps(p_first ? p : q, p_first ? q : p, s, 3, reference);
      EXPECT_LE(ulps_apart(circle.x(), reference.x()), BoostPredicates::ULPS) << frame.offset << " " << i;
      EXPECT_LE(ulps_apart(circle.y(), reference.y()), BoostPredicates::ULPS) << frame.offset << " " << i;
      EXPECT_LE(ulps_apart(circle.lower_x(), reference.lower_x()), BoostPredicates::ULPS)
          << frame.offset << " " << i;
    }
    EXPECT_GE(formed, frame.formed_at_least * tried) << frame.offset;
  }
  // q on the segment's line: no such circle.
  Circle circle(1.0, 2.0, 3.0);
  EXPECT_FALSE(through_end(Site(0, 0), Site(300, 150), Site(0, 0, 100, 50), circle));
  EXPECT_EQ(circle.x(), 1.0);
  // p at the end (0, 0) of a segment along (4, 3), q = (-3, 4) on its normal there: the centre halfway.
  ASSERT_TRUE(through_end(Site(0, 0), Site(-300, 400), Site(0, 0, 400, 300), circle));
  EXPECT_DOUBLE_EQ(circle.x(), -150.0);
  EXPECT_DOUBLE_EQ(circle.y(), 200.0);
  EXPECT_DOUBLE_EQ(circle.lower_x(), 100.0);
}

TEST(VoronoiCircles, OtherCasesAreLeftToBoost) {
  Circle circle(1.0, 2.0, 3.0);
  const Site a(0, 0, 100, 0), b(0, 50, 100, 80);
  // The point is an end of both segments (a corner), of neither, or left of the other's line.
  EXPECT_FALSE(tangent_at_end(Site(0, 0), a, Site(0, 0, 0, 100), circle));
  EXPECT_FALSE(tangent_at_end(Site(50, 10), a, b, circle));
  EXPECT_FALSE(tangent_at_end(Site(0, 0), a, Site(100, 80, 0, 50), circle));
  // Parallel and alike: no circle through the end of one touches both lines on their right.
  EXPECT_FALSE(tangent_at_end(Site(0, 0), a, Site(0, 50, 100, 50), circle));
  EXPECT_EQ(circle.x(), 1.0);
  EXPECT_EQ(circle.y(), 2.0);
  EXPECT_EQ(circle.lower_x(), 3.0);
  // Antiparallel: the circle halfway between the lines.
  ASSERT_TRUE(tangent_at_end(Site(100, 0), a, Site(100, -50, 0, -50), circle));
  EXPECT_DOUBLE_EQ(circle.x(), 100.0);
  EXPECT_DOUBLE_EQ(circle.y(), -25.0);
  EXPECT_DOUBLE_EQ(circle.lower_x(), 125.0);
}

double point_distance(const bp::point_data<int>& p, double x, double y) {
  return std::hypot(x - p.x(), y - p.y());
}

double segment_distance(const Segment& s, double x, double y) {
  const double ax = s.low().x(), ay = s.low().y(), dx = s.high().x() - ax, dy = s.high().y() - ay;
  const double t = std::clamp(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
  return std::hypot(x - ax - t * dx, y - ay - t * dy);
}

/// Rotated rectangles and triangles in the cells of a grid (apart), inside a frame, all offset far
/// from the origin, as voronoi_graph() feeds Boost: closed rings of segments.
std::vector<Segment> random_rings(std::mt19937& rng, int offset) {
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), extent(0.1, 0.45);
  const int cell = 10000, cells = 6;
  std::vector<Segment> segments;
  const auto ring = [&](const std::vector<bp::point_data<int>>& corners) {
    for (std::size_t k = 0; k < corners.size(); ++k)
      segments.emplace_back(corners[k], corners[(k + 1) % corners.size()]);
  };
  const int far = offset + cell * cells;
  ring({{offset, offset}, {far, offset}, {far, far}, {offset, far}});
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      const double cx = offset + (i + 0.5) * cell, cy = offset + (j + 0.5) * cell, turn = angle(rng);
      const int n = (i + j) % 2 == 0 ? 4 : 3;
      std::vector<bp::point_data<int>> corners;
      for (int k = 0; k < n; ++k) {
        const double r = extent(rng) * cell, t = turn + 2.0 * M_PI * k / n;
        corners.emplace_back(static_cast<int>(std::lround(cx + r * std::cos(t))),
                             static_cast<int>(std::lround(cy + r * std::sin(t))));
      }
      ring(corners);
    }
  return segments;
}

TEST(VoronoiCircles, DiagramVerticesAreEquidistantToTheirSitesAndNoSiteIsNearer) {
  std::mt19937 rng(7);
  for (const int offset : {0, 100000, 1 << 28}) {
    const std::vector<Segment> segments = random_rings(rng, offset);
    bp::voronoi_diagram<double> diagram, boost_diagram;
    VoronoiBuilder builder;
    bp::insert(segments.begin(), segments.end(), &builder);
    builder.construct(&diagram);
    bp::construct_voronoi(segments.begin(), segments.end(), &boost_diagram);
    // The same diagram as Boost's own predicates build, up to rounding.
    ASSERT_EQ(diagram.vertices().size(), boost_diagram.vertices().size()) << offset;
    ASSERT_EQ(diagram.edges().size(), boost_diagram.edges().size()) << offset;
    const auto sorted = [](const bp::voronoi_diagram<double>& d) {
      std::vector<std::array<double, 2>> v;
      for (const auto& vertex : d.vertices()) v.push_back({vertex.x(), vertex.y()});
      std::sort(v.begin(), v.end());
      return v;
    };
    const auto mine = sorted(diagram), boosts = sorted(boost_diagram);
    const double tolerance = 1e-9 * (offset + 1e5);
    for (std::size_t k = 0; k < mine.size(); ++k) {
      EXPECT_NEAR(mine[k][0], boosts[k][0], tolerance) << offset;
      EXPECT_NEAR(mine[k][1], boosts[k][1], tolerance) << offset;
    }
    // Brute force: each vertex is as far from the site of every cell it bounds as from the nearest
    // site of all.
    for (const auto& vertex : diagram.vertices()) {
      double nearest = INFINITY;
      for (const Segment& s : segments)
        nearest = std::min(nearest, segment_distance(s, vertex.x(), vertex.y()));
      const auto* edge = vertex.incident_edge();
      do {
        const bp::voronoi_cell<double>& cell = *edge->cell();
        const Segment& s = segments[cell.source_index()];
        const double d = !cell.contains_point() ? segment_distance(s, vertex.x(), vertex.y())
                         : cell.source_category() == bp::SOURCE_CATEGORY_SEGMENT_START_POINT
                             ? point_distance(s.low(), vertex.x(), vertex.y())
                             : point_distance(s.high(), vertex.x(), vertex.y());
        EXPECT_NEAR(d, nearest, tolerance) << offset << " vertex " << vertex.x() << ", " << vertex.y();
        edge = edge->rot_next();
      } while (edge != vertex.incident_edge());
    }
  }
}

TEST(VoronoiSites, StrictlyConvexRingsAreTheSimpleOnesWithLeftTurnsOnly) {
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> count(3, 12), coin(0, 3);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  int convex = 0;
  for (int i = 0; i < 4000; ++i) {
    // Points about a centre at increasing angles (convex, star-shaped or collinear runs), sometimes
    // shuffled (crossing) or around twice (a star polygon that turns left everywhere).
    const int n = count(rng), laps = coin(rng) == 0 ? 2 : 1;
    std::vector<double> angles(static_cast<std::size_t>(n));
    for (double& a : angles) a = angle(rng);
    std::sort(angles.begin(), angles.end());
    std::uniform_int_distribution<int> radius(coin(rng) < 2 ? 1000 : 10, 1000);
    std::vector<IntPoint> ring;
    for (const double a : angles) {
      const double r = radius(rng), t = laps * a;
      ring.emplace_back(static_cast<int>(std::lround(r * std::cos(t))) + 200000,
                        static_cast<int>(std::lround(r * std::sin(t))) - 100000);
    }
    if (coin(rng) == 0) std::shuffle(ring.begin(), ring.end(), rng);
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
    while (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
    // Oracle: geometry.hpp's simplicity test, and a strict left turn at every corner (exact here).
    std::vector<Vec2> points;
    for (const IntPoint& p : ring) points.emplace_back(p.x(), p.y());
    bool left_turns = points.size() >= 3;
    for (std::size_t k = 0, m = points.size(); k < m && left_turns; ++k)
      left_turns = orient(points[k], points[(k + 1) % m], points[(k + 2) % m]) > 0.0;
    const bool expected = left_turns && is_simple_polygon(points);
    EXPECT_EQ(strictly_convex(ring), expected) << i;
    convex += expected ? 1 : 0;
  }
  EXPECT_GE(convex, 800);
  // Far out in Boost's range, where the cross products need 64 bits.
  const int big = (1 << 30) + 7;
  EXPECT_TRUE(strictly_convex({{-big, -big}, {big, -big}, {big, big}, {-big, big}}));
  EXPECT_FALSE(strictly_convex({{-big, -big}, {-big, big}, {big, big}, {big, -big}}));  // clockwise
  EXPECT_FALSE(strictly_convex({{-big, -big}, {0, -big}, {big, -big}, {big, big}}));    // collinear
}

}  // namespace
}  // namespace amrrt::voronoi_detail
