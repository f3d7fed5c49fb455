// amrrt_motion: the whole pipeline on one scene (AM-RRT*, B-spline optimization, s-t speed
// planning) through amrrt::MotionPlanner; writes the pictures and a JSON result.
#include <ompl/util/Console.h>

#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"
#include "amrrt/visualization/svg.hpp"
#include "command_line.hpp"
#include "st_plot.hpp"

namespace {

using namespace amrrt;

constexpr const char* kUsage = R"(usage: amrrt_motion SCENE.yaml [options]

Plans the scene with the whole pipeline: AM-RRT* path, B-spline optimization, s-t RRT speed
profile (chained 5 s horizons until the robot stops at the goal). The settings come from the
scene's planner: block (docs/scene-format.md), with the overrides below. Prints a summary and
writes, in the output directory:
  NAME_path.svg   scene, AM-RRT* tree, raw path, control points, optimized path, trajectory
  NAME_st.svg     s-t diagram: dynamic-obstacle regions, first horizon's s-t RRT tree, profile s(t)
  NAME_vt.svg     v(t) and a(t) of the trajectory with the speed limit and the expected speed
  NAME.json       status, stage times, lengths, paths and the trajectory

options:
  --out-dir DIR      output directory (default out), created if missing
  --seed N           AM-RRT* seed, >= 1 (default: the scene's or 1)
  --iterations N     AM-RRT* iterations, >= 1 (default: the scene's or 2000)
  --no-optimize      skip the B-spline optimization
  --help             this text

exit status: 0 solved, 1 no solution or unsafe (no path, no safe speed),
2 bad arguments or input (or another error)
)";

struct Options {
  std::string scene, out_dir = "out";
  std::optional<std::uint32_t> seed;
  std::optional<unsigned> iterations;
  bool optimize = true;
};

Options parse_arguments(apps::CommandLine& args) {
  Options o;
  while (args.next()) {
    if (args.is("--out-dir"))
      o.out_dir = args.value();
    else if (args.is("--seed"))
      o.seed = args.seed_value();
    else if (args.is("--iterations"))
      o.iterations = static_cast<unsigned>(args.unsigned_value(1, 100000000));
    else if (args.is("--no-optimize"))
      o.optimize = false;
    else
      args.collect_positional();
  }
  const auto& scenes = args.positionals();
  if (scenes.empty()) throw apps::ArgumentError("no scene given");
  if (scenes.size() > 1)
    throw apps::ArgumentError("only one scene, got '" + scenes[0] + "' and '" + scenes[1] + "'");
  o.scene = scenes.front();
  return o;
}

void write_path_picture(const std::string& file, const Scene& scene, const MotionPlan& plan) {
  SvgCanvas canvas(scene.bounds, 100.0);
  canvas.draw_scene(scene);
  canvas.draw_tree(plan.tree_edges);
  canvas.add_legend("AM-RRT* tree (" + std::to_string(plan.tree_nodes) + " nodes)",
                    SvgStyle::line("#b4b4b4", 0.6));
  if (!plan.raw_path.empty())
    canvas.draw_path(plan.raw_path, SvgStyle::line("#1f77b4", 1.5, "5 3"), "raw path");
  if (!plan.control_points.empty()) {
    canvas.draw_path(plan.control_points, SvgStyle::line("#9467bd", 0.8, "2 2"));
    canvas.draw_points(plan.control_points, 3.0, SvgStyle::filled("#9467bd"));
    canvas.add_legend("B-spline control points", SvgStyle::filled("#9467bd"));
  }
  if (!plan.optimized_path.empty())
    canvas.draw_path(plan.optimized_path, SvgStyle::line("#d62728", 2.5), "optimized path");
  // One dot per second of the trajectory.
  std::vector<Vec2> seconds;
  for (const TrajectoryPoint& p : plan.trajectory)
    if (std::abs(p.t - std::round(p.t)) < 1e-6) seconds.emplace_back(p.x, p.y);
  canvas.draw_points(seconds, 3.5, SvgStyle::filled("black"));
  if (!seconds.empty()) canvas.add_legend("trajectory, one dot per second", SvgStyle::filled("black"));
  canvas.write(file);
}

void write_st_picture(const std::string& file, const Scene& scene, const MotionPlan& plan,
                      const MotionPlannerConfig& config) {
  const SpeedProfile& profile = plan.speed_profile;
  const double t0 = profile.t_begin(), t1 = std::max(profile.t_end(), t0 + 1.0);
  const double s_top = std::max(plan.optimized_path_length, 1.0);
  SvgPlot plot({t0, t1}, {0.0, s_top}, "t (s)", "s (m)", "s-t diagram: " + scene.name, 720, 480);
  if (!scene.dynamic_obstacles.empty()) {
    StSpaceConfig sc;
    sc.t_begin = t0;
    sc.horizon = t1 - t0;
    sc.time_step = 0.1;
    sc.s_end = plan.optimized_path_length;
    sc.s_step = config.speed.s_step;
    sc.danger_distance = config.speed.danger_distance;
    const StObstacleSpace space(ReferenceLine(plan.optimized_path), scene.robot, {}, scene.dynamic_obstacles,
                                sc);
    bool labelled = false;
    for (int k = 0; k < space.slice_count(); ++k) {
      const double t = space.slice_time(k);
      for (const auto& in : space.obstacle_intervals(k)) {
        plot.add_polygon({Vec2(std::max(t0, t - 0.05), in.s_lo), Vec2(std::min(t1, t + 0.05), in.s_lo),
                          Vec2(std::min(t1, t + 0.05), in.s_hi), Vec2(std::max(t0, t - 0.05), in.s_hi)},
                         SvgStyle::filled("#4a78c2", 0.5),
                         labelled ? "" : "within d_danger of a dynamic obstacle");
        labelled = true;
      }
    }
  }
  bool first = true;
  for (const auto& node : plan.st_tree.nodes) {
    if (node.parent < 0) continue;
    plot.add_polyline(apps::st_curve(node.edge.pieces), SvgStyle::line("#9a9a9a", 0.6),
                      first ? "s-t RRT tree (first horizon)" : "");
    first = false;
  }
  plot.add_polyline(apps::st_curve(profile.pieces), SvgStyle::line("#d62728", 2.4), "profile s(t)");
  plot.write(file);
}

void write_vt_picture(const std::string& file, const Scene& scene, const MotionPlan& plan,
                      const MotionPlannerConfig& config) {
  const SpeedLimits& limits = config.speed.st_rrt.limits;
  const double t0 = plan.trajectory.front().t, t1 = std::max(plan.trajectory.back().t, t0 + 1.0);
  SvgPlot plot({t0, t1}, {std::min(limits.a_min, 0.0) - 0.2, limits.v_max + 0.5}, "t (s)",
               "v (m/s), a (m/s^2)", "speed and acceleration: " + scene.name, 720, 400);
  plot.add_polyline({Vec2(t0, limits.v_max), Vec2(t1, limits.v_max)}, SvgStyle::line("#555555", 1.0, "2 3"),
                    "v_max");
  const double expected = config.speed.st_rrt.cost.expected_speed;
  plot.add_polyline({Vec2(t0, expected), Vec2(t1, expected)}, SvgStyle::line("#2ca02c", 1.0, "6 3"),
                    "expected speed");
  std::vector<Vec2> v, a;
  for (const TrajectoryPoint& p : plan.trajectory) v.emplace_back(p.t, p.v), a.emplace_back(p.t, p.a);
  plot.add_polyline(a, SvgStyle::line("#ff7f0e", 1.2), "a(t)");
  plot.add_polyline(v, SvgStyle::line("#d62728", 2.4), "v(t)");
  plot.write(file);
}

nlohmann::json points_json(const std::vector<Vec2>& points) {
  nlohmann::json j = nlohmann::json::array();
  for (const Vec2& p : points) j.push_back({p.x(), p.y()});
  return j;
}

nlohmann::json time_json(const StageTime& t) { return {{"wall_ms", t.wall_ms}, {"cpu_ms", t.cpu_ms}}; }

nlohmann::json plan_json(const Scene& scene, const std::string& source, const MotionPlan& plan,
                         const MotionPlannerConfig& config) {
  nlohmann::json trajectory = nlohmann::json::array();
  for (const TrajectoryPoint& p : plan.trajectory)
    trajectory.push_back({{"t", p.t},
                          {"s", p.s},
                          {"x", p.x},
                          {"y", p.y},
                          {"heading", p.heading},
                          {"curvature", p.curvature},
                          {"v", p.v},
                          {"a", p.a}});
  const SpeedLimits& limits = config.speed.st_rrt.limits;
  nlohmann::json planned_under = {{"v_max", limits.v_max},
                                  {"a_min", limits.a_min},
                                  {"a_max", limits.a_max},
                                  {"omega_max", limits.omega_max},
                                  {"d_danger", config.speed.danger_distance},
                                  {"goal_tolerance", scene.goal_tolerance},
                                  {"goal_heading_constrained", scene.goal_heading_constrained}};
  planned_under["kappa_max"] =
      plan.curvature_limit ? nlohmann::json(*plan.curvature_limit) : nlohmann::json();
  const double goal_distance = plan.trajectory.empty() ? NAN
                                                       : std::hypot(plan.trajectory.back().x - scene.goal.x,
                                                                    plan.trajectory.back().y - scene.goal.y);
  return {{"scene", scene.name},
          {"source", source},
          {"status", to_string(plan.status)},
          {"message", plan.message},
          {"limits", planned_under},
          {"path_source", to_string(plan.path_source)},
          {"max_curvature", plan.max_curvature},
          {"tracking_error", plan.tracking_error ? nlohmann::json(*plan.tracking_error) : nlohmann::json()},
          {"reaches_goal", std::isfinite(goal_distance) && goal_distance <= scene.goal_tolerance + 1e-6},
          {"goal_distance", std::isfinite(goal_distance) ? nlohmann::json(goal_distance) : nlohmann::json()},
          {"seed", config.path.seed},
          {"iterations", plan.planner_iterations},
          {"tree_nodes", plan.tree_nodes},
          {"raw_path_length", plan.raw_path_length},
          {"optimized_path_length", plan.optimized_path_length},
          {"smoothing", to_string(plan.smoothing_outcome)},
          {"speed_segments", plan.speed_segments},
          {"duration", plan.trajectory.empty() ? 0.0 : plan.trajectory.back().t - plan.trajectory.front().t},
          {"times",
           {{"path_planning", time_json(plan.path_planning_time)},
            {"optimization", time_json(plan.optimization_time)},
            {"speed_planning", time_json(plan.speed_planning_time)},
            {"total", time_json(plan.total_time)}}},
          {"raw_path", points_json(plan.raw_path)},
          {"control_points", points_json(plan.control_points)},
          {"optimized_path", points_json(plan.optimized_path)},
          {"trajectory", trajectory}};
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = apps::parse_command_line(argc, argv, "amrrt_motion", kUsage, parse_arguments);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // OMPL's progress messages would drown the summary
  return apps::run_tool("amrrt_motion", [&] {
    const Scene scene = load_scene(o.scene);
    MotionPlannerConfig config = load_motion_planner_config(o.scene);
    if (o.seed) config.path.seed = *o.seed;
    if (o.iterations) config.path.iterations = *o.iterations;
    if (!o.optimize) config.optimize = false;
    MotionPlanner planner(config);
    const MotionPlan plan = planner.plan(scene);

    std::cout << scene.name << ": " << to_string(plan.status) << "\n  path planning  "
              << plan.path_planning_time.wall_ms << " ms wall / " << plan.path_planning_time.cpu_ms
              << " ms CPU, " << plan.planner_iterations << " iterations, raw path " << plan.raw_path_length
              << " m\n  optimization   " << plan.optimization_time.wall_ms << " ms wall / "
              << plan.optimization_time.cpu_ms << " ms CPU, " << to_string(plan.smoothing_outcome)
              << ", path " << plan.optimized_path_length << " m\n  speed planning "
              << plan.speed_planning_time.wall_ms << " ms wall / " << plan.speed_planning_time.cpu_ms
              << " ms CPU, " << plan.speed_segments << " horizon(s)\n  total          "
              << plan.total_time.wall_ms << " ms wall / " << plan.total_time.cpu_ms << " ms CPU\n";
    if (!plan.message.empty()) std::cout << "  " << plan.message << "\n";
    if (plan.curvature_limit)
      std::cout << "  curvature: max " << plan.max_curvature << " 1/m against kappa_max "
                << *plan.curvature_limit << " 1/m; dynamic-bicycle tracking error "
                << (plan.tracking_error ? std::to_string(*plan.tracking_error) + " m" : std::string("n/a"))
                << "\n";
    if (!plan.trajectory.empty()) {
      const TrajectoryPoint& last = plan.trajectory.back();
      const double short_by = std::hypot(last.x - scene.goal.x, last.y - scene.goal.y);
      std::cout << "  trajectory: " << plan.trajectory.size() << " points, "
                << (short_by <= scene.goal_tolerance + 1e-6
                        ? "arrives at t = " + std::to_string(last.t) + " s"
                        : "stops " + std::to_string(short_by) +
                              " m short of the goal at t = " + std::to_string(last.t) + " s")
                << "\n";
    }

    std::filesystem::create_directories(o.out_dir);
    const std::string base = apps::output_path(o.out_dir, scene.name, "");
    write_path_picture(base + "_path.svg", scene, plan);
    if (!plan.trajectory.empty()) {
      write_st_picture(base + "_st.svg", scene, plan, config);
      write_vt_picture(base + "_vt.svg", scene, plan, config);
    }
    std::ofstream json(base + ".json");
    if (!json) throw std::runtime_error("cannot write " + base + ".json");
    json << plan_json(scene, o.scene, plan, config).dump(1) << "\n";
    std::cout << "  wrote " << base << "{_path.svg" << (plan.trajectory.empty() ? "" : ", _st.svg, _vt.svg")
              << ", .json}\n";
    return plan.status == MotionPlanStatus::Ok ? apps::kExitSolved : apps::kExitNoSolution;
  });
}
