#include "amrrt/path_planning/reference_shortest_path.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

#include "reference_grid_search.hpp"
#include "support/checked_int.hpp"

namespace amrrt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Slack of the relaxed (inner) geometry tests, metres: a point or segment must be this deep
/// inside a piece to count as colliding, so rounding can only make the lower bound looser.
constexpr double kRelaxedSlack = 1e-9;

enum class ChainKind { Inner, Outer };

/// A convex polygon with outward unit edge normals: a piece of the inner union U_in.
struct ConvexPiece {
  std::vector<Vec2> normals;
  std::vector<double> offsets;  // normal . x <= offset inside
  Vec2 lo, hi;                  // bounding box
};

/// Chain vertices with the two pruning neighbours of each (both in one convex piece
/// that contains the vertex), and for the inner chains the pieces of U_in.
struct ChainSet {
  std::vector<Vec2> nodes, before, after;
  std::vector<ConvexPiece> pieces;

  void add(const Vec2& node, const Vec2& b, const Vec2& a) {
    nodes.push_back(node);
    before.push_back(b);
    after.push_back(a);
  }
};

Vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }

/// Distance of chain vertices from the arc's centre: on the circle (inner), or at the
/// circumscribed distance for this angular step plus the contact clearance (outer).
double chain_distance(double rho, double step, ChainKind kind) {
  return kind == ChainKind::Inner ? rho : rho / std::cos(0.5 * step) + kContactClearance;
}

ConvexPiece make_piece(const std::vector<Vec2>& points) {
  const std::vector<Vec2> hull = convex_hull(points);
  ConvexPiece piece;
  piece.lo = piece.hi = hull.front();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2 edge = hull[(i + 1) % hull.size()] - hull[i];
    const Vec2 normal = Vec2(edge.y(), -edge.x()).normalized();
    piece.normals.push_back(normal);
    piece.offsets.push_back(normal.dot(hull[i]));
    piece.lo = piece.lo.cwiseMin(hull[i]);
    piece.hi = piece.hi.cwiseMax(hull[i]);
  }
  return piece;
}

/// Chains around a circle obstacle: n vertices, one full turn.
void add_circle(const Circle& circle, double robot_radius, int resolution, ChainKind kind, ChainSet& out) {
  const double rho = circle.radius + robot_radius;
  const double step = 2.0 * M_PI / resolution;
  const double dist = chain_distance(rho, step, kind);
  std::vector<Vec2> ring(resolution);
  for (int j = 0; j < resolution; ++j) ring[j] = circle.center + dist * unit(j * step);
  for (int j = 0; j < resolution; ++j)
    out.add(ring[j], ring[(j + resolution - 1) % resolution], ring[(j + 1) % resolution]);
  if (kind == ChainKind::Inner) out.pieces.push_back(make_piece(ring));
}

