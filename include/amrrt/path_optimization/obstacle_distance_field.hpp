#pragma once
/// @file
/// A Euclidean distance field of a collision world for gradient-based path optimization.

#include <limits>
#include <stdexcept>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/stop_condition.hpp"

namespace amrrt {

/// CollisionWorld::point_clearance sampled on a square grid over the bounds (plus two cells of
/// padding) and interpolated by bicubic Catmull-Rom splines, so that the value is continuous with
/// a continuous gradient. Between nodes the error is of the order of the resolution squared times
/// the curvature of the distance function (larger at concave corners and on the medial axis).
/// Outside the grid the value decreases with the distance from the grid.
///
/// Built in time linear in the nodes: the obstacles (and the grid layer's cells) are rasterized
/// onto the nodes, each node owning the square of one cell about it (boundary squares, inside
/// nodes), and an exact Euclidean distance transform (Felzenszwalb-Huttenlocher) on blocks of 4 x 4
/// nodes (a block is boundary when one of its squares is) gives every node D, within
/// e = 7 h / sqrt(2) (h the resolution) of its distance to the nearest obstacle boundary. Nodes with
/// D - e <= `band` or within `band` of a wall are sampled exactly (as point_clearance); every other
/// node takes +-max(D, band) (minus inside an obstacle) or its exact wall distance when smaller.
/// Error bound at the nodes, against point_clearance: 0 within `band` of the obstacles; beyond it
/// the sign is right, |value| > band, and |value - point_clearance| <= e (inside obstacles that
/// overlap one another the depth may be underestimated further: the value is minus the distance to
/// the nearest boundary, or to the grid's outer ring for an obstacle reaching beyond the grid). A
/// caller that only needs values up to some distance D sets band >= D + 3 resolutions (the
/// interpolation stencil reaches two cells); the exact samples then cost queries on a band
/// around the obstacles and walls only: polygon edges are evaluated on the nodes of each row near
/// the edge (not its bounding box), grid-layer cells by a search in rings of cells about the node
/// that ends once no nearer cell can follow.
class ObstacleDistanceField {
 public:
  /// Thrown by the constructor when its StopCondition says stop before the field is complete.
  struct Stopped : std::runtime_error {
    Stopped() : std::runtime_error("ObstacleDistanceField: the build was stopped (deadline or cancel)") {}
  };

  /// Samples the world at `resolution_m` spacing (> 0, metres), exactly within `band_m` (> 0,
  /// metres; infinity: every node) of the obstacle boundary. Frame: the world's.
  /// @throws std::invalid_argument for a non-positive resolution or band, or a resolution giving
  /// over 4e7 nodes.
  /// With `updatable`, the field keeps what update() needs (about 11 more bytes per node).
  /// `stop` is polled throughout the build (every few thousand nodes or cells).
  /// @throws Stopped once `stop` says stop (no field is made).
  ObstacleDistanceField(const CollisionWorld& world, double resolution_m,
                        double band_m = std::numeric_limits<double>::infinity(), bool updatable = false,
                        const StopCondition& stop = {});

  /// Makes this field, of `from`, the field of `to`: afterwards it holds exactly what
  /// ObstacleDistanceField(to, resolution(), band, true) holds. Only the nodes within the band (plus a
  /// cell) of the obstacles that differ between the two are sampled again, and those whose block
  /// distance changed (the block transform is run again, over nodes / 16 blocks). A field built
  /// without `updatable` or with an infinite band, a `to` with other bounds or another grid layer,
  /// or changes reaching over half the nodes, is built again instead.
  /// @pre the field is of `from` (built for it, or last updated to it).
  void update(const CollisionWorld& from, const CollisionWorld& to);

  /// Interpolated signed point clearance at p, metres; writes its gradient when asked.
  double distance(const Vec2& p, Vec2* gradient = nullptr) const;

  double resolution() const { return resolution_; }
  /// True when the field keeps what update() needs (built with `updatable`, or updated).
  bool updatable() const { return updatable_; }
  /// Number of grid nodes, and how many of them were sampled exactly (the build's queries).
  size_t num_nodes() const { return values_.size(); }
  size_t num_exact_nodes() const { return exact_nodes_; }
  /// Node values the last build or update computed (an update may count a node twice).
  size_t num_updated_nodes() const { return updated_nodes_; }

 private:
  Vec2 origin_ = Vec2::Zero();  // world position of node (0, 0)
  double resolution_ = 0.0;
  int nx_ = 0, ny_ = 0;
  size_t exact_nodes_ = 0, updated_nodes_ = 0;
  std::vector<double> values_;  // row-major, y rows
  // What update() needs (empty unless updatable): the band and bounds, each node's least splatted
  // distance, raster flags and exactness, and the blocks' boundary flags and squared distances.
  struct NodeValue;
  double band_ = 0.0;
  Bounds2 bounds_;
  bool updatable_ = false;
  int bx_ = 0, by_ = 0;
  std::vector<double> nearest_, blocks_;
  std::vector<char> boundary_, inside_, exact_, block_boundary_;
};

}  // namespace amrrt
