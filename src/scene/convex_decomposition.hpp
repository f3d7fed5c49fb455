#pragma once
// Convex decomposition of simple polygons for CollisionWorld (internal to the library).

#include <string>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt::detail {

/// Counter-clockwise copy without vertices that lie on the line through their neighbours
/// (at least three vertices are kept). Linear time.
std::vector<Vec2> ccw_without_collinear(std::vector<Vec2> v);

/// Splits a simple counter-clockwise polygon into convex counter-clockwise pieces whose union is
/// the polygon: ear clipping into triangles (candidate blockers looked up in a bucket grid), then
/// one Hertel-Mehlhorn pass that removes every diagonal whose removal keeps both sides' union
/// convex. Near n log n for the usual shapes (quadratic only when most vertices crowd into the
/// bounding boxes of the ears).
/// @throws std::invalid_argument naming `what` when no ear is found (a numerically degenerate polygon).
std::vector<std::vector<Vec2>> convex_decomposition(const std::vector<Vec2>& ccw, const std::string& what);

}  // namespace amrrt::detail
