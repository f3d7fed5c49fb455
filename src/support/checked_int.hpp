#pragma once
// Counts and indices computed from doubles (steps along a length, chords of a turn, cells of a grid):
// every such conversion to int in the library goes through these two, so that a value an int cannot
// hold (NaN, infinite, or beyond +-INT_MAX) is an error that names what it counts, or is clamped into the
// index range first, never undefined behaviour. Counts and ranks as std::size_t: checked_size.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace amrrt::detail {

/// Largest magnitude checked_int converts: INT_MAX (a 32-bit int everywhere this library builds).
inline constexpr double kMaxCheckedInt = 2147483647.0;

/// `rounded` (already ceil'd, floor'd or rounded) as an int.
/// @throws std::length_error naming `what` when it is NaN or beyond +-kMaxCheckedInt.
inline int checked_int(double rounded, const char* what) {
  if (!(rounded >= -kMaxCheckedInt && rounded <= kMaxCheckedInt))
    throw std::length_error(std::string("amrrt: ") + what + " (" + std::to_string(rounded) +
                            ") is out of the range of a count");
  return static_cast<int>(rounded);
}

/// Largest value checked_size converts: 2^53, below which a double holds every integer (and far more than
/// any vector this library builds holds).
inline constexpr double kMaxCheckedSize = 9007199254740992.0;

/// `rounded` (already ceil'd or floor'd) as a std::size_t.
/// @throws std::length_error naming `what` when it is NaN, negative or beyond kMaxCheckedSize.
inline std::size_t checked_size(double rounded, const char* what) {
  if (!(rounded >= 0.0 && rounded <= kMaxCheckedSize))
    throw std::length_error(std::string("amrrt: ") + what + " (" + std::to_string(rounded) +
                            ") is out of the range of a size");
  return static_cast<std::size_t>(rounded);
}

/// `rounded` clamped to [lo, hi] in floating point, then as an int (NaN gives lo): an index into a
/// grid for a point that may lie anywhere.
inline int clamped_int(double rounded, int lo, int hi) {
  if (!(rounded > lo)) return lo;
  if (rounded >= hi) return hi;
  return static_cast<int>(rounded);
}

}  // namespace amrrt::detail
