// amrrt_plan: plans one scene with one planner and writes what happened: a one-line summary
// on stdout, an SVG picture and a JSON result (schema: docs/plan-result-schema.md).
//
// Exit codes: 0 an exact solution was found, 1 none was (or the planner failed),
// 2 bad arguments or input files.

#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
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
#include "command_line.hpp"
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
  --no-reference      skip the reference shortest path (no "x reference optimum" figure)
  --reference-time S  time limit of the reference shortest path, seconds, on --clock (default:
                      --time when given, else 10); never more than --time, so a timed run
                      plans for at most twice --time in all; past the limit the run goes on
                      without a reference (JSON reference_status "cut")
  --json FILE         write the result as JSON
  --param NAME=VALUE  set a planner parameter by its OMPL name (repeatable), e.g.
                      --param range=0.5 --param attraction_probability=0
  --verbose           let OMPL print its informational messages
  --help              print this help

exit status: 0 solved (an exact solution), 1 no solution or unsafe (none, or only an
approximate one), 2 bad arguments or input (or another error)
)";

struct Options {
  std::string scene_file;
  amrrt::apps::RunRequest request;
  std::string svg_file;
  std::string json_file;
  bool verbose = false;
  bool reference = true;
  double reference_time_s = 10.0;  // what the reference path may take, after the --time cap
};

// The reference path's own limit without --time, seconds.
constexpr double kDefaultReferenceTime = 10.0;

std::string usage() {
  std::string planners;
  for (const auto& n : amrrt::apps::planner_names()) planners += (planners.empty() ? "" : ", ") + n;
  std::string text = kUsage;
  return text.replace(text.find("%s"), 2, planners);
}

