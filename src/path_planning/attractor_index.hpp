#pragma once
// The Local-mode nearest Voronoi point of PotentialInformedSampler (private to its source file).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "amrrt/path_planning/potential_sampler.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

/// Nearest point of the eligible ones of a set of points and segments (metres) through a uniform
/// grid of about one item per cell, each item listed in the cells its bounding box meets. Ties go to
/// the lowest index, points before segments, which is the order (and the arithmetic) of a linear scan
/// over the eligible ones. Eligibility is a key per item below a threshold (select_below), the items
/// ordered by key, so that a new informed set costs the items whose eligibility changes rather than a
/// new grid (the rebuild was 4 % of a run on `hard`) or a pass over all items (their ellipse costs were
/// 1.5 % on `obstacle`).
///
/// A query inside the grid scans only its cell's candidates: the eligible items within d + 2 rho of the
/// cell's centre, d the nearest item's distance from the centre and rho the cell's half-diagonal. For any
/// point p of the cell the nearest item j has d_j(centre) <= d_j(p) + rho <= d + 2 rho, so the list holds
/// it (and every item tied with it): the result is the full search's. The list is ordered by d_i(centre),
/// and since d_i(p) >= d_i(centre) - |p - centre| the scan stops at the first item farther from the centre
/// than the best distance so far plus |p - centre|: it reads a few items of a list of tens. A list is
/// gathered (by the full ring search) on the cell's first query and kept while its first item, the
/// centre's nearest, stays eligible: when eligibility only shrinks (the informed set shrinks) d, so the
/// bound d + 2 rho, is then unchanged and the list less its dropped items (skipped) still holds every
/// eligible item within the bound. Any item becoming eligible drops every list. (The descent's steps of a
/// few centimetres stay in one cell of about the items' spacing: on `obstacle` the per-query ring search
/// was 7 % of a run.) The grid also covers the region queries come from (the sampler's bounds) when that
/// costs at most a few times its cells: a query outside the grid needs the full search (2 % on `hard`).
class PotentialInformedSampler::AttractorIndex {
 public:
  /// The items, each with its key (a point: key(point); a segment: the lesser of its ends' keys), all
  /// eligible; `domain` is the box the queries mostly come from (see the class comment).
  template <class Key>
  void assign(const std::vector<Vec2>& points, const std::vector<std::pair<Vec2, Vec2>>& edges,
              const Bounds2& domain, Key&& key) {
    points_ = points;
    point_count_ = static_cast<std::uint32_t>(points_.size());
    edges_ = edges;
    const std::size_t n = points_.size() + edges_.size();
    cells_.clear();
    items_.clear();
    by_key_.clear();
    by_key_.reserve(n);
    // fmin, not min: a NaN key at one end leaves the other's, as `key(a) < t || key(b) < t` would; a NaN
    // key is below no finite threshold, as infinity.
    const auto add = [&](double k) {
      by_key_.emplace_back(std::isnan(k) ? std::numeric_limits<double>::infinity() : k,
                           static_cast<std::uint32_t>(by_key_.size()));
    };
    for (const Vec2& p : points_) add(key(p));
    for (const auto& [a, b] : edges_) add(std::fmin(key(a), key(b)));
    std::sort(by_key_.begin(), by_key_.end());
    eligible_count_ = n;
    eligible_.assign(n, 1);
    stamp_.assign(n, 0);
    any_eligible_ = n > 0;
    ++generation_;
    if (n == 0) return;
    lo_ = Vec2::Constant(std::numeric_limits<double>::infinity());
    Vec2 hi = -lo_;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [a, b] = box(i);
      lo_ = lo_.cwiseMin(a), hi = hi.cwiseMax(b);
    }
    const Vec2 size = (hi - lo_).cwiseMax(1e-9);
    const double side = std::ceil(std::sqrt(static_cast<double>(n)));
    cell_ = std::max(std::sqrt(size.prod() / static_cast<double>(n)), size.maxCoeff() / (2.0 * side));
    const auto cells_along = [&](double extent, const char* what) {
      return std::max(1, detail::checked_int(std::ceil(extent / cell_), what));
    };
    nx_ = cells_along(size.x(), "attractor_index: nx");
    ny_ = cells_along(size.y(), "attractor_index: ny");
    const Vec2 lo = lo_.cwiseMin(domain.min), wide = hi.cwiseMax(domain.max) - lo;
    // Finite and at most 4 times the cells (the extent is checked in doubles before any int).
    if (wide.allFinite() && (wide.x() / cell_ + 1.0) * (wide.y() / cell_ + 1.0) <= 4.0 * nx_ * ny_) {
      lo_ = lo;
      nx_ = cells_along(wide.x(), "attractor_index: nx");
      ny_ = cells_along(wide.y(), "attractor_index: ny");
    }
    cells_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    // Two passes (count, then fill) into one array: the cells' item lists end to end.
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto [a, b] = box(i);
        for (int y = row(a.y()); y <= row(b.y()); ++y)
          for (int x = column(a.x()); x <= column(b.x()); ++x) {
            const std::size_t c = index(x, y);
            if (pass == 0)
              ++cells_[c + 1];
            else
              items_[cells_[c]++] = static_cast<std::uint32_t>(i);
          }
      }
      if (pass == 0) {
        for (std::size_t c = 1; c < cells_.size(); ++c) cells_[c] += cells_[c - 1];
        items_.resize(cells_.back());
      } else {  // the fill moved each cell's start to its end
        for (std::size_t c = cells_.size() - 1; c > 0; --c) cells_[c] = cells_[c - 1];
        cells_[0] = 0;
      }
    }
    lists_.assign(static_cast<std::size_t>(nx_) * ny_ * kListsPerCell * kListsPerCell, List{});
    pool_.clear();
    shapes_.clear();
  }

  /// Makes the items whose key is below `threshold` eligible, every item when it is not finite.
  void select_below(double threshold) {
    // The eligible items are those of a prefix of by_key_: only the items between the old and the new
    // prefix's end change.
    const std::size_t count =
        !std::isfinite(threshold)
            ? by_key_.size()
            : static_cast<std::size_t>(std::lower_bound(by_key_.begin(), by_key_.end(), threshold,
                                                        [](const std::pair<double, std::uint32_t>& e,
                                                           double t) { return e.first < t; }) -
                                       by_key_.begin());
    for (std::size_t k = count; k < eligible_count_; ++k) eligible_[by_key_[k].second] = 0;
    for (std::size_t k = eligible_count_; k < count; ++k) eligible_[by_key_[k].second] = 1;
    if (count > eligible_count_) ++generation_;
    eligible_count_ = count;
    any_eligible_ = count > 0;
  }

  bool nearest(const Vec2& x, Vec2* attractor) const {
    if (!any_eligible_) return false;
    const Vec2 g = (x - lo_) * (kListsPerCell / cell_);
    const int lnx = nx_ * kListsPerCell;
    if (!(g.x() >= 0.0 && g.y() >= 0.0 && g.x() < lnx && g.y() < ny_ * kListsPerCell))
      return std::isfinite(search(x, attractor));
    const std::size_t c = static_cast<std::size_t>(static_cast<int>(g.y())) * lnx + static_cast<int>(g.x());
    double best = lists_[c].generation == generation_ ? scan(c, x, attractor) : kStale;
    if (best == kStale) {
      gather(c);
      best = scan(c, x, attractor);
    }
    return std::isfinite(best);
  }

 private:
  struct List {
    Vec2 centre = Vec2::Zero();
    std::uint32_t first = 0, count = 0;
    std::uint64_t generation = 0;  // of the eligibility it was gathered for (0: never)
  };
  struct Entry {
    double distance;  // of the item from the list's centre
    std::uint32_t item;
  };
  // An entry's item as the scan needs it, beside pool_ (the sort moves only the entries): a point, or a
  // segment's start, direction b - a and its squared length, so that the scan reads no item array.
  struct Shape {
    Vec2 a, ab;
    double ab2;
  };

  static constexpr double kStale = -1.0;
  // List cells per item cell along each axis: finer lists are shorter (d + 2 rho, rho their half-diagonal)
  // but more are gathered; with the ordered scan 1 measured best of 1 and 2 on `obstacle` and `hard`
  // (2 did before it, of 1, 2, 4, 8).
  static constexpr int kListsPerCell = 1;

  // The squared distance of the nearest item of cell c's list to x, its point in *attractor; kStale,
  // without a result, if the list's first item (the centre's nearest) is no longer eligible.
  double scan(std::size_t c, const Vec2& x, Vec2* attractor) const {
    const List& list = lists_[c];
    const Entry* entry = pool_.data() + list.first;
    const Entry* const end = entry + list.count;
    if (entry != end && !eligible_[entry->item]) return kStale;
    const Shape* shape = shapes_.data() + list.first;
    const double offset = (x - list.centre).norm();
    double best = std::numeric_limits<double>::infinity(), bound = best;
    std::uint32_t best_item = std::numeric_limits<std::uint32_t>::max();
    for (; entry != end && entry->distance <= bound; ++entry, ++shape) {
      const std::uint32_t i = entry->item;
      if (!eligible_[i]) continue;
      Vec2 q;
      const double d2 = i < point_count_ ? point_distance2(x, shape->a, &q)
                                         : segment_distance2(x, shape->a, shape->ab, shape->ab2, &q);
      if (d2 < best || (d2 == best && i < best_item)) {
        best = d2, best_item = i, *attractor = q;
        // Items farther from the centre are farther from x than this one (slack for round-off).
        bound = offset + std::sqrt(best) * (1.0 + 1e-12) + 1e-9;
      }
    }
    return best;
  }

  // List cell c's list: the eligible items within d + 2 rho of its centre, nearest first (see the class
  // comment).
  void gather(std::size_t c) const {
    const int lnx = nx_ * kListsPerCell;
    const double side = cell_ / kListsPerCell;
    const Vec2 centre = lo_ + Vec2(static_cast<int>(c % lnx) + 0.5, static_cast<int>(c / lnx) + 0.5) * side;
    Vec2 unused;
    const double d = std::sqrt(search(centre, &unused));
    // A relative and an absolute slack so that round-off cannot drop an item at the bound.
    const double reach = (d + std::sqrt(2.0) * side) * (1.0 + 1e-12) + 1e-9;
    ++stamp_generation_;
    // Lists gathered again leave their old entries behind: start afresh once they dominate.
    if (pool_.size() > 64 * lists_.size() + (std::size_t{1} << 16))
      pool_.clear(), shapes_.clear(), ++generation_;
    List& list = lists_[c];
    list.first = static_cast<std::uint32_t>(pool_.size());
    for (int y = row(centre.y() - reach); y <= row(centre.y() + reach); ++y)
      for (int x = column(centre.x() - reach); x <= column(centre.x() + reach); ++x) {
        const std::size_t cell = index(x, y);
        for (std::uint32_t k = cells_[cell]; k < cells_[cell + 1]; ++k) {
          const std::uint32_t i = items_[k];
          if (!eligible_[i] || stamp_[i] == stamp_generation_) continue;
          stamp_[i] = stamp_generation_;
          Vec2 q;
          const double d2 = distance2(centre, i, &q);
          if (d2 <= reach * reach) pool_.push_back({std::sqrt(d2), i});
        }
      }
    std::sort(pool_.begin() + list.first, pool_.end(), [](const Entry& a, const Entry& b) {
      return a.distance < b.distance || (a.distance == b.distance && a.item < b.item);
    });
    shapes_.resize(pool_.size());
    for (std::size_t k = list.first; k < pool_.size(); ++k) {
      const std::uint32_t i = pool_[k].item;
      if (i < point_count_) {
        shapes_[k] = {points_[i], Vec2::Zero(), 0.0};
      } else {
        const auto& [a, b] = edges_[i - point_count_];
        shapes_[k] = {a, b - a, (b - a).squaredNorm()};
      }
    }
    list.centre = centre;
    list.count = static_cast<std::uint32_t>(pool_.size() - list.first);
    list.generation = generation_;
  }

  // The full search: rings of cells outwards until nothing closer can remain. Returns the squared
  // distance of the nearest eligible item (infinity: none), its point in *attractor.
  double search(const Vec2& x, Vec2* attractor) const {
    const int cx = column(x.x()), cy = row(x.y());
    const int last_ring = std::max({cx, cy, nx_ - 1 - cx, ny_ - 1 - cy});
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t best_item = std::numeric_limits<std::uint32_t>::max();
    const auto visit = [&](int gx, int gy) {
      const std::size_t c = index(gx, gy);
      for (std::uint32_t k = cells_[c]; k < cells_[c + 1]; ++k) {
        const std::uint32_t i = items_[k];
        if (!eligible_[i]) continue;
        Vec2 q;
        const double d2 = distance2(x, i, &q);
        if (d2 < best || (d2 == best && i < best_item)) best = d2, best_item = i, *attractor = q;
      }
    };
    for (int ring = 0; ring <= last_ring; ++ring) {
      const int x0 = std::max(0, cx - ring), x1 = std::min(nx_ - 1, cx + ring);
      const int y0 = std::max(0, cy - ring), y1 = std::min(ny_ - 1, cy + ring);
      for (int gy = y0; gy <= y1; ++gy) {
        if (gy == cy - ring || gy == cy + ring) {
          for (int gx = x0; gx <= x1; ++gx) visit(gx, gy);
        } else {
          if (cx - ring >= 0) visit(cx - ring, gy);
          if (ring > 0 && cx + ring < nx_) visit(cx + ring, gy);
        }
      }
      // Distance from x to the cells not searched yet (sides on the grid's edge have none).
      constexpr double kNone = std::numeric_limits<double>::infinity();
      const double outside =
          std::min({cx - ring > 0 ? x.x() - (lo_.x() + (cx - ring) * cell_) : kNone,
                    cx + ring < nx_ - 1 ? lo_.x() + (cx + ring + 1) * cell_ - x.x() : kNone,
                    cy - ring > 0 ? x.y() - (lo_.y() + (cy - ring) * cell_) : kNone,
                    cy + ring < ny_ - 1 ? lo_.y() + (cy + ring + 1) * cell_ - x.y() : kNone});
      if (outside * outside > best) break;
    }
    return best;
  }

  std::pair<Vec2, Vec2> box(std::size_t i) const {
    if (i < points_.size()) return {points_[i], points_[i]};
    const auto& [a, b] = edges_[i - points_.size()];
    return {a.cwiseMin(b), a.cwiseMax(b)};
  }
  double distance2(const Vec2& x, std::size_t i, Vec2* nearest) const {
    if (i < point_count_) return point_distance2(x, points_[i], nearest);
    const auto& [a, b] = edges_[i - point_count_];
    const Vec2 ab = b - a;
    return segment_distance2(x, a, ab, ab.squaredNorm(), nearest);
  }
  // The squared distance from x to point p, p in *nearest.
  static double point_distance2(const Vec2& x, const Vec2& p, Vec2* nearest) {
    *nearest = p;
    return (x - p).squaredNorm();
  }
  // The squared distance from x to the segment from a to a + ab (ab2 = |ab|^2), its nearest point in
  // *nearest.
  static double segment_distance2(const Vec2& x, const Vec2& a, const Vec2& ab, double ab2, Vec2* nearest) {
    const double t = std::clamp((x - a).dot(ab) / ab2, 0.0, 1.0);
    *nearest = a + t * ab;
    return (x - *nearest).squaredNorm();
  }
  int column(double x) const { return detail::clamped_int(std::floor((x - lo_.x()) / cell_), 0, nx_ - 1); }
  int row(double y) const { return detail::clamped_int(std::floor((y - lo_.y()) / cell_), 0, ny_ - 1); }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * nx_ + x; }

  std::vector<Vec2> points_;
  std::uint32_t point_count_ = 0;  // points_.size(): the items below it are points
  std::vector<std::pair<Vec2, Vec2>> edges_;
  Vec2 lo_ = Vec2::Zero();
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> cells_;  // cell c's items are items_[cells_[c] .. cells_[c + 1])
  std::vector<std::uint32_t> items_;
  std::vector<std::pair<double, std::uint32_t>> by_key_;  // (key, item), ascending (see assign)
  std::size_t eligible_count_ = 0;                        // the eligible items: by_key_'s first ones
  std::vector<char> eligible_;                            // per item
  bool any_eligible_ = false;
  // Bumped when an item becomes eligible, for a new graph, or when pool_ is reset: drops every list.
  mutable std::uint64_t generation_ = 0;
  // Per cell, its candidates (pool_[first .. first + count)); gathered lazily, hence mutable.
  mutable std::vector<List> lists_;
  mutable std::vector<Entry> pool_;
  mutable std::vector<Shape> shapes_;         // per pool_ entry, its item's Shape
  mutable std::vector<std::uint64_t> stamp_;  // per item: the gather that last took it (dedup)
  mutable std::uint64_t stamp_generation_ = 0;
};

}  // namespace amrrt
