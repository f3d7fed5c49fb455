#pragma once
// Internal to amrrt_io: the semantic checks of a scene shared by parse_scene() and validate_scene()
// (finite values, documented ranges, valid shapes, start and goal placements free and in bounds),
// and the exact footprint-cell overlap the map loader also uses. Closed sets: touching overlaps.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "amrrt/scene/geometry.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt::detail {

/// Checks `scene`; `file` and line_of(field) (0: unknown) locate the error.
/// @throws InputError naming the first field that breaks a rule.
void check_scene(const Scene& scene, const std::string& file, std::function<int(const std::string&)> line_of);

/// Whether two shapes overlap (closed sets: touching counts), exactly.
bool shapes_overlap(const Shape& a, const Shape& b);

/// "(x, y)" for messages.
std::string format_point(const Vec2& p);

/// The first cell (column, row from the bottom) of `grid` that `shape` overlaps (closed sets) and
/// `take` accepts; the shape's bounding box bounds the cells tried.
template <typename Take>
std::optional<std::pair<int, int>> overlapped_cell(const OccupancyGrid& grid, const Shape& shape, Take take) {
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  if (const auto* c = std::get_if<Circle>(&shape)) {
    lo = c->center - Vec2::Constant(c->radius);
    hi = c->center + Vec2::Constant(c->radius);
  } else {
    for (const Vec2& v : shape_vertices(shape)) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
  // Clamped in floating point before the int conversion.
  const auto index = [](double cells, int count) {
    return static_cast<int>(std::clamp(cells, 0.0, static_cast<double>(count - 1)));
  };
  const Vec2 a = (lo - grid.origin) / grid.resolution, b = (hi - grid.origin) / grid.resolution;
  if (b.x() < 0.0 || b.y() < 0.0 || a.x() > grid.width || a.y() > grid.height) return std::nullopt;
  for (int y = index(std::ceil(a.y()) - 1.0, grid.height); y <= index(std::floor(b.y()), grid.height); ++y)
    for (int x = index(std::ceil(a.x()) - 1.0, grid.width); x <= index(std::floor(b.x()), grid.width); ++x) {
      if (!take(x, y)) continue;
      const double r = grid.resolution;
      const OrientedBox cell{grid.origin + r * Vec2(x + 0.5, y + 0.5), r, r, 0.0};
      if (shapes_overlap(shape, cell)) return std::pair{x, y};
    }
  return std::nullopt;
}

}  // namespace amrrt::detail
