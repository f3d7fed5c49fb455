#pragma once
// AM-RRT*'s default nearest-neighbour structure (private to the planner's source files).

#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "amrrt_grid_pairs.hpp"
#include "amrrt_star_motion.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

/// Nearest-neighbour queries over a uniform grid of square cells covering the bounds (regridded
/// as the tree grows), keyed on Motion::position (the state's planar position). Exact for any distance that
/// is at least a fixed multiple of the planar distance between positions, because rings of cells are searched
/// outwards until no closer motion can remain: R^2 (equal, computed inline), OMPL's SE2StateSpace (its
/// weighted sum is at least the position weight times it; computed inline, see use_se2_distance) and, by
/// assumption, any other distance of a space with planar positions (at least the planar distance: Dubins and
/// Reeds-Shepp lengths are).
///
/// Each entry holds a copy of its motion's position and cost-to-come, so that a query and the
/// choose-parent ordering read only the cells, not the Motion objects scattered over the heap. A cell
/// holds its entries in pairs by field (detail::EntryPair), which the radius query tests two at a time,
/// in a span of one pool shared by all cells (a vector per cell spent 2.5 % of a run on `obstacle`
/// in allocations as cells grew and were regridded).
/// AM-RRT* calls nearest_k / within_radius / set_cost directly; the ompl::NearestNeighbors
/// interface (its distance function: setDistanceFunction) is there for any other user.
class AMRRTstar::MotionGrid final : public ompl::NearestNeighbors<AMRRTstar::Motion*> {
 public:
  using Entry = detail::MotionCost<Motion>;
  using Pair = detail::EntryPair<Motion>;
  struct Candidate {
    double key;  // distance (after a query) or its ordering key (during one)
    const Entry* entry;
  };

  /// @param planar_distance true when the distance function is the planar distance of the positions.
  MotionGrid(const Bounds2& bounds, bool planar_distance) : bounds_(bounds), planar_(planar_distance) {
    regrid();
  }
  /// The distance is that of `space`, exactly OMPL's SE2StateSpace: w_p |p1 - p2| + w_yaw |yaw1 - yaw2| (the
  /// angle on the circle), the weights read from it at each query. Computed here from the states with OMPL's
  /// operations in OMPL's order (the same bits), not through the distance function, an std::function into
  /// three virtual calls that was half of a run on car_parking. @pre the position weight w_p > 0 (it bounds
  /// the rings searched: a motion within distance d is within d / w_p in the plane).
  void use_se2_distance(const ompl::base::SE2StateSpace* space) {
    se2_ = space;
    for (const Cell& cell : cells_)  // each motion's yaw, kept beside it from now on by append()
      for (std::size_t i = 0; i < cell.count; ++i)
        entry(cell, i).motion->grid_yaw = yaw_of(entry(cell, i).motion);
  }
  MotionGrid(const MotionGrid&) = delete;  // the cells point into pool_
  MotionGrid& operator=(const MotionGrid&) = delete;

