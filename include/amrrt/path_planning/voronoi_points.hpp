#pragma once
/// @file
/// Voronoi attraction points of a scene's static obstacles, for the U_vor potential of
/// AM-RRT* (paper section 3.1, Eq. 4).
///
/// Two constructions are offered:
///  - voronoi_graph(): the generalized Voronoi diagram (medial axis) of the free space's
///    boundary — obstacle edges, box edges, circles discretised into short chords, and the map
///    walls — built with Boost.Polygon. Its vertices are the points of the free space that are
///    locally farthest from the obstacles: they sit between two or more obstacles.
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

/// The generalized Voronoi diagram of `world`'s static obstacles and walls, restricted to
/// the part with CollisionWorld::point_clearance >= `min_clearance` (metres; pass the robot's
/// bounding radius plus a safety margin): its vertices, and its edges as segments whose end
/// points and midpoint have that clearance.
///
/// Overlapping obstacles are merged first (the diagram is built on the boundary of the free
/// space, clipped to the bounds). Circles are replaced by inscribed polygons with a chord
/// error of at most 1 mm, or, when that would take more than 2^14 chords for all circles
/// together, the error that keeps them to about 2^14 (at least 8 per circle): the work is then
/// bounded by the polygon edges plus 2^14 chords (or 8 per circle). A vertex is kept only if it is
/// equidistant to at least three boundary elements (a wall or polygon edge each count as one element, a whole
/// circle counts as one), so the many points where consecutive chords of one circle meet another boundary are
/// not reported as vertices: they are artefacts of the discretisation and lie on edges.
/// @throws std::invalid_argument if `min_clearance` is negative or not finite.
VoronoiGraph voronoi_graph(const CollisionWorld& world, double min_clearance);
/// As above, polling `stop()` between stages and every few thousand diagram elements: std::nullopt
/// once it returns true (Boost's diagram construction itself is not interrupted).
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
