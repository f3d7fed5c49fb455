#pragma once
// Obstacles drawn onto the nodes of ObstacleDistanceField's grid (internal to the library): which
// nodes' squares meet an obstacle's boundary or lie inside it (the input of the field's distance
// transform), and each shape's exact signed distance over the nodes near it (the field's band).

#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "amrrt/path_optimization/obstacle_distance_field.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/scene.hpp"

namespace amrrt::detail {

// "Far" in squared block units for the transform (finite: the envelope arithmetic subtracts it).
constexpr double kFar = 1e20;

/// Polls a StopCondition (none: never stops) once per kPollWork units of work (nodes, cells or edges
/// visited), so that the clock is read rarely; throws ObstacleDistanceField::Stopped once it says stop.
class Poller {
 public:
  explicit Poller(const StopCondition* stop = nullptr) : stop_(stop) {}
  void add(std::size_t units) {
    work_ += units;
    if (work_ < kPollWork) return;
    work_ = 0;
    if (stop_ && stop_->should_stop()) throw ObstacleDistanceField::Stopped();
  }

 private:
  static constexpr std::size_t kPollWork = 1 << 14;
  const StopCondition* stop_;
  std::size_t work_ = 0;
};

/// Node classes of the rasterization: each node owns the square of one cell centred on it.
struct Raster {
  int nx = 0, ny = 0;
  Vec2 origin = Vec2::Zero();
  double h = 1.0;
  std::vector<char> boundary;  // the node's square meets an obstacle's boundary
  std::vector<char> inside;    // the node lies inside an obstacle (closed)
  Poller* poll = nullptr;      // polled as the raster is drawn; null: never stops

  void tick(std::size_t units) {
    if (poll) poll->add(units);
  }

  size_t index(int i, int j) const { return static_cast<size_t>(j) * nx + i; }
  // Node index ranges whose squares meet [lo, hi] along an axis (clamped in floating point).
  std::pair<int, int> span(double lo, double hi, double origin_axis, int count) const {
    const double slack = 1e-9 * h;
    const double a = std::ceil((lo - origin_axis) / h - 0.5 - slack / h);
    const double b = std::floor((hi - origin_axis) / h + 0.5 + slack / h);
    return {static_cast<int>(std::clamp(a, 0.0, static_cast<double>(count))),
            static_cast<int>(std::clamp(b, -1.0, static_cast<double>(count - 1)))};
  }
  Vec2 node(int i, int j) const { return origin + h * Vec2(i, j); }

  // Marks the nodes whose squares the segment [a, b] meets: per row of squares, the segment's
  // part in the row's slab.
  void mark_segment(const Vec2& a, const Vec2& b);

  // Marks the boundary of a simple polygon and the nodes inside it (even-odd crossings per node row).
  void add_polygon(const std::vector<Vec2>& v);

  void add_circle(const Circle& c);

  // Every occupied cell of a grid layer is an obstacle of its own: its four edges are boundary,
  // nodes strictly inside it are inside. Only the cells meeting [lo, hi] (metres; default: all).
  void add_grid(const OccupancyGrid& g, const Vec2& lo_m = Vec2::Constant(-kFar),
                const Vec2& hi_m = Vec2::Constant(kFar));
};

/// The nodes o + h k (k in [0, count)) that lie in [a, b], as an index range (empty when first > last),
/// clamped in floating point before the int cast.
inline std::pair<int, int> node_range(double a, double b, double o, double h, int count) {
  return {static_cast<int>(std::clamp(std::ceil((a - o) / h), 0.0, double(count))),
          static_cast<int>(std::clamp(std::floor((b - o) / h), -1.0, double(count - 1)))};
}

/// Nodes [i0, i1] x [j0, j1] (empty when i1 < i0 or j1 < j0).
struct NodeWindow {
  int i0 = 0, j0 = 0, i1 = std::numeric_limits<int>::max(), j1 = std::numeric_limits<int>::max();
};

/// The bounding box of a shape, metres.
std::pair<Vec2, Vec2> shape_box(const Shape& shape);

/// Draws the shape onto the raster (its boundary and inside nodes).
void rasterize(Raster& raster, const Shape& shape);

/// Lowers `nearest` to the shape's exact signed distance over the nodes of `clip` within `band` of it
/// (circles and boxes: over the nodes of its bounding box grown by the band).
void splat_shape(const Shape& shape, double band, const Vec2& origin, double h, int nx, int ny,
                 std::vector<double>& nearest, const NodeWindow& clip, Poller* poll = nullptr);

}  // namespace amrrt::detail
