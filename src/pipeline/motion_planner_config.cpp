// The `planner:` block of a scene file (docs/scene-format.md, "planner").
#include <cmath>
#include <limits>
#include <string>

#include "../scene/yaml_fields.hpp"
#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/pipeline/planner_limits.hpp"
#include "amrrt/scene/input_limits.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {

namespace {

using detail::YamlReader;
using detail::YNode;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Reads the fields of one mapping into a config, each with its range rule.
class BlockReader {
 public:
  BlockReader(const YamlReader& reader, const YNode& block) : r_(reader), block_(block) {}

  // A real in [lo, hi] (closed unless the flags say open).
  void real(const char* key, double& target, double lo, double hi, bool lo_open = false,
            bool hi_open = false) const {
    const auto node = r_.optional(block_, key);
    if (!node) return;
    const double v = r_.number(*node);
    const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok)
      r_.fail(*node, "must be " + range_text(lo, hi, lo_open, hi_open) + ", got " + node->node.Scalar());
    target = v;
  }
  void positive(const char* key, double& target) const { real(key, target, 0.0, kInf, true, false); }
  void non_negative(const char* key, double& target) const { real(key, target, 0.0, kInf); }

  template <typename Int>
  void integer(const char* key, Int& target, long long lo, long long hi) const {
    const auto node = r_.optional(block_, key);
    if (!node) return;
    const long long v = r_.integer(*node);
    if (v < lo || v > hi)
      r_.fail(*node, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                         node->node.Scalar());
    target = static_cast<Int>(v);
  }
  void boolean(const char* key, bool& target) const {
    if (const auto node = r_.optional(block_, key)) target = r_.boolean(*node);
  }
  std::optional<YNode> child(const char* key) const { return r_.optional(block_, key); }

 private:
  static std::string number_text(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }
  static std::string range_text(double lo, double hi, bool lo_open, bool hi_open) {
    if (std::isinf(hi)) return std::string(lo_open ? "> " : ">= ") + number_text(lo);
    return std::string(lo_open ? "in (" : "in [") + number_text(lo) + ", " + number_text(hi) +
           (hi_open ? ")" : "]");
  }
  const YamlReader& r_;
  const YNode& block_;
};

void parse_path(const YamlReader& r, const YNode& n, MotionPlannerConfig::PathPlanning& c) {
  r.require_map(n,
                {"iterations", "time_limit", "seed", "range", "goal_bias", "rewire_factor", "k_goal", "k_vor",
                 "step_length", "max_steps", "attraction_probability", "clearance_margin", "voronoi"});
  const BlockReader b(r, n);
  b.integer("iterations", c.iterations, 1, kMaxPathIterations);
  b.real("time_limit", c.time_limit, 0.0, kMaxPathTimeLimit, true);
  b.integer("seed", c.seed, 1, 4294967295LL);
  b.real("range", c.range, 0.0, limits::kMaxDistance);
  b.real("goal_bias", c.goal_bias, 0.0, 1.0);
  b.real("rewire_factor", c.rewire_factor, 1.0, kInf);
  b.non_negative("k_goal", c.potential.k_goal);
  b.non_negative("k_vor", c.potential.k_vor);
  b.real("step_length", c.potential.step_length, limits::kMinSize, limits::kMaxSize);
  b.integer("max_steps", c.potential.max_steps, 0, 1000);
  b.real("attraction_probability", c.potential.attraction_probability, 0.0, 1.0, false, true);
  b.real("clearance_margin", c.potential.clearance_margin, 0.0, limits::kMaxDistance);
  if (const auto v = b.child("voronoi"))
    c.potential.mode = r.choice(*v, {"local", "literal"}) == "local" ? PotentialParams::VoronoiMode::Local
                                                                     : PotentialParams::VoronoiMode::Literal;
}

void parse_smoothing(const YamlReader& r, const YNode& n, BSplineOptimizerOptions& o) {
  r.require_map(n, {"lambda", "influence_distance", "control_point_spacing", "max_curvature",
                    "curvature_weight", "max_evaluations", "max_attempts", "distance_field_resolution",
                    "solver", "curvature_margin", "time_limit"});
  const BlockReader b(r, n);
  b.non_negative("lambda", o.lambda);
  b.positive("influence_distance", o.influence_distance);
  b.positive("control_point_spacing", o.control_point_spacing);
  if (b.child("max_curvature")) {
    double kappa = 0.0;
    b.positive("max_curvature", kappa);
    o.max_curvature = kappa;
  }
  b.non_negative("curvature_weight", o.curvature_weight);
  b.integer("max_evaluations", o.max_evaluations, 1, 1000000);
  b.integer("max_attempts", o.max_attempts, 1, 100);
  b.positive("distance_field_resolution", o.distance_field_resolution);
  b.real("curvature_margin", o.curvature_margin, 0.0, 0.5, false, true);
  b.real("time_limit", o.time_limit, 0.0, kMaxPathTimeLimit, true);
  if (const auto s = b.child("solver")) {
    const std::string name = r.choice(*s, {"lbfgs", "truncated_newton", "mma", "slsqp"});
    o.solver = name == "lbfgs"              ? BSplineSolver::Lbfgs
               : name == "truncated_newton" ? BSplineSolver::TruncatedNewton
               : name == "mma"              ? BSplineSolver::Mma
                                            : BSplineSolver::Slsqp;
  }
}