  using ompl::NearestNeighbors<Motion*>::add;
  bool reportsSortedResults() const override { return false; }
  void clear() override {
    for (Cell& cell : cells_) cell.last = cell.first, cell.count = 0;
    size_ = 0;
  }
  void add(Motion* const& motion) override {
    place(motion);
    if (++size_ > 2 * regridded_at_) regrid();
  }
  bool remove(Motion* const& motion) override {
    if (motion->grid_cell >= cells_.size()) return false;
    Cell& cell = cells_[motion->grid_cell];
    const std::size_t slot = motion->grid_slot, last = cell.count - 1;
    if (slot >= cell.count || entry(cell, slot).motion != motion) return false;
    // The last entry moves into the slot, and its own lane becomes padding.
    Pair& to = cell.first[slot / 2];
    Pair& from = cell.first[last / 2];
    to.x[slot % 2] = from.x[last % 2];
    to.y[slot % 2] = from.y[last % 2];
    to.entry[slot % 2] = from.entry[last % 2];
    to.entry[slot % 2].motion->grid_slot = motion->grid_slot;
    if (last % 2 == 0)
      --cell.last;
    else
      from.x[1] = from.y[1] = Pair::kNoPosition;
    --cell.count;
    --size_;
    return true;
  }
  void nearestK(Motion* const& query, std::size_t k, std::vector<Motion*>& found) const override {
    copy(nearest_k(query, k), found);
  }
  void nearestR(Motion* const& query, double radius, std::vector<Motion*>& found) const override {
    std::size_t cheapest = 0;
    const std::size_t count = within_radius(query, radius, radius_result_, cheapest);
    found.clear();
    for (std::size_t i = 0; i < count; ++i) found.push_back(radius_result_[i].motion);
  }
  /// Replaces the contents (after pruning) and resizes the cells to the new spread.
  void rebuild(const std::vector<Motion*>& motions) {
    clear();
    for (Motion* m : motions) place(m);
    size_ = motions.size();
    regrid();
  }
  /// Sets a motion's cost-to-come and its entry's copy.
  void set_cost(Motion* motion, double cost) const {
    motion->cost = cost;
    entry(cells_[motion->grid_cell], motion->grid_slot).cost = cost;
  }
  /// Every iteration's query: rings searched outwards keeping only the best, until nothing
  /// outside can be closer (as nearest_k(query, 1), without gathering candidates).
  Motion* nearest(Motion* const& query) const override {
    if (size_ == 0) return nullptr;
    return se2_ != nullptr ? nearest_of<true>(query) : nearest_of<false>(query);
  }
  /// Whether a motion lies within `range` of the query by the distance nearest() orders by (so exactly
  /// when the nearest motion does): sqrt(dx * dx + dy * dy) in R^2, OMPL's SE(2) distance (computed as
  /// the grid computes it). Rings outwards from the query's cell, ending at the first such motion.
  /// @pre planar distances or use_se2_distance().
  bool any_within(Motion* query, double range) const {
    if (size_ == 0) return false;
    return se2_ != nullptr ? any_within_of<true>(query, range) : any_within_of<false>(query, range);
  }
  /// Whether the grid computes OMPL's SE(2) distance itself (use_se2_distance).
  bool se2() const { return se2_ != nullptr; }
  /// A range of candidates, valid until the next query or change.
  struct Candidates {
    const Candidate* first;
    const Candidate* last;
    const Candidate* begin() const { return first; }
    const Candidate* end() const { return last; }
    bool empty() const { return first == last; }
  };
  /// The k nearest with their distances (from the motion to the query), in no particular order.
  Candidates nearest_k(Motion* query, std::size_t k) const {
    std::vector<Candidate>& result = result_;
    if (k == 0 || size_ == 0) return {nullptr, nullptr};
    const Vec2& q = query->position;
    const int cx = column(q.x()), cy = row(q.y());
    // Written field by field into a buffer that holds every motion: pushing Candidates built on
    // the stack stalled on store forwarding, and growing the buffer per cell cost a quarter of
    // the query on `hard` (perf, cachegrind).
    if (result.size() < size_) result.resize(2 * size_);
    std::size_t gathered = 0;
    const QueryKey query_keys = query_key(query);
    const auto gather_ring = [&](int ring) {
      visit_ring(
          cx, cy, ring,
          [&](const Cell& cell) {
            for (std::size_t i = 0; i < cell.count; ++i) {
              result[gathered].key = key(query_keys, cell, i);
              result[gathered++].entry = &entry(cell, i);
            }
          },
          q, [](double) { return true; });
    };
    const auto outside_distance = [&](int ring) { return this->outside_distance(q, cx, cy, ring); };
    const int last_ring = std::max({cx, cy, nx_ - 1 - cx, ny_ - 1 - cy});
    // Grow the square until it holds k motions closer than anything outside it: those include
    // the k nearest. Counting is a branch-free pass; one selection at the end (a selection per
    // ring was a fifth of the run time on `simple`, perf).
    int ring = 0;
    gather_ring(ring);
    std::size_t holding = 0;  // the k nearest are among the first `holding` candidates (0: all)
    const auto begin = result.begin();
    while (ring < last_ring) {
      // A circle holds at most pi/4 of its square: count only once that many could be within.
      if (4 * gathered >= 5 * k) {
        const double bound = key_of_gap(outside_distance(ring), gap_scale());
        std::size_t within = 0;
        for (auto c = begin; c != begin + gathered; ++c) within += c->key <= bound;
        if (within >= k) {
          std::partition(begin, begin + gathered, [bound](const Candidate& c) { return c.key <= bound; });
          holding = within;
          break;
        }
      }
      gather_ring(++ring);
    }
    if (holding == 0) holding = gathered;
    const std::size_t count = std::min(k, holding);
    const auto closer = [](const Candidate& a, const Candidate& b) { return a.key < b.key; };
    if (count == 1)  // a scan, not a selection
      std::iter_swap(begin, std::min_element(begin, begin + holding, closer));
    else if (count < holding)
      std::nth_element(begin, begin + (count - 1), begin + holding, closer);
    if (planar_)
      for (auto c = begin; c != begin + count; ++c) c->key = std::sqrt(c->key);
    return {result.data(), result.data() + count};
  }
  /// The motions within `radius` as neighbour records of `query` (distance from the motion to the
  /// query) in `found` (a buffer, grown as needed), in no particular order; returns their number, and
  /// in `cheapest` the index of the first record of least cost (the choose-parent candidate; 0 if none).
  /// Writing the records here, not candidates first, saves a pass through the entries' pointers.
  std::size_t within_radius(Motion* query, double radius, std::vector<Neighbour>& found,
                            std::size_t& cheapest) const {
    return se2_ != nullptr ? radius_query<true>(query, radius, found, cheapest)
                           : radius_query<false>(query, radius, found, cheapest);
  }
  std::size_t size() const override { return size_; }
  void list(std::vector<Motion*>& motions) const override {
    motions.clear();
    motions.reserve(size_);
    for (const Cell& cell : cells_)
      for (std::size_t i = 0; i < cell.count; ++i) motions.push_back(entry(cell, i).motion);
  }

