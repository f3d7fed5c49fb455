#pragma once
// The cell grid of a disk robot's collision world (internal to CollisionWorld): for each square
// cell of a grid over the bounds, whether it lies wholly inside the configuration-space obstacle
// (a "solid" cell), and a lower bound of the distance from any point of it to the obstacle parts.
// Both only shortcut exact queries: a "blocked" from the solid cells and a "clear" from the
// distance bounds are final, anything else goes on to the exact test.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "amrrt/scene/geometry.hpp"
#include "geometry/broadphase.hpp"
#include "geometry/planar_distance.hpp"

namespace amrrt::detail {

/// Cells of a square grid over the bounds.
///
/// Solid cells: every centre in such a cell puts the robot in contact with one part. A motion of
/// the disk with a sample point in such a cell is in collision, for any margin >= 0 (a margin only
/// grows the obstacles), so blocked motions are usually decided by a few bit tests. Planners
/// mostly ask about blocked motions (nine in ten on the maze `hard`), and the exact test of a
/// capsule against its candidate parts cost ~150 ns (perf), many times a few bit tests.
///
/// Distance bounds: per cell a lower bound of the distance from its points to every part, in
/// steps of 1/255 of twice the robot radius (the largest bound kept). A segment whose cells all
/// have bounds above a radius keeps that radius from every part, so the capsule query is clear of
/// the parts without visiting any (half of all queries on the five scenes are clear ones, and a
/// clear query visits every candidate part).
class DiskCells {
 public:
  DiskCells() = default;
  /// Cells of `cell` metres, none solid, every bound the largest; mark() marks a cell solid when its
  /// four corners lie in the same part grown by `radius`, that grown part being convex. Segments
  /// are sampled at most `radius` metres apart: a grown part is at least 2 radius thick and every
  /// point deeper than sqrt(2) cell in it lies in a marked cell, so with cells of radius / 4 its
  /// marked core is at least 1.3 radius thick and a segment crossing it squarely has a sample there.
  DiskCells(const Bounds2& bounds, double cell, double radius);

  /// A range of cells, [x0, x1) x [y0, y1).
  struct Window {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  /// The cells `part` (its bounding box `box`) may mark or bound: the box grown by the largest bound,
  /// clamped to the grid.
  Window window(const geometry::Box2& box) const;
  /// Marks the solid cells of `clip` that `part` covers and lowers their bounds to its distance: a
  /// cell's state depends only on the cell and the parts, so marking every part gives the same cells
  /// in any order and any clipping.
  void mark(const geometry::ConvexPart& part, const geometry::Box2& box, const Window& clip);
  /// Unmarks the cells of `window` and resets their bounds to the largest.
  void clear(const Window& window);
  double cell() const { return cell_; }
  /// How far beyond a part's box it can lower bounds, metres.
  double reach() const { return std::max(radius_, max_bound_ + kBoundCell * cell_); }

  /// What the cells say of the segment [a, b] (a = b: a point) for a disk of `radius`: kBlocked when
  /// `may_block` (the radius is at least the cells' own) and a sample of it lies in a solid cell;
  /// else kClear when every point of it is farther than `radius` from every part, by the bounds of
  /// the cells it passes through; else kUnknown. Both share one conversion to cell units.
  enum class Verdict { kBlocked, kClear, kUnknown };
  Verdict decide(const Vec2& a, const Vec2& b, bool may_block, double radius) const {
    double ax, ay, bx, by;
    if (solid_.empty() || !to_cells(a, b, &ax, &ay, &bx, &by)) return Verdict::kUnknown;
    const double length = (b - a).norm();
    if (may_block && sample_in_solid(length, ax, ay, bx, by)) return Verdict::kBlocked;
    return bounded_clear(length, ax, ay, bx, by, radius) ? Verdict::kClear : Verdict::kUnknown;
  }

