#include "amrrt/path_planning/voronoi_points.hpp"

#include <algorithm>
#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

namespace amrrt {
namespace {

namespace bp = boost::polygon;
using IntPoint = bp::point_data<int>;
using IntSegment = bp::segment_data<int>;
using IntPolygon = bp::polygon_data<int>;

constexpr double kUnitsPerMetre = 1e4;       // Boost.Polygon input resolution: 0.1 mm
constexpr double kCircleChordError = 1e-3;   // metres, max gap between a circle and its polygon
constexpr double kOnCircleTolerance = 3e-4;  // metres, rounding slack for "lies on the circle"

IntPoint to_int(const Vec2& p) {
  return {static_cast<int>(std::lround(p.x() * kUnitsPerMetre)),
          static_cast<int>(std::lround(p.y() * kUnitsPerMetre))};
}
Vec2 to_metres(double x, double y) { return {x / kUnitsPerMetre, y / kUnitsPerMetre}; }
Vec2 to_metres(const IntPoint& p) { return to_metres(p.x(), p.y()); }

void check_clearance(double min_clearance) {
  if (!std::isfinite(min_clearance) || min_clearance < 0.0)
    throw std::invalid_argument("voronoi points: min_clearance must be finite and >= 0, got " +
                                std::to_string(min_clearance));
}

/// Number of chords of the inscribed polygon that approximates a circle within kCircleChordError.
int circle_chord_count(double radius) {
  if (radius <= kCircleChordError) return 8;
  return std::max(8, static_cast<int>(std::ceil(M_PI / std::acos(1.0 - kCircleChordError / radius))));
}

std::vector<Vec2> circle_polygon(const Circle& c) {
  const int n = circle_chord_count(c.radius);
  std::vector<Vec2> ring;
  ring.reserve(n);
  for (int i = 0; i < n; ++i) ring.push_back(c.center + c.radius * heading_vector(2.0 * M_PI * i / n));
  return ring;
}

IntPolygon to_int_polygon(std::vector<Vec2> ring) {
  if (signed_area2(ring) < 0.0) std::reverse(ring.begin(), ring.end());
  std::vector<IntPoint> pts;
  pts.reserve(ring.size());
  for (const Vec2& p : ring) pts.push_back(to_int(p));
  IntPolygon poly;
  poly.set(pts.begin(), pts.end());
  return poly;
}

/// True when the segment's end points lie on circle `c`'s inscribed polygon (between the
/// chord distance and the radius from the centre).
bool on_circle_boundary(const Circle& c, const Vec2& a, const Vec2& b) {
  const double inner = c.radius * std::cos(M_PI / circle_chord_count(c.radius)) - kOnCircleTolerance;
  const double outer = c.radius + kOnCircleTolerance;
  const double da = (a - c.center).norm(), db = (b - c.center).norm(), dm = (0.5 * (a + b) - c.center).norm();
  return da >= inner && da <= outer && db >= inner && db <= outer && dm >= inner && dm <= outer;
}

bool has_clearance(const CollisionWorld& world, const Vec2& p, double min_clearance) {
  return world.bounds().contains(p) && world.point_clearance(p) >= min_clearance;
}

Vec2 position(const bp::voronoi_vertex<double>& v) { return to_metres(v.x(), v.y()); }

/// Emits `chain` (consecutive points along one diagram edge) as segments about
/// kVoronoiSegmentSpacing long, each with a clear midpoint.
void emit_polyline(const std::vector<Vec2>& chain, const CollisionWorld& world, double min_clearance,
                   VoronoiGraph* graph) {
  std::size_t last = 0;
  double travelled = 0.0;
  for (std::size_t i = 1; i < chain.size(); ++i) {
    travelled += (chain[i] - chain[i - 1]).norm();
    if (travelled < kVoronoiSegmentSpacing && i + 1 < chain.size()) continue;
    const Vec2 mid = 0.5 * (chain[last] + chain[i]);
    if (world.point_clearance(mid) >= min_clearance) graph->segments.emplace_back(chain[last], chain[i]);
    last = i;
    travelled = 0.0;
  }
}

/// Builds the graph from a Boost diagram. `is_vertex(v)` says which diagram vertices count as
/// vertices; the others are interior points of (polyline) edges. Uses the vertices' colours.
template <typename IsVertex>
VoronoiGraph extract_graph(const bp::voronoi_diagram<double>& vd, const CollisionWorld& world,
                           double min_clearance, IsVertex is_vertex) {
  enum : std::size_t { kBlocked = 0, kPassThrough = 1, kNode = 2 };
  const auto usable = [](const bp::voronoi_edge<double>& e) { return e.is_primary() && e.is_finite(); };
  for (const auto& v : vd.vertices())
    v.color(has_clearance(world, position(v), min_clearance) ? kPassThrough : kBlocked);
  VoronoiGraph graph;
  for (const auto& v : vd.vertices()) {
    if (v.color() == kBlocked) continue;
    int degree = 0;
    const auto* e = v.incident_edge();
    do {
      if (usable(*e) && e->vertex1()->color() != kBlocked) ++degree;
      e = e->rot_next();
    } while (e != v.incident_edge());
    const bool vertex = is_vertex(v);
    if (vertex) graph.vertices.push_back(position(v));
    if (vertex || degree != 2) v.color(kNode);
  }
  // Walk from every node along pass-through points to the next node or dead end.
  for (const auto& e : vd.edges()) e.color(0);
  std::vector<Vec2> chain;
  for (const auto& start : vd.edges()) {
    if (start.color() != 0 || !usable(start) || start.vertex0()->color() != kNode) continue;
    chain.assign(1, position(*start.vertex0()));
    const bp::voronoi_edge<double>* e = &start;
    while (true) {
      e->color(1);
      e->twin()->color(1);
      const auto* v = e->vertex1();
      if (v->color() == kBlocked) break;
      chain.push_back(position(*v));
      if (v->color() == kNode) break;
      // A pass-through point has exactly two usable edges: continue on the other one.
      const bp::voronoi_edge<double>* next = nullptr;
      for (const auto* f = e->twin()->rot_next(); f != e->twin(); f = f->rot_next())
        if (usable(*f) && f->vertex1()->color() != kBlocked) next = f;
      if (next == nullptr || next->color() != 0) break;
      e = next;
    }
    if (chain.size() >= 2) emit_polyline(chain, world, min_clearance, &graph);
  }
  return graph;
}

}  // namespace

VoronoiGraph voronoi_graph(const CollisionWorld& world, double min_clearance) {
  check_clearance(min_clearance);
  using namespace bp::operators;
  const Bounds2& bounds = world.bounds();

  // The free space: the bounds minus the union of the obstacles. Its boundary edges never
  // cross, which Boost's segment Voronoi diagram requires even when obstacles overlap.
  bp::polygon_set_data<int> obstacles;
  std::vector<Circle> circles;
  for (const StaticObstacle& obstacle : world.obstacles()) {
    if (const auto* circle = std::get_if<Circle>(&obstacle.shape)) {
      circles.push_back(*circle);
      obstacles.insert(to_int_polygon(circle_polygon(*circle)));
    } else {
      obstacles.insert(to_int_polygon(shape_vertices(obstacle.shape)));
    }
  }
  const IntPoint lo = to_int(bounds.min), hi = to_int(bounds.max);
  bp::polygon_set_data<int> free_space;
  free_space.insert(bp::rectangle_data<int>(lo.x(), lo.y(), hi.x(), hi.y()));
  free_space -= obstacles;

  std::vector<bp::polygon_with_holes_data<int>> regions;
  free_space.get(regions);
  std::vector<IntSegment> segments;
  auto add_ring = [&segments](auto begin, auto end) {
    const std::vector<IntPoint> ring(begin, end);
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
      const IntPoint& a = ring[i];
      const IntPoint& b = ring[(i + 1) % n];
      if (a != b) segments.emplace_back(a, b);
    }
  };
  for (const auto& region : regions) {
    add_ring(region.begin(), region.end());
    for (auto hole = region.begin_holes(); hole != region.end_holes(); ++hole)
      add_ring(hole->begin(), hole->end());
  }

