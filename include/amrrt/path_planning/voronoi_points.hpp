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

namespace amrrt {

/// Vertices of a Voronoi diagram (metres) and its edges as straight segments (metres).
/// Curved edges of a generalized diagram are polylines of segments about
/// `kVoronoiSegmentSpacing` long whose corners lie on the diagram.
struct VoronoiGraph {
  std::vector<Vec2> vertices;
  std::vector<std::pair<Vec2, Vec2>> segments;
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
/// inside the bounds joins the boundary as it is. The grid layer's occupied cells count as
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
/// diagram elements afterwards: std::nullopt once it returns true. Not polled inside the merge of
/// overlapping obstacles (Boost's polygon boolean).
std::optional<VoronoiGraph> voronoi_graph(const CollisionWorld& world, double min_clearance,
                                          const std::function<bool()>& stop);

/// voronoi_graph(world, min_clearance).vertices.
std::vector<Vec2> voronoi_vertices(const CollisionWorld& world, double min_clearance);

/// The Voronoi diagram of the obstacle centres (circle centres, box centres, polygon area
/// centroids): its vertices are the circumcentres of the Delaunay triangles of those centres.
/// Filtered like voronoi_graph(). Fewer than three non-collinear centres give no vertex.
/// @throws std::invalid_argument if `min_clearance` is negative or not finite.
VoronoiGraph delaunay_circumcentres(const CollisionWorld& world, double min_clearance);

}  // namespace amrrt
