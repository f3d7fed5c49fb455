#pragma once
/// @file
/// Voronoi attraction points of a scene's static obstacles, for the U_vor potential of
/// AM-RRT* (paper section 3.1, Eq. 4).
///
/// Two constructions are offered:
///  - voronoi_graph(): the generalized Voronoi diagram (medial axis) of the free space's
///    boundary — obstacle edges, box edges, circles discretised into short chords, the grid
///    layer's occupied cells, and the map walls — built with Boost.Polygon. Its vertices are the points of
///    the free space that are locally farthest from the obstacles: they sit between two or more obstacles.
///  - delaunay_circumcentres(): the paper's literal wording, "Voronoi points are the
///    circumscribed centre of three obstacles": the circumcentres of the Delaunay triangles of
///    the obstacle centres (the vertices of the Voronoi diagram of those centre points).
/// Both keep only points inside the bounds whose point clearance is at least `min_clearance`.
///
/// Units: metres, world frame. Boost.Polygon works on integers: inputs are rounded to 0.1 mm.

#include <cstddef>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/stop_condition.hpp"

namespace amrrt {

/// What a Voronoi graph was built from: a build within a setup budget (attraction_graph()) falls
/// back to a coarser input when the finer one does not fit.
enum class VoronoiInput {
  Boundaries,  ///< the free space's boundary: voronoi_graph()
  Centres,     ///< the obstacle centres: delaunay_circumcentres(), O(n log n) in the obstacles
  None,        ///< nothing fitted: the graph is empty (AM-RRT* then has the goal potential only)
};

/// Vertices of a Voronoi diagram (metres) and its edges as straight segments (metres).
/// Curved edges of a generalized diagram are polylines of segments about
/// `kVoronoiSegmentSpacing` long whose corners lie on the diagram.
struct VoronoiGraph {
  std::vector<Vec2> vertices;
  std::vector<std::pair<Vec2, Vec2>> segments;
  VoronoiInput input = VoronoiInput::Boundaries;
};

/// Target length of the segments that approximate a curved Voronoi edge, metres.
inline constexpr double kVoronoiSegmentSpacing = 0.25;

/// At most this many boxes stand for a world's grid layer in voronoi_graph(): a grid whose
/// occupied cells merge into more is coarsened by 2 x 2 blocks (occupied when any cell is) until
/// they fit, so the boxes still cover every occupied cell.
inline constexpr std::size_t kMaxVoronoiGridBoxes = std::size_t{1} << 13;

/// The generalized Voronoi diagram of `world`'s static obstacles, grid layer and walls, restricted to
/// the part with CollisionWorld::point_clearance >= `min_clearance` (metres; pass the robot's
/// bounding radius plus a safety margin): its vertices, and its edges as segments whose end
/// points and midpoint have that clearance.
///
/// Overlapping obstacles are merged first (the diagram is built on the boundary of the free
/// space, clipped to the bounds); an obstacle whose bounding box meets no other one's and lies
/// inside the bounds joins the boundary as it is. A vertex of the graph is between three boundary
/// elements (a corner counts as part of both edges it joins, so where a point nearest to one edge
/// becomes nearest to its corner is no vertex). The grid layer's occupied cells count as
/// obstacles (as kMaxVoronoiGridBoxes says). Circles are replaced by inscribed polygons with a
/// chord error of at most 1 cm, or, when that would take more than 2^12 chords for all circles
/// together, the error that keeps them to about 2^12 (at least 8 per circle): the work is then
/// bounded by the polygon edges plus 2^12 chords (or 8 per circle). A vertex is kept only if it is
/// equidistant to at least three boundary elements (a wall or polygon edge each count as one element, a whole
/// circle counts as one), so the many points where consecutive chords of one circle meet another boundary are
/// not reported as vertices: they are artefacts of the discretisation and lie on edges.
/// @throws std::invalid_argument if `min_clearance` is negative or not finite.
VoronoiGraph voronoi_graph(const CollisionWorld& world, double min_clearance);
/// As above, polling `stop()` between stages, every 256 new edges of Boost's sweep and every 256
/// diagram elements afterwards: std::nullopt once it returns true. Touching axis-aligned rectangles
/// (grid cells, a map's merged boxes) are traced on the grid of their coordinates, linear in it and
/// polled; only groups of other overlapping shapes go through Boost's polygon boolean, not polled
/// inside.
std::optional<VoronoiGraph> voronoi_graph(const CollisionWorld& world, double min_clearance,
                                          const std::function<bool()>& stop);

/// Obstacle vertices (a circle counts 8) above which attraction_graph() without a setup deadline
/// builds from the obstacle centres instead of their boundaries (voronoi_graph() takes about 0.7 s
/// CPU at this size: docs/reliability.md).
inline constexpr std::size_t kMaxVoronoiObstacleVertices = std::size_t{1} << 15;

/// At most this many obstacle centres go into delaunay_circumcentres() (a sample of larger worlds).
inline constexpr std::size_t kMaxDelaunayCentres = std::size_t{1} << 14;

/// Share of a setup budget that attraction_graph() gives the boundary graph before it falls back.
inline constexpr double kBoundaryGraphShare = 0.75;

/// The attraction graph of `world` within the setup budget `setup` (its deadline, on its clock):
/// voronoi_graph() until kBoundaryGraphShare of the time to the deadline has passed (tried only when
/// 2e-5 s per obstacle vertex, its cost on 5000 disks, is at most four times that share); if that did not
/// finish, delaunay_circumcentres() until the deadline; if that did not finish either, an empty graph
/// with input None. The result's `input` says which. Without a deadline: voronoi_graph() up to
/// kMaxVoronoiObstacleVertices obstacle vertices, delaunay_circumcentres() above. std::nullopt once
/// `stop()` (the caller's own condition, polled as in voronoi_graph()) is true.
/// @throws std::invalid_argument if `min_clearance` is negative or not finite.
std::optional<VoronoiGraph> attraction_graph(const CollisionWorld& world, double min_clearance,
                                             const std::function<bool()>& stop, const StopCondition& setup);

/// voronoi_graph(world, min_clearance).vertices.
std::vector<Vec2> voronoi_vertices(const CollisionWorld& world, double min_clearance);

/// The Voronoi diagram of the obstacle centres (circle centres, box centres, polygon area
/// centroids): its vertices are the circumcentres of the Delaunay triangles of those centres.
/// Filtered like voronoi_graph(). Fewer than three non-collinear centres give no vertex. Above
/// kMaxDelaunayCentres obstacles only every k-th one's centre is used (k the smallest that fits). The
/// graph's `input` is Centres.
/// @throws std::invalid_argument if `min_clearance` is negative or not finite.
VoronoiGraph delaunay_circumcentres(const CollisionWorld& world, double min_clearance);
/// As above, polling `stop()` every 256 new edges of the sweep and every 256 diagram elements:
/// std::nullopt once it returns true.
std::optional<VoronoiGraph> delaunay_circumcentres(const CollisionWorld& world, double min_clearance,
                                                   const std::function<bool()>& stop);

}  // namespace amrrt
