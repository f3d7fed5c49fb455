#include "reference_grid_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <new>
#include <queue>
#include <utility>
#include <vector>

#include "support/checked_int.hpp"

namespace amrrt::detail {

Deadline::Deadline(const StopCondition& stop, double seconds) : stop_(stop) {
  // Capped so that the conversion to clock ticks cannot overflow; 1e9 s is no limit in practice.
  if (std::isfinite(seconds))
    stop_ = stop.until(stop.now() + std::chrono::duration_cast<StopCondition::Clock::duration>(
                                        std::chrono::duration<double>(std::min(seconds, 1e9))));
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Search steps between two looks at the clock.
constexpr std::uint32_t kStepsPerClockCheck = 256;

Pose2 pose(const Vec2& p) { return {p.x(), p.y(), 0.0}; }

/// n zero bytes' worth of T (an integer or a double) from calloc: a large block comes as fresh pages the
/// kernel zeroes on first touch, so a search pays for the cells it visits, not for the whole grid
/// (filling 14 bytes per cell of a 4M-cell grid took some 50 ms CPU before the first look at the clock).
template <typename T>
class ZeroedArray {
 public:
  explicit ZeroedArray(std::size_t n) : data_(static_cast<T*>(std::calloc(n, sizeof(T)))) {
    if (!data_) throw std::bad_alloc();
  }
  T& operator[](std::size_t k) { return data_.get()[k]; }
  const T& operator[](std::size_t k) const { return data_.get()[k]; }

 private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T, Free> data_;
};

/// Path costs, +infinity until set, over a ZeroedArray: a cost c is stored as -c, so the zero bytes
/// (+0.0) read as unset while a cost of 0 is stored as -0.0.
class Costs {
 public:
  explicit Costs(std::size_t n) : stored_(n) {}
  double get(std::size_t k) const {
    const double v = stored_[k];
    return v == 0.0 && !std::signbit(v) ? kInf : -v;
  }
  void set(std::size_t k, double cost) { stored_[k] = -cost; }

 private:
  ZeroedArray<double> stored_;
};

/// Square cells over the bounds, each decided on first use: Free (the robot may be anywhere in
/// it), Near (its centre is a valid position, not all of it), Blocked (its centre is not).
class LazyCells {
 public:
  enum State : std::uint8_t { Unknown, Free, Near, Blocked };

  LazyCells(const CollisionWorld& world, double cell)
      : world_(world),
        origin_(world.bounds().min),
        cell_(cell),
        nx_(std::max(
            1, detail::checked_int(std::ceil(world.bounds().width() / cell), "reference_grid_search: nx"))),
        ny_(std::max(
            1, detail::checked_int(std::ceil(world.bounds().height() / cell), "reference_grid_search: ny"))),
        // Half the diagonal, and room for the round-off of the traversal's cell boundaries.
        margin_(cell * std::sqrt(0.5) * (1.0 + 1e-9) + 1e-9),
        size_(static_cast<std::size_t>(nx_) * ny_),
        states_(size_) {}  // all Unknown (0)

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  std::size_t size() const { return size_; }
  std::size_t decided() const { return decided_; }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * nx_ + i; }
  Vec2 centre(std::size_t k) const {
    return origin_ + cell_ * Vec2(static_cast<double>(k % nx_) + 0.5, static_cast<double>(k / nx_) + 0.5);
  }
  int column(double x) const {
    return detail::clamped_int(std::floor((x - origin_.x()) / cell_), 0, nx_ - 1);
  }
  int row(double y) const { return detail::clamped_int(std::floor((y - origin_.y()) / cell_), 0, ny_ - 1); }

  State state(std::size_t k) {
    if (states_[k] == Unknown) {
      ++decided_;
      const Pose2 c = pose(centre(k));
      states_[k] = world_.is_valid(c, margin_) ? Free : world_.is_valid(c) ? Near : Blocked;
    }
    return static_cast<State>(states_[k]);
  }

  /// True when the disk robot moves freely along [p, q] (both inside the bounds): every cell
  /// the segment touches is Free, or none is Blocked and the exact motion check accepts it.
  /// Refusing a segment through a Blocked cell is conservative, never wrong.
  bool line_of_sight(const Vec2& p, const Vec2& q) {
    int i = column(p.x()), j = row(p.y());
    const int i_end = column(q.x()), j_end = row(q.y());
    const Vec2 d = q - p;
    const int step_i = d.x() > 0 ? 1 : -1, step_j = d.y() > 0 ? 1 : -1;
    // Amanatides-Woo traversal: the parameter t at which the segment crosses the next column
    // and row boundary, and how far t moves per column and row.
    const auto first_crossing = [&](double from, double delta, int index, int step, double origin) {
      if (delta == 0.0) return kInf;
      const double boundary = origin + (index + (step > 0 ? 1 : 0)) * cell_;
      return (boundary - from) / delta;
    };
    double t_i = first_crossing(p.x(), d.x(), i, step_i, origin_.x());
    double t_j = first_crossing(p.y(), d.y(), j, step_j, origin_.y());
    const double dt_i = d.x() != 0.0 ? cell_ / std::abs(d.x()) : kInf;
    const double dt_j = d.y() != 0.0 ? cell_ / std::abs(d.y()) : kInf;
    bool needs_exact_check = false;
    while (true) {
      const State s = state(index(i, j));
      if (s == Blocked) return false;
      needs_exact_check |= s == Near;
      if (i == i_end && j == j_end) break;
      // Each step moves one index towards the end cell, so the walk always arrives there.
      if (j == j_end || (i != i_end && t_i < t_j)) {
        i += step_i;
        t_i += dt_i;
      } else {
        j += step_j;
        t_j += dt_j;
      }
    }
    return !needs_exact_check || world_.is_motion_valid(pose(p), pose(q));
  }

 private:
  const CollisionWorld& world_;
  Vec2 origin_;
  double cell_;
  int nx_, ny_;
  double margin_;
  std::size_t size_;
  ZeroedArray<std::uint8_t> states_;
  std::size_t decided_ = 0;
};

double polyline_length(const std::vector<Vec2>& points) {
  double sum = 0.0;
  for (std::size_t k = 1; k < points.size(); ++k) sum += (points[k] - points[k - 1]).norm();
  return sum;
}

}  // namespace

