#include "amrrt/scene/collision_world.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "disk_cells.hpp"
#include "geometry/broadphase.hpp"
#include "geometry/convex_decomposition.hpp"
#include "geometry/planar_distance.hpp"
#include "geometry/swept_cover.hpp"
#include "grid_layer.hpp"
#include "obstacle_changes.hpp"

// Obstacles are split into convex parts held in the geometry core's broadphase (FCL's AABB
// tree, its only use of FCL); every narrow-phase question is closed-form in the plane
// (geometry/planar_distance.hpp), exact up to round-off. FCL's own narrow phase was measurably
// worse on these flat shapes: its capsule-box MPR missed penetrations up to 1e-7 m, its libccd
// GJK distance was up to 1 m too large for low convex prisms, and its EPA threw on overlapping
// box prisms (docs/architecture.md, "Exactness").

namespace amrrt {
namespace {

using geometry::convex_polygon_signed_distance;
using geometry::convex_polygons_signed_distance;

using geometry::Box2;

/// Obstacles must keep strictly positive distance when no margin is asked; with a margin
/// they must keep at least that distance.
bool keeps_distance(double distance, double margin) {
  return margin > 0.0 ? distance >= margin : distance > 0.0;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("CollisionWorld: " + message);
}

std::string obstacle_label(size_t index, const StaticObstacle& obstacle) {
  std::ostringstream s;
  s << "obstacle " << index;
  if (!obstacle.name.empty()) s << " ('" << obstacle.name << "')";
  return s.str();
}

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

// The documented ranges (amrrt/scene/input_limits.hpp): beyond them FCL's broadphase build crashes
// (coordinates near 1e155 m) and the cell grids overflow their indices.
void require_in_range(const Bounds2& bounds, const Footprint& robot) {
  std::optional<limits::RangeViolation> violation = limits::range_violation(bounds, "bounds");
  if (!violation) violation = limits::range_violation(robot, "robot.footprint");
  if (violation) require(false, violation->field + " " + violation->message);
}

// The obstacles at `indices`: each shape valid, then each within the documented ranges (the
// messages name the obstacle by its index in `obstacles`).
void require_valid(const std::vector<StaticObstacle>& obstacles, const std::vector<std::size_t>& indices) {
  for (const std::size_t i : indices) {
    const Shape& shape = obstacles[i].shape;
    const std::string what = obstacle_label(i, obstacles[i]);
    if (const auto* circle = std::get_if<Circle>(&shape)) {
      require(finite(circle->center) && std::isfinite(circle->radius) && circle->radius > 0.0,
              what + ": circle needs a finite centre and radius > 0");
    } else if (const auto* obox = std::get_if<OrientedBox>(&shape)) {
      require(finite(obox->center) && std::isfinite(obox->heading) && std::isfinite(obox->length) &&
                  obox->length > 0.0 && std::isfinite(obox->width) && obox->width > 0.0,
              what + ": box needs a finite centre and heading, length > 0 and width > 0");
    } else {
      const auto& v = std::get<Polygon>(shape).vertices;
      for (const Vec2& p : v) require(finite(p), what + ": polygon vertices must be finite");
      require(is_simple_polygon(v), what + ": polygon must be simple (>= 3 vertices, no self-intersection)");
    }
  }
}

void require_in_range(const std::vector<StaticObstacle>& obstacles, const std::vector<std::size_t>& indices) {
  for (const std::size_t i : indices)
    if (auto violation = limits::range_violation(obstacles[i].shape, "obstacles[" + std::to_string(i) + "]"))
      require(false, violation->field + " " + violation->message);
}

void require_consistent(const OccupancyGrid& grid) {
  require(grid.width > 0 && grid.height > 0 &&
              grid.occupied.size() == static_cast<std::size_t>(grid.width) * grid.height,
          "occupancy must have width, height > 0 and width * height flags");
  std::optional<limits::RangeViolation> violation =
      limits::size_violation(grid.resolution, "occupancy.resolution");
  if (!violation && !(std::isfinite(grid.origin.x()) && std::isfinite(grid.origin.y())))
    violation = limits::RangeViolation{"occupancy.origin", "must be finite"};
  if (!violation) violation = limits::range_violation(grid.extent(), "occupancy.extent");
  if (violation) require(false, violation->field + " " + violation->message);
}

}  // namespace

/// One convex part of an obstacle: a circle or a convex polygon. Piece i is entry i of its layer's
/// broadphase.
struct ObstaclePiece : geometry::ConvexPart {
  Box2 box;                   // its bounding box, as the broadphase holds it
  std::size_t obstacle = 0;   // index of the obstacle it is part of, in its layer's list
  geometry::EdgeLines lines;  // of a polygon, to tell most clear capsules without the exact distance
};

/// The swept (or placed) robot region a query asks about, in the plane.
///
/// Either a capsule (segment [a, b] thickened by `radius`; a = b for a disk pose) or a convex
/// polygon (a rectangle pose, or the cover of a rectangle motion).
struct QueryRegion {
  bool is_capsule = true;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  double radius = 0.0;
  std::vector<Vec2> polygon;  // counter-clockwise

