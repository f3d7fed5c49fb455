#include "amrrt/scene/collision_world.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <atomic>
#include <boost/container/small_vector.hpp>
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
#include "convex_decomposition.hpp"
#include "grid_layer.hpp"
#include "planar_distance.hpp"

// What FCL is asked, and what is computed in the plane:
//
// Every obstacle piece is a vertical prism over its 2-D shape, z in [-H, H] (a circle a
// cylinder, a box a box, a convex polygon a convex prism), held in FCL's broadphase tree,
// which yields the pieces whose bounding boxes meet a query's. FCL also decides whether the
// rectangle robot at a pose (a box prism of the same height) overlaps a polygon piece: box-box
// by FCL's separating-axis routine, box-convex by MPR through libccd; probes found both exact
// to 1e-10 m. Prisms over the same z range overlap exactly when their 2-D shapes do, for any
// H > 0; H only affects speed (GJK/MPR ran ~10x slower with H 100 times the shape size), so it
// is the robot's bounding radius.
//
// Everything else is closed-form in the plane, where FCL 0.7 was measurably worse:
//  * A disk robot, posed or swept along a segment (a capsule): distances from a point or a
//    segment to circles and convex polygons. FCL's capsule (in the plane, axis at z = 0)
//    against a box prism missed penetrations up to 1e-7 m (MPR).
//  * Motion covers of a rectangle: separating axes. Building an FCL convex per cover made
//    rectangle motion checks 2-3x slower.
//  * Distances and penetration depths (margins, clearance): vertex-edge distances and the
//    separating-axis depth. FCL's libccd GJK distance returned distances up to 1 m too large
//    for a box against a low convex prism (probe: 2000 random box/hexagon pairs, H = 0.76 m,
//    ~4% wrong; right only once H exceeded their separation), and its EPA signed distance threw
//    "degenerate (zero-area) triangle" on two overlapping box prisms.
//  * Circle obstacles, always.

namespace amrrt {
namespace {

using detail::convex_polygon_signed_distance;
using detail::convex_polygons_signed_distance;
using detail::segment_convex_polygon_distance;

/// Axis-aligned 2-D box.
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
};

/// Obstacles must keep strictly positive distance when no margin is asked; with a margin
/// they must keep at least that distance.
bool keeps_distance(double distance, double margin) {
  return margin > 0.0 ? distance >= margin : distance > 0.0;
}

/// A counter-clockwise convex polygon whose edges are those of `ccw` pushed out by `offset`:
/// it contains `ccw` thickened by a disk of radius `offset` (its edges are tangent to that
/// rounded shape). With interior angles >= 90 degrees a vertex moves at most sqrt(2) offset.
std::vector<Vec2> offset_convex_polygon(const std::vector<Vec2>& ccw, double offset) {
  const size_t n = ccw.size();
  std::vector<Vec2> out(n);
  auto normal = [&](size_t i) {  // outward unit normal of edge i -> i + 1
    const Vec2 e = ccw[(i + 1) % n] - ccw[i];
    return Vec2(e.y(), -e.x()).normalized();
  };
  for (size_t i = 0; i < n; ++i) {
    const Vec2 n0 = normal((i + n - 1) % n), n1 = normal(i);
    // The point where both shifted edge lines meet: v + offset (n0 + n1) / (1 + n0 . n1).
    out[i] = ccw[i] + offset * (n0 + n1) / (1.0 + n0.dot(n1));
  }
  return out;
}

/// Exact signed distance from a point to one obstacle shape (negative inside).
double shape_signed_distance(const Shape& shape, const Vec2& p) {
  if (const auto* circle = std::get_if<Circle>(&shape)) return (p - circle->center).norm() - circle->radius;
  if (const auto* box = std::get_if<OrientedBox>(&shape)) {
    // Box frame: the classic rectangle SDF.
    const Vec2 d = p - box->center;
    const Vec2 u = heading_vector(box->heading);
    const Vec2 local(std::abs(d.dot(u)), std::abs(cross(u, d)));
    const Vec2 q = local - Vec2(0.5 * box->length, 0.5 * box->width);
    return q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0);
  }
  const auto& v = std::get<Polygon>(shape).vertices;
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = v.size(); i < n; ++i)
    nearest = std::min(nearest, point_segment_distance(p, v[i], v[(i + 1) % n]));
  return polygon_contains(v, p) ? -nearest : nearest;
}

