// amrrt_scene: loads scenes, computes each one's reference shortest path (the true optimum
// every planner is measured against), prints its length, and writes an SVG and a JSON file.
// Scenes with a rectangle robot, and every scene with --no-reference, are drawn without one.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amrrt/path_planning/reference_shortest_path.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "command_line.hpp"

namespace {

constexpr const char* kUsage = R"(usage: amrrt_scene SCENE.yaml [SCENE.yaml ...] [options]

Loads each scene, computes its reference shortest path for a disk robot (a tangent graph
over the obstacles inflated by the robot radius, within the relative tolerance; on large maps
an any-angle grid search, an upper bound), and prints its length. A rectangle robot has no
reference path: its scene is only drawn. With one scene, --svg and --json write that scene's
picture and result; with several, --out-dir writes NAME.svg and NAME.json for each.

options:
  --svg FILE         write the scene and its reference path as SVG (one scene only)
  --json FILE        write the result as JSON (one scene only)
  --out-dir DIR      write DIR/NAME.svg and DIR/NAME.json for every scene (DIR is created if
                     missing; NAME is the scene name made safe as a file name)
  --tolerance REL    relative length tolerance of the reference path, in [1e-6, 0.1) (default 0.001)
  --no-reference     load and draw the scenes only
  --time-limit S     time limit of each reference path, seconds (default 10)
  --help             this text

exit status: 0 solved, 1 no solution or unsafe, 2 bad arguments or input (or another error);
with several scenes, the largest of theirs
)";

struct Options {
  std::vector<std::string> scenes;
  std::string svg, json, out_dir;
  double tolerance = 1e-3;
  bool reference = true;
  double time_limit_s = 10.0;
};

Options parse_arguments(amrrt::apps::CommandLine& args) {
  Options o;
  while (args.next()) {
    if (args.is("--svg"))
      o.svg = args.value();
    else if (args.is("--json"))
      o.json = args.value();
    else if (args.is("--out-dir"))
      o.out_dir = args.value();
    else if (args.is("--tolerance"))
      o.tolerance = args.number_value({1e-6, 0.1, false, true});  // finer: resolution past an int
    else if (args.is("--no-reference"))
      o.reference = false;
    else if (args.is("--time-limit"))
      o.time_limit_s = args.seconds_value();
    else
      args.collect_positional();
  }
  o.scenes = args.positionals();
  if (o.scenes.empty()) throw amrrt::apps::ArgumentError("no scene file given");
  if (o.scenes.size() > 1 && (!o.svg.empty() || !o.json.empty()))
    throw amrrt::apps::ArgumentError("--svg and --json take one scene; use --out-dir for several");
  return o;
}

nlohmann::json to_json(const std::vector<amrrt::Vec2>& points) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : points) a.push_back({p.x(), p.y()});
  return a;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = amrrt::apps::parse_command_line(argc, argv, "amrrt_scene", kUsage, parse_arguments);
  int status = 0;
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);
  for (const std::string& file : options.scenes) {
    try {
      const amrrt::Scene scene = amrrt::load_scene(file);
      const amrrt::CollisionWorld world(scene);
      nlohmann::json result = {{"scene", scene.name},
                               {"source", scene.source},
                               {"obstacles", scene.obstacles.size()},
                               {"robot_radius", scene.robot.bounding_radius()},
                               {"reference", nullptr}};
      amrrt::ReferencePath ref;
      if (!options.reference || !scene.robot.is_disk()) {
        std::printf("%-10s %zu obstacles, no reference path (%s)\n", scene.name.c_str(),
                    scene.obstacles.size(), options.reference ? "rectangle robot" : "--no-reference");
      } else {
        amrrt::ReferenceOptions reference_options;
        reference_options.relative_tolerance = options.tolerance;
        reference_options.time_limit_s = options.time_limit_s;
        const auto t0 = std::chrono::steady_clock::now();
        ref = amrrt::reference_shortest_path(scene, world, reference_options);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const bool grid = ref.method == amrrt::ReferenceMethod::Grid;
        if (ref.found)
          std::printf("%-10s reference shortest path %.4f m (%s %.4f m; %zu nodes, %zu edges; %.3f s)\n",
                      scene.name.c_str(), ref.length,
                      grid ? "grid search, an upper bound; lower bound" : "lower bound", ref.lower_bound,
                      ref.graph_nodes, ref.graph_edges, seconds);
        else if (ref.timed_out)
          std::printf("%-10s reference path not computed within %g s\n", scene.name.c_str(),
                      options.time_limit_s);
        else
          std::printf("%-10s no collision-free path from start to goal (%.3f s)\n", scene.name.c_str(),
                      seconds);
        result["reference"] = {{"found", ref.found},
                               {"timed_out", ref.timed_out},
                               {"method", grid ? "grid" : "tangent_graph"},
                               {"length", ref.length},
                               {"lower_bound", ref.lower_bound},
                               {"relative_tolerance", options.tolerance},
                               {"path", to_json(ref.waypoints)},
                               {"graph_nodes", ref.graph_nodes},
                               {"graph_edges", ref.graph_edges},
                               {"time_s", seconds}};
        if (!ref.found) status = std::max(status, amrrt::apps::kExitNoSolution);
      }

      amrrt::SvgCanvas canvas(scene.bounds, 600.0 / std::max(scene.bounds.width(), scene.bounds.height()));
      canvas.draw_scene(scene);
      if (ref.found)
        canvas.draw_path(ref.waypoints, amrrt::SvgStyle::line("#2ca02c", 2.0, "6 4"),
                         "reference optimum " + std::to_string(ref.length).substr(0, 6) + " m",
                         amrrt::SvgLayer::Reference);

      const std::string svg_path = !options.svg.empty() ? options.svg
                                   : !options.out_dir.empty()
                                       ? amrrt::apps::output_path(options.out_dir, scene.name, ".svg")
                                       : "";
      const std::string json_path = !options.json.empty() ? options.json
                                    : !options.out_dir.empty()
                                        ? amrrt::apps::output_path(options.out_dir, scene.name, ".json")
                                        : "";
      if (!svg_path.empty()) canvas.write(svg_path);
      if (!json_path.empty()) write_text(json_path, result.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "amrrt_scene: " << e.what() << "\n";
      status = amrrt::apps::kExitBadInput;
    }
  }
  return status;
}
