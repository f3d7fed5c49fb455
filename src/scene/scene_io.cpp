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
#include "scene_checks.hpp"
#include "yaml_fields.hpp"

namespace amrrt {
namespace {

using detail::format_point;
using detail::overlapped_cell;
using detail::YamlReader;
using detail::YNode;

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
  detail::check_scene(scene, source_name,
                      [&reader](const std::string& field) { return reader.line_of_path(field); });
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
  detail::check_scene(scene, "<scene>", [](const std::string&) { return 0; });
}

}  // namespace amrrt
