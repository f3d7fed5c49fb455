#pragma once
/// @file
/// The reference shortest collision-free path of a disk robot among a scene's static
/// obstacles: the physical limit every planner's path length is measured against, with a
/// proven lower bound next to it.
///
/// Units: metres. Frame: the scene's world frame. Dynamic obstacles are ignored.
///
/// ## Problem
/// The robot is a disk of radius r. Its free space is the bounds shrunk by r (the walls)
/// minus every obstacle inflated by r (Minkowski sum with the disk). A shortest path there
/// is taut: straight segments and arcs, the arcs lying on circles of radius ρ = R + r about
/// circle obstacles (radius R) and ρ = r about convex vertices of boxes and polygons, over
/// the range of that vertex's exterior normals. Reflex vertices and the walls are never
/// wrapped. The path runs from scene.start.position() to scene.goal.position() exactly (the
/// goal tolerance disk is not used).
///
/// ## Method
/// Every arc is replaced by polygon chains with vertices at the same angles φ_0 … φ_k, at
/// most 2π/n apart (n chosen from the tolerance, see below; polygon vertices are covered
/// from their first to their last exterior normal, circles all round):
///  * inner chain: vertices on the circle, distance ρ from the centre. The inner chains and
///    the obstacles' vertices span convex pieces (one polygon per circle; per polygon edge the
///    convex hull of the edge and the inner chains of its two end vertices) whose union U_in
///    lies inside the inflated obstacles, so every truly collision-free path avoids U_in;
///  * outer chain: the inner chain scaled by s = 1/cos(Δφ/2) about the centre, which makes its
///    edges tangent to the circle, pushed out by kContactClearance so that grazing segments are
///    not decided by the collision checker's contact tolerance. Its union U_out contains the
///    inflated obstacles.
/// Two shortest-path searches (A* with the Euclidean heuristic over a visibility graph
/// built lazily, one node per chain vertex plus start and goal) then give:
///  * `length`: the shortest path over outer-chain vertices whose every segment
///    CollisionWorld::is_motion_valid accepts. It is a collision-free path, so
///    L_true <= length.
///  * `lower_bound`: the exact shortest path around U_in (edges decided by exact
///    segment-versus-convex-piece tests, which are permissive by 1e-9 m so that rounding can
///    only loosen the bound). U_in's free space contains the true free space, and a shortest
///    path among polygons bends only at their convex vertices, which are all nodes, so
///    lower_bound <= L_true.
/// Candidate edges are pruned by local tangency: a segment is kept only if, at each chain
/// vertex it touches, the two neighbours of that vertex in one convex piece lie on the same
/// side of its line (or on it). A shortest path among convex pieces satisfies this at every
/// bend, so the pruning removes no edge of the optimum; start and goal connect to any node.
///
/// ## What is guaranteed
///  * Always (exact collision world, rounding aside): lower_bound <= L_true <= length.
///  * n is the smallest count (at least 8) with s - 1 = 1/cos(π/n) - 1 <= relative_tolerance / 2
///    (n = 100 for the default 1e-3). Scaling
///    every wrapped chain by s lengthens a taut path by at most about (s - 1) times its arc
///    length (the derivative of a taut path's length with respect to an arc radius is that
///    arc's angle), so length <= (1 + relative_tolerance) * lower_bound when no passage the
///    optimum uses is narrower than about (s - 1) ρ. This is the expected case, not a
///    guarantee: a passage narrower than the chains resolve is open for U_in but closed for
///    U_out. Whenever the gap exceeds the tolerance, n is doubled (at most
///    kMaxRefinements times) and the tightest bounds found are kept.
///  * `within_tolerance` reports the certificate length <= (1 + relative_tolerance) *
///    lower_bound, which implies length <= (1 + relative_tolerance) * L_true.
///
/// Cost: n nodes per circle and about n/2π per radian of polygon turn; each search expands
/// nodes in A* order and scans all nodes for tangent candidates (O(nodes^2) cheap tests at
/// worst), so it is meant for tens of obstacles, not for building maps.
///
/// ## The grid method (large scenes)
/// Above ReferenceOptions::max_tangent_nodes chain vertices (estimated before building them),
/// ReferenceMethod::Automatic uses an any-angle grid search instead: Theta* (Nash, Daniel,
/// Koenig & Felner, AAAI 2007) over square cells of `grid_cell` metres, each cell decided
/// lazily when the search reaches it. A cell is *free* when the disk of radius r plus half the
/// cell's diagonal at its centre is collision-free (then the robot may be anywhere in it); a
/// line of sight through free cells only needs no further check, one through a cell whose
/// centre is merely valid is decided by CollisionWorld::is_motion_valid, one through a cell
/// whose centre is in collision is refused. The path found is shortened greedily by exact
/// motion checks. Guarantee: `length` is an UPPER bound on L_true (every segment is accepted
/// by is_motion_valid); `lower_bound` is only the straight-line distance from start to goal.
/// A passage narrower than about one cell beyond the robot may be missed: `found` is then
/// false with a finite lower bound.
///
/// ## Time limit
/// ReferenceOptions::time_limit_s bounds the whole computation, and ReferenceOptions::stop lets a
/// caller bound it by its own deadline or cancel flag (amrrt_plan: its `--time`), both polled every
/// few hundred search steps and between stages on the stop's clock (steady_clock unless the stop
/// brings one): once either says stop the result is `timed_out`, not found.