ReferencePath grid_reference_path(const Vec2& start, const Vec2& goal, const CollisionWorld& world,
                                  double cell, const Deadline& deadline) {
  ReferencePath out;
  out.method = ReferenceMethod::Grid;
  out.grid_cell = cell;
  out.length = kInf;
  out.lower_bound = (goal - start).norm();
  const auto motion_free = [&world](const Vec2& p, const Vec2& q) {
    return world.is_motion_valid(pose(p), pose(q));
  };
  if (motion_free(start, goal)) {  // the straight segment: exact, and certified
    out.found = out.within_tolerance = true;
    out.waypoints = {start, goal};
    out.length = out.lower_bound;
    return out;
  }

  LazyCells cells(world, cell);
  // Nodes: the cells, then the start and the goal.
  const std::size_t n_cells = cells.size(), start_node = n_cells, goal_node = n_cells + 1;
  const auto position = [&](std::size_t k) {
    return k == start_node ? start : k == goal_node ? goal : cells.centre(k);
  };
  Costs g(n_cells + 2);
  ZeroedArray<std::uint32_t> parent(n_cells + 2);
  ZeroedArray<std::uint8_t> closed(n_cells + 2);
  constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const auto push = [&](std::size_t k, double cost, std::size_t from) {
    g.set(k, cost);
    parent[k] = static_cast<std::uint32_t>(from);
    open.push({cost + (goal - position(k)).norm(), k});
  };
  g.set(start_node, 0.0);
  parent[start_node] = kNoParent;
  open.push({out.lower_bound, start_node});

  const int start_i = cells.column(start.x()), start_j = cells.row(start.y());
  const int goal_i = cells.column(goal.x()), goal_j = cells.row(goal.y());
  const auto cell_of = [&](std::size_t k, int* i, int* j) {
    *i = k == start_node ? start_i : k == goal_node ? goal_i : static_cast<int>(k % cells.nx());
    *j = k == start_node ? start_j : k == goal_node ? goal_j : static_cast<int>(k / cells.nx());
  };
  // Calls visit(cell) for the cells of the 3 x 3 block around (ci, cj) that are not Blocked.
  const auto for_each_neighbour = [&](int ci, int cj, const auto& visit) {
    for (int j = std::max(0, cj - 1); j <= std::min(cells.ny() - 1, cj + 1); ++j)
      for (int i = std::max(0, ci - 1); i <= std::min(cells.nx() - 1, ci + 1); ++i) {
        const std::size_t y = cells.index(i, j);
        if (cells.state(y) != LazyCells::Blocked) visit(y);
      }
  };
  // An edge of the search graph: cell to cell (free when both cells are), or start or goal to
  // a cell of its own 3 x 3 block, decided by an exact check otherwise.
  const auto edge_free = [&](std::size_t a, std::size_t b) {
    if (a < n_cells && b < n_cells && cells.state(a) == LazyCells::Free && cells.state(b) == LazyCells::Free)
      return true;
    return motion_free(position(a), position(b));
  };

  // Lazy Theta* (Nash, Koenig & Tovey, AAAI 2010): a node generated from x inherits x's parent
  // unchecked; the line of sight to that parent is checked once, when the node is expanded, and
  // if it is blocked the node takes its best expanded neighbour with a free edge instead.
  std::uint32_t steps = 0;
  while (!open.empty()) {
    if (++steps % kStepsPerClockCheck == 0 && deadline.passed()) {
      out.timed_out = true;
      out.graph_nodes = cells.decided() + 2;
      return out;
    }
    // Named copies, not a structured binding: the relaxation lambda below captures x (C++17).
    const double f = open.top().first;
    const std::size_t x = open.top().second;
    open.pop();
    if (closed[x] || f > g.get(x) + (goal - position(x)).norm()) continue;  // stale entry
    int ci = 0, cj = 0;
    cell_of(x, &ci, &cj);
    if (x != start_node && !cells.line_of_sight(position(parent[x]), position(x))) {
      g.set(x, kInf);
      const auto consider = [&](std::size_t y) {
        const double through = g.get(y) + (position(x) - position(y)).norm();
        if (y != x && closed[y] && through < g.get(x) && edge_free(y, x))
          g.set(x, through), parent[x] = static_cast<std::uint32_t>(y);
      };
      for_each_neighbour(ci, cj, consider);
      if (std::abs(ci - start_i) <= 1 && std::abs(cj - start_j) <= 1) consider(start_node);
      if (!std::isfinite(g.get(x))) continue;  // no expanded neighbour reaches it (yet)
    }
    closed[x] = 1;
    ++out.graph_edges;
    if (x == goal_node) break;
    // Children of the start keep the start as their parent; the others inherit x's parent.
    const std::size_t up = x == start_node ? start_node : parent[x];
    const auto generate = [&](std::size_t y) {
      if (y == x || closed[y]) return;
      const double cost = g.get(up) + (position(y) - position(up)).norm();
      if (cost < g.get(y)) push(y, cost, up);
    };
    for_each_neighbour(ci, cj, generate);
    if (std::abs(ci - goal_i) <= 1 && std::abs(cj - goal_j) <= 1) generate(goal_node);
  }
  out.graph_nodes = cells.decided() + 2;
  if (!closed[goal_node]) return out;

  std::vector<Vec2> chain;
  for (std::size_t k = goal_node; k != kNoParent; k = parent[k]) chain.push_back(position(k));
  std::reverse(chain.begin(), chain.end());
  // Greedy shortcuts: from each kept point, the farthest later point it reaches in a straight
  // line (consecutive points are joined by construction).
  out.waypoints = {chain.front()};
  for (std::size_t i = 0; i + 1 < chain.size();) {
    std::size_t j = chain.size() - 1;
    while (j > i + 1 && !motion_free(chain[i], chain[j])) --j;
    out.waypoints.push_back(chain[j]);
    i = j;
    if (deadline.passed()) {
      out.waypoints.insert(out.waypoints.end(), chain.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                           chain.end());
      break;
    }
  }
  out.found = true;
  out.length = polyline_length(out.waypoints);
  return out;
}

}  // namespace amrrt::detail