void parse_speed(const YamlReader& r, const YNode& n, MotionPlannerConfig::SpeedPlanning& c) {
  r.require_map(n, {"v_max", "a_min", "a_max", "omega_max", "expected_speed", "iterations",
                    "stall_iterations", "stall_tolerance", "seed", "horizon", "segments", "danger_distance",
                    "time_step", "s_step", "sample_step", "path_spacing"});
  const BlockReader b(r, n);
  b.real("v_max", c.st_rrt.limits.v_max, 0.0, kMaxSpeedLimit, true);
  b.real("a_min", c.st_rrt.limits.a_min, -kMaxSpeedLimit, 0.0, false, true);
  b.real("a_max", c.st_rrt.limits.a_max, 0.0, kMaxSpeedLimit, true);
  b.real("omega_max", c.st_rrt.limits.omega_max, 0.0, kMaxSpeedLimit, true);
  b.real("expected_speed", c.st_rrt.cost.expected_speed, 0.0, kMaxSpeedLimit, true);
  b.integer("iterations", c.st_rrt.iterations, 0, kMaxSpeedIterations);
  b.integer("stall_iterations", c.st_rrt.stall_iterations, 0, kMaxSpeedIterations);
  b.real("stall_tolerance", c.st_rrt.stall_tolerance, 0.0, 1.0, false, true);
  b.integer("seed", c.st_rrt.seed, 0, std::numeric_limits<long long>::max());
  b.real("horizon", c.horizon, 0.0, kMaxSpeedHorizon, true);
  b.integer("segments", c.segments, 0, kMaxSpeedSegments);
  b.real("danger_distance", c.danger_distance, 0.0, limits::kMaxDistance);
  b.positive("time_step", c.time_step);
  b.real("s_step", c.s_step, kMinSpeedStep, limits::kMaxSize);
  b.real("sample_step", c.sample_step, kMinSpeedStep, kMaxSpeedHorizon);
  b.real("path_spacing", c.path_spacing, kMinSpeedStep, limits::kMaxSize);
  if (c.st_rrt.cost.expected_speed > c.st_rrt.limits.v_max) {
    const auto at = r.optional(n, "expected_speed");
    r.fail(at ? *at : n, "expected_speed " + std::to_string(c.st_rrt.cost.expected_speed) +
                             " exceeds v_max " + std::to_string(c.st_rrt.limits.v_max));
  }
}

}  // namespace

MotionPlannerConfig parse_motion_planner_config(const std::string& yaml_text,
                                                const std::string& source_name) {
  const YamlReader r(source_name);
  const YNode root = r.parse(yaml_text);
  MotionPlannerConfig config;
  if (root.node.IsNull()) return config;
  r.require_mapping(root);
  // The car is the scene's top-level vehicle: block (one description for every stage): its
  // kinematic wheelbase and steering limit bound the optimizer's curvature.
  if (const std::optional<VehicleConfig> vehicle = parse_vehicle(yaml_text, source_name)) {
    KinematicBicycleParams car = vehicle->kinematic;
    if (vehicle->model == VehicleConfig::Model::Dynamic)
      car = {vehicle->dynamic.wheelbase(), vehicle->dynamic.max_steering};
    config.vehicle = car;
  }
  const auto block = r.optional(root, "planner");
  if (!block || block->node.IsNull()) return config;
  r.require_map(*block, {"path", "optimize", "smoothing", "speed"});
  if (const auto n = r.optional(*block, "path")) parse_path(r, *n, config.path);
  if (const auto n = r.optional(*block, "optimize")) config.optimize = r.boolean(*n);
  if (const auto n = r.optional(*block, "smoothing")) parse_smoothing(r, *n, config.smoothing);
  if (const auto n = r.optional(*block, "speed")) parse_speed(r, *n, config.speed);
  try {
    config.validate();  // every field was range-checked above; this guards combinations
  } catch (const std::invalid_argument& e) {
    // "MotionPlannerConfig.FIELD: ..." is reported at planner.FIELD when the file gives it.
    const std::string what = e.what(), prefix = "MotionPlannerConfig.";
    const size_t colon = what.find(':');
    if (what.rfind(prefix, 0) == 0 && colon != std::string::npos) {
      const std::string field = block->path + "." + what.substr(prefix.size(), colon - prefix.size());
      const int line = r.line_of_path(field);
      r.fail(field, line > 0 ? line : block->line, what.substr(colon + 2));
    }
    r.fail(block->path, block->line, e.what());
  }
  return config;
}

MotionPlannerConfig load_motion_planner_config(const std::string& scene_path) {
  return parse_motion_planner_config(detail::read_file_or_throw(scene_path), scene_path);
}

}  // namespace amrrt