  // What the grid layer is asked: the hull's points and the thickening radius.
  std::vector<Vec2> hull() const { return is_capsule ? capsule_hull(a, b) : polygon; }
  // The hull's points of the segment [a, b]: one point for a pose.
  static std::vector<Vec2> capsule_hull(const Vec2& a, const Vec2& b) {
    if (a == b) return {a};
    return {a, b};
  }

  Box2 bounding_box() const {
    if (is_capsule) return capsule_box(a, b, radius);
    Box2 box;
    for (const Vec2& p : polygon) box.add(p);
    return box;
  }
  // The box of the segment [a, b] thickened by `radius`.
  static Box2 capsule_box(const Vec2& a, const Vec2& b, double radius) {
    Box2 box;
    box.add(a);
    box.add(b);
    box.inflate(radius);
    return box;
  }
};

/// The convex parts of a list of obstacles in a broadphase. Immutable once built: shared by the
/// world built from scratch with them and by the worlds updated from it (with_obstacles).
struct PieceLayer {
  std::vector<StaticObstacle> obstacles;  // the obstacles the pieces are of (ObstaclePiece::obstacle)
  std::vector<ObstaclePiece> pieces;      // entry i of the broadphase, in the obstacles' order
  std::vector<std::size_t> first_piece;   // obstacle k's pieces: [first_piece[k], first_piece[k + 1])
  geometry::Broadphase broadphase;
  std::shared_ptr<const detail::DiskCells> cells;  // of the world built with this layer alone, if it has any
};

struct CollisionWorld::Impl {
  Bounds2 bounds;
  Footprint robot;
  std::vector<StaticObstacle> obstacles;
  // The pieces: those of `base` (the obstacles of the world built from scratch that this one was
  // updated from, or its own) less the base obstacles flagged in `removed` (empty: none), plus the
  // pieces of `added` (null: none), the obstacles not in the base. Every query visits both layers.
  std::shared_ptr<const PieceLayer> base;
  std::vector<char> removed;
  std::shared_ptr<const PieceLayer> added;
  std::size_t live_pieces = 0;
  // Index into `obstacles` of base obstacle k (empty: k itself), and of added obstacle k.
  std::vector<std::size_t> base_index, added_index;
  std::shared_ptr<const OccupancyGrid> occupancy;  // null without a grid layer
  std::shared_ptr<const detail::GridLayer> grid;   // never null (empty without a layer)
  // Disk robots with pieces only (a rectangle's obstacle depends on its heading); shared with the base's.
  std::shared_ptr<const detail::DiskCells> cells;
  // Unique per world in the process (from 1), for the per-thread cache of blocked().
  const std::uint64_t serial = next_serial();
  static std::uint64_t next_serial() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }

  // Largest slack, metres, the cover of a turning rectangle may add (see rectangle_motion_valid).
  static constexpr double kTurnCoverTolerance = 1e-3;

