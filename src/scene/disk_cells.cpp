#include "disk_cells.hpp"

#include <limits>

#include "support/checked_int.hpp"

namespace amrrt::detail {
namespace {

using geometry::Box2;
using geometry::ConvexPart;

constexpr double kUnbounded = std::numeric_limits<double>::infinity();
constexpr int kBoundSteps = 255;     // a bound is a byte: 0 .. kBoundSteps steps
constexpr double kBoundRadii = 2.0;  // the largest bound, robot radii
// Marches past this many steps go to the exact test.
constexpr int kMaxMarchSteps = 8;
// Segments past this many cells go to the exact test (and the traversal's round-off stays tiny).
constexpr int kMaxTraversedCells = 4096;

/// What a horizontal line y = const sees of a counter-clockwise convex polygon: the chord
/// [chord_lo, chord_hi] it cuts (empty: lo > hi), and the x range [reach_lo, reach_hi] that holds
/// every point of the line within `grow` of the polygon (the polygon's part within `grow` of the
/// line, widened by `grow`; empty when none is).
struct PolygonRow {
  double reach_lo, reach_hi, chord_lo, chord_hi;
};

PolygonRow polygon_row(const std::vector<Vec2>& ccw, double y, double grow) {
  PolygonRow row{kUnbounded, -kUnbounded, kUnbounded, -kUnbounded};
  for (size_t k = 0, n = ccw.size(); k < n; ++k) {
    const Vec2 &a = ccw[k], &b = ccw[(k + 1) % n];
    // The edge clipped to the slab |y' - y| <= grow, by its parameter range.
    const double dy = b.y() - a.y();
    double t0 = 0.0, t1 = 1.0;
    if (dy != 0.0) {
      const double ta = (y - grow - a.y()) / dy, tb = (y + grow - a.y()) / dy;
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    } else if (std::abs(a.y() - y) > grow) {
      continue;
    }
    if (t0 <= t1) {
      const double xa = a.x() + t0 * (b.x() - a.x()), xb = a.x() + t1 * (b.x() - a.x());
      row.reach_lo = std::min({row.reach_lo, xa - grow, xb - grow});
      row.reach_hi = std::max({row.reach_hi, xa + grow, xb + grow});
    }
    // The chord: where the edge crosses the line (a horizontal edge on the line is the chord).
    if ((a.y() <= y && b.y() >= y) || (a.y() >= y && b.y() <= y)) {
      if (dy == 0.0) {
        row.chord_lo = std::min({row.chord_lo, a.x(), b.x()});
        row.chord_hi = std::max({row.chord_hi, a.x(), b.x()});
      } else {
        const double x = a.x() + (y - a.y()) / dy * (b.x() - a.x());
        row.chord_lo = std::min(row.chord_lo, x);
        row.chord_hi = std::max(row.chord_hi, x);
      }
    }
  }
  return row;
}

/// An edge's supporting line: outward unit normal, offset (n . p <= offset inside), and the half
/// extent of a cell along the normal.
struct EdgeLine {
  Vec2 normal;
  double offset, half_cell;
};

}  // namespace

DiskCells::DiskCells(const Bounds2& bounds, double cell, double radius)
    : origin_(bounds.min),
      cell_(cell),
      radius_(radius),
      inverse_cell_(1.0 / cell),
      inverse_spacing_(1.0 / radius),
      max_bound_(kBoundRadii * radius),
      bound_step_(kBoundRadii * radius / kBoundSteps),
      // The bounds and the exact tests each round off by a few ulps of the coordinates and distances.
      slack_(1e-9 * (1.0 + radius +
                     std::max({std::abs(bounds.min.x()), std::abs(bounds.min.y()), std::abs(bounds.max.x()),
                               std::abs(bounds.max.y())}))),
      own_needed_(needed_steps(radius)),
      nx_(detail::checked_int(std::ceil(bounds.width() / cell), "disk_cells: nx")),
      ny_(detail::checked_int(std::ceil(bounds.height() / cell), "disk_cells: ny")),
      extent_x_(nx_),
      extent_y_(ny_),
      solid_((static_cast<std::size_t>(nx_) * ny_ + 63) / 64, 0),
      bound_nx_((nx_ + kBoundCell - 1) / kBoundCell),
      bound_ny_((ny_ + kBoundCell - 1) / kBoundCell),
      bound_(static_cast<std::size_t>(bound_nx_) * bound_ny_, kBoundSteps) {}

DiskCells::Window DiskCells::window(const Box2& part_box) const { return grown_window(part_box, reach()); }

DiskCells::Window DiskCells::grown_window(const Box2& part_box, double grow) const {
  Box2 box = part_box;
  box.inflate(grow);
  // Clamped to the grid before the conversion: a part far outside the bounds must not overflow an int.
  const auto grid_index = [](double cells, int count) {
    return static_cast<int>(std::clamp(cells, 0.0, static_cast<double>(count)));
  };
  return {grid_index(std::floor((box.lo.x() - origin_.x()) * inverse_cell_), nx_),
          grid_index(std::floor((box.lo.y() - origin_.y()) * inverse_cell_), ny_),
          grid_index(std::ceil((box.hi.x() - origin_.x()) * inverse_cell_), nx_),
          grid_index(std::ceil((box.hi.y() - origin_.y()) * inverse_cell_), ny_)};
}

DiskCells::Window DiskCells::bound_window(const Window& w) {
  return {w.x0 / kBoundCell, w.y0 / kBoundCell, (w.x1 + kBoundCell - 1) / kBoundCell,
          (w.y1 + kBoundCell - 1) / kBoundCell};
}

void DiskCells::clear(const Window& w) {
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * nx_ + x;
      solid_[k >> 6] &= ~(std::uint64_t{1} << (k & 63));
    }
  const Window b = bound_window(w);
  for (int y = b.y0; y < b.y1; ++y)
    std::fill_n(bound_.begin() + static_cast<std::ptrdiff_t>(y) * bound_nx_ + b.x0, b.x1 - b.x0, kBoundSteps);
}

