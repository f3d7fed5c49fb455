#include "scene_checks.hpp"

#include <sstream>
#include <utility>
#include <vector>

#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/input_limits.hpp"

namespace amrrt::detail {
namespace {

// ---- exact overlap of a footprint placement with an obstacle (closed sets: touching overlaps) ----

bool circle_overlaps_polygon(const Circle& c, const std::vector<Vec2>& polygon) {
  if (polygon_contains(polygon, c.center)) return true;
  for (size_t i = 0, n = polygon.size(); i < n; ++i)
    if (point_segment_distance(c.center, polygon[i], polygon[(i + 1) % n]) <= c.radius) return true;
  return false;
}

bool polygons_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j)
      if (segments_intersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  // No boundary crossing: they overlap only if one lies inside the other.
  return polygon_contains(b, a[0]) || polygon_contains(a, b[0]);
}

}  // namespace

bool shapes_overlap(const Shape& a, const Shape& b) {
  const auto* ca = std::get_if<Circle>(&a);
  const auto* cb = std::get_if<Circle>(&b);
  if (ca && cb) return (ca->center - cb->center).norm() <= ca->radius + cb->radius;
  if (ca) return circle_overlaps_polygon(*ca, shape_vertices(b));
  if (cb) return circle_overlaps_polygon(*cb, shape_vertices(a));
  return polygons_overlap(shape_vertices(a), shape_vertices(b));
}

namespace {

bool shape_inside_bounds(const Shape& shape, const Bounds2& bounds) {
  if (const auto* c = std::get_if<Circle>(&shape)) {
    const Vec2 r(c->radius, c->radius);
    return bounds.contains(c->center - r) && bounds.contains(c->center + r);
  }
  for (const Vec2& v : shape_vertices(shape))
    if (!bounds.contains(v)) return false;
  return true;
}

}  // namespace