  Impl() = default;
  Impl(const Bounds2& b, const Footprint& r, const std::vector<StaticObstacle>& obs,
       std::shared_ptr<const OccupancyGrid> grid_layer);

  bool live(const ObstaclePiece& piece, const PieceLayer& layer) const {
    return &layer != base.get() || removed.empty() || !removed[piece.obstacle];
  }
  // Calls visit(piece, layer, code) for the live pieces whose boxes meet `reach` until it returns true
  // (code: unique per piece of the world); returns whether one did.
  template <typename Visit>
  bool any_piece(const Box2& reach, Visit&& visit) const {
    const auto in = [&](const PieceLayer& layer, std::size_t tag) {
      return layer.broadphase.any_overlapping(reach, [&](std::size_t i) {
        const ObstaclePiece& piece = layer.pieces[i];
        return live(piece, layer) && visit(piece, layer, 2 * i + tag);
      });
    };
    return in(*base, 0) || (added && in(*added, 1));
  }
  // True when a live piece whose box meets `reach` is not clear(piece). Most motions a planner asks
  // about are blocked, and consecutive ones usually by the same piece (neighbours of one new node
  // behind one wall): the last blocker is tried first. Keyed by the world's serial number, not its
  // address: a new world may reuse a freed one's.
  template <typename Clear>
  bool blocked(const Box2& reach, Clear&& clear) const {
    thread_local std::pair<std::uint64_t, std::size_t> last_blocker{0, 0};
    if (last_blocker.first == serial) {
      const ObstaclePiece& piece = piece_by_code(last_blocker.second);
      const Box2& box = piece.box;
      if (box.lo.x() <= reach.hi.x() && box.hi.x() >= reach.lo.x() && box.lo.y() <= reach.hi.y() &&
          box.hi.y() >= reach.lo.y() && !clear(piece))
        return true;
    }
    return any_piece(reach, [&](const ObstaclePiece& piece, const PieceLayer&, std::size_t code) {
      if (clear(piece)) return false;
      last_blocker = {serial, code};
      return true;
    });
  }
  // Broadphase::visit_near over the live pieces of both layers; visit(piece, layer).
  template <typename BoxDistance, typename Bound, typename Visit>
  void visit_pieces_near(BoxDistance&& box_distance, Bound&& bound, Visit&& visit) const {
    const auto in = [&](const PieceLayer& layer) {
      layer.broadphase.visit_near(box_distance, bound, [&](std::size_t i) {
        const ObstaclePiece& piece = layer.pieces[i];
        if (live(piece, layer)) visit(piece, layer);
      });
    };
    in(*base);
    if (added) in(*added);
  }
  const ObstaclePiece& piece_by_code(std::size_t code) const {
    return ((code & 1) ? *added : *base).pieces[code >> 1];
  }
  // The cells of a disk robot, of the size its worlds use, none marked.
  detail::DiskCells empty_cells() const;

  // ---- queries -------------------------------------------------------------------------
  double wall_clearance(const QueryRegion& region) const;
  // The wall clearance of the segment [a, b] thickened by `radius`.
  double capsule_wall_clearance(const Vec2& a, const Vec2& b, double radius) const {
    // The capsule's box (QueryRegion::capsule_box) in the same operations, without building it.
    return std::min({std::min(a.x(), b.x()) - radius - bounds.min.x(),
                     std::min(a.y(), b.y()) - radius - bounds.min.y(),
                     bounds.max.x() - (std::max(a.x(), b.x()) + radius),
                     bounds.max.y() - (std::max(a.y(), b.y()) + radius)});
  }
  // True when the region keeps `margin` from the walls and every obstacle: a polygon region, or the
  // disk robot along [a, b] (a pose, a = b, or a motion: a capsule).
  bool polygon_valid(const QueryRegion& region, double margin) const;
  bool capsule_valid(const Vec2& a, const Vec2& b, double margin) const;
  double region_clearance(const QueryRegion& region) const;
  // True when the polygon region keeps `margin` from every cell of the grid layer; when the capsule of
  // `radius` around [a, b] touches none (@pre a layer: !grid->empty()).
  bool grid_clear(const QueryRegion& region, double margin) const;
  bool grid_clear(const Vec2& a, const Vec2& b, double radius) const;
  // min(bound, signed distance from the region to the grid layer's cells).
  double grid_distance(const QueryRegion& region, double bound) const;
  QueryRegion pose_region(const Pose2& pose) const;
  // Motion from a to b turning by `turn` (b.heading = a.heading + turn, not wrapped).
  bool rectangle_motion_valid(const Pose2& a, const Pose2& b, double turn, double margin) const;

