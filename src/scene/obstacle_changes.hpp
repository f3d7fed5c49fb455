#pragma once
// Which obstacles two obstacle lists do not share (internal to the library): what an incremental
// update of a collision world or a distance field has to touch. Shapes are compared exactly, names
// aside, as multisets (a shape listed twice in both is kept twice).

#include <cstddef>
#include <vector>

#include "amrrt/scene/scene.hpp"

namespace amrrt::detail {

struct ObstacleChanges {
  std::vector<std::size_t> removed;  // indices into `from` of the shapes `to` does not have
  std::vector<std::size_t> added;    // indices into `to` of the shapes `from` does not have
  /// For every index into `to`: the index into `from` of its shape, or `npos` when it was added.
  std::vector<std::size_t> source;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

/// Linear expected time in the two lists' sizes (a hash of the shapes' coordinates).
ObstacleChanges obstacle_changes(const std::vector<StaticObstacle>& from,
                                 const std::vector<StaticObstacle>& to);

}  // namespace amrrt::detail