std::string format_point(const Vec2& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

namespace {

class SceneChecker {
 public:
  SceneChecker(std::string file, std::function<int(const std::string&)> line_of)
      : file_(std::move(file)), line_of_(std::move(line_of)) {}

  void check(const Scene& scene) const {
    finite(scene.bounds.min, "bounds.min");
    finite(scene.bounds.max, "bounds.max");
    if (!(scene.bounds.min.x() < scene.bounds.max.x() && scene.bounds.min.y() < scene.bounds.max.y()))
      fail("bounds", "min must be < max in both x and y, got min " + format_point(scene.bounds.min) +
                         " and max " + format_point(scene.bounds.max));
    footprint(scene.robot, "robot.footprint");
    pose(scene.start, "start");
    pose(scene.goal, "goal");
    finite(scene.goal_tolerance, "goal.tolerance");
    if (scene.goal_tolerance < 0.0)
      fail("goal.tolerance", "must be >= 0, got " + std::to_string(scene.goal_tolerance));
    for (size_t i = 0; i < scene.obstacles.size(); ++i)
      obstacle(scene.obstacles[i], "obstacles[" + std::to_string(i) + "]");
    for (size_t i = 0; i < scene.dynamic_obstacles.size(); ++i)
      dynamic_obstacle(scene.dynamic_obstacles[i], "dynamic_obstacles[" + std::to_string(i) + "]");
    ranges(scene);
    if (scene.occupancy) occupancy(*scene.occupancy);
    placement(scene, scene.start, "start");
    placement(scene, scene.goal, "goal");
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(file_, field, line_of_(field), message);
  }
  void finite(double v, const std::string& field) const {
    if (!std::isfinite(v)) fail(field, "must be a finite number, got " + std::to_string(v));
  }
  void finite(const Vec2& v, const std::string& field) const {
    finite(v.x(), field + "[0]");
    finite(v.y(), field + "[1]");
  }
  void positive(double v, const std::string& field) const {
    finite(v, field);
    if (!(v > 0.0)) fail(field, "must be > 0, got " + std::to_string(v));
  }
  void pose(const Pose2& p, const std::string& field) const {
    finite(p.x, field + ".x");
    finite(p.y, field + ".y");
    finite(p.heading, field + ".heading");
  }
  void in_range(const std::optional<limits::RangeViolation>& violation) const {
    if (violation) fail(violation->field, violation->message);
  }
  // The documented physical ranges, once every value is known to be finite and positive where needed.
  void ranges(const Scene& scene) const {
    in_range(limits::range_violation(scene.bounds, "bounds"));
    in_range(limits::range_violation(scene.robot, "robot.footprint"));
    in_range(limits::range_violation(scene.start, "start"));
    in_range(limits::range_violation(scene.goal, "goal"));
    in_range(limits::distance_violation(scene.goal_tolerance, "goal.tolerance"));
    for (size_t i = 0; i < scene.obstacles.size(); ++i)
      in_range(limits::range_violation(scene.obstacles[i].shape, "obstacles[" + std::to_string(i) + "]"));
    for (size_t i = 0; i < scene.dynamic_obstacles.size(); ++i)
      in_range(limits::range_violation(scene.dynamic_obstacles[i],
                                       "dynamic_obstacles[" + std::to_string(i) + "]"));
  }
  void footprint(const Footprint& f, const std::string& field) const {
    if (f.is_disk()) {
      positive(f.radius, field + ".radius");
    } else {
      positive(f.length, field + ".length");
      positive(f.width, field + ".width");
      finite(f.center_offset, field + ".center_offset");
    }
  }
  void obstacle(const StaticObstacle& o, const std::string& field) const {
    if (const auto* c = std::get_if<Circle>(&o.shape)) {
      finite(c->center, field + ".center");
      positive(c->radius, field + ".radius");
    } else if (const auto* b = std::get_if<OrientedBox>(&o.shape)) {
      finite(b->center, field + ".center");
      positive(b->length, field + ".length");
      positive(b->width, field + ".width");
      finite(b->heading, field + ".heading");
    } else {
      const auto& vertices = std::get<Polygon>(o.shape).vertices;
      for (size_t k = 0; k < vertices.size(); ++k)
        finite(vertices[k], field + ".vertices[" + std::to_string(k) + "]");
      if (vertices.size() < 3)
        fail(field + ".vertices",
             "a polygon needs at least 3 vertices, got " + std::to_string(vertices.size()));
      if (!is_simple_polygon(vertices))
        fail(field + ".vertices",
             "the polygon is not simple (edges cross or overlap, a vertex repeats, or the area is zero)");
    }
  }
  void dynamic_obstacle(const DynamicObstacle& d, const std::string& field) const {
    footprint(d.footprint, field + ".footprint");
    const Trajectory& t = d.trajectory;
    const std::string tf = field + ".trajectory";
    if (t.kind == Trajectory::Kind::ConstantVelocity) {
      finite(t.start_time, tf + ".start_time");
      pose(t.start, tf + ".start");
      finite(t.velocity, tf + ".velocity");
      return;
    }
    if (t.waypoints.empty()) fail(tf + ".points", "needs at least one waypoint");
    for (size_t k = 0; k < t.waypoints.size(); ++k) {
      const std::string wf = tf + ".points[" + std::to_string(k) + "]";
      finite(t.waypoints[k].t, wf + ".t");
      pose(t.waypoints[k].pose, wf);
      if (k > 0 && !(t.waypoints[k].t > t.waypoints[k - 1].t))
        fail(wf + ".t", "waypoint times must increase strictly: " + std::to_string(t.waypoints[k].t) +
                            " follows " + std::to_string(t.waypoints[k - 1].t));
    }
  }
  void placement(const Scene& scene, const Pose2& p, const std::string& field) const {
    if (!scene.bounds.contains(p.position()))
      fail(field, field + " position " + format_point(p.position()) + " is outside the bounds " +
                      format_point(scene.bounds.min) + " - " + format_point(scene.bounds.max));
    const Shape placed = scene.robot.at(p);
    if (!shape_inside_bounds(placed, scene.bounds))
      fail(field, "the robot footprint at the " + field + " pose crosses the bounds " +
                      format_point(scene.bounds.min) + " - " + format_point(scene.bounds.max));
    for (size_t i = 0; i < scene.obstacles.size(); ++i) {
      if (!shapes_overlap(placed, scene.obstacles[i].shape)) continue;
      const std::string& name = scene.obstacles[i].name;
      fail(field, "the robot footprint at the " + field + " pose " + format_point(p.position()) +
                      " overlaps static obstacle obstacles[" + std::to_string(i) + "]" +
                      (name.empty() ? std::string() : " ('" + name + "')"));
    }
    if (!scene.occupancy) return;
    const OccupancyGrid& grid = *scene.occupancy;
    if (const auto cell = overlapped_cell(grid, placed, [&](int x, int y) { return grid.is_occupied(x, y); }))
      fail(field, "the robot footprint at the " + field + " pose " + format_point(p.position()) +
                      " overlaps " + (grid.is_unknown(cell->first, cell->second) ? "unknown" : "occupied") +
                      " map cell (" + std::to_string(cell->first) + ", " + std::to_string(cell->second) +
                      ")" +
                      (grid.is_unknown(cell->first, cell->second)
                           ? " (unknown cells are occupied: set map.unknown: free to plan through them)"
                           : ""));
  }
  void occupancy(const OccupancyGrid& grid) const {
    if (!(grid.width > 0 && grid.height > 0 &&
          grid.occupied.size() == static_cast<size_t>(grid.width) * grid.height))
      fail("occupancy", "needs width, height > 0 and width * height occupied flags");
    if (!grid.unknown.empty() && grid.unknown.size() != grid.occupied.size())
      fail("occupancy.unknown", "needs width * height flags or none");
    positive(grid.resolution, "occupancy.resolution");
    finite(grid.origin, "occupancy.origin");
    in_range(limits::size_violation(grid.resolution, "occupancy.resolution"));
    in_range(limits::range_violation(grid.extent(), "occupancy.extent"));
  }

  std::string file_;
  std::function<int(const std::string&)> line_of_;
};

}  // namespace

void check_scene(const Scene& scene, const std::string& file,
                 std::function<int(const std::string&)> line_of) {
  SceneChecker(file, std::move(line_of)).check(scene);
}

}  // namespace amrrt::detail