 private:
  // The samples of the segment (ends in cell units, `length` metres long), at most the radius apart.
  bool sample_in_solid(double length, double ax, double ay, double bx, double by) const {
    // Beyond a million samples the exact test is cheaper; also keeps the count within an int.
    const double spacings = length * inverse_spacing_;
    if (!(spacings < 1e6)) return false;
    const int samples = 1 + static_cast<int>(spacings);
    const double sx = (bx - ax) / samples, sy = (by - ay) / samples;
    double x = ax + 0.5 * sx, y = ay + 0.5 * sy;
    for (int i = 0; i < samples; ++i, x += sx, y += sy) {
      const std::size_t cell = cell_index(x, y, nx_);
      if ((solid_[cell >> 6] >> (cell & 63)) & 1u) return true;
    }
    return false;
  }
  // The index of the cell holding (x, y) >= 0, cell units, in a grid `nx` cells wide. Through int:
  // the counts fit an int, and a double's conversion to an unsigned integer costs a compare and a
  // branch more than to a signed one.
  static std::size_t cell_index(double x, double y, int nx) {
    return static_cast<std::size_t>(static_cast<int>(y)) * nx + static_cast<std::size_t>(static_cast<int>(x));
  }
  // The kClear of decide(), ends in cell units.
  bool bounded_clear(double length, double ax, double ay, double bx, double by, double radius) const;
  Window grown_window(const geometry::Box2& box, double grow) const;
  void mark_bounds(const geometry::ConvexPart& part, const geometry::Box2& box, const Window& clip);
  void mark_solid(const geometry::ConvexPart& part, const geometry::Box2& box, const Window& clip);
  // bounded_clear() by marching along the segment with the bounds (kStopped: at a cell that does not
  // clear the radius; kTooLong: past kMaxMarchSteps steps), and by visiting every cell it crosses.
  enum class March { kClear, kStopped, kTooLong };
  March marched(double length, double ax, double ay, double bx, double by, double radius) const;
  bool traversed_clear(double ax, double ay, double bx, double by, double radius) const;
  // The least bound that clears `radius`: k steps exceed it by the slack.
  double needed_steps(double radius) const { return std::floor((radius + slack_) / bound_step_) + 1.0; }
  // The ends in cell units; false when one is off the grid (the samples or cells of a segment whose
  // ends are on the grid are all on it: the grid is convex).
  bool to_cells(const Vec2& a, const Vec2& b, double* ax, double* ay, double* bx, double* by) const {
    *ax = (a.x() - origin_.x()) * inverse_cell_, *ay = (a.y() - origin_.y()) * inverse_cell_;
    *bx = (b.x() - origin_.x()) * inverse_cell_, *by = (b.y() - origin_.y()) * inverse_cell_;
    return *ax >= 0.0 && *ay >= 0.0 && *ax < extent_x_ && *ay < extent_y_ && *bx >= 0.0 && *by >= 0.0 &&
           *bx < extent_x_ && *by < extent_y_;
  }

  Vec2 origin_ = Vec2::Zero();
  double cell_ = 0.0, radius_ = 0.0;
  double inverse_cell_ = 0.0;
  double inverse_spacing_ = 0.0;
  double max_bound_ = 0.0, bound_step_ = 0.0;  // metres; bound k of a cell means >= k * bound_step_
  double slack_ = 0.0;                         // metres: room for the round-off of the bounds
  double own_needed_ = 0.0;                    // needed_steps(radius_)
  int nx_ = 0, ny_ = 0;
  double extent_x_ = 0.0, extent_y_ = 0.0;  // nx_, ny_ as doubles, for to_cells
  std::vector<std::uint64_t> solid_;
  // The bounds are kept per square of kBoundCell x kBoundCell cells (their own grid from the same
  // origin): a quarter of the cells to mark, at a small loss of tightness.
  static constexpr int kBoundCell = 2;
  static Window bound_window(const Window& w);  // the bound cells meeting the cells of w
  int bound_nx_ = 0, bound_ny_ = 0;
  std::vector<std::uint8_t> bound_;
};

}  // namespace amrrt::detail
