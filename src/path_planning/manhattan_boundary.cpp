#include "manhattan_boundary.hpp"

#include <algorithm>
#include <cstdint>

namespace amrrt::detail {
namespace {

// Directions of grid edges, anticlockwise: a left turn adds one.
enum : int { kEast = 0, kNorth = 1, kWest = 2, kSouth = 3 };
constexpr std::size_t kRowsPerPoll = 64;
constexpr std::size_t kStepsPerPoll = std::size_t{1} << 16;

std::size_t index_of(const std::vector<int>& coords, int c) {
  return static_cast<std::size_t>(std::lower_bound(coords.begin(), coords.end(), c) - coords.begin());
}

}  // namespace

ManhattanBoundary manhattan_free_boundary(const std::vector<IntRect>& rects, const IntRect& frame, bool walls,
                                          const std::function<bool()>& stop, std::size_t max_cells) {
  ManhattanBoundary out;
  std::vector<int> xs{frame.x0, frame.x1}, ys{frame.y0, frame.y1};
  std::vector<IntRect> clipped;
  clipped.reserve(rects.size());
  for (const IntRect& r : rects) {
    const IntRect c{std::max(r.x0, frame.x0), std::max(r.y0, frame.y0), std::min(r.x1, frame.x1),
                    std::min(r.y1, frame.y1)};
    if (c.x0 >= c.x1 || c.y0 >= c.y1) continue;
    clipped.push_back(c);
    xs.push_back(c.x0), xs.push_back(c.x1), ys.push_back(c.y0), ys.push_back(c.y1);
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  const std::size_t nx = xs.size() - 1, ny = ys.size() - 1;
  if (nx > max_cells / std::max<std::size_t>(ny, 1)) {
    out.outcome = ManhattanBoundary::Outcome::TooLarge;
    return out;
  }
  // The cells of the grid of distinct coordinates that a rectangle covers.
  std::vector<std::uint8_t> occupied(nx * ny, 0);
  std::size_t filled = 0, rows = 0;
  for (const IntRect& c : clipped) {
    const std::size_t i0 = index_of(xs, c.x0), i1 = index_of(xs, c.x1);
    const std::size_t j0 = index_of(ys, c.y0), j1 = index_of(ys, c.y1);
    filled += (i1 - i0) * (j1 - j0);
    if (filled > 4 * max_cells) {
      out.outcome = ManhattanBoundary::Outcome::TooLarge;
      return out;
    }
    for (std::size_t j = j0; j < j1; ++j) {
      if (++rows % kRowsPerPoll == 0 && stop()) {
        out.outcome = ManhattanBoundary::Outcome::Stopped;
        return out;
      }
      std::fill(occupied.begin() + static_cast<std::ptrdiff_t>(j * nx + i0),
                occupied.begin() + static_cast<std::ptrdiff_t>(j * nx + i1), std::uint8_t{1});
    }
  }
  const auto is_occupied = [&](std::ptrdiff_t i, std::ptrdiff_t j) {
    if (i < 0 || j < 0 || i >= static_cast<std::ptrdiff_t>(nx) || j >= static_cast<std::ptrdiff_t>(ny))
      return walls;
    return occupied[static_cast<std::size_t>(j) * nx + static_cast<std::size_t>(i)] != 0;
  };
  // Every grid edge between a free and an occupied cell, directed with the free cell on its left, as a
  // bit of its start vertex (low four bits; the high four mark edges already traced).
  const std::size_t vx = nx + 1;
  std::vector<std::uint8_t> edges(vx * (ny + 1), 0);
  const auto vertex = [vx](std::size_t i, std::size_t j) { return j * vx + i; };
  for (std::size_t j = 0; j <= ny; ++j) {
    if ((j + 1) % kRowsPerPoll == 0 && stop()) {
      out.outcome = ManhattanBoundary::Outcome::Stopped;
      return out;
    }
    const auto row = static_cast<std::ptrdiff_t>(j);
    for (std::size_t i = 0; i <= nx; ++i) {
      const auto column = static_cast<std::ptrdiff_t>(i);
      if (j < ny) {  // the vertical edge from (i, j) to (i, j + 1)
        const bool west = is_occupied(column - 1, row), east = is_occupied(column, row);
        if (!west && east) edges[vertex(i, j)] |= 1u << kNorth;
        if (west && !east) edges[vertex(i, j + 1)] |= 1u << kSouth;
      }
      if (i < nx) {  // the horizontal edge from (i, j) to (i + 1, j)
        const bool south = is_occupied(column, row - 1), north = is_occupied(column, row);
        if (!south && north) edges[vertex(i + 1, j)] |= 1u << kWest;
        if (south && !north) edges[vertex(i, j)] |= 1u << kEast;
      }
    }
  }
  // Rings: from each untraced edge, turn left where two edges leave a vertex (two obstacles meeting
  // at a corner): each free region keeps its own ring. Every edge has one successor and one
  // predecessor, so the walk returns to the edge it started from.
  constexpr int kDi[4] = {1, 0, -1, 0}, kDj[4] = {0, 1, 0, -1};
  std::size_t steps = 0;
  for (std::size_t start = 0; start < edges.size(); ++start) {
    while ((edges[start] & 0x0f & ~(edges[start] >> 4)) != 0) {
      const unsigned untraced = edges[start] & 0x0f & ~(edges[start] >> 4);
      int direction = 0;
      while ((untraced & (1u << direction)) == 0) ++direction;
      const int first_direction = direction;
      std::size_t at = start;
      std::vector<std::size_t> corners;
      while (true) {
        if (++steps % kStepsPerPoll == 0 && stop()) {
          out.outcome = ManhattanBoundary::Outcome::Stopped;
          out.rings.clear();
          return out;
        }
        edges[at] |= static_cast<std::uint8_t>(1u << (direction + 4));
        const std::size_t i = at % vx, j = at / vx;
        at = vertex(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + kDi[direction]),
                    static_cast<std::size_t>(static_cast<std::ptrdiff_t>(j) + kDj[direction]));
        int next = -1;
        for (const int turn : {1, 0, 3})
          if (next < 0 && (edges[at] & (1u << ((direction + turn) % 4))) != 0) next = (direction + turn) % 4;
        if (next != direction) corners.push_back(at);
        if (at == start && next == first_direction) break;
        direction = next;
      }
      IntRing ring;
      ring.reserve(corners.size());
      for (const std::size_t c : corners) ring.push_back({xs[c % vx], ys[c / vx]});
      out.rings.push_back(std::move(ring));
    }
  }
  return out;
}

}  // namespace amrrt::detail
