#pragma once
// The grid method of reference_shortest_path() (see reference_shortest_path.hpp): an any-angle
// Theta* search over lazily decided cells. Internal to the library.

#include <chrono>

#include "amrrt/path_planning/reference_shortest_path.hpp"

namespace amrrt::detail {

/// A point in time past which a computation gives up; `unlimited` never passes.
class Deadline {
 public:
  explicit Deadline(double seconds);
  bool passed() const { return !unlimited_ && std::chrono::steady_clock::now() >= end_; }

 private:
  bool unlimited_ = true;
  std::chrono::steady_clock::time_point end_{};
};

/// Theta* from `start` to `goal` (both valid poses of the disk robot of `world`) over square
/// cells of `cell` metres covering the world's bounds, then greedy shortcutting by exact motion
/// checks. The result's method is ReferenceMethod::Grid; its lower_bound is |goal - start|.
/// Precondition: cell > 0 and the grid has fewer than 2^32 - 2 cells.
ReferencePath grid_reference_path(const Vec2& start, const Vec2& goal, const CollisionWorld& world,
                                  double cell, const Deadline& deadline);

}  // namespace amrrt::detail