/// Chains around the convex vertices of a polygon (counter-clockwise after normalisation),
/// the two edge-offset points of each reflex vertex, and (inner) one piece per edge.
void add_polygon(std::vector<Vec2> v, double robot_radius, int resolution, ChainKind kind, ChainSet& out) {
  const size_t m = v.size();
  if (signed_area2(v) < 0.0) std::reverse(v.begin(), v.end());
  auto next = [m](size_t i) { return (i + 1) % m; };
  auto prev = [m](size_t i) { return (i + m - 1) % m; };
  std::vector<Vec2> normals(m);  // outward normal of edge i = (v_i, v_{i+1})
  for (size_t i = 0; i < m; ++i) {
    const Vec2 d = v[next(i)] - v[i];
    normals[i] = Vec2(d.y(), -d.x()).normalized();
  }
  std::vector<std::vector<Vec2>> chain(m);
  std::vector<bool> convex(m);
  std::vector<double> cross_turn(m);
  const double offset_dist = kind == ChainKind::Inner ? robot_radius : robot_radius + kContactClearance;
  for (size_t i = 0; i < m; ++i) {
    const Vec2& n_in = normals[prev(i)];
    const Vec2& n_out = normals[i];
    cross_turn[i] = cross(v[i] - v[prev(i)], v[next(i)] - v[i]);
    convex[i] = cross_turn[i] > 0.0;
    if (convex[i]) {
      const double turn = std::atan2(cross(n_in, n_out), n_in.dot(n_out));  // in (0, pi)
      const int steps = std::max(1, detail::checked_int(std::ceil(turn * resolution / (2.0 * M_PI) - 1e-9),
                                                        "reference_shortest_path: steps"));
      const double step = turn / steps;
      const double dist = chain_distance(robot_radius, step, kind);
      const double first = std::atan2(n_in.y(), n_in.x());
      for (int j = 0; j <= steps; ++j) chain[i].push_back(v[i] + dist * unit(first + j * step));
    } else {
      chain[i] = {v[i] + offset_dist * n_in, v[i] + offset_dist * n_out};
    }
  }
  for (size_t i = 0; i < m; ++i) {
    const Vec2& last_of_previous = chain[prev(i)].back();
    const Vec2& first_of_next = chain[next(i)].front();
    const std::vector<Vec2>& c = chain[i];
    if (convex[i]) {
      for (size_t j = 0; j < c.size(); ++j)
        out.add(c[j], j > 0 ? c[j - 1] : last_of_previous, j + 1 < c.size() ? c[j + 1] : first_of_next);
    } else if (cross_turn[i] < 0.0) {
      // Usually inside the neighbouring edge's piece; a convex corner of U_in only next to
      // very short edges, where leaving it out would make the inner search incomplete.
      out.add(c[0], last_of_previous, v[i]);
      out.add(c[1], v[i], first_of_next);
    }
  }
  if (kind == ChainKind::Inner) {
    for (size_t i = 0; i < m; ++i) {
      const size_t j = next(i);
      std::vector<Vec2> points{v[i], v[j]};
      if (convex[i])
        points.insert(points.end(), chain[i].begin(), chain[i].end());
      else
        points.push_back(chain[i].back());
      if (convex[j])
        points.insert(points.end(), chain[j].begin(), chain[j].end());
      else
        points.push_back(chain[j].front());
      out.pieces.push_back(make_piece(points));
    }
  }
}

ChainSet build_chains(const CollisionWorld& world, int resolution, ChainKind kind) {
  if (world.occupancy())
    throw std::invalid_argument(
        "reference_shortest_path: the tangent graph needs obstacles, not a grid layer: use the grid method");
  ChainSet out;
  const double r = world.robot().radius;
  for (size_t k = 0; k < world.obstacles().size(); ++k) {
    const Shape& shape = world.obstacles()[k].shape;
    if (const auto* circle = std::get_if<Circle>(&shape)) {
      add_circle(*circle, r, resolution, kind, out);
    } else {
      std::vector<Vec2> vertices = shape_vertices(shape);
      if (vertices.size() < 3)
        throw std::invalid_argument("reference_shortest_path: obstacle " + std::to_string(k) + " ('" +
                                    world.obstacles()[k].name + "') is a polygon with fewer than 3 vertices");
      add_polygon(std::move(vertices), r, resolution, kind, out);
    }
  }
  return out;
}

bool point_inside_piece(const Vec2& p, const ConvexPiece& piece) {
  for (size_t e = 0; e < piece.normals.size(); ++e)
    if (piece.normals[e].dot(p) - piece.offsets[e] + kRelaxedSlack >= 0.0) return false;
  return true;
}

/// True when some point of [p, q] is deeper than kRelaxedSlack inside the piece
/// (parametric clipping against its half-planes).
bool segment_enters_piece(const Vec2& p, const Vec2& q, const ConvexPiece& piece) {
  if (std::max(p.x(), q.x()) <= piece.lo.x() || std::min(p.x(), q.x()) >= piece.hi.x() ||
      std::max(p.y(), q.y()) <= piece.lo.y() || std::min(p.y(), q.y()) >= piece.hi.y())
    return false;
  const Vec2 d = q - p;
  double t_in = 0.0, t_out = 1.0;
  for (size_t e = 0; e < piece.normals.size(); ++e) {
    const double a = piece.normals[e].dot(p) - piece.offsets[e] + kRelaxedSlack;  // < 0 inside at t = 0
    const double b = piece.normals[e].dot(d);
    if (b == 0.0) {
      if (a >= 0.0) return false;
      continue;
    }
    const double t = -a / b;
    if (b > 0.0)
      t_out = std::min(t_out, t);
    else
      t_in = std::max(t_in, t);
    if (t_in >= t_out) return false;
  }
  return true;
}