  // Which circle (if any) each segment comes from, to drop vertices made by one circle alone.
  std::vector<int> circle_of_segment(segments.size(), -1);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const Vec2 a = to_metres(segments[s].low()), b = to_metres(segments[s].high());
    for (std::size_t c = 0; c < circles.size(); ++c)
      if (on_circle_boundary(circles[c], a, b)) {
        circle_of_segment[s] = static_cast<int>(c);
        break;
      }
  }

  bp::voronoi_diagram<double> vd;
  bp::construct_voronoi(segments.begin(), segments.end(), &vd);
  // Boundary element of a site: its circle, or its own segment.
  const auto element = [&](const bp::voronoi_cell<double>* cell) -> std::size_t {
    const std::size_t s = cell->source_index();
    return circle_of_segment[s] >= 0 ? static_cast<std::size_t>(circle_of_segment[s]) : circles.size() + s;
  };
  const auto between_three_elements = [&](const bp::voronoi_vertex<double>& v) {
    std::size_t found[2];
    int distinct = 0;
    const auto* e = v.incident_edge();
    do {
      const std::size_t id = element(e->cell());
      if ((distinct < 1 || found[0] != id) && (distinct < 2 || found[1] != id)) {
        if (distinct == 2) return true;
        found[distinct++] = id;
      }
      e = e->rot_next();
    } while (e != v.incident_edge());
    return false;
  };
  return extract_graph(vd, world, min_clearance, between_three_elements);
}

std::vector<Vec2> voronoi_vertices(const CollisionWorld& world, double min_clearance) {
  return voronoi_graph(world, min_clearance).vertices;
}

VoronoiGraph delaunay_circumcentres(const CollisionWorld& world, double min_clearance) {
  check_clearance(min_clearance);
  std::vector<IntPoint> centres;
  for (const StaticObstacle& obstacle : world.obstacles()) {
    Vec2 centre;
    if (const auto* circle = std::get_if<Circle>(&obstacle.shape)) {
      centre = circle->center;
    } else if (const auto* box = std::get_if<OrientedBox>(&obstacle.shape)) {
      centre = box->center;
    } else {
      const std::vector<Vec2>& v = std::get<Polygon>(obstacle.shape).vertices;
      Vec2 weighted = Vec2::Zero();
      for (std::size_t i = 0, n = v.size(); i < n; ++i)
        weighted += cross(v[i], v[(i + 1) % n]) * (v[i] + v[(i + 1) % n]);
      centre = weighted / (3.0 * signed_area2(v));
    }
    centres.push_back(to_int(centre));
  }
  // Boost's point Voronoi diagram needs distinct sites.
  std::sort(centres.begin(), centres.end(), [](const IntPoint& a, const IntPoint& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  centres.erase(std::unique(centres.begin(), centres.end()), centres.end());

  bp::voronoi_diagram<double> vd;
  bp::construct_voronoi(centres.begin(), centres.end(), &vd);
  return extract_graph(vd, world, min_clearance, [](const bp::voronoi_vertex<double>&) { return true; });
}

}  // namespace amrrt