/// A counter-clockwise convex polygon extruded to z in [-half_height, half_height], in world coordinates.
std::shared_ptr<fcl::Convexd> convex_prism(const std::vector<Vec2>& ccw, double half_height) {
  const int n = static_cast<int>(ccw.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  vertices->reserve(2 * ccw.size());
  for (const Vec2& p : ccw) vertices->emplace_back(p.x(), p.y(), -half_height);
  for (const Vec2& p : ccw) vertices->emplace_back(p.x(), p.y(), half_height);
  // Face encoding: vertex count, then indices counter-clockwise seen from outside.
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);  // bottom, seen from below
  faces->push_back(n);
  for (int i = 0; i < n; ++i) faces->push_back(n + i);  // top
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces, /*throw_if_invalid=*/true);
}

fcl::Transform3d planar_transform(const Vec2& position, double heading) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tf.translation() = Eigen::Vector3d(position.x(), position.y(), 0.0);
  return tf;
}

/// A shared_ptr that does not own: FCL's CollisionObject wants one, and the per-call query
/// geometry lives on the stack (no allocation on the hot path).
std::shared_ptr<fcl::CollisionGeometryd> borrowed(fcl::CollisionGeometryd& geometry) {
  return std::shared_ptr<fcl::CollisionGeometryd>(std::shared_ptr<fcl::CollisionGeometryd>(), &geometry);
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
void require_in_range(const Bounds2& bounds, const Footprint& robot,
                      const std::vector<StaticObstacle>& obstacles) {
  std::optional<limits::RangeViolation> violation = limits::range_violation(bounds, "bounds");
  if (!violation) violation = limits::range_violation(robot, "robot.footprint");
  for (size_t i = 0; i < obstacles.size() && !violation; ++i)
    violation = limits::range_violation(obstacles[i].shape, "obstacles[" + std::to_string(i) + "]");
  if (violation) require(false, violation->field + " " + violation->message);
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

/// One convex part of an obstacle: a circle or a convex polygon. Every piece sits in the
/// broadphase tree, its user data pointing back here.
struct ObstaclePiece {
  std::optional<Circle> circle;
  std::vector<Vec2> polygon;  // counter-clockwise, when not a circle
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d transform = fcl::Transform3d::Identity();
  std::unique_ptr<fcl::CollisionObjectd> object;
  std::size_t obstacle = 0;  // index of the static obstacle it is part of
};

/// The swept (or placed) robot region a query asks about, in the plane.
///
/// Either a capsule (segment [a, b] thickened by `radius`; a = b for a disk pose) or a convex
/// polygon (a rectangle pose, or the cover of a rectangle motion).
struct QueryRegion {
  bool is_capsule = true;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  double radius = 0.0;
  std::vector<Vec2> polygon;        // counter-clockwise
  std::optional<Pose2> robot_pose;  // set when the polygon is the robot rectangle at this pose

  // What the grid layer is asked: the hull's points and the thickening radius.
  std::vector<Vec2> hull() const {
    if (!is_capsule) return polygon;
    if (a == b) return {a};
    return {a, b};
  }

  Box2 bounding_box() const {
    Box2 box;
    if (is_capsule) {
      box.add(a);
      box.add(b);
      box.inflate(radius);
    } else {
      for (const Vec2& p : polygon) box.add(p);
    }
    return box;
  }
};

/// Cells of a square grid over the bounds that lie wholly inside the configuration-space
/// obstacle of a disk robot: every centre in such a cell puts the robot in contact with one
/// piece. A motion of the disk with a sample point in such a cell is in collision, for any
/// margin >= 0 (a margin only grows the obstacles), so blocked motions are usually decided by
/// a few bit tests. Planners mostly ask about blocked motions (nine in ten on the maze `hard`),
/// and the exact test of a capsule against its candidate pieces cost ~150 ns (perf), many times
/// a few bit tests. A "no" from here is final; anything else goes on to the exact test.
class SolidCells {
 public:
  SolidCells() = default;
  /// Cells of `cell` metres; a cell is marked when its four corners lie in the same piece grown
  /// by `radius`, that grown piece being convex. Segments are sampled at most `radius` metres
  /// apart: a grown piece is at least 2 radius thick and every point deeper than sqrt(2) cell in
  /// it lies in a marked cell, so with cells of radius / 4 its marked core is at least 1.3
  /// radius thick and a segment crossing it squarely has a sample there.
  SolidCells(const Bounds2& bounds, double cell, double radius, const std::vector<ObstaclePiece>& pieces);

  /// True when a sample of the segment [a, b] lies in a marked cell.
  bool blocks(const Vec2& a, const Vec2& b) const {
    if (words_.empty()) return false;
    // In cell units; samples of a segment whose ends are on the grid are all on it (the grid is
    // convex), so only the ends are tested against its extent.
    const double ax = (a.x() - origin_.x()) * inverse_cell_, ay = (a.y() - origin_.y()) * inverse_cell_;
    const double bx = (b.x() - origin_.x()) * inverse_cell_, by = (b.y() - origin_.y()) * inverse_cell_;
    if (!(ax >= 0.0 && ay >= 0.0 && ax < nx_ && ay < ny_ && bx >= 0.0 && by >= 0.0 && bx < nx_ && by < ny_))
      return false;
    // Beyond a million samples the exact test is cheaper; also keeps the count within an int.
    const double spacings = (b - a).norm() * inverse_spacing_;
    if (!(spacings < 1e6)) return false;
    const int samples = 1 + static_cast<int>(spacings);
    const double sx = (bx - ax) / samples, sy = (by - ay) / samples;
    double x = ax + 0.5 * sx, y = ay + 0.5 * sy;
    for (int i = 0; i < samples; ++i, x += sx, y += sy) {
      const std::size_t cell = static_cast<std::size_t>(y) * nx_ + static_cast<std::size_t>(x);
      if ((words_[cell >> 6] >> (cell & 63)) & 1u) return true;
    }
    return false;
  }

 private:
  Vec2 origin_ = Vec2::Zero();
  double inverse_cell_ = 0.0;
  double inverse_spacing_ = 0.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint64_t> words_;
};

struct CollisionWorld::Impl {
  Bounds2 bounds;
  Footprint robot;
  std::vector<StaticObstacle> obstacles;
  std::vector<ObstaclePiece> pieces;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::shared_ptr<const OccupancyGrid> occupancy;  // null without a grid layer
  detail::GridLayer grid;
  SolidCells solid;          // disk robots only (a rectangle's obstacle depends on its heading)
  double half_height = 1.0;  // prism half-height, metres (see the note at the top of this file)
  // Unique per world in the process (from 1), for the per-thread cache of region_valid.
  const std::uint64_t serial = next_serial();
  static std::uint64_t next_serial() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }

  // Largest slack, metres, the cover of a turning rectangle may add (see rectangle_motion_valid).
  static constexpr double kTurnCoverTolerance = 1e-3;

  Impl(const Bounds2& b, const Footprint& r, const std::vector<StaticObstacle>& obs,
       std::shared_ptr<const OccupancyGrid> grid_layer);

  // ---- queries -------------------------------------------------------------------------
  double wall_clearance(const QueryRegion& region) const;
  bool region_valid(const QueryRegion& region, double margin) const;
  double region_clearance(const QueryRegion& region) const;
  // True when the region keeps `margin` from every cell of the grid layer (see region_valid).
  bool grid_clear(const QueryRegion& region, double margin) const;
  // min(bound, signed distance from the region to the grid layer's cells).
  double grid_distance(const QueryRegion& region, double bound) const;
  QueryRegion pose_region(const Pose2& pose) const;
  // Motion from a to b turning by `turn` (b.heading = a.heading + turn, not wrapped).
  bool rectangle_motion_valid(const Pose2& a, const Pose2& b, double turn, double margin) const;

  // FCL box of the robot rectangle at a pose (built lazily: most queries never reach the narrow phase).
  struct RegionGeometry {
    std::shared_ptr<fcl::CollisionGeometryd> shape;
    fcl::Transform3d transform = fcl::Transform3d::Identity();
  };
  RegionGeometry robot_box_geometry(const Pose2& pose) const;
  // Signed distance of a pose region (a disk, a = b, or a polygon) to one piece; exact, closed-form.
  double piece_signed_distance(const ObstaclePiece& piece, const QueryRegion& region) const;
  // True when the region keeps `required` metres (touching is a collision when 0) from the piece.
  bool piece_keeps_clear(const ObstaclePiece& piece, const QueryRegion& region, double required,
                         std::optional<RegionGeometry>& geometry) const;
};

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// What a horizontal line y = const sees of a counter-clockwise convex polygon: the chord
/// [chord_lo, chord_hi] it cuts (empty: lo > hi), and the x range [reach_lo, reach_hi] that holds
/// every point of the line within `grow` of the polygon (the polygon's part within `grow` of the
/// line, widened by `grow`; empty when none is).
struct PolygonRow {
  double reach_lo, reach_hi, chord_lo, chord_hi;
};

PolygonRow polygon_row(const std::vector<Vec2>& ccw, double y, double grow) {
  PolygonRow row{kInfinity, -kInfinity, kInfinity, -kInfinity};
  for (size_t k = 0, n = ccw.size(); k < n; ++k) {
    const Vec2 &a = ccw[k], &b = ccw[(k + 1) % n];
    // The edge clipped to the slab |y' - y| <= grow, by its parameter range.
    const double dy = b.y() - a.y();
    double t0 = 0.0, t1 = 1.0;
    if (dy != 0.0) {
      const double ta = (y - grow - a.y()) / dy, tb = (y + grow - a.y()) / dy;
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    } else if (std::abs(a.y() - y) > grow) {
      continue;
    }
    if (t0 <= t1) {
      const double xa = a.x() + t0 * (b.x() - a.x()), xb = a.x() + t1 * (b.x() - a.x());
      row.reach_lo = std::min({row.reach_lo, xa - grow, xb - grow});
      row.reach_hi = std::max({row.reach_hi, xa + grow, xb + grow});
    }
    // The chord: where the edge crosses the line (a horizontal edge on the line is the chord).
    if ((a.y() <= y && b.y() >= y) || (a.y() >= y && b.y() <= y)) {
      if (dy == 0.0) {
        row.chord_lo = std::min({row.chord_lo, a.x(), b.x()});
        row.chord_hi = std::max({row.chord_hi, a.x(), b.x()});
      } else {
        const double x = a.x() + (y - a.y()) / dy * (b.x() - a.x());
        row.chord_lo = std::min(row.chord_lo, x);
        row.chord_hi = std::max(row.chord_hi, x);
      }
    }
  }
  return row;
}

}  // namespace