/// The relaxed problem: walls exact, obstacles replaced by U_in.
struct RelaxedWorld {
  Vec2 lo, hi;  // bounds shrunk by the robot radius
  const std::vector<ConvexPiece>* pieces;

  bool point_free(const Vec2& p) const {
    if ((p.array() < lo.array() - kRelaxedSlack).any() || (p.array() > hi.array() + kRelaxedSlack).any())
      return false;
    for (const ConvexPiece& piece : *pieces)
      if (point_inside_piece(p, piece)) return false;
    return true;
  }
  // Both ends are free and the shrunk bounds are convex, so only the pieces matter.
  bool segment_free(const Vec2& p, const Vec2& q) const {
    for (const ConvexPiece& piece : *pieces)
      if (segment_enters_piece(p, q, piece)) return false;
    return true;
  }
};

/// True unless a and b lie strictly on opposite sides of the line through x and y.
bool keeps_one_side(const Vec2& x, const Vec2& y, const Vec2& a, const Vec2& b) {
  const Vec2 d = y - x, xa = a - x, xb = b - x;
  const double sa = cross(d, xa), sb = cross(d, xb);
  // Near-collinear counts as on the line: keeping an edge is always safe.
  const double tol = 1e-12 * d.lpNorm<1>() * (xa.lpNorm<1>() + xb.lpNorm<1>());
  return !((sa > tol && sb < -tol) || (sa < -tol && sb > tol));
}

struct SearchResult {
  bool found = false;
  bool timed_out = false;
  std::vector<Vec2> waypoints;
  double length = kInf;
  size_t nodes = 0, edges = 0;
};

/// A* from node 0 (start) to node 1 (goal) over the lazily built tangent visibility graph.
/// Nodes from index 2 on are chain vertices with pruning neighbours `before`/`after`.
SearchResult search(const std::vector<Vec2>& points, const std::vector<Vec2>& before,
                    const std::vector<Vec2>& after,
                    const std::function<bool(const Vec2&, const Vec2&)>& segment_free,
                    const detail::Deadline& deadline) {
  const size_t n = points.size();
  const Vec2& goal = points[1];
  std::vector<double> g(n, kInf);
  std::vector<size_t> parent(n, n);
  std::vector<char> closed(n, 0);
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  g[0] = 0.0;
  open.push({(goal - points[0]).norm(), 0});
  SearchResult result;
  result.nodes = n;
  // The clock is read per expansion and within one: an expansion scans every node and may test a
  // segment against every convex piece (seconds for 3000 disks forced onto the tangent graph).
  std::size_t scanned = 0, tested = 0;
  while (!open.empty()) {
    if (deadline.passed()) {
      result.timed_out = true;
      return result;
    }
    const size_t x = open.top().second;
    open.pop();
    if (closed[x]) continue;
    closed[x] = 1;
    if (x == 1) break;
    const Vec2& px = points[x];
    for (size_t y = 1; y < n; ++y) {
      if (++scanned % 4096 == 0 && deadline.passed()) {
        result.timed_out = true;
        return result;
      }
      if (closed[y]) continue;
      const Vec2& py = points[y];
      if (x >= 2 && !keeps_one_side(px, py, before[x], after[x])) continue;
      if (y >= 2 && !keeps_one_side(py, px, before[y], after[y])) continue;
      const double candidate = g[x] + (py - px).norm();
      if (candidate >= g[y]) continue;
      if (++tested % 64 == 0 && deadline.passed()) {
        result.timed_out = true;
        return result;
      }
      if (!segment_free(px, py)) continue;
      ++result.edges;
      g[y] = candidate;
      parent[y] = x;
      open.push({candidate + (goal - py).norm(), y});
    }
  }
  if (!closed[1]) return result;
  result.found = true;
  for (size_t k = 1; k != n; k = parent[k]) result.waypoints.push_back(points[k]);
  std::reverse(result.waypoints.begin(), result.waypoints.end());
  result.length = 0.0;
  for (size_t k = 1; k < result.waypoints.size(); ++k)
    result.length += (result.waypoints[k] - result.waypoints[k - 1]).norm();
  return result;
}