#include <cstddef>
#include <limits>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"
#include "amrrt/scene/stop_condition.hpp"

namespace amrrt {

/// How the reference path is computed (see the file comment).
enum class ReferenceMethod {
  Automatic,     ///< TangentGraph up to max_tangent_nodes chain vertices, else (or with a grid layer) Grid
  TangentGraph,  ///< certified bracket lower_bound <= L_true <= length
  Grid,          ///< any-angle grid search: length is an upper bound only
};

/// The finest relative_tolerance: about 3000 chain vertices per circle, 4x that after the refinements.
inline constexpr double kMinRelativeTolerance = 1e-6;

/// Parameters of reference_shortest_path().
struct ReferenceOptions {
  /// TangentGraph: target for length / lower_bound - 1, in [kMinRelativeTolerance, 0.5].
  double relative_tolerance = 1e-3;
  /// Seconds for the whole computation on `stop`'s clock, > 0; infinity: no limit.
  double time_limit_s = std::numeric_limits<double>::infinity();
  /// The caller's deadline, cancel flag and clock; the earlier of its deadline and time_limit_s ends
  /// the computation. Default: never stops.
  StopCondition stop;
  ReferenceMethod method = ReferenceMethod::Automatic;
  /// Automatic: the largest estimated chain vertex count still solved by TangentGraph, >= 0.
  std::size_t max_tangent_nodes = 8000;
  /// Grid: cell side, metres, giving at most 2^23 cells; 0 picks robot radius / 4, coarsened to
  /// at most 2^22 cells.
  double grid_cell = 0.0;
};

/// The reference shortest path and its bounds.
struct ReferencePath {
  /// True when a collision-free path was found. False with an infinite lower_bound means
  /// the goal is provably unreachable (or start or goal is in collision); false with a finite
  /// lower_bound means only a passage too narrow for the chains could connect them.
  bool found = false;
  /// Start, bend points, goal (metres). Consecutive points are joined by collision-free
  /// straight motions (CollisionWorld::is_motion_valid). Start and goal are both present
  /// even when they coincide. Empty when not found.
  std::vector<Vec2> waypoints;
  /// Length of the waypoint polyline, metres; +infinity when not found.
  double length = 0.0;
  /// Metres: a proven lower bound on the true shortest length (see the file comment);
  /// +infinity when no path exists.
  double lower_bound = 0.0;
  /// length <= (1 + relative_tolerance) * lower_bound.
  bool within_tolerance = false;
  /// Polygon chain resolution used by the returned path: vertices per full turn.
  int chain_resolution = 0;
  /// Nodes of the returned path's graph (valid chain vertices plus start and goal; Grid: the
  /// cells the search decided).
  std::size_t graph_nodes = 0;
  /// Graph edges found collision-free during that search (the graph is built lazily, so
  /// edges the search never needed are not counted; Grid: the cells expanded).
  std::size_t graph_edges = 0;
  /// True when the time limit ended the computation first (then found is false and both
  /// bounds are those known so far: lower_bound at least the straight-line distance).
  bool timed_out = false;
  /// The method that produced this result (never Automatic).
  ReferenceMethod method = ReferenceMethod::TangentGraph;
  /// Grid: the cell side used, metres; 0 for TangentGraph.
  double grid_cell = 0.0;
};

/// Clearance added to outer chain vertices, metres: larger than the collision world's
/// 1e-6 m contact tolerance for polygons, small against any path length.
inline constexpr double kContactClearance = 1e-5;

/// Times the chain resolution may be doubled when the gap exceeds the tolerance.
inline constexpr int kMaxRefinements = 2;

/// Computes the reference shortest path from scene.start.position() to
/// scene.goal.position() for a disk robot (headings are ignored).
///
/// @param scene  start and goal; its robot must be a disk.
/// @param world  the collision world built from `scene` (its bounds, robot and static
///               obstacles define the geometry and decide every motion).
/// @throws std::invalid_argument when the scene's or the world's robot is not a disk, when an
///         option is out of range, or when a polygon obstacle has fewer than three vertices.
ReferencePath reference_shortest_path(const Scene& scene, const CollisionWorld& world,
                                      const ReferenceOptions& options);

/// reference_shortest_path() with the default options and the given relative_tolerance.
ReferencePath reference_shortest_path(const Scene& scene, const CollisionWorld& world,
                                      double relative_tolerance = 1e-3);

}  // namespace amrrt