  // Signed distance of a pose region (a disk, a = b, or a polygon) to one piece; exact, closed-form.
  double piece_signed_distance(const ObstaclePiece& piece, const QueryRegion& region) const;
  // True when the capsule of `radius` around the probe's segment does not touch the piece; `probe` is
  // segment_probe(a, b, radius).
  static bool capsule_clear(const ObstaclePiece& piece, const geometry::SegmentProbe& probe, double radius);
  // True when the polygon region keeps `required` metres (touching is a collision when 0) from the piece.
  bool polygon_keeps_clear(const ObstaclePiece& piece, const QueryRegion& region, double required) const;
};

namespace {

// The convex parts of the obstacles at `indices`, each tagged with its position in that list, in a
// broadphase. @pre the obstacles are valid.
std::shared_ptr<PieceLayer> make_layer(const std::vector<StaticObstacle>& obstacles,
                                       const std::vector<std::size_t>& indices) {
  auto layer = std::make_shared<PieceLayer>();
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::size_t i = indices[k];
    layer->first_piece.push_back(layer->pieces.size());
    layer->obstacles.push_back(obstacles[i]);
    for (geometry::ConvexPart& part :
         geometry::convex_parts(obstacles[i].shape, obstacle_label(i, obstacles[i]))) {
      ObstaclePiece piece;
      static_cast<geometry::ConvexPart&>(piece) = std::move(part);
      piece.obstacle = k;
      if (piece.circle) {
        piece.box.add(piece.circle->center);
        piece.box.inflate(piece.circle->radius);
      } else {
        for (const Vec2& v : piece.polygon) piece.box.add(v);
        piece.lines = geometry::edge_lines(piece.polygon);
      }
      layer->pieces.push_back(std::move(piece));
    }
  }
  layer->first_piece.push_back(layer->pieces.size());
  std::vector<Box2> boxes;
  for (const ObstaclePiece& piece : layer->pieces) boxes.push_back(piece.box);
  layer->broadphase = geometry::Broadphase(boxes);
  return layer;
}

std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> indices(n);
  for (std::size_t i = 0; i < n; ++i) indices[i] = i;
  return indices;
}

}  // namespace

detail::DiskCells CollisionWorld::Impl::empty_cells() const {
  // A quarter of the robot radius: the narrowest obstacle in the scenes (0.2 m walls, r = 0.2 m)
  // keeps a marked core 0.46 m thick; at most 2^20 cells (128 KiB), and at most 2^20 along either
  // axis for elongated bounds (so the counts fit an int).
  const double max_cells = static_cast<double>(1 << 20);
  const double cell = std::max({robot.radius / 4.0, std::sqrt(bounds.width() * bounds.height() / max_cells),
                                bounds.width() / max_cells, bounds.height() / max_cells});
  return detail::DiskCells(bounds, cell, robot.radius);
}