/// Start, goal, then the chain vertices that pass `node_free`.
SearchResult search_chains(const ChainSet& chains, const Vec2& start, const Vec2& goal,
                           const std::function<bool(const Vec2&)>& node_free,
                           const std::function<bool(const Vec2&, const Vec2&)>& segment_free,
                           const detail::Deadline& deadline) {
  std::vector<Vec2> points{start, goal}, before{start, goal}, after{start, goal};
  // A look at the clock per node: node_free tests every convex piece, which with thousands of them
  // costs far more than the clock.
  for (size_t k = 0; k < chains.nodes.size(); ++k) {
    if (deadline.passed()) {
      SearchResult late;
      late.timed_out = true;
      return late;
    }
    if (!node_free(chains.nodes[k])) continue;
    points.push_back(chains.nodes[k]);
    before.push_back(chains.before[k]);
    after.push_back(chains.after[k]);
  }
  return search(points, before, after, segment_free, deadline);
}

/// Smallest n >= 8 with 1/cos(pi/n) - 1 <= tolerance / 2.
int initial_resolution(double relative_tolerance) {
  const double max_half_step = std::acos(1.0 / (1.0 + 0.5 * relative_tolerance));
  return std::max(
      8, detail::checked_int(std::ceil(M_PI / max_half_step), "reference_shortest_path: steps of a turn"));
}

/// Chain vertices build_chains() makes at this resolution (start and goal not counted).
std::size_t estimated_chain_nodes(const CollisionWorld& world, int resolution) {
  std::size_t nodes = 0;
  for (const StaticObstacle& obstacle : world.obstacles()) {
    if (std::holds_alternative<Circle>(obstacle.shape)) {
      nodes += static_cast<std::size_t>(resolution);
      continue;
    }
    // A polygon turns by 2 pi in all; each vertex adds at most one node beyond its share.
    const std::size_t vertices = shape_vertices(obstacle.shape).size();
    nodes += static_cast<std::size_t>(resolution) + 2 * vertices;
  }
  return nodes;
}

ReferencePath tangent_graph_path(const Vec2& start, const Vec2& goal, const CollisionWorld& world,
                                 double relative_tolerance, const detail::Deadline& deadline) {
  auto pose = [](const Vec2& p) { return Pose2{p.x(), p.y(), 0.0}; };
  ReferencePath out;
  out.length = kInf;
  out.lower_bound = (goal - start).norm();
  const double r = world.robot().radius;
  const auto motion_free = [&](const Vec2& p, const Vec2& q) {
    return world.is_motion_valid(pose(p), pose(q));
  };
  const auto pose_free = [&](const Vec2& p) { return world.is_valid(pose(p)); };

  double best_lower = out.lower_bound;
  int resolution = initial_resolution(relative_tolerance);
  for (int attempt = 0; attempt <= kMaxRefinements; ++attempt, resolution *= 2) {
    const ChainSet inner = build_chains(world, resolution, ChainKind::Inner);
    const RelaxedWorld relaxed{world.bounds().min + Vec2::Constant(r), world.bounds().max - Vec2::Constant(r),
                               &inner.pieces};
    const SearchResult lower = search_chains(
        inner, start, goal, [&](const Vec2& p) { return relaxed.point_free(p); },
        [&](const Vec2& p, const Vec2& q) { return relaxed.segment_free(p, q); }, deadline);
    if (lower.timed_out) {
      out.timed_out = !out.found;
      return out;
    }
    if (!lower.found) {  // even the relaxed problem has no path: none exists
      out = ReferencePath{};
      out.length = out.lower_bound = kInf;
      return out;
    }
    best_lower = std::max(best_lower, lower.length);
    out.lower_bound = best_lower;

    const SearchResult upper = search_chains(build_chains(world, resolution, ChainKind::Outer), start, goal,
                                             pose_free, motion_free, deadline);
    if (upper.found && upper.length < out.length) {
      out.found = true;
      out.waypoints = upper.waypoints;
      out.length = upper.length;
      out.chain_resolution = resolution;
      out.graph_nodes = upper.nodes;
      out.graph_edges = upper.edges;
    }
    out.within_tolerance = out.found && out.length <= (1.0 + relative_tolerance) * out.lower_bound;
    if (upper.timed_out) {
      out.timed_out = !out.found;
      return out;
    }
    if (out.within_tolerance) break;
  }
  return out;
}

