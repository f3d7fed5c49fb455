#pragma once
// The occupancy-grid obstacle layer of a CollisionWorld (internal to the library): the occupied
// cells of a grid held as a bitmap, each cell a closed axis-aligned square obstacle. Queries visit
// only the cells a query region can reach, row by row, skipping free cells 64 at a time, and
// decide each occupied one exactly with the same closed-form distances as the obstacle pieces,
// so the answers are those of one box per occupied cell.

#include <cstdint>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt {
struct OccupancyGrid;
}

namespace amrrt::detail {

class GridLayer {
 public:
  GridLayer() = default;
  /// @pre the grid is consistent (width * height flags, resolution > 0).
  explicit GridLayer(const OccupancyGrid& grid);

  bool empty() const { return occupied_cells_ == 0; }
  std::size_t occupied_cells() const { return occupied_cells_; }

  /// The region is the convex hull of `hull` (one point, a segment's two ends, or a convex
  /// polygon counter-clockwise) thickened by `radius` >= 0.
  /// True when the region keeps `required` metres from every occupied cell (any positive
  /// distance when `required` is 0: touching is a collision).
  bool clear(const std::vector<Vec2>& hull, double radius, double required) const;
  /// min(bound, signed distance from the region to the nearest occupied cell), where the signed
  /// distance to a cell the region overlaps is minus the penetration depth into that cell.
  double distance(const std::vector<Vec2>& hull, double radius, double bound) const;

 private:
  // Calls visit(cell corners) for every occupied cell within `reach` of the hull (a superset:
  // whole rows clipped to the hull's slab); stops and returns true once visit returns true.
  template <typename Visit>
  bool visit_cells(const std::vector<Vec2>& hull, double reach, Visit&& visit) const;
  // Exact signed distance from the region to the cell with these corners.
  static double cell_distance(const std::vector<Vec2>& hull, double radius, const std::vector<Vec2>& cell);

  Vec2 origin_ = Vec2::Zero();
  double resolution_ = 1.0;
  int width_ = 0, height_ = 0;
  std::size_t words_per_row_ = 0;
  std::vector<std::uint64_t> bits_;  // row-major, each row padded to whole words
  std::size_t occupied_cells_ = 0;
};

}  // namespace amrrt::detail