SolidCells::SolidCells(const Bounds2& bounds, double cell, double radius,
                       const std::vector<ObstaclePiece>& pieces)
    : origin_(bounds.min),
      inverse_cell_(1.0 / cell),
      inverse_spacing_(1.0 / radius),
      nx_(static_cast<int>(std::ceil(bounds.width() / cell))),
      ny_(static_cast<int>(std::ceil(bounds.height() / cell))),
      words_((static_cast<std::size_t>(nx_) * ny_ + 63) / 64, 0) {
  // Strictly inside the grown piece (a corner exactly on its boundary also touches), with
  // room for the round-off of the corner coordinates.
  const double inside = radius - 1e-9 * (1.0 + radius);
  std::vector<char> corner_in;
  for (const ObstaclePiece& piece : pieces) {
    Box2 box;
    if (piece.circle) {
      box.add(piece.circle->center);
      box.inflate(piece.circle->radius);
    } else {
      for (const Vec2& v : piece.polygon) box.add(v);
    }
    box.inflate(radius);
    // Clamped to the grid before the conversion: a piece far outside the bounds must not overflow an int.
    const auto grid_index = [](double cells, int count) {
      return static_cast<int>(std::clamp(cells, 0.0, static_cast<double>(count)));
    };
    const int x0 = grid_index(std::floor((box.lo.x() - origin_.x()) * inverse_cell_), nx_);
    const int y0 = grid_index(std::floor((box.lo.y() - origin_.y()) * inverse_cell_), ny_);
    const int x1 = grid_index(std::ceil((box.hi.x() - origin_.x()) * inverse_cell_), nx_);
    const int y1 = grid_index(std::ceil((box.hi.y() - origin_.y()) * inverse_cell_), ny_);
    if (x1 <= x0 || y1 <= y0) continue;
    // Corner (i, j) of the box's cells is the grid vertex (x0 + i, y0 + j).
    const int w = x1 - x0 + 1, h = y1 - y0 + 1;
    corner_in.assign(static_cast<std::size_t>(w) * h, 0);
    for (int j = 0; j < h; ++j) {
      const double y = origin_.y() + (y0 + j) * cell;
      // A polygon's corners are decided by the row: outside its slab reach (the polygon within
      // `radius` of this row, grown by `radius`) out, on its own chord in, the exact distance in
      // between. Long thin pieces and pieces with many vertices then cost their area, not their
      // bounding box times their vertex count.
      PolygonRow row{-kInfinity, kInfinity, kInfinity, -kInfinity};
      if (!piece.circle) {
        row = polygon_row(piece.polygon, y, radius);
        if (!(row.reach_lo <= row.reach_hi)) continue;
      }
      for (int i = 0; i < w; ++i) {
        const Vec2 p = origin_ + Vec2(x0 + i, y0 + j) * cell;
        bool in = false;
        if (piece.circle)
          in = (p - piece.circle->center).norm() - piece.circle->radius < inside;
        else if (p.x() >= row.chord_lo && p.x() <= row.chord_hi)
          in = true;
        else if (p.x() >= row.reach_lo && p.x() <= row.reach_hi)
          in = convex_polygon_signed_distance(piece.polygon, p) < inside;
        corner_in[static_cast<std::size_t>(j) * w + i] = in;
      }
    }
    for (int j = 0; j + 1 < h; ++j)
      for (int i = 0; i + 1 < w; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * w + i;
        if (corner_in[c] && corner_in[c + 1] && corner_in[c + w] && corner_in[c + w + 1]) {
          const std::size_t k = static_cast<std::size_t>(y0 + j) * nx_ + (x0 + i);
          words_[k >> 6] |= std::uint64_t{1} << (k & 63);
        }
      }
  }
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

  for (size_t i = 0; i < obstacles.size(); ++i) {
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
  require_in_range(bounds, robot, obstacles);
  if (occupancy) {
    require_consistent(*occupancy);
    grid = detail::GridLayer(*occupancy);
  }
  half_height = robot.bounding_radius();

  for (size_t i = 0; i < obstacles.size(); ++i) {
    const Shape& shape = obstacles[i].shape;
    if (const auto* circle = std::get_if<Circle>(&shape)) {
      ObstaclePiece piece;
      piece.obstacle = i;
      piece.circle = *circle;
      // The cylinder only gives the broadphase its bounding box; the narrow phase is closed-form.
      piece.geometry = std::make_shared<fcl::Cylinderd>(circle->radius, 2.0 * half_height);
      piece.transform = planar_transform(circle->center, 0.0);
      pieces.push_back(std::move(piece));
    } else if (const auto* obox = std::get_if<OrientedBox>(&shape)) {
      ObstaclePiece piece;
      piece.obstacle = i;
      const auto corners = obox->corners();
      piece.polygon.assign(corners.begin(), corners.end());
      piece.geometry = std::make_shared<fcl::Boxd>(obox->length, obox->width, 2.0 * half_height);
      piece.transform = planar_transform(obox->center, obox->heading);
      pieces.push_back(std::move(piece));
    } else {
      const std::vector<Vec2> ccw = detail::ccw_without_collinear(std::get<Polygon>(shape).vertices);
      std::vector<std::vector<Vec2>> parts;
      if (is_convex_polygon(ccw))
        parts.push_back(ccw);
      else
        parts = detail::convex_decomposition(ccw, obstacle_label(i, obstacles[i]));
      for (const auto& part : parts) {
        ObstaclePiece piece;
        piece.obstacle = i;
        piece.polygon = part;
        piece.geometry = convex_prism(part, half_height);
        pieces.push_back(std::move(piece));
      }
    }
  }
  std::vector<fcl::CollisionObjectd*> objects;
  for (ObstaclePiece& piece : pieces) {
    piece.object = std::make_unique<fcl::CollisionObjectd>(piece.geometry, piece.transform);
    piece.object->setUserData(&piece);  // pieces never reallocate after this point
    objects.push_back(piece.object.get());
  }
  manager.registerObjects(objects);
  manager.setup();
  // A quarter of the robot radius: the narrowest obstacle in the scenes (0.2 m walls, r = 0.2 m)
  // keeps a marked core 0.46 m thick; at most 2^20 cells (128 KiB), and at most 2^20 along either
  // axis for elongated bounds (so the counts fit an int).
  if (robot.is_disk() && !pieces.empty()) {
    const double max_cells = static_cast<double>(1 << 20);
    const double cell = std::max({robot.radius / 4.0, std::sqrt(bounds.width() * bounds.height() / max_cells),
                                  bounds.width() / max_cells, bounds.height() / max_cells});
    solid = SolidCells(bounds, cell, robot.radius, pieces);
  }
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
    region.robot_pose = pose;
  }
  return region;
}

