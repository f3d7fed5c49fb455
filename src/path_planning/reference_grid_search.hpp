#pragma once
// The grid method of reference_shortest_path() (see reference_shortest_path.hpp): an any-angle
// Theta* search over lazily decided cells. Internal to the library.

#include "amrrt/path_planning/reference_shortest_path.hpp"

namespace amrrt::detail {

/// When a computation gives up: the caller's stop (ReferenceOptions::stop) with its deadline moved to
/// at most `seconds` after construction on the stop's own clock (infinity: the stop's deadline only).
class Deadline {
 public:
  Deadline(const StopCondition& stop, double seconds);
  bool passed() const { return stop_.should_stop(); }

 private:
  StopCondition stop_;
};

/// Theta* from `start` to `goal` (both valid poses of the disk robot of `world`) over square
/// cells of `cell` metres covering the world's bounds, then greedy shortcutting by exact motion
/// checks. The result's method is ReferenceMethod::Grid; its lower_bound is |goal - start|.
/// Precondition: cell > 0 and the grid has fewer than 2^32 - 2 cells.
ReferencePath grid_reference_path(const Vec2& start, const Vec2& goal, const CollisionWorld& world,
                                  double cell, const Deadline& deadline);

}  // namespace amrrt::detail
