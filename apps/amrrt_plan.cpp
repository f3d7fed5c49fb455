// amrrt_plan: plans one scene with one planner and writes what happened: a one-line summary
// on stdout, an SVG picture and a JSON result (schema: docs/plan-result-schema.md).
//
// Exit codes: 0 an exact solution was found, 1 none was (or the planner failed),
// 2 bad arguments or input files.

#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/path_planning/reference_shortest_path.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "planner_registry.hpp"

namespace {

using amrrt::apps::ArgumentError;

constexpr const char* kUsage = R"(usage: amrrt_plan SCENE.yaml [options]

Plans a path through the scene with one planner, prints a one-line summary and optionally
writes an SVG picture and a JSON result (schema: docs/plan-result-schema.md).

options:
  --planner NAME      planner (default AMRRTstar); one of: %s
  --seed N            random seed, integer >= 1 (default 1); equal seeds give equal results
  --iterations N      stop after N iterations (ptc evaluations; default 10000)
  --time SECONDS      stop after this time instead of an iteration count
  --clock wall|cpu    clock of --time and of the improvement times (default wall; cpu is the
                      process CPU time)
  --svg FILE          write the scene, the search tree, the path and the reference optimum
  --json FILE         write the result as JSON
  --param NAME=VALUE  set a planner parameter by its OMPL name (repeatable), e.g.
                      --param range=0.5 --param attraction_probability=0
  --verbose           let OMPL print its informational messages
  --help              print this help

exit status: 0 exact solution found, 1 no exact solution, 2 bad arguments or input
)";

struct Options {
  std::string scene_file;
  amrrt::apps::RunRequest request;
  std::string svg_file;
  std::string json_file;
  bool verbose = false;
};