double CollisionWorld::Impl::wall_clearance(const QueryRegion& region) const {
  // A convex region's extreme extent along each axis is reached at a vertex (or a segment
  // endpoint, for a capsule), so the distance to each wall is exact.
  const Box2 box = region.bounding_box();
  return std::min({box.lo.x() - bounds.min.x(), box.lo.y() - bounds.min.y(), bounds.max.x() - box.hi.x(),
                   bounds.max.y() - box.hi.y()});
}

CollisionWorld::Impl::RegionGeometry CollisionWorld::Impl::robot_box_geometry(const Pose2& pose) const {
  const auto box = std::get<OrientedBox>(robot.at(pose));
  RegionGeometry g;
  g.transform = planar_transform(box.center, box.heading);
  g.shape = std::make_shared<fcl::Boxd>(box.length, box.width, 2.0 * half_height);
  return g;
}

double CollisionWorld::Impl::piece_signed_distance(const ObstaclePiece& piece,
                                                   const QueryRegion& region) const {
  if (piece.circle) {
    const Circle& c = *piece.circle;
    if (region.is_capsule) return (c.center - region.a).norm() - region.radius - c.radius;
    return convex_polygon_signed_distance(region.polygon, c.center) - c.radius;
  }
  if (region.is_capsule) return convex_polygon_signed_distance(piece.polygon, region.a) - region.radius;
  return convex_polygons_signed_distance(region.polygon, piece.polygon);
}