CollisionWorld::Impl::Impl(const Bounds2& b, const Footprint& r, const std::vector<StaticObstacle>& obs,
                           std::shared_ptr<const OccupancyGrid> grid_layer)
    : bounds(b), robot(r), obstacles(obs), occupancy(std::move(grid_layer)) {
  require(finite(bounds.min) && finite(bounds.max) && bounds.max.x() > bounds.min.x() &&
              bounds.max.y() > bounds.min.y(),
          "bounds must be finite with max > min on both axes");
  if (robot.is_disk()) {
    require(std::isfinite(robot.radius) && robot.radius > 0.0, "disk footprint radius must be > 0");
  } else {
    require(
        std::isfinite(robot.length) && robot.length > 0.0 && std::isfinite(robot.width) && robot.width > 0.0,
        "rectangle footprint length and width must be > 0");
    require(finite(robot.center_offset), "rectangle footprint center_offset must be finite");
  }

  const std::vector<std::size_t> every = all_indices(obstacles.size());
  require_valid(obstacles, every);
  require_in_range(bounds, robot);
  require_in_range(obstacles, every);
  if (occupancy) require_consistent(*occupancy);
  grid = occupancy ? std::make_shared<const detail::GridLayer>(*occupancy)
                   : std::make_shared<const detail::GridLayer>();
  std::shared_ptr<PieceLayer> layer = make_layer(obstacles, every);
  live_pieces = layer->pieces.size();
  if (robot.is_disk() && live_pieces > 0) {
    auto marked = std::make_shared<detail::DiskCells>(empty_cells());
    for (const ObstaclePiece& piece : layer->pieces)
      marked->mark(piece, piece.box, marked->window(piece.box));
    layer->cells = cells = std::move(marked);
  }
  base = std::move(layer);
}

QueryRegion CollisionWorld::Impl::pose_region(const Pose2& pose) const {
  QueryRegion region;
  if (robot.is_disk()) {
    region.is_capsule = true;
    region.a = region.b = pose.position();
    region.radius = robot.radius;
  } else {
    region.is_capsule = false;
    const auto corners = std::get<OrientedBox>(robot.at(pose)).corners();
    region.polygon.assign(corners.begin(), corners.end());
  }
  return region;
}

double CollisionWorld::Impl::wall_clearance(const QueryRegion& region) const {
  // A convex region's extreme extent along each axis is reached at a vertex (or a segment
  // endpoint, for a capsule), so the distance to each wall is exact.
  if (region.is_capsule) return capsule_wall_clearance(region.a, region.b, region.radius);
  const Box2 box = region.bounding_box();
  return std::min({box.lo.x() - bounds.min.x(), box.lo.y() - bounds.min.y(), bounds.max.x() - box.hi.x(),
                   bounds.max.y() - box.hi.y()});
}

double CollisionWorld::Impl::piece_signed_distance(const ObstaclePiece& piece,
                                                   const QueryRegion& region) const {
  if (region.is_capsule) return geometry::signed_distance(piece, Circle{region.a, region.radius});
  return geometry::signed_distance(region.polygon, piece);
}

bool CollisionWorld::Impl::capsule_clear(const ObstaclePiece& piece, const geometry::SegmentProbe& probe,
                                         double radius) {
  if (piece.circle) {
    const Circle& c = *piece.circle;
    return point_segment_distance(c.center, probe.a, probe.b) - radius - c.radius > 0.0;
  }
  // Most candidates a disk robot's query reaches are clear, and most of those are so by a separating line.
  if (geometry::segment_separated(probe, piece.polygon, piece.lines)) return true;
  return geometry::segment_farther_than(probe.a, probe.b, piece.polygon, radius);
}

bool CollisionWorld::Impl::polygon_keeps_clear(const ObstaclePiece& piece, const QueryRegion& region,
                                               double required) const {
  if (piece.circle)
    return keeps_distance(
        convex_polygon_signed_distance(region.polygon, piece.circle->center) - piece.circle->radius,
        required);
  // Touching is a collision: without a margin a strictly separating axis decides, no distances.
  if (required <= 0.0) return geometry::convex_polygons_separated(region.polygon, piece.polygon);
  return keeps_distance(convex_polygons_signed_distance(region.polygon, piece.polygon), required);
}