// Largest grid the grid method allocates: 14 bytes per cell, 117 MB. The automatic cell size
// keeps to half of it.
constexpr double kMaxGridCells = 1 << 23;

/// Grid cells: a quarter of the robot radius, coarser when that would exceed kMaxGridCells / 2.
double grid_cell_size(const CollisionWorld& world, double requested) {
  if (requested > 0.0) return requested;
  const Bounds2& b = world.bounds();
  return std::max(world.robot().radius / 4.0, std::sqrt(b.width() * b.height() / (0.5 * kMaxGridCells)));
}

}  // namespace

ReferencePath reference_shortest_path(const Scene& scene, const CollisionWorld& world,
                                      const ReferenceOptions& options) {
  if (!scene.robot.is_disk() || !world.robot().is_disk())
    throw std::invalid_argument(
        "reference_shortest_path: the robot footprint must be a disk (a rectangle footprint has no "
        "tangent-graph shortest path)");
  // Below 1e-6 the chain resolution outgrows an int (1e-300: pi / acos(1) is infinite) and the chains
  // any memory.
  if (!(options.relative_tolerance >= kMinRelativeTolerance && options.relative_tolerance <= 0.5))
    throw std::invalid_argument("reference_shortest_path: relative_tolerance must be in [1e-6, 0.5], got " +
                                std::to_string(options.relative_tolerance));
  if (!(options.time_limit_s > 0.0))
    throw std::invalid_argument("reference_shortest_path: time_limit_s must be > 0, got " +
                                std::to_string(options.time_limit_s));
  if (!(options.grid_cell >= 0.0 && std::isfinite(options.grid_cell)))
    throw std::invalid_argument("reference_shortest_path: grid_cell must be finite and >= 0, got " +
                                std::to_string(options.grid_cell));
  const Vec2 start = scene.start.position(), goal = scene.goal.position();
  auto pose = [](const Vec2& p) { return Pose2{p.x(), p.y(), 0.0}; };
  const detail::Deadline deadline(options.stop, options.time_limit_s);

  ReferenceMethod method = options.method;
  if (method == ReferenceMethod::Automatic)
    method =
        !world.occupancy() && estimated_chain_nodes(world, initial_resolution(options.relative_tolerance)) <=
                                  options.max_tangent_nodes
            ? ReferenceMethod::TangentGraph
            : ReferenceMethod::Grid;
  const double cell = grid_cell_size(world, options.grid_cell);
  if (method == ReferenceMethod::Grid &&
      std::ceil(world.bounds().width() / cell) * std::ceil(world.bounds().height() / cell) > kMaxGridCells)
    throw std::invalid_argument("reference_shortest_path: grid_cell " + std::to_string(cell) +
                                " m gives more than 2^23 cells");

  ReferencePath out;
  out.method = method;
  out.length = kInf;
  out.lower_bound = kInf;
  if (!world.is_valid(pose(start)) || !world.is_valid(pose(goal))) return out;
  if (start == goal) {
    out.found = out.within_tolerance = true;
    out.waypoints = {start, goal};
    out.length = out.lower_bound = 0.0;
    out.graph_nodes = 2;
    return out;
  }
  if (method == ReferenceMethod::Grid) return detail::grid_reference_path(start, goal, world, cell, deadline);
  return tangent_graph_path(start, goal, world, options.relative_tolerance, deadline);
}

ReferencePath reference_shortest_path(const Scene& scene, const CollisionWorld& world,
                                      double relative_tolerance) {
  ReferenceOptions options;
  options.relative_tolerance = relative_tolerance;
  return reference_shortest_path(scene, world, options);
}

}  // namespace amrrt