bool CollisionWorld::Impl::piece_keeps_clear(const ObstaclePiece& piece, const QueryRegion& region,
                                             double required, std::optional<RegionGeometry>& geometry) const {
  if (piece.circle) {
    const Circle& c = *piece.circle;
    const double d = region.is_capsule
                         ? point_segment_distance(c.center, region.a, region.b) - region.radius - c.radius
                         : convex_polygon_signed_distance(region.polygon, c.center) - c.radius;
    return keeps_distance(d, required);
  }
  if (region.is_capsule)
    return keeps_distance(segment_convex_polygon_distance(region.a, region.b, piece.polygon) - region.radius,
                          required);
  // FCL decides the robot box at a pose; motion covers and margins go closed-form (building
  // an FCL convex per cover made rectangle motion checks 2-3x slower than separating axes).
  if (required > 0.0 || !region.robot_pose)
    return keeps_distance(convex_polygons_signed_distance(region.polygon, piece.polygon), required);
  if (!geometry) geometry = robot_box_geometry(*region.robot_pose);
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(geometry->shape.get(), geometry->transform, piece.geometry.get(), piece.transform,
                      request, result) == 0;
}

bool CollisionWorld::Impl::region_valid(const QueryRegion& region, double margin) const {
  if (wall_clearance(region) < margin) return false;
  if (pieces.empty()) return grid_clear(region, margin);
  // The cells are those of the robot's own radius; a larger region only collides more.
  if (region.is_capsule && region.radius >= robot.radius && solid.blocks(region.a, region.b)) return false;

  // A capsule absorbs the margin exactly into its radius (a capsule thickened by m is a
  // capsule of radius r + m), so disk queries stay boolean collision tests.
  QueryRegion query = region;
  double required = margin;
  if (query.is_capsule) {
    query.radius += margin;
    required = 0.0;
  }

  // Candidates come from FCL's broadphase tree, descended here with the planar box of the
  // region plus the required distance: FCL's collide() needs a query CollisionObject, and
  // building one per call, with FCL's generic traversal, made disk motion checks ~1.5x slower
  // (10k AM-RRT* iterations on `hard`: 0.47 s against 0.30 s).
  Box2 reach = query.bounding_box();
  if (!query.is_capsule) reach.inflate(margin);
  std::optional<RegionGeometry> geometry;
  // Most motions a planner asks about are blocked, and consecutive ones usually by the same
  // piece (neighbours of one new node behind one wall): try the last blocker first.
  const auto overlaps = [&reach](const fcl::AABBd& bv) {
    return bv.min_.x() <= reach.hi.x() && bv.max_.x() >= reach.lo.x() && bv.min_.y() <= reach.hi.y() &&
           bv.max_.y() >= reach.lo.y();
  };
  // Keyed by the world's serial number, not its address: a new world may reuse a freed one's.
  thread_local std::pair<std::uint64_t, std::size_t> last_blocker{0, 0};
  if (last_blocker.first == serial) {
    const ObstaclePiece& piece = pieces[last_blocker.second];
    if (overlaps(piece.object->getAABB()) && !piece_keeps_clear(piece, query, required, geometry))
      return false;
  }
  using Node = fcl::detail::NodeBase<fcl::AABBd>;
  boost::container::small_vector<const Node*, 64> stack;
  if (const Node* root = manager.getTree().getRoot()) stack.push_back(root);
  while (!stack.empty()) {
    const Node* node = stack.back();
    stack.pop_back();
    if (!overlaps(node->bv)) continue;
    if (!node->isLeaf()) {
      stack.push_back(node->children[0]);
      stack.push_back(node->children[1]);
      continue;
    }
    const auto* object = static_cast<const fcl::CollisionObjectd*>(node->data);
    const auto* piece = static_cast<const ObstaclePiece*>(object->getUserData());
    if (!piece_keeps_clear(*piece, query, required, geometry)) {
      last_blocker = {serial, static_cast<std::size_t>(piece - pieces.data())};
      return false;
    }
  }
  return grid_clear(region, margin);
}