bool CollisionWorld::Impl::polygon_valid(const QueryRegion& region, double margin) const {
  if (wall_clearance(region) < margin) return false;
  if (live_pieces == 0) return grid_clear(region, margin);
  Box2 reach = region.bounding_box();
  reach.inflate(margin);
  return !blocked(reach, [&](const ObstaclePiece& piece) {
    return polygon_keeps_clear(piece, region, margin);
  }) && grid_clear(region, margin);
}

bool CollisionWorld::Impl::capsule_valid(const Vec2& a, const Vec2& b, double margin) const {
  // A capsule absorbs the margin exactly into its radius (a capsule thickened by m is a capsule of
  // radius r + m), so disk queries stay boolean collision tests.
  const double grown = robot.radius + margin;
  // The cells are those of the robot's radius, so their "blocked" holds (a margin only collides
  // more). It comes first: a blocked query is invalid whatever the walls say.
  auto verdict = detail::DiskCells::Verdict::kUnknown;
  if (cells) {
    verdict = cells->decide(a, b, true, grown);
    if (verdict == detail::DiskCells::Verdict::kBlocked) return false;
  }
  if (capsule_wall_clearance(a, b, robot.radius) < margin) return false;
  // Clear of every piece by the cells' distance bounds: the exact test would say so too. Else the
  // candidates are the pieces whose boxes meet the capsule's box.
  if (verdict == detail::DiskCells::Verdict::kUnknown && live_pieces > 0) {
    const geometry::SegmentProbe probe = geometry::segment_probe(a, b, grown);
    if (blocked(QueryRegion::capsule_box(a, b, grown),
                [&](const ObstaclePiece& piece) { return capsule_clear(piece, probe, grown); }))
      return false;
  }
  return grid->empty() || grid_clear(a, b, grown);  // most worlds have no grid layer: no call
}

double CollisionWorld::Impl::grid_distance(const QueryRegion& region, double bound) const {
  // Checked first: without a layer no query pays for building the hull.
  if (grid->empty()) return bound;
  return grid->distance(region.hull(), region.is_capsule ? region.radius : 0.0, bound);
}

bool CollisionWorld::Impl::grid_clear(const QueryRegion& region, double margin) const {
  return grid->empty() || grid->clear(region.polygon, 0.0, margin);
}

bool CollisionWorld::Impl::grid_clear(const Vec2& a, const Vec2& b, double radius) const {
  return grid->clear(QueryRegion::capsule_hull(a, b), radius, 0.0);
}

double CollisionWorld::Impl::region_clearance(const QueryRegion& region) const {
  const double walls = wall_clearance(region);
  if (live_pieces == 0) return grid_distance(region, walls);
  // A piece's distance is at least that of its box from the region's box, so boxes farther than
  // the best so far are skipped (and, once inside a piece, all but the overlapping ones).
  const Box2 box = region.bounding_box();
  double best = walls;
  visit_pieces_near([&box](const Box2& b) { return b.distance(box); },
                    [&best] { return std::max(best, 0.0); },
                    [&](const ObstaclePiece& piece, const PieceLayer&) {
                      best = std::min(best, piece_signed_distance(piece, region));
                    });
  return grid_distance(region, best);
}

bool CollisionWorld::Impl::rectangle_motion_valid(const Pose2& a, const Pose2& b, double turn,
                                                  double margin) const {
  // A conservative cover of the swept area (geometry/swept_cover.hpp), exact without turning.
  // Coarse first: one cover for the whole motion. Only when it is not clear is the motion
  // halved (the cover's slack drops fourfold), down to a slack of kTurnCoverTolerance.
  const double rho = robot.bounding_radius();
  const double slack = geometry::turning_chord_slack(rho, turn);
  QueryRegion region;
  region.is_capsule = false;
  region.polygon = geometry::rectangle_motion_cover(std::get<OrientedBox>(robot.at(a)),
                                                    std::get<OrientedBox>(robot.at(b)), turn, rho);
  if (polygon_valid(region, margin)) return true;
  if (slack <= kTurnCoverTolerance) return false;
  const Vec2 mid = 0.5 * (a.position() + b.position());
  const Pose2 middle{mid.x(), mid.y(), a.heading + 0.5 * turn};
  return rectangle_motion_valid(a, middle, 0.5 * turn, margin) &&
         rectangle_motion_valid(middle, b, 0.5 * turn, margin);
}

