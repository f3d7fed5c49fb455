#include "obstacle_changes.hpp"

#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <variant>

namespace amrrt::detail {
namespace {

// Hash of a coordinate's bits (-0 as 0, so that equal values hash equally).
std::size_t mix(std::size_t seed, double value) {
  if (value == 0.0) value = 0.0;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return seed ^ (static_cast<std::size_t>(bits) + 0x9e3779b97f4a7c15ull + (seed << 6) + (seed >> 2));
}

struct ShapeHash {
  std::size_t operator()(const Shape* shape) const {
    std::size_t h = shape->index();
    if (const auto* c = std::get_if<Circle>(shape)) {
      h = mix(mix(mix(h, c->center.x()), c->center.y()), c->radius);
    } else if (const auto* b = std::get_if<OrientedBox>(shape)) {
      h = mix(mix(mix(mix(mix(h, b->center.x()), b->center.y()), b->length), b->width), b->heading);
    } else {
      for (const Vec2& v : std::get<Polygon>(*shape).vertices) h = mix(mix(h, v.x()), v.y());
    }
    return h;
  }
};

struct ShapeEqual {
  bool operator()(const Shape* a, const Shape* b) const {
    if (a->index() != b->index()) return false;
    if (const auto* c = std::get_if<Circle>(a)) {
      const auto& d = std::get<Circle>(*b);
      return c->center == d.center && c->radius == d.radius;
    }
    if (const auto* x = std::get_if<OrientedBox>(a)) {
      const auto& y = std::get<OrientedBox>(*b);
      return x->center == y.center && x->length == y.length && x->width == y.width && x->heading == y.heading;
    }
    return std::get<Polygon>(*a).vertices == std::get<Polygon>(*b).vertices;
  }
};

}  // namespace

ObstacleChanges obstacle_changes(const std::vector<StaticObstacle>& from,
                                 const std::vector<StaticObstacle>& to) {
  // Every shape of `from` not yet matched, with its index.
  std::unordered_multimap<const Shape*, std::size_t, ShapeHash, ShapeEqual> unmatched;
  unmatched.reserve(from.size());
  for (std::size_t i = from.size(); i-- > 0;) unmatched.emplace(&from[i].shape, i);
  ObstacleChanges changes;
  changes.source.assign(to.size(), ObstacleChanges::npos);
  std::vector<char> kept(from.size(), 0);
  for (std::size_t j = 0; j < to.size(); ++j) {
    const auto it = unmatched.find(&to[j].shape);
    if (it == unmatched.end()) {
      changes.added.push_back(j);
      continue;
    }
    changes.source[j] = it->second;
    kept[it->second] = 1;
    unmatched.erase(it);
  }
  for (std::size_t i = 0; i < from.size(); ++i)
    if (!kept[i]) changes.removed.push_back(i);
  return changes;
}

}  // namespace amrrt::detail