double CollisionWorld::Impl::grid_distance(const QueryRegion& region, double bound) const {
  // Checked first: without a layer no query pays for building the hull.
  if (grid.empty()) return bound;
  return grid.distance(region.hull(), region.is_capsule ? region.radius : 0.0, bound);
}

bool CollisionWorld::Impl::grid_clear(const QueryRegion& region, double margin) const {
  if (grid.empty()) return true;
  // As for the pieces: a capsule absorbs the margin into its radius.
  if (region.is_capsule) return grid.clear(region.hull(), region.radius + margin, 0.0);
  return grid.clear(region.polygon, 0.0, margin);
}

double CollisionWorld::Impl::region_clearance(const QueryRegion& region) const {
  const double walls = wall_clearance(region);
  if (pieces.empty()) return grid_distance(region, walls);
  const Box2 box = region.bounding_box();
  const Vec2 size = (box.hi - box.lo).cwiseMax(Vec2::Constant(1e-12));
  fcl::Boxd proxy_box(size.x(), size.y(), 1e-6);
  fcl::CollisionObjectd proxy(borrowed(proxy_box), planar_transform(0.5 * (box.lo + box.hi), 0.0));

  struct Data {
    const Impl* world;
    const QueryRegion* region;
    double best;
  } data{this, &region, walls};
  manager.distance(&proxy, &data,
                   [](fcl::CollisionObjectd* tree_object, fcl::CollisionObjectd*, void* raw, double& prune) {
                     auto* d = static_cast<Data*>(raw);
                     const auto* piece = static_cast<const ObstaclePiece*>(tree_object->getUserData());
                     d->best = std::min(d->best, d->world->piece_signed_distance(*piece, *d->region));
                     // The tree skips boxes at distance >= prune. Keep it positive so that
                     // every overlapping box (distance 0) is still visited when best < 0.
                     prune = std::max(d->best, std::numeric_limits<double>::min());
                     return false;
                   });
  return grid_distance(region, data.best);
}