// ---- CollisionWorld ------------------------------------------------------------------------

CollisionWorld::CollisionWorld(const Scene& scene)
    : CollisionWorld(scene.bounds, scene.robot, scene.obstacles, scene.occupancy) {}

CollisionWorld::CollisionWorld(const Bounds2& bounds, const Footprint& robot,
                               const std::vector<StaticObstacle>& obstacles,
                               std::shared_ptr<const OccupancyGrid> occupancy)
    : impl_(std::make_unique<Impl>(bounds, robot, obstacles, std::move(occupancy))) {}

CollisionWorld::CollisionWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

CollisionWorld CollisionWorld::with_obstacles(const std::vector<StaticObstacle>& obstacles) const {
  const Impl& from = *impl_;
  const PieceLayer& base = *from.base;
  const detail::ObstacleChanges changes = detail::obstacle_changes(base.obstacles, obstacles);
  // Past a quarter of the base (and a few dozen obstacles) a build from scratch costs about as much,
  // and its queries search one tree.
  constexpr std::size_t kFewChanges = 64;
  if (changes.removed.size() + changes.added.size() > std::max(kFewChanges, base.obstacles.size() / 4))
    return CollisionWorld(from.bounds, from.robot, obstacles, from.occupancy);
  require_valid(obstacles, changes.added);
  require_in_range(obstacles, changes.added);

  auto impl = std::make_unique<Impl>();
  Impl& to = *impl;
  to.bounds = from.bounds;
  to.robot = from.robot;
  to.obstacles = obstacles;
  to.base = from.base;
  to.occupancy = from.occupancy;
  to.grid = from.grid;
  to.live_pieces = base.pieces.size();
  if (!changes.removed.empty()) {
    to.removed.assign(base.obstacles.size(), 0);
    for (const std::size_t k : changes.removed) {
      to.removed[k] = 1;
      to.live_pieces -= base.first_piece[k + 1] - base.first_piece[k];
    }
  }
  bool renumbered = obstacles.size() != base.obstacles.size();
  to.base_index.assign(base.obstacles.size(), detail::ObstacleChanges::npos);
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    if (changes.source[i] != detail::ObstacleChanges::npos) {
      to.base_index[changes.source[i]] = i;
      renumbered = renumbered || changes.source[i] != i;
    }
  if (!renumbered) to.base_index.clear();
  if (!changes.added.empty()) {
    to.added = make_layer(obstacles, changes.added);
    to.added_index = changes.added;
    to.live_pieces += to.added->pieces.size();
  }
  if (to.robot.is_disk() && to.live_pieces > 0) {
    if (changes.removed.empty() && changes.added.empty()) {
      to.cells = base.cells;
    } else {
      // The base's cells, less those of the removed pieces (re-marked from the pieces left around
      // them), plus those of the added ones: the cells a build from scratch marks.
      auto marked = std::make_shared<detail::DiskCells>(base.cells ? *base.cells : to.empty_cells());
      std::vector<detail::DiskCells::Window> cleared;
      for (const std::size_t k : changes.removed)
        for (std::size_t p = base.first_piece[k]; p < base.first_piece[k + 1]; ++p) {
          cleared.push_back(marked->window(base.pieces[p].box));
          marked->clear(cleared.back());
        }
      const double cell = marked->cell(), reach = marked->reach() + 2.0 * cell;
      for (const detail::DiskCells::Window& w : cleared) {
        Box2 box;
        box.add(to.bounds.min + cell * Vec2(w.x0, w.y0));
        box.add(to.bounds.min + cell * Vec2(w.x1, w.y1));
        box.inflate(reach);
        to.any_piece(box, [&](const ObstaclePiece& piece, const PieceLayer&, std::size_t) {
          marked->mark(piece, piece.box, w);
          return false;
        });
      }
      if (to.added)
        for (const ObstaclePiece& piece : to.added->pieces)
          marked->mark(piece, piece.box, marked->window(piece.box));
      to.cells = std::move(marked);
    }
  }
  return CollisionWorld(std::move(impl));
}