std::string planner_list() {
  std::string list;
  for (const auto& n : amrrt::apps::planner_names()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

void print_usage() { std::printf(kUsage, planner_list().c_str()); }

// Returns nullopt when --help was given.
std::optional<Options> parse_arguments(int argc, char** argv) {
  Options options;
  std::optional<unsigned> iterations;
  std::optional<double> time_limit;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw ArgumentError(arg + ": missing value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") return std::nullopt;
    if (arg == "--planner") {
      options.request.planner = value();
      amrrt::apps::require_known_planner(options.request.planner);
    } else if (arg == "--seed") {
      options.request.seed = amrrt::apps::parse_seed(value(), arg);
    } else if (arg == "--iterations") {
      iterations = static_cast<unsigned>(amrrt::apps::parse_unsigned(value(), arg, 1, 4'000'000'000u));
    } else if (arg == "--time") {
      time_limit = amrrt::apps::parse_positive_seconds(value(), arg);
    } else if (arg == "--clock") {
      const std::string clock = value();
      if (clock != "cpu" && clock != "wall")
        throw ArgumentError("--clock: '" + clock + "' is not wall or cpu");
      options.request.cpu_clock = clock == "cpu";
    } else if (arg == "--svg") {
      options.svg_file = value();
    } else if (arg == "--json") {
      options.json_file = value();
    } else if (arg == "--param") {
      const std::string assignment = value();
      const auto eq = assignment.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ArgumentError("--param: expected NAME=VALUE, got '" + assignment + "'");
      options.request.params.emplace_back(assignment.substr(0, eq), assignment.substr(eq + 1));
    } else if (arg == "--verbose") {
      options.verbose = true;
    } else if (!arg.empty() && arg[0] == '-') {
      throw ArgumentError("unknown option '" + arg + "'");
    } else if (options.scene_file.empty()) {
      options.scene_file = arg;
    } else {
      throw ArgumentError("unexpected argument '" + arg + "' (only one scene file is planned)");
    }
  }
  if (options.scene_file.empty()) throw ArgumentError("missing the scene file");
  if (iterations && time_limit) throw ArgumentError("give either --iterations or --time, not both");
  options.request.iterations = time_limit ? 0u : iterations.value_or(10000u);
  options.request.time_limit_s = time_limit.value_or(0.0);
  options.request.collect_tree = !options.svg_file.empty();
  return options;
}

void write_svg(const Options& options, const amrrt::Scene& scene, const amrrt::ReferencePath* reference,
               const amrrt::apps::RunResult& result) {
  using amrrt::SvgStyle;
  const double pixels_per_metre = 700.0 / std::max(scene.bounds.width(), scene.bounds.height());
  amrrt::SvgCanvas canvas(scene.bounds, pixels_per_metre, 30.0);
  canvas.draw_scene(scene);
  canvas.draw_tree(result.tree);
  char label[160];
  if (reference) {
    std::snprintf(label, sizeof label, "reference shortest path to the goal %.3f m", reference->length);
    canvas.draw_path(reference->waypoints, SvgStyle::line("#2563eb", 2.0, "7 5"), label,
                     amrrt::SvgLayer::Reference);
  }
  std::vector<amrrt::Vec2> path;
  for (const auto& p : result.path) path.push_back(p.position());
  if (result.solved) {
    std::snprintf(label, sizeof label, "%s %.3f m%s", result.planner.c_str(), result.path_length,
                  result.exact ? "" : " (approximate)");
    canvas.draw_path(path, SvgStyle::line("#dc2626", 2.5), label);
  }
  std::snprintf(label, sizeof label, "%s, %s, seed %u, %zu nodes, %.3f s", scene.name.c_str(),
                result.planner.c_str(), result.seed, result.nodes, result.time_s);
  canvas.draw_text({scene.bounds.min.x(), scene.bounds.max.y() + 8.0 / pixels_per_metre}, label, 15.0);
  canvas.write(options.svg_file);
}

void write_json(const Options& options, const amrrt::ReferencePath* reference,
                const amrrt::apps::RunResult& result) {
  auto doc = nlohmann::ordered_json::parse(amrrt::apps::run_result_json(result, false));
  doc["scene_file"] = options.scene_file;
  nlohmann::ordered_json reference_path = nlohmann::ordered_json::array();
  if (reference)
    for (const auto& p : reference->waypoints) reference_path.push_back({p.x(), p.y()});
  doc["reference_path"] = reference_path;
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
  };
  doc["reference_length_to_goal"] = finite(reference ? reference->length : NAN);
  doc["reference_lower_bound_to_goal"] = finite(reference ? reference->lower_bound : NAN);
  std::ofstream out(options.json_file);
  out << doc.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write '" + options.json_file + "'");
}

int run(const Options& options) {
  ompl::msg::setLogLevel(options.verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_WARN);
  const amrrt::Scene scene = amrrt::load_scene(options.scene_file);
  const auto world = std::make_shared<const amrrt::CollisionWorld>(scene);
  std::optional<amrrt::ReferencePath> reference;
  std::string reference_note;
  if (scene.robot.is_disk()) {
    reference = amrrt::reference_shortest_path(scene, *world);
    if (!reference->found) {
      reference_note = "no reference path";
      reference.reset();
    }
  } else {
    reference_note = "no reference (the reference shortest path is defined for disk robots)";
  }

  auto result = amrrt::apps::run_planner(scene, world, options.request);
  result.reference_length = reference
                                ? amrrt::apps::goal_region_optimum(reference->length, scene.goal_tolerance)
                                : std::numeric_limits<double>::quiet_NaN();

  std::printf("%s %s seed %u: ", scene.name.c_str(), result.planner.c_str(), result.seed);
  if (!result.error.empty())
    std::printf("planner failed: %s", result.error.c_str());
  else if (!result.solved)
    std::printf("no solution (%s)", result.status.c_str());
  else
    std::printf("%s solution, length %.4f m", result.exact ? "exact" : "approximate", result.path_length);
  if (result.exact && reference)
    std::printf(" (%.4f x reference optimum %.4f m)", result.path_length / result.reference_length,
                result.reference_length);
  else if (!reference_note.empty())
    std::printf(" (%s)", reference_note.c_str());
  std::printf(", %zu nodes, %llu iterations, %.3f s (CPU %.3f s)\n", result.nodes,
              static_cast<unsigned long long>(result.iterations), result.time_s, result.cpu_time_s);

  const amrrt::ReferencePath* reference_ptr = reference ? &*reference : nullptr;
  if (!options.svg_file.empty()) write_svg(options, scene, reference_ptr, result);
  if (!options.json_file.empty()) write_json(options, reference_ptr, result);
  return result.exact ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const auto options = parse_arguments(argc, argv);
    if (!options) {
      print_usage();
      return 0;
    }
    return run(*options);
  } catch (const ArgumentError& e) {
    std::fprintf(stderr, "amrrt_plan: %s\n(see amrrt_plan --help)\n", e.what());
  } catch (const amrrt::InputError& e) {
    std::fprintf(stderr, "amrrt_plan: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amrrt_plan: %s\n", e.what());
  }
  return 2;
}
