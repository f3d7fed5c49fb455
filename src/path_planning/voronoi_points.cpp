#include "amrrt/path_planning/voronoi_points.hpp"

#include <algorithm>
#include <array>
#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "amrrt/scene/grid_map.hpp"  // OccupancyGrid
#include "manhattan_boundary.hpp"
#include "support/checked_int.hpp"
#include "voronoi_circles.hpp"
#include "voronoi_sites.hpp"

namespace amrrt {
namespace {

using namespace voronoi_detail;  // NOLINT: the sites' types and helpers, voronoi_sites.hpp
using IntPolygon = bp::polygon_data<int>;

constexpr double kUnitsPerMetre = 1e4;  // Boost.Polygon input resolution: 0.1 mm
// How often (in diagram vertices or edges, or new edges of the sweep) the stop predicate is polled.
constexpr std::size_t kStopPollInterval = 256;
constexpr std::size_t kMaxRecheckedRing = 4096;  // vertices: larger rings skip the simplicity check
constexpr double kMinLargeRingEdge = 10.0;       // units (1 mm): shortest edge of such a ring
constexpr double kMinSpokeUnits = 10.0;          // units (1 mm): least chord distance of a circle with spokes
// Cells of the grid of distinct coordinates a group of rectangles may be traced on (a 4096^2 map's).
constexpr std::size_t kMaxTracedCells = std::size_t{1} << 25;
// attraction_graph(): CPU seconds voronoi_graph() took per obstacle vertex on 5000 disks (0.74 s for
// 40,000: docs/reliability.md), and how many times its share the estimate may exceed for a try.
constexpr double kVoronoiSecondsPerVertex = 2e-5;
constexpr double kBoundaryGraphTries = 4.0;

IntPoint to_int(const Vec2& p) {
  return {detail::checked_int(std::round(p.x() * kUnitsPerMetre), "voronoi_points: x in integer units"),
          detail::checked_int(std::round(p.y() * kUnitsPerMetre), "voronoi_points: y in integer units")};
}
Vec2 to_metres(double x, double y) { return {x / kUnitsPerMetre, y / kUnitsPerMetre}; }
Vec2 to_metres(const IntPoint& p) { return to_metres(p.x(), p.y()); }

void check_clearance(double min_clearance) {
  if (!std::isfinite(min_clearance) || min_clearance < 0.0)
    throw std::invalid_argument("voronoi points: min_clearance must be finite and >= 0, got " +
                                std::to_string(min_clearance));
}

/// An obstacle's outline in Boost.Polygon units, anticlockwise, and its bounding box.
struct Outline {
  std::vector<IntPoint> ring;
  IntPoint lo, hi;
  bool isolated = false;  // see group_obstacles
};

Outline make_outline(std::vector<Vec2> ring) {
  if (signed_area2(ring) < 0.0) std::reverse(ring.begin(), ring.end());
  Outline outline;
  for (const Vec2& p : ring)
    if (const IntPoint q = to_int(p); outline.ring.empty() || q != outline.ring.back())
      outline.ring.push_back(q);
  while (outline.ring.size() > 1 && outline.ring.front() == outline.ring.back()) outline.ring.pop_back();
  outline.lo = outline.hi = outline.ring.front();
  for (const IntPoint& q : outline.ring) {
    outline.lo = {std::min(outline.lo.x(), q.x()), std::min(outline.lo.y(), q.y())};
    outline.hi = {std::max(outline.hi.x(), q.x()), std::max(outline.hi.y(), q.y())};
  }
  return outline;
}

/// Obstacles (outlines, then grid boxes, by index) whose bounding boxes, grown by a unit,
/// overlap, transitively: groups that can be merged apart from each other.
struct ObstacleGroup {
  std::vector<std::size_t> members;
  bool at_bounds = false;  // a member's box reaches the bounds: merged with the walls
};

/// Groups the obstacles (sort and sweep over the boxes' x ranges, union-find), and marks the
/// outlines alone in their group, inside the bounds, whose rounded ring is still simple: such a
/// ring is a boundary ring of the free space as it is. Only the other groups go through Boost's
/// polygon boolean, each on its own, since its scanline costs far more than the Voronoi sweep
/// (about quadratic in the edges it crosses: 1.3 s for one 20,000-vertex star).
/// std::nullopt once `stop()` (polled every kStopPollInterval boxes of the sweep) is true.
std::optional<std::vector<ObstacleGroup>> group_obstacles(std::vector<Outline>& outlines,
                                                          const std::vector<bp::rectangle_data<int>>& boxes,
                                                          const IntPoint& lo, const IntPoint& hi,
                                                          const std::function<bool()>& stop) {
  struct Item {
    std::int64_t x0, x1, y0, y1;
    std::size_t index;
  };
  std::vector<Item> items;
  items.reserve(outlines.size() + boxes.size());
  for (std::size_t k = 0; k < outlines.size(); ++k) {
    const Outline& o = outlines[k];
    items.push_back({o.lo.x() - 1LL, o.hi.x() + 1LL, o.lo.y() - 1LL, o.hi.y() + 1LL, k});
  }
  for (std::size_t k = 0; k < boxes.size(); ++k)
    items.push_back({bp::xl(boxes[k]) - 1LL, bp::xh(boxes[k]) + 1LL, bp::yl(boxes[k]) - 1LL,
                     bp::yh(boxes[k]) + 1LL, outlines.size() + k});
  std::vector<std::size_t> parent(items.size());
  for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = k;
  const auto root = [&parent](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  std::vector<bool> at_bounds(items.size());
  for (const Item& item : items)
    at_bounds[item.index] = item.x0 <= lo.x() || item.y0 <= lo.y() || item.x1 >= hi.x() || item.y1 >= hi.y();
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.x0 < b.x0; });
  for (std::size_t i = 0; i < items.size(); ++i) {
    if ((i + 1) % kStopPollInterval == 0 && stop()) return std::nullopt;
    for (std::size_t j = i + 1; j < items.size() && items[j].x0 <= items[i].x1; ++j)
      if (items[j].y0 <= items[i].y1 && items[i].y0 <= items[j].y1)
        parent[root(items[i].index)] = root(items[j].index);
  }
  std::vector<ObstacleGroup> groups;
  std::vector<std::size_t> group_of(parent.size(), parent.size());
  for (std::size_t k = 0; k < parent.size(); ++k) {
    std::size_t& g = group_of[root(k)];
    if (g == parent.size()) g = groups.size(), groups.emplace_back();
    groups[g].members.push_back(k);
    groups[g].at_bounds = groups[g].at_bounds || at_bounds[k];
  }
  for (const ObstacleGroup& group : groups) {
    if (group.members.size() != 1 || group.at_bounds || group.members[0] >= outlines.size()) continue;
    Outline& o = outlines[group.members[0]];
    if (o.ring.size() < 3) continue;
    // The world's polygons are simple (CollisionWorld checks); rounding to a unit can break that
    // only where two edges come within about a unit. Small rings are checked again (a strictly
    // convex one by its turns alone, voronoi_sites.hpp, the others in full); for large
    // ones (the check costs ~0.1 s on a 20,000-vertex star) edges of at least kMinLargeRingEdge
    // units are taken as enough: non-adjacent edges of one polygon within 0.1 mm are assumed away.
    if (o.ring.size() > kMaxRecheckedRing) {
      bool long_edges = true;
      for (std::size_t i = 0, n = o.ring.size(); i < n && long_edges; ++i)
        long_edges = bp::euclidean_distance(o.ring[i], o.ring[(i + 1) % n]) >= kMinLargeRingEdge;
      o.isolated = long_edges;
      continue;
    }
    if (strictly_convex(o.ring)) {
      o.isolated = true;
      continue;
    }
    std::vector<Vec2> ring;
    ring.reserve(o.ring.size());
    for (const IntPoint& q : o.ring) ring.emplace_back(q.x(), q.y());
    o.isolated = is_simple_polygon(ring);
  }
  return groups;
}

/// The occupied cells of `grid` as rectangles in Boost.Polygon units: the row runs, each grown
/// upwards while the rows above hold the same run (linear in the cells). Empty optional once
/// there would be more than `max_boxes`.
std::optional<std::vector<bp::rectangle_data<int>>> cell_rectangles(const OccupancyGrid& grid,
                                                                    std::size_t max_boxes) {
  struct Run {
    int x0, x1, y0;
  };
  std::vector<bp::rectangle_data<int>> boxes;
  const auto emit = [&](const Run& r, int y1) {
    const IntPoint a = to_int(grid.origin + grid.resolution * Vec2(r.x0, r.y0));
    const IntPoint b = to_int(grid.origin + grid.resolution * Vec2(r.x1, y1));
    boxes.emplace_back(a.x(), a.y(), b.x(), b.y());
  };
  std::vector<Run> open, row;
  for (int y = 0; y <= grid.height; ++y) {
    row.clear();
    for (int x = 0; y < grid.height && x < grid.width;) {
      if (!grid.is_occupied(x, y)) {
        ++x;
        continue;
      }
      const int x0 = x;
      while (x < grid.width && grid.is_occupied(x, y)) ++x;
      row.push_back({x0, x, y});
    }
    // Both lists are sorted by x0: a run continues an open one with the same extent.
    std::size_t k = 0;
    for (const Run& r : open) {
      while (k < row.size() && row[k].x0 < r.x0) ++k;
      if (k < row.size() && row[k].x0 == r.x0 && row[k].x1 == r.x1)
        row[k].y0 = r.y0;
      else
        emit(r, y);
    }
    if (boxes.size() + row.size() > max_boxes) return std::nullopt;
    open.swap(row);
  }
  return boxes;
}

/// The grid layer's occupied cells as at most kMaxVoronoiGridBoxes rectangles (coarsened as the
/// header says; each halving costs a quarter of the one before: linear in the cells in all), or
/// std::nullopt once `stop()`, polled between halvings, is true.
std::optional<std::vector<bp::rectangle_data<int>>> grid_layer_boxes(const CollisionWorld& world,
                                                                     const std::function<bool()>& stop) {
  if (!world.occupancy()) return std::vector<bp::rectangle_data<int>>{};
  OccupancyGrid grid;
  const OccupancyGrid* source = world.occupancy().get();
  while (true) {
    if (auto boxes = cell_rectangles(*source, kMaxVoronoiGridBoxes)) return boxes;
    if (stop()) return std::nullopt;
    OccupancyGrid coarse;
    coarse.width = (source->width + 1) / 2;
    coarse.height = (source->height + 1) / 2;
    coarse.resolution = 2.0 * source->resolution;
    coarse.origin = source->origin;
    coarse.occupied.assign(static_cast<std::size_t>(coarse.width) * coarse.height, 0);
    for (int y = 0; y < source->height; ++y)
      for (int x = 0; x < source->width; ++x)
        if (source->is_occupied(x, y))
          coarse.occupied[static_cast<std::size_t>(y / 2) * coarse.width + x / 2] = 1;
    grid = std::move(coarse);
    source = &grid;
  }
}

/// Thrown out of Boost's sweep when the stop predicate fires (the builder is discarded).
struct SweepStopped {};

/// A voronoi_diagram whose construction polls `stop` every kStopPollInterval new edges: Boost's
/// builder calls these members of its output while sweeping, so the sweep can be abandoned.
class StoppableDiagram : public bp::voronoi_diagram<double> {
 public:
  explicit StoppableDiagram(const std::function<bool()>& stop) : stop_(stop) {}
  template <typename... Args>
  std::pair<void*, void*> _insert_new_edge(const Args&... args) {
    if (++edges_ % kStopPollInterval == 0 && stop_()) throw SweepStopped{};
    return bp::voronoi_diagram<double>::_insert_new_edge(args...);
  }