void DiskCells::mark(const ConvexPart& part, const Box2& box, const Window& clip) {
  mark_bounds(part, box, clip);
  mark_solid(part, box, clip);
}

void DiskCells::mark_bounds(const ConvexPart& part, const Box2& box, const Window& clip) {
  const Window own = bound_window(window(box)), cut = bound_window(clip);
  const int x0 = std::max(own.x0, cut.x0), y0 = std::max(own.y0, cut.y0);
  const int x1 = std::min(own.x1, cut.x1), y1 = std::min(own.y1, cut.y1);
  if (x1 <= x0 || y1 <= y0) return;
  const double cell = kBoundCell * cell_;

  // Bounds. A circle: the exact distance from the cell (a box) to its centre, less the radius. A
  // polygon: its distance is at least that to each edge's line, and the least over the cell of that
  // linear function is at the centre less the cell's half extent along the normal.
  std::vector<EdgeLine> lines;
  for (std::size_t k = 0, n = part.polygon.size(); k < n; ++k) {
    const Vec2 &a = part.polygon[k], &b = part.polygon[(k + 1) % n];
    const Vec2 normal = Vec2(b.y() - a.y(), a.x() - b.x()).normalized();
    lines.push_back({normal, normal.dot(a), 0.5 * cell * (std::abs(normal.x()) + std::abs(normal.y()))});
  }
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const Vec2 lo = origin_ + Vec2(x, y) * cell;
      double distance;
      if (part.circle) {
        Box2 c;
        c.add(lo);
        c.add(lo + Vec2(cell, cell));
        distance = c.distance(part.circle->center) - part.circle->radius;
      } else {
        const Vec2 centre = lo + Vec2(0.5 * cell, 0.5 * cell);
        distance = -kUnbounded;
        for (const EdgeLine& e : lines)
          distance = std::max(distance, e.normal.dot(centre) - e.offset - e.half_cell);
      }
      const double steps = std::floor((distance - slack_) / bound_step_);
      if (steps >= kBoundSteps) continue;
      std::uint8_t& bound = bound_[static_cast<std::size_t>(y) * bound_nx_ + x];
      bound = std::min<std::uint8_t>(bound, static_cast<std::uint8_t>(std::max(steps, 0.0)));
    }
}

void DiskCells::mark_solid(const ConvexPart& part, const Box2& box, const Window& clip) {
  const Window own = grown_window(box, radius_);
  const int x0 = std::max(own.x0, clip.x0), y0 = std::max(own.y0, clip.y0);
  const int x1 = std::min(own.x1, clip.x1), y1 = std::min(own.y1, clip.y1);
  if (x1 <= x0 || y1 <= y0) return;
  const double cell = cell_, radius = radius_;
  // Solid cells: strictly inside the grown part (a corner exactly on its boundary also touches),
  // with room for the round-off of the corner coordinates. Corner (i, j) of the window's cells is
  // the grid vertex (x0 + i, y0 + j).
  const double inside = radius - 1e-9 * (1.0 + radius);
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<char> corner_in(static_cast<std::size_t>(w) * h, 0);
  for (int j = 0; j < h; ++j) {
    const double y = origin_.y() + (y0 + j) * cell;
    // A polygon's corners are decided by the row: outside its slab reach (the polygon within
    // `radius` of this row, grown by `radius`) out, on its own chord in, the exact distance in
    // between. Long thin parts and parts with many vertices then cost their area, not their
    // bounding box times their vertex count.
    PolygonRow row{-kUnbounded, kUnbounded, kUnbounded, -kUnbounded};
    if (!part.circle) {
      row = polygon_row(part.polygon, y, radius);
      if (!(row.reach_lo <= row.reach_hi)) continue;
    }
    for (int i = 0; i < w; ++i) {
      const Vec2 p = origin_ + Vec2(x0 + i, y0 + j) * cell;
      bool in = false;
      if (part.circle)
        in = (p - part.circle->center).norm() - part.circle->radius < inside;
      else if (p.x() >= row.chord_lo && p.x() <= row.chord_hi)
        in = true;
      else if (p.x() >= row.reach_lo && p.x() <= row.reach_hi)
        in = geometry::convex_polygon_signed_distance(part.polygon, p) < inside;
      corner_in[static_cast<std::size_t>(j) * w + i] = in;
    }
  }
  for (int j = 0; j + 1 < h; ++j)
    for (int i = 0; i + 1 < w; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * w + i;
      if (corner_in[c] && corner_in[c + 1] && corner_in[c + w] && corner_in[c + w + 1]) {
        const std::size_t k = static_cast<std::size_t>(y0 + j) * nx_ + (x0 + i);
        solid_[k >> 6] |= std::uint64_t{1} << (k & 63);
      }
    }
}

