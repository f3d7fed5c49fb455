#pragma once
// The boundary of the free space among axis-aligned rectangles, traced on the grid of their own
// coordinates: linear in that grid's cells, without a polygon boolean (Boost.Polygon's general one was
// about quadratic on a map's thousands of touching boxes, and could not be interrupted). Used by
// voronoi_graph() for groups of rectangles (grid cells, merged map boxes, axis-aligned boxes).
#include <array>
#include <cstddef>
#include <functional>
#include <vector>

namespace amrrt::detail {

/// [x0, x1) x [y0, y1) in integer units, x0 < x1 and y0 < y1.
struct IntRect {
  int x0, y0, x1, y1;
};

using IntRing = std::vector<std::array<int, 2>>;

struct ManhattanBoundary {
  enum class Outcome { Done, Stopped, TooLarge } outcome = Outcome::Done;
  /// Closed rings (the last corner joins the first), each with the free space on its left, corners only
  /// (no two consecutive edges collinear). Rings may touch at a corner (two obstacles meeting
  /// diagonally), never cross.
  std::vector<IntRing> rings;
};

/// The free space is `frame` minus the union of `rects` (clipped to it); outside the frame is an
/// obstacle when `walls` (its edges are then boundary), free otherwise. TooLarge, with no rings, when the
/// grid of distinct coordinates would exceed `max_cells` cells or filling the rectangles would visit
/// more than 4 x `max_cells` cells; Stopped once `stop()` (polled every 64 grid rows) is true.
ManhattanBoundary manhattan_free_boundary(const std::vector<IntRect>& rects, const IntRect& frame, bool walls,
                                          const std::function<bool()>& stop, std::size_t max_cells);

}  // namespace amrrt::detail