 private:
  const std::function<bool()>& stop_;
  std::size_t edges_ = 0;
};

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

/// Builds the graph from a Boost diagram. `is_clear(v)` says which diagram vertices have the
/// clearance; `is_vertex(v)` which of those count as vertices (the others are interior points of
/// (polyline) edges). Uses the vertices' colours. Empty optional once `stop()` is true.
template <typename IsClear, typename IsVertex>
std::optional<VoronoiGraph> extract_graph(const bp::voronoi_diagram<double>& vd, const CollisionWorld& world,
                                          double min_clearance, IsClear is_clear, IsVertex is_vertex,
                                          const std::function<bool()>& stop) {
  enum : std::size_t { kBlocked = 0, kPassThrough = 1, kNode = 2 };
  const auto usable = [](const bp::voronoi_edge<double>& e) { return e.is_primary() && e.is_finite(); };
  std::size_t visited = 0;
  const auto stopped = [&] { return ++visited % kStopPollInterval == 0 && stop(); };
  for (const auto& v : vd.vertices()) {
    if (stopped()) return std::nullopt;
    v.color(is_clear(v) ? kPassThrough : kBlocked);
  }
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
    if (stopped()) return std::nullopt;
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
  return *voronoi_graph(world, min_clearance, [] { return false; });
}

std::optional<VoronoiGraph> voronoi_graph(const CollisionWorld& world, double min_clearance,
                                          const std::function<bool()>& stop) {
  check_clearance(min_clearance);
  if (stop()) return std::nullopt;
  using namespace bp::operators;
  const Bounds2& bounds = world.bounds();

  // The boundary of the free space (the bounds minus the union of the obstacles): its edges never
  // cross, which Boost's segment Voronoi diagram requires even when obstacles overlap.
  std::vector<Outline> outlines;
  std::vector<CircleBand> circles;
  std::vector<int> circle_of_outline;  // index into circles, -1 (or past the end): not a circle
  const double chord_error = chord_error_for(world);
  for (const StaticObstacle& obstacle : world.obstacles()) {
    if ((outlines.size() + 1) % kStopPollInterval == 0 && stop()) return std::nullopt;
    if (const auto* circle = std::get_if<Circle>(&obstacle.shape)) {
      circle_of_outline.resize(outlines.size(), -1);
      circle_of_outline.push_back(static_cast<int>(circles.size()));
      circles.emplace_back(*circle, chord_error);
      outlines.push_back(make_outline(circle_polygon(*circle, chord_error)));
    } else {
      outlines.push_back(make_outline(shape_vertices(obstacle.shape)));
    }
  }
  const std::optional<std::vector<bp::rectangle_data<int>>> grid_boxes = grid_layer_boxes(world, stop);
  if (!grid_boxes) return std::nullopt;
  const std::vector<bp::rectangle_data<int>>& boxes = *grid_boxes;
  const IntPoint lo = to_int(bounds.min), hi = to_int(bounds.max);
  const std::optional<std::vector<ObstacleGroup>> grouped = group_obstacles(outlines, boxes, lo, hi, stop);
  if (!grouped || stop()) return std::nullopt;
  const std::vector<ObstacleGroup>& groups = *grouped;

  std::vector<IntSegment> segments;
  BoundaryRings rings;
  std::vector<std::pair<std::size_t, int>> spokes;  // (segment, circle)
  // Appends a closed ring's edges; `free_on_left(twice its signed area)` says where the free space is.
  auto append_ring = [&segments, &rings](const std::vector<IntPoint>& ring, auto free_on_left) {
    const std::size_t first = segments.size();
    double area2 = 0.0;
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
      const IntPoint& a = ring[i];
      const IntPoint& b = ring[(i + 1) % n];
      area2 += static_cast<double>(a.x()) * b.y() - static_cast<double>(b.x()) * a.y();
      if (a != b) segments.emplace_back(a, b);
    }
    rings.add_ring(first, segments.size(), free_on_left(area2));
  };
  // Free space lies left of an anticlockwise outer ring and right of an anticlockwise hole.
  auto add_ring = [&append_ring](auto begin, auto end, bool outer) {
    append_ring(std::vector<IntPoint>(begin, end), [outer](double area2) { return (area2 > 0.0) == outer; });
  };
  // A group of axis-aligned rectangles is traced on the grid of its coordinates instead of merged
  // (manhattan_boundary.hpp): linear in that grid, polled. False (Boost's boolean instead) for other
  // shapes or a grid past kMaxTracedCells; `stopped` once the stop predicate fired in it.
  const auto rectangle = [&](std::size_t member) -> std::optional<detail::IntRect> {
    if (member >= outlines.size()) {
      const bp::rectangle_data<int>& b = boxes[member - outlines.size()];
      return detail::IntRect{bp::xl(b), bp::yl(b), bp::xh(b), bp::yh(b)};
    }
    const Outline& o = outlines[member];
    if (o.ring.size() != 4) return std::nullopt;
    for (std::size_t i = 0; i < 4; ++i)
      if (o.ring[i].x() != o.ring[(i + 1) % 4].x() && o.ring[i].y() != o.ring[(i + 1) % 4].y())
        return std::nullopt;
    return detail::IntRect{o.lo.x(), o.lo.y(), o.hi.x(), o.hi.y()};
  };
  bool stopped = false;
  // Whether every obstacle is in the sites as it is, but for the rounding and the chords: Boost's
  // boolean, and the tracing of a rectangle without area, can lose pieces thinner than a unit.
  bool complete = true;
  const auto traced = [&](const std::vector<std::size_t>& members, bool walls) {
    std::vector<detail::IntRect> rects;
    rects.reserve(members.size());
    for (std::size_t member : members) {
      const std::optional<detail::IntRect> r = rectangle(member);
      if (!r) return false;
      rects.push_back(*r);
    }
    for (const detail::IntRect& r : rects) complete = complete && r.x0 < r.x1 && r.y0 < r.y1;
    // Walls: the bounds, whose edges are boundary; a group on its own: its bounding box, free around.
    detail::IntRect frame{lo.x(), lo.y(), hi.x(), hi.y()};
    if (!walls && !rects.empty()) {
      frame = rects.front();
      for (const detail::IntRect& r : rects)
        frame = {std::min(frame.x0, r.x0), std::min(frame.y0, r.y0), std::max(frame.x1, r.x1),
                 std::max(frame.y1, r.y1)};
    }
    const detail::ManhattanBoundary boundary =
        detail::manhattan_free_boundary(rects, frame, walls, stop, kMaxTracedCells);
    if (boundary.outcome == detail::ManhattanBoundary::Outcome::Stopped) stopped = true;
    if (boundary.outcome != detail::ManhattanBoundary::Outcome::Done) return stopped;
    std::vector<IntPoint> ring;
    for (const detail::IntRing& r : boundary.rings) {
      ring.clear();
      for (const auto& [x, y] : r) ring.emplace_back(x, y);
      append_ring(ring, [](double) { return true; });
    }
    return true;
  };
  const auto insert = [&](bp::polygon_set_data<int>& set, std::size_t member) {
    if (member >= outlines.size()) {
      set.insert(boxes[member - outlines.size()]);
    } else {
      IntPolygon polygon;
      polygon.set(outlines[member].ring.begin(), outlines[member].ring.end());
      set.insert(polygon);
    }
  };
  std::vector<std::size_t> at_walls_members;
  std::vector<bp::polygon_with_holes_data<int>> regions;
  // The rings of `set`'s polygons: free space inside their outer rings when `free_inside`.
  const auto add_regions = [&](const bp::polygon_set_data<int>& set, bool free_inside) {
    complete = false;
    regions.clear();
    set.get(regions);
    for (const auto& region : regions) {
      add_ring(region.begin(), region.end(), free_inside);
      for (auto hole = region.begin_holes(); hole != region.end_holes(); ++hole)
        add_ring(hole->begin(), hole->end(), !free_inside);
    }
  };
  for (const ObstacleGroup& group : groups) {
    if (group.members.size() == 1 && group.members[0] < outlines.size() &&
        outlines[group.members[0]].isolated) {
      const Outline& outline = outlines[group.members[0]];
      const std::size_t first = segments.size();
      add_ring(outline.ring.begin(), outline.ring.end(), false);
      const std::size_t m = group.members[0];
      // Only where the ring keeps a few units from its centre (every circle of the input ranges but
      // the tiniest), so that no spoke degenerates or crosses a chord after the rounding.
      if (m < circle_of_outline.size() && circle_of_outline[m] >= 0 &&
          circles[circle_of_outline[m]].inner * kUnitsPerMetre >= kMinSpokeUnits) {
        // Spokes from every corner to the centre: the chords of a circle all touch one inner circle,
        // a degenerate input whose interior diagram Boost builds with exact arithmetic; with the
        // spokes the interior is triangles with one vertex each. Nearer to every free point is the
        // ring, so the diagram in the free space is the same.
        const int c = circle_of_outline[m];
        const IntPoint centre = to_int(circles[c].circle.center);
        const std::size_t end = segments.size();
        for (std::size_t k = first; k < end; ++k) {
          segments.emplace_back(segments[k].low(), centre);
          rings.add_spoke(k);
          spokes.emplace_back(segments.size() - 1, c);
        }
      }
      continue;
    }
    if (group.at_bounds) {
      at_walls_members.insert(at_walls_members.end(), group.members.begin(), group.members.end());
      continue;
    }
    if (traced(group.members, false)) {
      if (stopped) return std::nullopt;
      continue;
    }
    // A group away from the walls merges on its own: the outer rings of its union are holes of the
    // free space, the holes of its union are free pockets.
    bp::polygon_set_data<int> merged;
    for (std::size_t member : group.members) insert(merged, member);
    add_regions(merged, false);
    if (stop()) return std::nullopt;
  }
  // The free space next to the walls: the bounds minus the groups that reach them.
  if (!traced(at_walls_members, true)) {
    bp::polygon_set_data<int> at_walls, free_space;
    for (std::size_t member : at_walls_members) insert(at_walls, member);
    free_space.insert(bp::rectangle_data<int>(lo.x(), lo.y(), hi.x(), hi.y()));
    free_space -= at_walls;
    add_regions(free_space, true);
  }
  if (stopped || stop()) return std::nullopt;

