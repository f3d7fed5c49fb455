#include "amrrt/scene/scene_io.hpp"

#include <cctype>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <tuple>

#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "yaml_fields.hpp"

namespace amrrt {
namespace {

using detail::YamlReader;
using detail::YNode;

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

bool shapes_overlap(const Shape& a, const Shape& b) {
  const auto* ca = std::get_if<Circle>(&a);
  const auto* cb = std::get_if<Circle>(&b);
  if (ca && cb) return (ca->center - cb->center).norm() <= ca->radius + cb->radius;
  if (ca) return circle_overlaps_polygon(*ca, shape_vertices(b));
  if (cb) return circle_overlaps_polygon(*cb, shape_vertices(a));
  return polygons_overlap(shape_vertices(a), shape_vertices(b));
}

bool shape_inside_bounds(const Shape& shape, const Bounds2& bounds) {
  if (const auto* c = std::get_if<Circle>(&shape)) {
    const Vec2 r(c->radius, c->radius);
    return bounds.contains(c->center - r) && bounds.contains(c->center + r);
  }
  for (const Vec2& v : shape_vertices(shape))
    if (!bounds.contains(v)) return false;
  return true;
}

/// The first cell (column, row from the bottom) of `grid` that `shape` overlaps (closed sets) and
/// `take` accepts; the shape's bounding box bounds the cells tried.
template <typename Take>
std::optional<std::pair<int, int>> overlapped_cell(const OccupancyGrid& grid, const Shape& shape, Take take) {
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  if (const auto* c = std::get_if<Circle>(&shape)) {
    lo = c->center - Vec2::Constant(c->radius);
    hi = c->center + Vec2::Constant(c->radius);
  } else {
    for (const Vec2& v : shape_vertices(shape)) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
  // Clamped in floating point before the int conversion.
  const auto index = [](double cells, int count) {
    return static_cast<int>(std::clamp(cells, 0.0, static_cast<double>(count - 1)));
  };
  const Vec2 a = (lo - grid.origin) / grid.resolution, b = (hi - grid.origin) / grid.resolution;
  if (b.x() < 0.0 || b.y() < 0.0 || a.x() > grid.width || a.y() > grid.height) return std::nullopt;
  for (int y = index(std::ceil(a.y()) - 1.0, grid.height); y <= index(std::floor(b.y()), grid.height); ++y)
    for (int x = index(std::ceil(a.x()) - 1.0, grid.width); x <= index(std::floor(b.x()), grid.width); ++x) {
      if (!take(x, y)) continue;
      const double r = grid.resolution;
      const OrientedBox cell{grid.origin + r * Vec2(x + 0.5, y + 0.5), r, r, 0.0};
      if (shapes_overlap(shape, cell)) return std::pair{x, y};
    }
  return std::nullopt;
}

std::string format_point(const Vec2& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

// ---- semantic checks shared by parse_scene() and validate_scene() -----------------------------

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

// ---- the `vehicle:` block ---------------------------------------------------------------------

// A steering limit: radians in (0, pi/2).
double steering_limit(const YamlReader& r, const YNode& n) {
  const double value = r.number(n);
  if (!(value > 0.0 && value < M_PI / 2.0))
    r.fail(n,
           "must be in (0, pi/2) radians (1.5708), got " + n.node.Scalar() + " (degrees are not accepted)");
  return value;
}

VehicleConfig parse_vehicle_block(const YamlReader& r, const YNode& n) {
  r.require_mapping(n);  // the keys allowed depend on the model
  VehicleConfig v;
  const std::string model = r.choice(r.required(n, "model"), {"kinematic", "dynamic"});
  std::string preset = "scale_car";
  if (auto p = r.optional(n, "preset")) preset = r.choice(*p, {"scale_car", "passenger_car"});
  v.dynamic =
      preset == "scale_car" ? DynamicBicycleParams::scale_car() : DynamicBicycleParams::passenger_car();
  // A kinematic car takes the preset's wheelbase and steering limit unless given.
  v.kinematic.wheelbase = v.dynamic.wheelbase();
  v.kinematic.max_steering = v.dynamic.max_steering;
  if (model == "kinematic") {
    v.model = VehicleConfig::Model::Kinematic;
    r.require_map(n, {"model", "preset", "wheelbase", "max_steering", "speed"});
    if (auto w = r.optional(n, "wheelbase")) {
      v.kinematic.wheelbase = r.positive(*w);
      if (const auto violation = limits::size_violation(v.kinematic.wheelbase, w->path))
        r.fail(*w, violation->message);
    }
    if (auto d = r.optional(n, "max_steering")) v.kinematic.max_steering = steering_limit(r, *d);
  } else {
    v.model = VehicleConfig::Model::Dynamic;
    r.require_map(n, {"model", "preset", "max_steering", "speed", "mass", "yaw_inertia", "cg_to_front",
                      "cg_to_rear", "front_cornering_stiffness", "rear_cornering_stiffness"});
    DynamicBicycleParams& p = v.dynamic;
    for (const auto& [key, field] :
         {std::pair{"mass", &p.mass}, std::pair{"yaw_inertia", &p.yaw_inertia},
          std::pair{"cg_to_front", &p.cg_to_front}, std::pair{"cg_to_rear", &p.cg_to_rear},
          std::pair{"front_cornering_stiffness", &p.front_cornering_stiffness},
          std::pair{"rear_cornering_stiffness", &p.rear_cornering_stiffness}})
      if (auto value = r.optional(n, key)) *field = r.positive(*value);
    if (auto d = r.optional(n, "max_steering")) p.max_steering = steering_limit(r, *d);
  }
  if (auto speed = r.optional(n, "speed")) {
    v.speed = r.positive(*speed);
    // Slower than 1 mm/s, the tracking simulation's step counts would pass any integer.
    if (v.speed < 1e-3)
      r.fail(*speed, "is out of range: " + speed->node.Scalar() + " m/s is below 0.001 m/s");
    if (const auto violation = limits::speed_violation(v.speed, speed->path))
      r.fail(*speed, violation->message);
  }
  // The ranges a VehicleConfig built in code must meet too (vehicle_model.hpp), e.g. a mass of 1e300.
  if (const auto violation = limits::range_violation(v, "vehicle"))
    r.fail(violation->field, r.line_of_path(violation->field), violation->message);
  return v;
}

// ---- the YAML document -> Scene -------------------------------------------------------------

// What a `map:` block asks for; loaded after the rest of the document has been read.
struct MapSpec {
  std::string type;
  YNode file_field;
  std::string file;
  double resolution = 1.0;
  Vec2 origin = Vec2::Zero();
  std::optional<YNode> scenario_file_field;
  std::string scenario_file;
  YNode scenario_index_field;
  long long scenario_index = 0;
  UnknownCells unknown = UnknownCells::Occupied;
};

class SceneParser {
 public:
  SceneParser(const YamlReader& reader, std::string base_dir) : r_(reader), base_dir_(std::move(base_dir)) {}

  Scene parse(const YNode& root, const std::string& source_name) const {
    if (root.node.IsNull())
      r_.fail("", 1, "the scene is empty (expected a mapping with robot, start, goal, ...)");
    r_.require_map(root, {"name", "bounds", "robot", "start", "goal", "obstacles", "map", "dynamic_obstacles",
                          "planner", "vehicle"});
    if (auto vehicle = r_.optional(root, "vehicle")) parse_vehicle_block(r_, *vehicle);
    Scene scene;
    scene.source = source_name;
    const auto name = r_.optional(root, "name");
    scene.name = name ? r_.nonempty_string(*name) : std::filesystem::path(source_name).stem().string();
    if (name && !is_safe_file_stem(scene.name))
      r_.fail(*name,
              "'" + scene.name +
                  "' cannot name output files: use letters, digits, '_', '-' and '.', not starting with "
                  "'.', at most 100 characters");

    const auto bounds = r_.optional(root, "bounds");
    if (bounds) scene.bounds = parse_bounds(*bounds);

    const YNode robot = r_.required(root, "robot");
    r_.require_map(robot, {"footprint"});
    scene.robot = parse_footprint(r_.required(robot, "footprint"));

    const auto start = r_.optional(root, "start");
    if (start) scene.start = parse_pose(*start, {"x", "y", "heading"});
    const auto goal = r_.optional(root, "goal");
    if (goal) {
      scene.goal = parse_pose(*goal, {"x", "y", "heading", "tolerance", "heading_constrained"});
      if (auto tolerance = r_.optional(*goal, "tolerance")) scene.goal_tolerance = r_.number(*tolerance);
      if (auto constrained = r_.optional(*goal, "heading_constrained"))
        scene.goal_heading_constrained = r_.boolean(*constrained);
    }

    if (auto obstacles = r_.optional(root, "obstacles"))
      for (const YNode& o : r_.sequence(*obstacles)) scene.obstacles.push_back(parse_obstacle(o));
    if (auto dynamic = r_.optional(root, "dynamic_obstacles"))
      for (const YNode& d : r_.sequence(*dynamic)) scene.dynamic_obstacles.push_back(parse_dynamic(d));

    const auto map = r_.optional(root, "map");
    const std::optional<MapSpec> spec = map ? std::optional<MapSpec>(parse_map(*map)) : std::nullopt;
    if (!bounds && !spec)
      r_.fail("bounds", root.line, "missing required field 'bounds' (required unless a map is given)");
    const bool from_scenario = spec && spec->scenario_file_field;
    for (const auto& [field, present] :
         {std::pair{"start", start.has_value()}, std::pair{"goal", goal.has_value()}})
      if (!present && !from_scenario)
        r_.fail(
            field, root.line,
            std::string("missing required field '") + field + "' (required unless map.scenario is given)");
    if (spec) apply_map(*spec, !bounds, !start, !goal, scene);
    return scene;
  }

 private:
  Bounds2 parse_bounds(const YNode& n) const {
    r_.require_map(n, {"min", "max"});
    return {r_.vec2(r_.required(n, "min")), r_.vec2(r_.required(n, "max"))};
  }

  Pose2 parse_pose(const YNode& n, std::initializer_list<const char*> allowed) const {
    r_.require_map(n, allowed);
    Pose2 p;
    p.x = r_.number(r_.required(n, "x"));
    p.y = r_.number(r_.required(n, "y"));
    if (auto heading = r_.optional(n, "heading")) p.heading = r_.number(*heading);
    return p;
  }

  Footprint parse_footprint(const YNode& n) const {
    r_.require_mapping(n);  // the keys allowed depend on the type
    const std::string type = r_.choice(r_.required(n, "type"), {"disk", "rectangle"});
    if (type == "disk") {
      r_.require_map(n, {"type", "radius"});
      return Footprint::disk(r_.positive(r_.required(n, "radius")));
    }
    r_.require_map(n, {"type", "length", "width", "center_offset"});
    const double length = r_.positive(r_.required(n, "length"));
    const double width = r_.positive(r_.required(n, "width"));
    const auto offset = r_.optional(n, "center_offset");
    return Footprint::rectangle(length, width, offset ? r_.vec2(*offset) : Vec2::Zero());
  }

  StaticObstacle parse_obstacle(const YNode& n) const {
    r_.require_mapping(n);  // the keys allowed depend on the type
    StaticObstacle o;
    const std::string type = r_.choice(r_.required(n, "type"), {"circle", "rectangle", "polygon"});
    if (type == "circle") {
      r_.require_map(n, {"type", "name", "center", "radius"});
      o.shape = Circle{r_.vec2(r_.required(n, "center")), r_.positive(r_.required(n, "radius"))};
    } else if (type == "rectangle") {
      r_.require_map(n, {"type", "name", "center", "length", "width", "heading"});
      OrientedBox box;
      box.center = r_.vec2(r_.required(n, "center"));
      box.length = r_.positive(r_.required(n, "length"));
      box.width = r_.positive(r_.required(n, "width"));
      if (auto heading = r_.optional(n, "heading")) box.heading = r_.number(*heading);
      o.shape = box;
    } else {
      r_.require_map(n, {"type", "name", "vertices"});
      Polygon polygon;
      for (const YNode& v : r_.sequence(r_.required(n, "vertices"))) polygon.vertices.push_back(r_.vec2(v));
      o.shape = polygon;
    }
    if (auto name = r_.optional(n, "name")) o.name = r_.string(*name);
    return o;
  }

  DynamicObstacle parse_dynamic(const YNode& n) const {
    r_.require_map(n, {"name", "footprint", "trajectory"});
    DynamicObstacle d;
    if (auto name = r_.optional(n, "name")) d.name = r_.string(*name);
    d.footprint = parse_footprint(r_.required(n, "footprint"));
    const YNode t = r_.required(n, "trajectory");
    r_.require_mapping(t);  // the keys allowed depend on the type
    const std::string type = r_.choice(r_.required(t, "type"), {"constant_velocity", "waypoints"});
    if (type == "constant_velocity") {
      r_.require_map(t, {"type", "start_time", "start", "velocity"});
      d.trajectory.kind = Trajectory::Kind::ConstantVelocity;
      if (auto start_time = r_.optional(t, "start_time")) d.trajectory.start_time = r_.number(*start_time);
      d.trajectory.start = parse_pose(r_.required(t, "start"), {"x", "y", "heading"});
      d.trajectory.velocity = r_.vec2(r_.required(t, "velocity"));
    } else {
      r_.require_map(t, {"type", "points"});
      d.trajectory.kind = Trajectory::Kind::Waypoints;
      for (const YNode& p : r_.sequence(r_.required(t, "points"))) {
        Trajectory::Waypoint w;
        r_.require_map(p, {"t", "x", "y", "heading"});
        w.t = r_.number(r_.required(p, "t"));
        w.pose = parse_pose(p, {"t", "x", "y", "heading"});
        d.trajectory.waypoints.push_back(w);
      }
    }
    return d;
  }

  MapSpec parse_map(const YNode& n) const {
    r_.require_mapping(n);  // the keys allowed depend on the type
    MapSpec spec;
    spec.type = r_.choice(r_.required(n, "type"), {"ros", "movingai"});
    if (spec.type == "ros") {
      r_.require_map(n, {"type", "file", "unknown"});  // the ROS YAML carries resolution and origin
      if (auto unknown = r_.optional(n, "unknown"))
        spec.unknown =
            r_.choice(*unknown, {"occupied", "free"}) == "free" ? UnknownCells::Free : UnknownCells::Occupied;
    } else {
      r_.require_map(n, {"type", "file", "resolution", "origin", "scenario"});
    }
    spec.file_field = r_.required(n, "file");
    spec.file = detail::resolve_path(base_dir_, r_.nonempty_string(spec.file_field));
    if (auto resolution = r_.optional(n, "resolution")) {
      spec.resolution = r_.positive(*resolution);
      if (const auto violation = limits::size_violation(spec.resolution, resolution->path))
        r_.fail(*resolution, violation->message);
    }
    if (auto origin = r_.optional(n, "origin")) spec.origin = r_.vec2(*origin);
    if (auto scenario = r_.optional(n, "scenario")) {
      r_.require_map(*scenario, {"file", "index"});
      spec.scenario_file_field = r_.required(*scenario, "file");
      spec.scenario_file = detail::resolve_path(base_dir_, r_.nonempty_string(*spec.scenario_file_field));
      spec.scenario_index_field = r_.required(*scenario, "index");
      spec.scenario_index = r_.integer(spec.scenario_index_field);
      if (spec.scenario_index < 0) r_.fail(spec.scenario_index_field, "must be >= 0");
    }
    return spec;
  }

  void require_readable(const YNode& field, const std::string& path, const std::string& what) const {
    std::string ignored;
    if (auto error = detail::try_read_file(path, &ignored))
      r_.fail(field, "cannot read " + what + " '" + path + "': " + *error);
  }

  void apply_map(const MapSpec& spec, bool bounds_from_map, bool start_from_map, bool goal_from_map,
                 Scene& scene) const {
    require_readable(spec.file_field, spec.file, "map file");
    OccupancyGrid grid = spec.type == "ros" ? load_ros_map(spec.file, spec.unknown)
                                            : load_movingai_map(spec.file, spec.resolution, spec.origin);
    const Bounds2 extent = grid.extent();
    if (const auto violation = limits::range_violation(extent, "extent"))
      r_.fail(spec.file_field, "the map '" + spec.file + "' " + violation->field + " " + violation->message +
                                   " (check its origin and resolution)");
    if (bounds_from_map) scene.bounds = extent;
    // A start or goal on unknown cells is named as such (the later placement check would only
    // see a merged box).
    for (const auto& [pose, field, given] : {std::tuple{scene.start, "start", !start_from_map},
                                             std::tuple{scene.goal, "goal", !goal_from_map}}) {
      if (!given || spec.unknown != UnknownCells::Occupied || grid.unknown.empty()) continue;
      if (const auto cell = overlapped_cell(grid, scene.robot.at(pose),
                                            [&](int x, int y) { return grid.is_unknown(x, y); }))
        r_.fail(field, r_.line_of_path(field),
                std::string("the robot footprint at the ") + field + " pose " +
                    format_point(pose.position()) + " overlaps unknown cell (" + std::to_string(cell->first) +
                    ", " + std::to_string(cell->second) + ") of the map '" + spec.file +
                    "' (unknown cells are occupied by default: set map.unknown: free to plan through them)");
    }
    std::vector<OrientedBox> boxes = merge_occupied_cells(grid, kMaxMergedMapBoxes);
    if (boxes.size() > kMaxMergedMapBoxes)
      scene.occupancy = std::make_shared<const OccupancyGrid>(std::move(grid));
    else
      for (const OrientedBox& box : boxes) scene.obstacles.push_back({box, "map"});
    if (!spec.scenario_file_field) return;
    const OccupancyGrid& map = scene.occupancy ? *scene.occupancy : grid;  // grid may be moved from

    require_readable(*spec.scenario_file_field, spec.scenario_file, "scenario file");
    const std::vector<MovingAiProblem> problems = load_movingai_scenarios(spec.scenario_file);
    if (spec.scenario_index >= static_cast<long long>(problems.size()))
      r_.fail(spec.scenario_index_field, "index " + std::to_string(spec.scenario_index) +
                                             " is out of range: '" + spec.scenario_file + "' has " +
                                             std::to_string(problems.size()) + " problem(s)");
    const MovingAiProblem& problem = problems[static_cast<size_t>(spec.scenario_index)];
    const std::string map_name = std::filesystem::path(spec.file).filename().string();
    if (std::filesystem::path(problem.map).filename().string() != map_name)
      r_.fail(spec.scenario_index_field, "problem " + std::to_string(spec.scenario_index) + " is for map '" +
                                             problem.map + "', not '" + map_name + "'");
    if (problem.map_width != map.width || problem.map_height != map.height)
      r_.fail(spec.scenario_index_field, "problem " + std::to_string(spec.scenario_index) + " is for a " +
                                             std::to_string(problem.map_width) + " x " +
                                             std::to_string(problem.map_height) + " map, but the map is " +
                                             std::to_string(map.width) + " x " + std::to_string(map.height));
    // Derived start and goal are reported at the scenario's line.
    if (start_from_map) {
      const Vec2 p = movingai_cell_center(problem.start_cell, map.height, map.resolution, map.origin);
      scene.start = {p.x(), p.y(), 0.0};
      r_.record_line("start", spec.scenario_index_field.line);
    }
    if (goal_from_map) {
      const Vec2 p = movingai_cell_center(problem.goal_cell, map.height, map.resolution, map.origin);
      scene.goal = {p.x(), p.y(), 0.0};
      scene.goal_tolerance = 0.0;
      r_.record_line("goal", spec.scenario_index_field.line);
    }
  }

  const YamlReader& r_;
  std::string base_dir_;
};

}  // namespace

Scene parse_scene(const std::string& yaml_text, const std::string& source_name, const std::string& base_dir) {
  const YamlReader reader(source_name);
  Scene scene = SceneParser(reader, base_dir).parse(reader.parse(yaml_text), source_name);
  SceneChecker(source_name, [&reader](const std::string& field) {
    return reader.line_of_path(field);
  }).check(scene);
  return scene;
}

Scene load_scene(const std::string& path) {
  return parse_scene(detail::read_file_or_throw(path), path,
                     std::filesystem::path(path).parent_path().string());
}

std::optional<VehicleConfig> parse_vehicle(const std::string& yaml_text, const std::string& source_name) {
  const YamlReader reader(source_name);
  const YNode root = reader.parse(yaml_text);
  if (!root.node.IsMap()) return std::nullopt;  // parse_scene reports what is wrong with such a file
  reader.require_mapping(root);
  const auto vehicle = reader.optional(root, "vehicle");
  if (!vehicle) return std::nullopt;
  return parse_vehicle_block(reader, *vehicle);
}

std::optional<VehicleConfig> load_vehicle(const std::string& path) {
  return parse_vehicle(detail::read_file_or_throw(path), path);
}

bool is_safe_file_stem(const std::string& name) {
  if (name.empty() || name.size() > kMaxFileStemLength || name.front() == '.') return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

std::string safe_file_stem(const std::string& name) {
  std::string stem = name.substr(0, kMaxFileStemLength);
  for (char& c : stem)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  if (stem.empty() || stem.front() == '.') stem.insert(0, "scene");
  return stem.substr(0, kMaxFileStemLength);
}

void validate_scene(const Scene& scene) {
  SceneChecker("<scene>", [](const std::string&) { return 0; }).check(scene);
}

}  // namespace amrrt