 private:
  // any_within() on the plane (kSe2 false: planar_) or OMPL's SE(2).
  template <bool kSe2>
  bool any_within_of(Motion* query, double range) const {
    const Vec2& q = query->position;
    const int cx = column(q.x()), cy = row(q.y());
    const int last_ring = std::max({cx, cy, nx_ - 1 - cx, ny_ - 1 - cy});
    const double slack = ring_slack(q);
    const double scale = kSe2 ? se2_->getSubspaceWeight(0) : 1.0;  // distance >= scale * planar distance
    bool found = false;
    const auto visit = [&, weights = kSe2 ? se2_weights() : Se2Weights{},
                        yaw = kSe2 ? yaw_of(query) : 0.0](const Cell& cell) {
      if (found) return;
      // A NaN padding lane is never within. On SE(2) the distance is at least its first term, w_p times
      // the planar distance (0 + a + b >= a for b >= 0 in floating point), which decides most entries.
      detail::visit_squared_distances(cell.first, cell.last, q.x(), q.y(), [&](double d2, const Entry& e) {
        if constexpr (kSe2)
          found = found || (weights.position * std::sqrt(d2) <= range &&
                            se2_distance(d2, e.motion->grid_yaw, yaw, weights) <= range);
        else
          found = found || std::sqrt(d2) <= range;
      });
    };
    // On the plane, a ring whose farthest point is within range: any motion in it is.
    const auto any_motion = [&found](const Cell& cell) { found = found || cell.count > 0; };
    const auto side_wanted = [&](double gap) { return !(scale * (gap - slack) > range); };
    for (int ring = 0; ring <= last_ring && !found; ++ring) {
      const RingSquare r = ring_square(cx, cy, ring);
      const double far_x = std::max(q.x() - r.x0, r.x1 - q.x()), far_y = std::max(q.y() - r.y0, r.y1 - q.y());
      if (!kSe2 && std::sqrt(far_x * far_x + far_y * far_y) + slack <= range)
        visit_ring(cx, cy, ring, any_motion, q, [](double) { return true; });
      else
        visit_ring(cx, cy, ring, visit, q, side_wanted);
      if (scale * (outside_distance(q, cx, cy, ring) - slack) > range) break;
    }
    return found;
  }
  // nearest() for OMPL's SE(2) (kSe2) or any other distance, one instantiation each (as radius_query).
  template <bool kSe2>
  Motion* nearest_of(Motion* query) const {
    const Vec2& q = query->position;
    const int cx = column(q.x()), cy = row(q.y());
    const int last_ring = std::max({cx, cy, nx_ - 1 - cx, ny_ - 1 - cy});
    detail::NearestScan<Motion> scan(q.x(), q.y());
    // A side of a ring farther than the best so far holds nothing nearer (and the first of least
    // key wins, so equal keys do not matter): the first ring was mostly scanned for nothing when
    // the query lay near one edge of its cell. The gap is lowered by a slack (ring_slack).
    const double slack = ring_slack(q);
    const double scale = kSe2 ? se2_->getSubspaceWeight(0) : 1.0;
    const auto side_wanted = [&](double gap) {
      return !(key_of_gap(std::max(0.0, gap - slack), scale) > scan.best());
    };
    // The walk written once for each kind of key, so that no cell tests which.
    const auto walk = [&](auto&& visit) {
      for (int ring = 0; ring <= last_ring; ++ring) {
        visit_ring(cx, cy, ring, visit, q, side_wanted);
        if (scan.nearest() != nullptr && scan.best() <= key_of_gap(outside_distance(q, cx, cy, ring), scale))
          break;
      }
    };
    if constexpr (kSe2)
      walk([&, weights = se2_weights(), query_yaw = yaw_of(query)](const Cell& cell) {
        // The distance's first term, w_p * the planar distance, in the same operations: when it is
        // not below the best the distance is not either (padding lanes, NaN, are skipped too).
        detail::visit_squared_distances(cell.first, cell.last, q.x(), q.y(), [&](double d2, const Entry& e) {
          if (weights.position * std::sqrt(d2) < scan.best())
            scan.offer(se2_distance(d2, e.motion->grid_yaw, query_yaw, weights), e);
        });
      });
    else if (planar_)
      walk([&scan](const Cell& cell) { scan(cell.first, cell.last); });
    else
      walk([&, query_keys = query_key(query)](const Cell& cell) {
        for (std::size_t i = 0; i < cell.count; ++i) scan.offer(key(query_keys, cell, i), entry(cell, i));
      });
    return scan.nearest()->motion;
  }
  // within_radius() for OMPL's SE(2) (kSe2) or any other distance: one instantiation each, since a
  // branch to the SE(2) loop inside the planar query cost it 0.5 M instructions on `obstacle`.
  template <bool kSe2>
  std::size_t radius_query(Motion* query, double radius, std::vector<Neighbour>& found,
                           std::size_t& cheapest) const {
    if (found.size() <= size_) found.resize(2 * size_ + 1);  // as in nearest_k, and RadiusScan's scratch
    const Vec2 q = query->position;
    const double bound = key_of_length(radius);
    // Only the cells that meet the disk (a row's columns from the chord at its edge nearer to q),
    // the disk widened by a slack far above the rounding of positions and cell edges, so that no
    // motion within is left out: a square of cells held ~40 % more entries than the disk, and a
    // cell's loop overhead was as much as two entries'.
    const double slack = 1e-9 * (radius + cell_ + std::abs(q.x()) + std::abs(q.y()) +
                                 std::abs(bounds_.min.x()) + std::abs(bounds_.min.y()));
    const double reach = (kSe2 ? radius / se2_->getSubspaceWeight(0) : radius) + slack,
                 reach2 = reach * reach;
    const int y0 = row(q.y() - reach), y1 = row(q.y() + reach), cy = row(q.y());
    detail::RadiusScan<Motion, Neighbour> scan(q.x(), q.y(), bound, found.data());
    // The columns of a row by a product with 1 / cell_ from q's offset in the grid: the rounding
    // differs from column()'s by far less than the slack, which still covers it.
    // The grid's fields as locals: the records' stores might alias them, so they were reloaded on
    // every row.
    const double qx = q.x() - bounds_.min.x(), min_y = bounds_.min.y(), size = cell_, inverse = inverse_cell_;
    const int last_column = nx_ - 1;
    const std::ptrdiff_t row_length = nx_;
    const auto column_of = [=](double x) {
      return std::clamp(static_cast<int>(x * inverse), 0, last_column);
    };
    const auto rows = [&](auto&& scan_cell) {
      const Cell* row_cells = cells_.data() + index(0, y0);
      for (int y = y0; y <= y1; ++y, row_cells += row_length) {
        // A row's chord at its edge nearer to q (the top edge below q's row, the bottom edge
        // above it); q's own row, which at the grid's edges also holds what lies beyond (row()
        // clamps), takes the whole width.
        const double edge = min_y + (y + (y < cy)) * size;
        const double dy = y == cy ? 0.0 : std::abs(q.y() - edge);
        const double half = std::sqrt(std::max(0.0, reach2 - dy * dy)) + slack;
        const Cell* const last = row_cells + column_of(qx + half);
        for (const Cell* cell = row_cells + column_of(qx - half); cell <= last; ++cell) scan_cell(*cell);
      }
    };
    if constexpr (kSe2) {
      // Only the motions whose planar part alone is within the radius can be; the planar test's
      // relative slack of 1e-12 is far above the rounding of the distance, which decides.
      const Se2Weights weights = se2_weights();
      const double within = radius / weights.position, limit2 = within * within * (1.0 + 1e-12);
      const double query_x = q.x(), query_y = q.y(), query_yaw = yaw_of(query);
      rows([&](const Cell& cell) {
        detail::visit_squared_distances(
            cell.first, cell.last, query_x, query_y, [&](double d2, const Entry& e) {
              if (!(d2 <= limit2)) return;  // a NaN lane too
              const double distance = se2_distance(d2, e.motion->grid_yaw, query_yaw, weights);
              scan.add(distance, distance <= bound, e);
            });
      });
    } else if (planar_) {
      rows([&scan](const Cell& cell) { scan(cell.first, cell.last); });
    } else {
      rows([&](const Cell& cell) {
        for (std::size_t i = 0; i < cell.count; ++i) {
          const Entry& e = entry(cell, i);
          const double distance = distFun_(e.motion, query);
          scan.add(distance, distance <= bound, e);
        }
      });
    }
    // The first record of the least cost, found with the scratch record past the last as a
    // sentinel of that cost (no bound check).
    Neighbour* const first = found.data();
    Neighbour* const end = scan.end();
    const double least = scan.least();
    end->cost = least;
    const Neighbour* nb = first;
    while (!(nb->cost == least)) ++nb;
    cheapest = nb != end ? static_cast<std::size_t>(nb - first) : 0;
    return static_cast<std::size_t>(end - first);
  }
  // The cells of ring `ring` around cell (cx, cy), query q in it. Only the ring's cells inside the
  // grid are visited: on elongated bounds most of a ring lies outside, and walking it cost time
  // quadratic in the number of rings. A side (bottom and top rows, left and right columns) only if
  // side_wanted(the gap from q to its inner edge): every position in it is at least that far.
  template <class Visit, class SideWanted>
  void visit_ring(int cx, int cy, int ring, Visit&& visit, const Vec2& q, SideWanted&& side_wanted) const {
    if (ring == 0) return visit(cells_[index(cx, cy)]);
    const int x0 = std::max(0, cx - ring), x1 = std::min(nx_ - 1, cx + ring);
    const int y0 = std::max(0, cy - ring + 1), y1 = std::min(ny_ - 1, cy + ring - 1);
    const Vec2& lo = bounds_.min;
    if (cy - ring >= 0 && side_wanted(q.y() - (lo.y() + (cy - ring + 1) * cell_)))
      for (int x = x0; x <= x1; ++x) visit(cells_[index(x, cy - ring)]);
    if (cy + ring < ny_ && side_wanted(lo.y() + (cy + ring) * cell_ - q.y()))
      for (int x = x0; x <= x1; ++x) visit(cells_[index(x, cy + ring)]);
    if (cx - ring >= 0 && side_wanted(q.x() - (lo.x() + (cx - ring + 1) * cell_)))
      for (int y = y0; y <= y1; ++y) visit(cells_[index(cx - ring, y)]);
    if (cx + ring < nx_ && side_wanted(lo.x() + (cx + ring) * cell_ - q.x()))
      for (int y = y0; y <= y1; ++y) visit(cells_[index(cx + ring, y)]);
  }
  // Distance from q (in cell (cx, cy)) to the nearest cell outside the square of `ring` rings
  // around it (sides on the grid's edge have none beyond them).
  double outside_distance(const Vec2& q, int cx, int cy, int ring) const {
    constexpr double kNone = std::numeric_limits<double>::infinity();
    const RingSquare r = ring_square(cx, cy, ring);
    return std::min({cx - ring > 0 ? q.x() - r.x0 : kNone, cx + ring < nx_ - 1 ? r.x1 - q.x() : kNone,
                     cy - ring > 0 ? q.y() - r.y0 : kNone, cy + ring < ny_ - 1 ? r.y1 - q.y() : kNone});
  }
  // The edges of the square of `ring` rings around cell (cx, cy), metres (past the grid where it is).
  struct RingSquare {
    double x0, x1, y0, y1;
  };
  RingSquare ring_square(int cx, int cy, int ring) const {
    return {bounds_.min.x() + (cx - ring) * cell_, bounds_.min.x() + (cx + ring + 1) * cell_,
            bounds_.min.y() + (cy - ring) * cell_, bounds_.min.y() + (cy + ring + 1) * cell_};
  }
  // The ring walks' slack for query q: far above the rounding of the cell edges and of the keys.
  double ring_slack(const Vec2& q) const {
    return 1e-9 * (cell_ + std::abs(q.x()) + std::abs(q.y()) + std::abs(bounds_.min.x()) +
                   std::abs(bounds_.min.y()));
  }
  struct Cell {
    Pair* first = nullptr;  // the pairs [first, last) of pool_, (count + 1) / 2 of them
    Pair* last = nullptr;
    std::uint32_t count = 0;
    std::uint32_t capacity = 0;  // pairs from first that are this cell's
  };
  static Entry& entry(Cell& cell, std::size_t slot) { return cell.first[slot / 2].entry[slot % 2]; }
  static const Entry& entry(const Cell& cell, std::size_t slot) {
    return cell.first[slot / 2].entry[slot % 2];
  }
  static void copy(const Candidates& candidates, std::vector<Motion*>& found) {
    found.clear();
    for (const Candidate& c : candidates) found.push_back(c.entry->motion);
  }
  struct Se2Weights {
    double position, yaw;
  };
  // What key() reads of a query and of the space, loaded once per query: the callers' loops store
  // candidates, after which the compiler reloads what it cannot prove unchanged.
  struct QueryKey {
    Motion* motion;
    Vec2 position;
    double yaw;
    Se2Weights weights;
    bool planar, se2;
  };
  QueryKey query_key(Motion* query) const {
    const bool se2 = se2_ != nullptr;
    return {query,
            query->position,
            se2 ? yaw_of(query) : 0.0,
            se2 ? se2_weights() : Se2Weights{0.0, 0.0},
            planar_,
            se2};
  }
  // Ordering key of a distance: its square in R^2 (no square root), the distance in SE(2).
  double key(const QueryKey& query, const Cell& cell, std::size_t slot) const {
    // From the tree node to the query: the direction of the edge a parent would get (matters
    // for asymmetric distances such as Dubins path length).
    if (!query.planar && !query.se2) return distFun_(entry(cell, slot).motion, query.motion);
    const Pair& pair = cell.first[slot / 2];
    const double dx = query.position.x() - pair.x[slot % 2], dy = query.position.y() - pair.y[slot % 2];
    if (query.se2)
      return se2_distance(dx * dx + dy * dy, entry(cell, slot).motion->grid_yaw, query.yaw, query.weights);
    return dx * dx + dy * dy;
  }
  double key_of_length(double length) const { return planar_ ? length * length : length; }
  // The least key of a motion at least `gap` from the query in the plane: the distance is at least
  // scale * gap (gap_scale()).
  double key_of_gap(double gap, double scale) const { return planar_ ? gap * gap : scale * gap; }
  double gap_scale() const { return se2_ != nullptr ? se2_->getSubspaceWeight(0) : 1.0; }
  Se2Weights se2_weights() const { return {se2_->getSubspaceWeight(0), se2_->getSubspaceWeight(1)}; }
  static double yaw_of(const Motion* m) {
    return m->state->as<ompl::base::SE2StateSpace::StateType>()->getYaw();
  }
  // OMPL's CompoundStateSpace::distance of SE2StateSpace from the squared planar distance d2 = dx^2 + dy^2
  // (R^2's sum from 0, d = the positions' difference either way) and the two yaws: 0 + w_p * sqrt(d2) +
  // w_yaw * the SO2 distance (|difference|, or 2 pi less it past pi).
  static double se2_distance(double d2, double yaw_a, double yaw_b, const Se2Weights& weights) {
    constexpr double kPi = boost::math::constants::pi<double>();
    const double yaw = std::fabs(yaw_a - yaw_b);
    return 0.0 + weights.position * std::sqrt(d2) + weights.yaw * (yaw > kPi ? 2.0 * kPi - yaw : yaw);
  }
  int column(double x) const {
    return std::clamp(static_cast<int>((x - bounds_.min.x()) / cell_), 0, nx_ - 1);
  }
  int row(double y) const { return std::clamp(static_cast<int>((y - bounds_.min.y()) / cell_), 0, ny_ - 1); }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * nx_ + x; }
  std::size_t cell_of(const Vec2& p) const { return index(column(p.x()), row(p.y())); }
  void place(Motion* m) {
    m->grid_cell = static_cast<std::uint32_t>(cell_of(m->position));
    append(m);
  }
  // Appends m's entry to its cell, m->grid_cell.
  void append(Motion* m) {
    Cell& cell = cells_[m->grid_cell];
    m->grid_slot = cell.count;
    if (cell.count % 2 == 0) {
      if (cell.last == cell.first + cell.capacity) grow(cell);
      *cell.last++ = Pair{};  // the second lane padding until filled
    }
    Pair& pair = cell.last[-1];
    pair.x[cell.count % 2] = m->position.x();
    pair.y[cell.count % 2] = m->position.y();
    pair.entry[cell.count % 2] = {m, m->cost};
    if (se2_ != nullptr) m->grid_yaw = yaw_of(m);
    ++cell.count;
  }

  // Cells sized for kMotionsPerCell over the bounding box of the motions, not of the map: once
  // a solution exists the tree lives in the informed ellipse, often a small part of the map.
  // The cells over the whole map are capped by the motion count (and 2^18, 6 MiB of empty cells),
  // also along each axis, so that elongated or huge bounds cannot ask for millions of cells.
  void regrid() {
    constexpr double kMotionsPerCell = 2.0;
    std::vector<Motion*> all;
    list(all);
    const double max_cells = std::min(double{1 << 18}, std::max(double{1 << 16}, 8.0 * all.size()));
    Vec2 lo = bounds_.max, hi = bounds_.min;
    for (const Motion* m : all) lo = lo.cwiseMin(m->position), hi = hi.cwiseMax(m->position);
    const double map_area = bounds_.width() * bounds_.height();
    const double area = all.size() < 2 ? map_area : std::max((hi - lo).prod(), 1e-6 * map_area);
    const double cells = std::max(1.0, static_cast<double>(all.size()) / kMotionsPerCell);
    cell_ = std::max({std::sqrt(area / cells), std::sqrt(map_area / max_cells), bounds_.width() / max_cells,
                      bounds_.height() / max_cells});
    inverse_cell_ = 1.0 / cell_;
    nx_ = std::max(1, detail::checked_int(std::ceil(bounds_.width() / cell_), "amrrt_motion_grid: nx"));
    ny_ = std::max(1, detail::checked_int(std::ceil(bounds_.height() / cell_), "amrrt_motion_grid: ny"));
    cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
    // Room for twice the pairs each cell holds now: the count doubles before the next regrid.
    for (Motion* m : all) {
      m->grid_cell = static_cast<std::uint32_t>(cell_of(m->position));
      ++cells_[m->grid_cell].capacity;
    }
    for (Cell& cell : cells_) cell.capacity = (cell.capacity + 1) & ~std::uint32_t{1};
    lay_out();
    for (Motion* m : all) append(m);
    regridded_at_ = std::max<std::size_t>(all.size(), 16);
  }
  // A full cell moves to the free end of the pool with twice its room (its old span stays unused
  // until the next lay_out); without free room for it, the pool is laid out again.
  void grow(Cell& cell) {
    const std::uint32_t capacity = std::max<std::uint32_t>(2, 2 * cell.capacity);
    if (static_cast<std::size_t>(pool_.data() + pool_.size() - free_) < capacity) {
      cell.capacity = capacity;
      return lay_out();
    }
    cell.last = std::copy(cell.first, cell.last, free_);
    cell.first = free_;
    cell.capacity = capacity;
    free_ += capacity;
  }
  // A new pool with each cell's pairs and room in cell order, and as much again free.
  void lay_out() {
    std::size_t room = 0;
    for (const Cell& cell : cells_) room += cell.capacity;
    std::vector<Pair> pool(2 * room + 16);
    Pair* at = pool.data();
    for (Cell& cell : cells_) {
      Pair* const first = at;
      cell.last = std::copy(cell.first, cell.last, first);
      cell.first = first;
      at += cell.capacity;
    }
    pool_.swap(pool);
    free_ = at;
  }

  Bounds2 bounds_;
  bool planar_;
  const ompl::base::SE2StateSpace* se2_ = nullptr;  // when the distance is exactly its (use_se2_distance)
  double cell_ = 1.0;
  double inverse_cell_ = 1.0;  // of within_radius()'s columns
  int nx_ = 1, ny_ = 1;
  mutable std::vector<Cell> cells_;  // mutable: set_cost edits a copy, not the structure
  std::vector<Pair> pool_;           // the cells' pairs, and free room from free_
  Pair* free_ = nullptr;
  std::size_t size_ = 0;
  std::size_t regridded_at_ = 16;  // size at the last regrid
  // Of the last query, reused so that queries do not allocate.
  mutable std::vector<Candidate> result_;
  mutable std::vector<Neighbour> radius_result_;  // of nearestR()
};

}  // namespace amrrt