  // Which circle (if any) each segment comes from, to drop vertices made by one circle alone.
  const CircleIndex circle_index(circles);
  std::vector<int> circle_of_segment(segments.size(), -1);
  for (std::size_t s = 0; s < segments.size(); ++s)
    circle_of_segment[s] =
        circle_index.circle_of(to_metres(segments[s].low()), to_metres(segments[s].high()));
  for (const auto& [s, c] : spokes) circle_of_segment[s] = c;

  StoppableDiagram vd(stop);
  try {
    VoronoiBuilder builder;  // Boost's, with the circles through corners in closed form: voronoi_circles.hpp
    bp::insert(segments.begin(), segments.end(), &builder);
    builder.construct(&vd);
  } catch (const SweepStopped&) {
    return std::nullopt;
  }
  if (stop()) return std::nullopt;
  // A vertex is on the free side of its nearest site (each of its cells' sites is a nearest
  // boundary element), found in constant time; only then is its clearance measured, which
  // keeps the exact depth of points inside large polygons (O(vertices) each) out of the build.
  // The sites are within `tolerance` of the obstacles (the chords, and the rounding: under 0.71
  // units), so when they hold every obstacle a free vertex that far beyond the clearance is clear.
  const double tolerance = (chord_error + 2.0 / kUnitsPerMetre) * kUnitsPerMetre;  // units
  const double min_units = min_clearance * kUnitsPerMetre;
  const auto is_clear = [&](const bp::voronoi_vertex<double>& v) {
    const double distance = rings.site_distance(segments, *v.incident_edge()->cell(), v);
    if (distance + tolerance < min_units) return false;  // too close whichever side it is on
    if (distance > tolerance) {
      if (!rings.on_free_side(segments, *v.incident_edge()->cell(), v)) return false;
      if (complete && distance - tolerance >= min_units) return true;
    }
    return has_clearance(world, position(v), min_clearance);
  };
  // Boundary elements of a site: its circle, or its own segment; a corner (a point site) belongs to both
  // segments it joins, whichever of them Boost filed it under.
  const auto element = [&](std::size_t s) -> std::size_t {
    return circle_of_segment[s] >= 0 ? static_cast<std::size_t>(circle_of_segment[s]) : circles.size() + s;
  };
  const auto elements = [&](const bp::voronoi_cell<double>* cell) -> std::array<std::size_t, 2> {
    const std::size_t s = cell->source_index();
    if (!cell->contains_point()) return {element(s), element(s)};
    const bool start = cell->source_category() == bp::SOURCE_CATEGORY_SEGMENT_START_POINT;
    return {element(s), element(start ? rings.previous(s) : rings.next(s))};
  };
  // A vertex: three of its cells with no element in common (a point where one element's nearest part
  // changes from an edge to its corner is not one).
  const auto between_three_elements = [&](const bp::voronoi_vertex<double>& v) {
    std::array<std::array<std::size_t, 2>, 8> sites;
    std::size_t count = 0;
    const auto* e = v.incident_edge();
    do {
      if (count == sites.size()) return true;  // eight or more cells meet: a vertex in any case
      sites[count++] = elements(e->cell());
      e = e->rot_next();
    } while (e != v.incident_edge());
    const auto apart = [](const std::array<std::size_t, 2>& a, const std::array<std::size_t, 2>& b) {
      return a[0] != b[0] && a[0] != b[1] && a[1] != b[0] && a[1] != b[1];
    };
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t j = i + 1; j < count; ++j)
        if (apart(sites[i], sites[j]))
          for (std::size_t k = j + 1; k < count; ++k)
            if (apart(sites[i], sites[k]) && apart(sites[j], sites[k])) return true;
    return false;
  };
  return extract_graph(vd, world, min_clearance, is_clear, between_three_elements, stop);
}