bool CollisionWorld::shares_parts(const CollisionWorld& other) const {
  return impl_->base == other.impl_->base;
}

std::vector<std::size_t> CollisionWorld::obstacles_meeting(const Bounds2& region) const {
  Box2 reach;
  reach.add(region.min);
  reach.add(region.max);
  std::vector<std::size_t> found;
  impl_->any_piece(reach, [&](const ObstaclePiece& piece, const PieceLayer& layer, std::size_t) {
    const std::vector<std::size_t>& index =
        &layer == impl_->base.get() ? impl_->base_index : impl_->added_index;
    found.push_back(index.empty() ? piece.obstacle : index[piece.obstacle]);
    return false;
  });
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  return found;
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

const Bounds2& CollisionWorld::bounds() const { return impl_->bounds; }
const Footprint& CollisionWorld::robot() const { return impl_->robot; }
const std::vector<StaticObstacle>& CollisionWorld::obstacles() const { return impl_->obstacles; }
const std::shared_ptr<const OccupancyGrid>& CollisionWorld::occupancy() const { return impl_->occupancy; }

bool CollisionWorld::is_valid(const Pose2& pose, double margin) const {
  margin = std::max(margin, 0.0);
  const Impl& impl = *impl_;
  if (impl.robot.is_disk()) return impl.capsule_valid(pose.position(), pose.position(), margin);
  return impl.polygon_valid(impl.pose_region(pose), margin);
}

bool CollisionWorld::is_motion_valid(const Pose2& a, const Pose2& b, double margin) const {
  margin = std::max(margin, 0.0);
  if (!impl_->robot.is_disk()) {
    const double turn = wrap_angle(b.heading - a.heading);
    if (a.position() == b.position() && turn == 0.0) return is_valid(a, margin);
    return impl_->rectangle_motion_valid(a, Pose2{b.x, b.y, a.heading + turn}, turn, margin);
  }
  return impl_->capsule_valid(a.position(), b.position(), margin);
}

double CollisionWorld::clearance(const Pose2& pose) const {
  return impl_->region_clearance(impl_->pose_region(pose));
}

double CollisionWorld::point_clearance(const Vec2& point) const {
  const Bounds2& b = impl_->bounds;
  double best =
      std::min({point.x() - b.min.x(), point.y() - b.min.y(), b.max.x() - point.x(), b.max.y() - point.y()});
  // Nearer boxes first: a point outside a box is outside everything in it, at least that far away,
  // so a box farther than the best so far (or than 0 once inside an obstacle, where only obstacles
  // containing the point can be deeper) is skipped.
  std::pair<const PieceLayer*, std::size_t> last_measured{nullptr, 0};
  impl_->visit_pieces_near(
      [&point](const Box2& box) { return box.distance(point); }, [&best] { return std::max(best, 0.0); },
      [&](const ObstaclePiece& piece, const PieceLayer& layer) {
        // Outside every piece of an obstacle its distance is the least piece distance (the pieces'
        // union is the obstacle); a piece holding the point calls for the whole shape's depth.
        const double d = piece.circle ? (point - piece.circle->center).norm() - piece.circle->radius
                                      : convex_polygon_signed_distance(piece.polygon, point);
        if (d > 0.0) {
          best = std::min(best, d);
        } else if (last_measured != std::make_pair(&layer, piece.obstacle)) {
          last_measured = {&layer, piece.obstacle};
          best =
              std::min(best, geometry::shape_signed_distance(layer.obstacles[piece.obstacle].shape, point));
        }
      });
  return impl_->grid->empty() ? best : impl_->grid->distance({point}, 0.0, best);
}

}  // namespace amrrt