bool CollisionWorld::Impl::rectangle_motion_valid(const Pose2& a, const Pose2& b, double turn,
                                                  double margin) const {
  // Position moves linearly while the heading turns uniformly by `turn`. For a body point q
  // (|q| <= rho, rho the footprint's bounding radius about the reference point) its world
  // path w(t), t in [0, 1], differs from the chord c(t) = (1 - t) w(0) + t w(1) by
  // g(t) = w(t) - c(t), with g(0) = g(1) = 0 and |g''| = turn^2 |q| (the linear part cancels).
  // The interpolation bound |g(t)| <= t (1 - t) / 2 max|g''| gives |g| <= rho turn^2 / 8.
  // Every chord point lies in the convex hull of the two end placements, so that hull
  // thickened by rho turn^2 / 8 covers the swept area, and so does the hull with its edges
  // pushed out by that much. A conservative cover, exact without turning.
  //
  // Coarse first: one cover for the whole motion. Only when it is not clear is the motion
  // halved (the cover's slack drops fourfold), down to a slack of kTurnCoverTolerance.
  const double rho = robot.bounding_radius();
  const double slack = rho * turn * turn / 8.0;
  const auto c0 = std::get<OrientedBox>(robot.at(a)).corners();
  const auto c1 = std::get<OrientedBox>(robot.at(b)).corners();
  std::vector<Vec2> points(c0.begin(), c0.end());
  points.insert(points.end(), c1.begin(), c1.end());
  QueryRegion region;
  region.is_capsule = false;
  // Interior angles of a hull of rectangle corners are >= 90 degrees (each hull vertex is a
  // corner of a rectangle the hull contains), so pushing edges out moves vertices <= sqrt(2) slack.
  region.polygon = convex_hull(std::move(points));
  if (slack > 0.0) region.polygon = offset_convex_polygon(region.polygon, slack);
  if (region_valid(region, margin)) return true;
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

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

const Bounds2& CollisionWorld::bounds() const { return impl_->bounds; }
const Footprint& CollisionWorld::robot() const { return impl_->robot; }
const std::vector<StaticObstacle>& CollisionWorld::obstacles() const { return impl_->obstacles; }
const std::shared_ptr<const OccupancyGrid>& CollisionWorld::occupancy() const { return impl_->occupancy; }

bool CollisionWorld::is_valid(const Pose2& pose, double margin) const {
  return impl_->region_valid(impl_->pose_region(pose), std::max(margin, 0.0));
}

bool CollisionWorld::is_motion_valid(const Pose2& a, const Pose2& b, double margin) const {
  margin = std::max(margin, 0.0);
  if (!impl_->robot.is_disk()) {
    const double turn = wrap_angle(b.heading - a.heading);
    if (a.position() == b.position() && turn == 0.0) return is_valid(a, margin);
    return impl_->rectangle_motion_valid(a, Pose2{b.x, b.y, a.heading + turn}, turn, margin);
  }
  QueryRegion capsule;
  capsule.a = a.position();
  capsule.b = b.position();
  capsule.radius = impl_->robot.radius;
  return impl_->region_valid(capsule, margin);
}

double CollisionWorld::clearance(const Pose2& pose) const {
  return impl_->region_clearance(impl_->pose_region(pose));
}

double CollisionWorld::point_clearance(const Vec2& point) const {
  const Bounds2& b = impl_->bounds;
  double best =
      std::min({point.x() - b.min.x(), point.y() - b.min.y(), b.max.x() - point.x(), b.max.y() - point.y()});
  // Down the broadphase tree, nearer child first: a point outside a box is outside everything in
  // it, at least that far away, so a box farther than the best so far (or than 0 once inside
  // an obstacle, where only obstacles containing the point can be deeper) is skipped.
  using Node = fcl::detail::NodeBase<fcl::AABBd>;
  const auto box_distance = [&point](const Node* node) {
    const fcl::AABBd& bv = node->bv;
    const double dx = std::max({bv.min_.x() - point.x(), point.x() - bv.max_.x(), 0.0});
    const double dy = std::max({bv.min_.y() - point.y(), point.y() - bv.max_.y(), 0.0});
    return std::sqrt(dx * dx + dy * dy);
  };
  boost::container::small_vector<const Node*, 64> stack;
  if (const Node* root = impl_->manager.getTree().getRoot()) stack.push_back(root);
  std::size_t last_measured = impl_->obstacles.size();
  while (!stack.empty()) {
    const Node* node = stack.back();
    stack.pop_back();
    if (box_distance(node) > std::max(best, 0.0)) continue;
    if (!node->isLeaf()) {
      const bool left_nearer = box_distance(node->children[0]) <= box_distance(node->children[1]);
      stack.push_back(node->children[left_nearer ? 1 : 0]);
      stack.push_back(node->children[left_nearer ? 0 : 1]);
      continue;
    }
    const auto* object = static_cast<const fcl::CollisionObjectd*>(node->data);
    const auto* piece = static_cast<const ObstaclePiece*>(object->getUserData());
    // Outside every piece of an obstacle its distance is the least piece distance (the pieces'
    // union is the obstacle); a piece holding the point calls for the whole shape's depth.
    const double d = piece->circle ? (point - piece->circle->center).norm() - piece->circle->radius
                                   : convex_polygon_signed_distance(piece->polygon, point);
    if (d > 0.0) {
      best = std::min(best, d);
    } else if (piece->obstacle != last_measured) {
      last_measured = piece->obstacle;
      best = std::min(best, shape_signed_distance(impl_->obstacles[piece->obstacle].shape, point));
    }
  }
  return impl_->grid.empty() ? best : impl_->grid.distance({point}, 0.0, best);
}

}  // namespace amrrt