std::vector<Vec2> voronoi_vertices(const CollisionWorld& world, double min_clearance) {
  return voronoi_graph(world, min_clearance).vertices;
}

VoronoiGraph delaunay_circumcentres(const CollisionWorld& world, double min_clearance) {
  return *delaunay_circumcentres(world, min_clearance, [] { return false; });
}

std::optional<VoronoiGraph> delaunay_circumcentres(const CollisionWorld& world, double min_clearance,
                                                   const std::function<bool()>& stop) {
  check_clearance(min_clearance);
  std::vector<IntPoint> centres;
  // At most kMaxDelaunayCentres obstacles, every k-th: Boost sorts all sites before its first poll.
  const std::vector<StaticObstacle>& obstacles = world.obstacles();
  const std::size_t stride = (obstacles.size() + kMaxDelaunayCentres - 1) / kMaxDelaunayCentres;
  for (std::size_t k = 0; k < obstacles.size(); k += std::max<std::size_t>(stride, 1)) {
    const StaticObstacle& obstacle = obstacles[k];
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
  if (stop()) return std::nullopt;
  // Boost's point Voronoi diagram needs distinct sites.
  std::sort(centres.begin(), centres.end(), [](const IntPoint& a, const IntPoint& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  centres.erase(std::unique(centres.begin(), centres.end()), centres.end());

  StoppableDiagram vd(stop);
  try {
    bp::construct_voronoi(centres.begin(), centres.end(), &vd);
  } catch (const SweepStopped&) {
    return std::nullopt;
  }
  std::optional<VoronoiGraph> graph = extract_graph(
      vd, world, min_clearance,
      [&](const bp::voronoi_vertex<double>& v) { return has_clearance(world, position(v), min_clearance); },
      [](const bp::voronoi_vertex<double>&) { return true; }, stop);
  if (graph) graph->input = VoronoiInput::Centres;
  return graph;
}

std::optional<VoronoiGraph> attraction_graph(const CollisionWorld& world, double min_clearance,
                                             const std::function<bool()>& stop, const StopCondition& setup) {
  check_clearance(min_clearance);
  std::size_t vertices = 0;
  for (const StaticObstacle& obstacle : world.obstacles())
    vertices += std::holds_alternative<Circle>(obstacle.shape) ? 8 : shape_vertices(obstacle.shape).size();
  if (!setup.deadline)
    return vertices > kMaxVoronoiObstacleVertices ? delaunay_circumcentres(world, min_clearance, stop)
                                                  : voronoi_graph(world, min_clearance, stop);
  // The boundary graph gets the first share of the time left, and is tried only when the estimate
  // says it could fit in a few times that share (Boost sorts all its sites before the first poll);
  // the centres get what remains. The caller's stop ends the whole build; the setup's deadline only
  // moves on to the next input.
  const StopCondition::Clock::time_point now = setup.now();
  const auto left = std::max(*setup.deadline - now, StopCondition::Clock::duration{0});
  const StopCondition boundary_setup = setup.until(
      now + std::chrono::duration_cast<StopCondition::Clock::duration>(left * kBoundaryGraphShare));
  const double boundary_share_s = std::chrono::duration<double>(left).count() * kBoundaryGraphShare;
  const bool boundary_may_fit =
      kVoronoiSecondsPerVertex * static_cast<double>(vertices) <= kBoundaryGraphTries * boundary_share_s;
  const auto attempt = [&](const StopCondition& within, auto build) -> std::optional<VoronoiGraph> {
    if (within.expired()) return std::nullopt;
    return build([&] { return stop() || within.expired(); });
  };
  std::optional<VoronoiGraph> graph;
  if (boundary_may_fit)
    graph = attempt(boundary_setup, [&](const std::function<bool()>& cut) {
      return voronoi_graph(world, min_clearance, cut);
    });
  if (!graph && !stop())
    graph = attempt(setup, [&](const std::function<bool()>& cut) {
      return delaunay_circumcentres(world, min_clearance, cut);
    });
  if (graph) return graph;
  if (stop()) return std::nullopt;
  VoronoiGraph none;
  none.input = VoronoiInput::None;
  return none;
}

}  // namespace amrrt