Options parse_arguments(amrrt::apps::CommandLine& args) {
  Options options;
  std::optional<unsigned> iterations;
  std::optional<double> time_limit, reference_time;
  while (args.next()) {
    if (args.is("--planner")) {
      options.request.planner = args.value();
      amrrt::apps::require_known_planner(options.request.planner);
    } else if (args.is("--seed")) {
      options.request.seed = args.seed_value();
    } else if (args.is("--iterations")) {
      iterations = static_cast<unsigned>(args.unsigned_value(1, 4'000'000'000u));
    } else if (args.is("--time")) {
      time_limit = args.seconds_value();
    } else if (args.is("--clock")) {
      options.request.cpu_clock = args.choice_value({"wall", "cpu"}) == "cpu";
    } else if (args.is("--svg")) {
      options.svg_file = args.value();
    } else if (args.is("--json")) {
      options.json_file = args.value();
    } else if (args.is("--param")) {
      const std::string assignment = args.value();
      const auto eq = assignment.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ArgumentError("--param: expected NAME=VALUE, got '" + assignment + "'");
      options.request.params.emplace_back(assignment.substr(0, eq), assignment.substr(eq + 1));
    } else if (args.is("--no-reference")) {
      options.reference = false;
    } else if (args.is("--reference-time")) {
      reference_time = args.seconds_value();
    } else if (args.is("--verbose")) {
      options.verbose = true;
    } else {
      args.collect_positional();
    }
  }
  if (args.positionals().empty()) throw ArgumentError("missing the scene file");
  if (args.positionals().size() > 1)
    throw ArgumentError("unexpected argument '" + args.positionals()[1] +
                        "' (only one scene file is planned)");
  options.scene_file = args.positionals().front();
  if (iterations && time_limit) throw ArgumentError("give either --iterations or --time, not both");
  options.request.iterations = time_limit ? 0u : iterations.value_or(10000u);
  options.request.time_limit_s = time_limit.value_or(0.0);
  // The reference path is measured on the run's budget: it may take no more than the planner.
  options.reference_time_s = std::min(reference_time.value_or(kDefaultReferenceTime),
                                      time_limit.value_or(std::numeric_limits<double>::infinity()));
  options.request.collect_tree = !options.svg_file.empty();
  return options;
}

/// The reference path as the run measured it: the path when found, else a note and a status.
struct Reference {
  std::optional<amrrt::ReferencePath> path;
  std::string note;
  const char* status = "found";  // JSON reference_status
  double seconds = 0.0;          // on the run's clock
};

// The run's clock: wall (steady), or with --clock cpu this process's CPU time.
amrrt::StopCondition::Clock::time_point run_clock_now(bool cpu_clock) {
  return cpu_clock ? amrrt::apps::process_cpu_now() : amrrt::StopCondition::Clock::now();
}

Reference compute_reference(const Options& options, const amrrt::Scene& scene,
                            const amrrt::CollisionWorld& world) {
  Reference r;
  if (!options.reference) {
    r.note = "reference skipped";
    r.status = "skipped";
    return r;
  }
  if (!scene.robot.is_disk()) {
    r.note = "no reference (the reference shortest path is defined for disk robots)";
    r.status = "not_disk";
    return r;
  }
  amrrt::ReferenceOptions reference_options;
  reference_options.time_limit_s = options.reference_time_s;
  const bool cpu = options.request.cpu_clock;
  reference_options.stop.clock = [cpu] { return run_clock_now(cpu); };
  const auto start = run_clock_now(cpu);
  r.path = amrrt::reference_shortest_path(scene, world, reference_options);
  r.seconds = std::chrono::duration<double>(run_clock_now(cpu) - start).count();
  if (!r.path->found) {
    char note[128];
    std::snprintf(note, sizeof note, "reference path cut at its limit of %g s%s", options.reference_time_s,
                  options.request.time_limit_s > 0.0 ? ", from --time" : "");
    r.note = r.path->timed_out ? note : "no reference path";
    r.status = r.path->timed_out ? "cut" : "none";
    r.path.reset();
  }
  return r;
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

void write_json(const Options& options, const Reference& measured, const amrrt::apps::RunResult& result) {
  const amrrt::ReferencePath* reference = measured.path ? &*measured.path : nullptr;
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
  doc["reference_status"] = measured.status;
  doc["reference_time_limit_s"] = options.reference_time_s;
  doc["reference_time_s"] = measured.seconds;
  std::ofstream out(options.json_file);
  out << doc.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write '" + options.json_file + "'");
}

int run(const Options& options) {
  ompl::msg::setLogLevel(options.verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_WARN);
  const amrrt::Scene scene = amrrt::load_scene(options.scene_file);
  // OMPL's goal test is strict (distance < tolerance), so a start on the goal would never count as
  // solved; the answer is known without planning.
  const double start_to_goal = (scene.start.position() - scene.goal.position()).norm();
  if (start_to_goal <= scene.goal_tolerance) {
    std::printf(
        "%s: the start lies in the goal region (%.4g m from the goal, tolerance %.4g m): solved "
        "without planning, path length 0 m (no files written)\n",
        scene.name.c_str(), start_to_goal, scene.goal_tolerance);
    return 0;
  }
  const auto world = std::make_shared<const amrrt::CollisionWorld>(scene);
  const Reference measured = compute_reference(options, scene, *world);
  const std::optional<amrrt::ReferencePath>& reference = measured.path;
  const std::string& reference_note = measured.note;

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
  // A goal region reaching the start has optimum 0 m: no ratio then.
  if (result.exact && reference && result.reference_length > 0.0)
    std::printf(" (%.4f x reference optimum %.4f m)", result.path_length / result.reference_length,
                result.reference_length);
  else if (result.exact && reference)
    std::printf(" (reference optimum 0 m: the start lies in the goal region)");
  else if (!reference_note.empty())
    std::printf(" (%s)", reference_note.c_str());
  std::printf(", %zu nodes, %llu iterations, %.3f s (CPU %.3f s)\n", result.nodes,
              static_cast<unsigned long long>(result.iterations), result.time_s, result.cpu_time_s);

  const amrrt::ReferencePath* reference_ptr = reference ? &*reference : nullptr;
  if (!options.svg_file.empty()) write_svg(options, scene, reference_ptr, result);
  if (!options.json_file.empty()) write_json(options, measured, result);
  return result.exact ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = amrrt::apps::parse_command_line(argc, argv, "amrrt_plan", usage(), parse_arguments);
  try {
    return run(options);
  } catch (const ArgumentError& e) {  // a --param the planner does not have shows only now
    std::fprintf(stderr, "amrrt_plan: %s\n(see amrrt_plan --help)\n", e.what());
  } catch (const amrrt::InputError& e) {
    std::fprintf(stderr, "amrrt_plan: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amrrt_plan: %s\n", e.what());
  }
  return 2;
}
