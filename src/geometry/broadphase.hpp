#pragma once
// The broadphase of the 2-D geometry core (internal to the library): FCL's dynamic AABB tree
// over the axis-aligned boxes of convex parts, built by FCL and then flattened into one array
// (the queries walk it without FCL's nodes or a stack). This is the one place FCL is used; every
// narrow phase question is answered in closed form by planar_distance.hpp. FCL's box tree is the
// better tool for "which parts can a region reach", and 3-D only in name here (all boxes are flat
// slabs).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt::geometry {

/// An axis-aligned 2-D box, metres; empty (lo > hi) until a point is added.
struct Box2 {
  Vec2 lo{Vec2::Constant(std::numeric_limits<double>::infinity())};
  Vec2 hi{Vec2::Constant(-std::numeric_limits<double>::infinity())};
  void add(const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void inflate(double by) {
    lo.array() -= by;
    hi.array() += by;
  }
  /// Distance from p to the box (0 inside).
  double distance(const Vec2& p) const {
    const double dx = std::max({lo.x() - p.x(), p.x() - hi.x(), 0.0});
    const double dy = std::max({lo.y() - p.y(), p.y() - hi.y(), 0.0});
    return std::sqrt(dx * dx + dy * dy);
  }
  /// Distance between the two boxes (0 when they meet).
  double distance(const Box2& other) const {
    const double dx = std::max({lo.x() - other.hi.x(), other.lo.x() - hi.x(), 0.0});
    const double dy = std::max({lo.y() - other.hi.y(), other.lo.y() - hi.y(), 0.0});
    return std::sqrt(dx * dx + dy * dy);
  }
};

/// A static set of boxes, indexed 0..n-1 in the order given, and the queries the collision world
/// asks of it. Queries are const and may run concurrently.
class Broadphase {
 public:
  Broadphase() = default;
  /// @pre every box is non-empty and finite.
  explicit Broadphase(const std::vector<Box2>& boxes);

  /// The box of entry i as the tree holds it: the given box grown by a few ulps of its coordinates.
  Box2 box(std::size_t i) const { return boxes_.at(i); }

  /// Calls visit(i) for every entry whose box meets `reach` (closed), in tree order, until visit
  /// returns true; returns whether one did.
  template <typename Visit>
  bool any_overlapping(const Box2& reach, Visit&& visit) const {
    // Pre-order: a subtree the reach misses is skipped by jumping to its end, so no stack.
    for (std::uint32_t i = 0, n = static_cast<std::uint32_t>(nodes_.size()); i < n;) {
      const Node& node = nodes_[i];
      if (!(node.box.lo.x() <= reach.hi.x() && node.box.hi.x() >= reach.lo.x() &&
            node.box.lo.y() <= reach.hi.y() && node.box.hi.y() >= reach.lo.y())) {
        i = node.end;
        continue;
      }
      if (node.entry != kInner && visit(static_cast<std::size_t>(node.entry))) return true;
      ++i;  // a leaf's end, or an inner node's first child
    }
    return false;
  }

  /// Calls visit(i) for every entry whose box lies within bound() of the query, nearer child
  /// first; `box_distance(Box2)` measures a box's distance from the query, and bound() is read
  /// again before every node (visit may lower it). Entries farther than the bound are skipped,
  /// which is exact for any query whose true distance to an entry is at least its box distance.
  template <typename BoxDistance, typename Bound, typename Visit>
  void visit_near(BoxDistance&& box_distance, Bound&& bound, Visit&& visit) const {
    if (nodes_.empty()) return;
    // Pending nodes with their box distances (each measured once): at most one per level and one more.
    struct Pending {
      std::uint32_t node;
      double distance;
    };
    constexpr std::size_t kLocal = 64;
    Pending local[kLocal];
    std::vector<Pending> deep(depth_ + 1 > kLocal ? depth_ + 1 : 0);
    Pending* const stack = deep.empty() ? local : deep.data();
    std::size_t size = 0;
    stack[size++] = {0, box_distance(nodes_[0].box)};
    while (size > 0) {
      const Pending next = stack[--size];
      if (next.distance > bound()) continue;
      const Node& node = nodes_[next.node];
      if (node.entry != kInner) {
        visit(static_cast<std::size_t>(node.entry));
        continue;
      }
      // Ties go to the second child (FCL's children[0]), as in FCL's tree before it was flattened.
      const Pending first{next.node + 1, box_distance(nodes_[next.node + 1].box)};
      const Pending second{node.second, box_distance(nodes_[node.second].box)};
      const bool second_first = second.distance <= first.distance;
      stack[size++] = second_first ? first : second;
      stack[size++] = second_first ? second : first;
    }
  }

 private:
  static constexpr std::uint32_t kInner = std::numeric_limits<std::uint32_t>::max();
  // FCL's AABB tree, flattened in pre-order: an inner node's first child follows it, `second` is
  // its other child and `end` the index past its subtree (a leaf's: the next index).
  struct Node {
    Box2 box;
    std::uint32_t end = 0, second = 0;
    std::uint32_t entry = kInner;  // the entry of a leaf
  };
  std::vector<Node> nodes_;
  std::vector<Box2> boxes_;  // by entry
  std::size_t depth_ = 0;    // inner nodes on the longest path from the root
};

}  // namespace amrrt::geometry