bool DiskCells::bounded_clear(double length, double ax, double ay, double bx, double by,
                              double radius) const {
  // In bound cells (kBoundCell cells each; the grid's last ones may reach past the bounds).
  constexpr double kScale = 1.0 / kBoundCell;
  ax *= kScale, ay *= kScale, bx *= kScale, by *= kScale;
  // A march stopped by a cell of its segment leaves the traversal nothing to clear: it would visit
  // that cell too. Only a march of too many steps is worth the traversal.
  const March march = marched(length, ax, ay, bx, by, radius);
  return march == March::kClear || (march == March::kTooLong && traversed_clear(ax, ay, bx, by, radius));
}

DiskCells::March DiskCells::marched(double length, double ax, double ay, double bx, double by,
                                    double radius) const {
  // Marching along the segment: every point within d of a point of a cell with bound B is at least
  // B - d from the parts, so from a point in a cell whose bound exceeds the radius by `gain` the
  // next `gain` metres of the segment are clear, and the next point is that far on. The slack
  // covers the round-off of the points; a point whose cell does not clear the radius by the
  // slack, or a march of too many steps, leaves the query to the exact test. A point (length 0)
  // is its own end: one step.
  const double need = radius + slack_;
  double travelled = 0.0;
  for (int step = 0; step < kMaxMarchSteps; ++step) {
    const double t = length > 0.0 ? std::min(travelled / length, 1.0) : 1.0;
    const double x = ax + t * (bx - ax), y = ay + t * (by - ay);
    const std::size_t cell = cell_index(x, y, bound_nx_);
    const double gain = bound_[cell] * bound_step_ - need;
    if (!(gain > 0.0)) return March::kStopped;
    if (t >= 1.0) return March::kClear;
    travelled += gain;
  }
  return March::kTooLong;
}

bool DiskCells::traversed_clear(double ax, double ay, double bx, double by, double radius) const {
  // Most queries are of the cells' own radius.
  const double needed = radius == radius_ ? own_needed_ : needed_steps(radius);
  if (!(needed <= kBoundSteps)) return false;
  const auto threshold = static_cast<std::uint8_t>(needed);
  int ix = static_cast<int>(ax), iy = static_cast<int>(ay);
  const int jx = static_cast<int>(bx), jy = static_cast<int>(by);
  const auto clear = [&](int x, int y) {
    return bound_[static_cast<std::size_t>(y) * bound_nx_ + x] >= threshold;
  };
  if (!clear(ix, iy)) return false;
  const int steps = std::abs(jx - ix) + std::abs(jy - iy);
  if (steps == 0) return true;
  if (steps > kMaxTraversedCells) return false;
  // The cells the segment crosses, in order (Amanatides and Woo): the next column or row boundary
  // whichever comes first along it. Round-off can only swap the order of two nearly simultaneous
  // crossings, so a skipped cell holds only points within round-off of a visited one (the slack
  // covers that); once the last column or row is reached, only the other axis steps.
  const double dx = bx - ax, dy = by - ay;
  const int step_x = dx > 0.0 ? 1 : -1, step_y = dy > 0.0 ? 1 : -1;
  const double delta_x = dx != 0.0 ? 1.0 / std::abs(dx) : kUnbounded;
  const double delta_y = dy != 0.0 ? 1.0 / std::abs(dy) : kUnbounded;
  double next_x = dx > 0.0 ? (ix + 1 - ax) * delta_x : dx < 0.0 ? (ax - ix) * delta_x : kUnbounded;
  double next_y = dy > 0.0 ? (iy + 1 - ay) * delta_y : dy < 0.0 ? (ay - iy) * delta_y : kUnbounded;
  for (int k = 0; k < steps; ++k) {
    if (iy == jy || (ix != jx && next_x < next_y)) {
      ix += step_x;
      next_x += delta_x;
    } else {
      iy += step_y;
      next_y += delta_y;
    }
    if (!clear(ix, iy)) return false;
  }
  return true;
}

}  // namespace amrrt::detail
