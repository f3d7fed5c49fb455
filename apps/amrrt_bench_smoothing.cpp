// amrrt_bench_smoothing: the paper's Fig. 4 (B-spline path optimization for lambda in
// {100, 50, 10}, plus the optimizer's default lambda) and its comparison with OMPL's
// PathSimplifier on the same raw paths, ending with the default's length ratio, curvature and
// clearance against PathSimplifier per scene (the target: lower max curvature, higher min
// clearance, at most 1.05 x its length, medians over seeds).
//
// Raw paths come from AM-RRT* (or OMPL's RRT*), one planner run per seed, each in a forked
// child process so that ompl::RNG::setSeed applies before any OMPL object exists (as
// `amrrt_plan --seed N` does). The child also runs OMPL's PathSimplifier on its raw path, so
// that the simplifier's own random shortcuts are seeded too. The parent then optimizes every
// raw path with BSplineOptimizer for each lambda, checks every output for collisions with an
// independent dense check, and reports medians over seeds per scene and method.
//
// With --gbench it instead times one optimization per iteration with Google Benchmark.

#include <benchmark/benchmark.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/path_optimization/path_metrics.hpp"
#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "child_process.hpp"
#include "command_line.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using amrrt::Vec2;

const char* kUsage = R"(usage: amrrt_bench_smoothing [options] [--gbench [--benchmark_...]]

Fig. 4 of the paper and the smoothing comparison, on raw paths of one planner run per seed.
  --scenes L        comma list of scene names in --scenes-dir (default bug,simple,normal,obstacle,hard)
  --scenes-dir D    directory of <name>.yaml (default the source tree's scenes/)
  --seeds N         planner seeds 1..N per scene (default 100)
  --fig4-seeds N    seeds 1..N of the Fig. 4 table on the normal scene (default 20)
  --iterations N    planner iterations per run (default 3000)
  --planner P       AMRRTstar (default) or RRTstar
  --lambdas L       comma list of lambda (default 100,50,10, the paper's); the optimizer's
                    default lambda (or --default-lambda) is always added
  --default-lambda X  the setting the summary judges (default: the optimizer's default)
  --influence D     influence distance d0 of the potential, metres (default: the optimizer's)
  --spacing S       control point spacing, metres (default: the optimizer's)
  --keep-nodes      control points at the path's nodes (Eq. 7) instead of evenly spread
  --kappa-max K     penalise curvature above K (1/m) (default: off)
  --kappa-weight W  weight w_kappa of that penalty (default: the optimizer's)
  --solvers         also compare the NLopt solvers on the normal scene (default lambda)
  --out-dir D       where results.md and fig4.svg go (default .;
                    a PNG: rsvg-convert -o fig4.png fig4.svg)
  --gbench          time BSplineOptimizer::optimize with Google Benchmark (all scenes, default
                    lambda, round-robin over the first --fig4-seeds raw paths)
  --help            this text
Exit status: 0 done, 1 failure, 2 bad arguments.
)";

struct Options {
  std::vector<std::string> scenes{"bug", "simple", "normal", "obstacle", "hard"};
  std::string scenes_dir = AMRRT_SCENES_DIR;
  int seeds = 100;
  int fig4_seeds = 20;
  unsigned iterations = 3000;
  std::string planner = "AMRRTstar";
  std::vector<double> lambdas{100.0, 50.0, 10.0};
  double default_lambda = amrrt::BSplineOptimizerOptions{}.lambda;
  bool solvers = false;
  amrrt::BSplineOptimizerOptions optimizer;
  std::string out_dir = ".";
  bool gbench = false;
  std::vector<std::string> gbench_args;  // --benchmark_* flags, passed on to Google Benchmark
};

// The option's value as a comma list of numbers in `range`.
std::vector<double> number_list(amrrt::apps::CommandLine& args, const amrrt::apps::NumberRange& range) {
  std::vector<double> numbers;
  for (const auto& item : args.list_value())
    numbers.push_back(amrrt::apps::parse_number(item, args.argument(), range));
  return numbers;
}

Options parse_arguments(amrrt::apps::CommandLine& args) {
  const auto non_negative = amrrt::apps::NumberRange::at_least(0.0);
  Options o;
  while (args.next()) {
    if (args.is("--scenes"))
      o.scenes = args.list_value();
    else if (args.is("--scenes-dir"))
      o.scenes_dir = args.value();
    else if (args.is("--seeds"))
      o.seeds = static_cast<int>(args.unsigned_value(1, 100000));
    else if (args.is("--fig4-seeds"))
      o.fig4_seeds = static_cast<int>(args.unsigned_value(1, 100000));
    else if (args.is("--iterations"))
      o.iterations = static_cast<unsigned>(args.unsigned_value(1, 100000000));
    else if (args.is("--planner"))
      o.planner = args.choice_value({"AMRRTstar", "RRTstar"});
    else if (args.is("--lambdas"))
      o.lambdas = number_list(args, non_negative);
    else if (args.is("--default-lambda"))
      o.default_lambda = args.number_value(non_negative);
    else if (args.is("--influence"))
      o.optimizer.influence_distance = args.number_value(non_negative);
    else if (args.is("--spacing"))
      o.optimizer.control_point_spacing = args.number_value(non_negative);
    else if (args.is("--keep-nodes"))
      o.optimizer.equal_control_spacing = false;
    else if (args.is("--kappa-max"))
      o.optimizer.max_curvature = args.number_value(non_negative);
    else if (args.is("--kappa-weight"))
      o.optimizer.curvature_weight = args.number_value(non_negative);
    else if (args.is("--solvers"))
      o.solvers = true;
    else if (args.is("--out-dir"))
      o.out_dir = args.value();
    else if (args.is("--gbench"))
      o.gbench = true;
    else if (args.starts_with("--benchmark_"))
      o.gbench_args.push_back(args.argument());
    else
      args.collect_positional();
  }
  if (!args.positionals().empty())
    throw amrrt::apps::ArgumentError("unexpected argument '" + args.positionals().front() + "'");
  if (o.fig4_seeds > o.seeds) o.seeds = o.fig4_seeds;
  if (std::find(o.lambdas.begin(), o.lambdas.end(), o.default_lambda) == o.lambdas.end())
    o.lambdas.push_back(o.default_lambda);
  return o;
}

// ---- one planner run in a child process ----------------------------------------------------

struct PlannedPath {
  bool solved = false;
  std::vector<Vec2> raw;
  std::vector<Vec2> ompl_smoothed;  // PathSimplifier: shortcutPath then smoothBSpline
  double ompl_time_s = 0.0;
};

std::vector<Vec2> planar_states(const ob::StateSpace& space, og::PathGeometric& path) {
  std::vector<Vec2> points;
  for (const ob::State* s : path.getStates()) points.push_back(amrrt::to_pose(space, s).position());
  return points;
}

PlannedPath plan_in_this_process(const amrrt::Scene& scene,
                                 const std::shared_ptr<const amrrt::CollisionWorld>& world,
                                 const Options& options, std::uint32_t seed) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  const ob::SpaceInformationPtr si = amrrt::make_space_information(scene, world);
  const auto& space = *si->getStateSpace();
  const ob::ProblemDefinitionPtr pdef =
      amrrt::make_problem_definition(si, scene.start, scene.goal, scene.goal_tolerance);
  ob::PlannerPtr planner;
  if (options.planner == "AMRRTstar") {
    planner = std::make_shared<amrrt::AMRRTstar>(si, world);
  } else {
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    planner = std::make_shared<og::RRTstar>(si);
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  PlannedPath out;
  const ob::PlannerStatus status = planner->solve(ob::IterationTerminationCondition(options.iterations));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return out;
  const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  if (!path) return out;
  out.solved = true;
  out.raw = planar_states(space, *path);

  og::PathGeometric smoothed(*path);
  og::PathSimplifier simplifier(si);
  const auto t0 = std::chrono::steady_clock::now();
  simplifier.shortcutPath(smoothed);   // defaults: maxSteps = states, maxEmptySteps = states,
                                       // rangeRatio 0.33, snapToVertex 0.005
  simplifier.smoothBSpline(smoothed);  // defaults: maxSteps 5, minChange machine epsilon
  out.ompl_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.ompl_smoothed = planar_states(space, smoothed);
  return out;
}

PlannedPath plan_in_child(const amrrt::Scene& scene,
                          const std::shared_ptr<const amrrt::CollisionWorld>& world, const Options& options,
                          std::uint32_t seed) {
  const auto message = amrrt::apps::run_in_child_process(
      [&] {
        const PlannedPath p = plan_in_this_process(scene, world, options, seed);
        amrrt::apps::ChildMessage m;
        m.put(p.solved, p.raw, p.ompl_smoothed, p.ompl_time_s);
        return m;
      },
      "seed " + std::to_string(seed));
  PlannedPath p;
  if (message &&
      !amrrt::apps::ChildMessageReader(*message).get(p.solved, p.raw, p.ompl_smoothed, p.ompl_time_s))
    p.solved = false;
  return p;
}

// ---- measuring outputs ---------------------------------------------------------------------

struct Sample {
  double length = NAN, min_clearance = NAN, max_curvature = NAN, time_ms = NAN;
  bool colliding = false;
  amrrt::SmoothingOutcome outcome = amrrt::SmoothingOutcome::Optimized;
  int control_points = 0;
};

// Independent collision check of an output polyline: every edge exactly.
bool polyline_collides(const amrrt::CollisionWorld& world, const std::vector<Vec2>& path) {
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec2 d = path[i] - path[i - 1];
    const double heading = std::atan2(d.y(), d.x());
    if (!world.is_motion_valid({path[i - 1].x(), path[i - 1].y(), heading},
                               {path[i].x(), path[i].y(), heading}))
      return true;
  }
  return false;
}

// Independent collision check of a curve: the footprint every 2 mm of arc length.
bool curve_collides(const amrrt::CollisionWorld& world, const amrrt::BSpline2d& spline) {
  for (double u : spline.arc_length_parameters(0.002)) {
    const Vec2 p = spline.position(u);
    if (!world.is_valid({p.x(), p.y(), spline.heading(u)})) return true;
  }
  return false;
}

Sample measure_polyline(const amrrt::CollisionWorld& world, const std::vector<Vec2>& path, double time_ms) {
  const amrrt::PathMetrics m = amrrt::compute_path_metrics(path, &world);
  Sample s;
  s.length = m.length;
  s.min_clearance = *m.min_clearance;
  s.max_curvature = m.max_curvature;
  s.time_ms = time_ms;
  s.colliding = polyline_collides(world, path);
  return s;
}

Sample optimize_and_measure(const amrrt::BSplineOptimizer& optimizer, const amrrt::CollisionWorld& world,
                            const std::vector<Vec2>& raw, amrrt::BSplineOptimizationResult* keep = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  amrrt::BSplineOptimizationResult r = optimizer.optimize(raw);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  Sample s;
  if (r.spline) {
    const amrrt::PathMetrics m =
        amrrt::compute_path_metrics(r.spline->resample(amrrt::kDefaultMetricSpacing), &world);
    s.length = m.length;
    s.min_clearance = *m.min_clearance;
    s.max_curvature = m.max_curvature;
    s.colliding = curve_collides(world, *r.spline) || polyline_collides(world, r.path);
    s.control_points = static_cast<int>(r.spline->control_points().size());
  } else {
    s = measure_polyline(world, r.path, ms);
  }
  s.time_ms = ms;
  s.outcome = r.outcome;
  if (keep) *keep = std::move(r);
  return s;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::string method;
  std::vector<Sample> samples;
};

std::string fmt(double x, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << x;
  return s.str();
}

// Shortest decimal form of a setting, e.g. 0.25, 10.
std::string label(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void write_table(std::ostream& out, const std::vector<Row>& rows) {
  out << "| method | length (m) | min clearance (m) | max curvature (1/m) | time (ms) | colliding | "
         "optimized / retried / input returned |\n|---|---|---|---|---|---|---|\n";
  for (const Row& row : rows) {
    std::vector<double> len, clr, kap, ms;
    int colliding = 0, outcomes[3] = {0, 0, 0};
    for (const Sample& s : row.samples) {
      len.push_back(s.length);
      clr.push_back(s.min_clearance);
      kap.push_back(s.max_curvature);
      ms.push_back(s.time_ms);
      colliding += s.colliding;
      ++outcomes[static_cast<int>(s.outcome)];
    }
    const bool ours = row.method.rfind("B-spline", 0) == 0;
    out << "| " << row.method << " | " << fmt(median(len), 3) << " | " << fmt(median(clr), 3) << " | "
        << fmt(median(kap), 2) << " | " << fmt(median(ms), 2) << " | " << colliding << "/"
        << row.samples.size() << " | "
        << (ours ? std::to_string(outcomes[0]) + " / " + std::to_string(outcomes[1]) + " / " +
                       std::to_string(outcomes[2])
                 : std::string("-"))
        << " |\n";
  }
}

struct SceneData {
  amrrt::Scene scene;
  std::shared_ptr<const amrrt::CollisionWorld> world;
  std::vector<PlannedPath> paths;  // solved runs only, in seed order
  int unsolved = 0;
};

SceneData plan_scene(const std::string& name, const Options& options, int seeds) {
  SceneData d;
  d.scene = amrrt::load_scene(options.scenes_dir + "/" + name + ".yaml");
  d.world = std::make_shared<amrrt::CollisionWorld>(d.scene);
  for (int seed = 1; seed <= seeds; ++seed) {
    PlannedPath p = plan_in_child(d.scene, d.world, options, static_cast<std::uint32_t>(seed));
    if (p.solved)
      d.paths.push_back(std::move(p));
    else
      ++d.unsolved;
  }
  return d;
}

// The optimizer settings of the command line and the lambda the summary judges; set once in
// main before any use.
amrrt::BSplineOptimizerOptions g_optimizer_options;
double g_default_lambda = 0.0;

std::string row_name(double lambda) {
  return "B-spline lambda=" + label(lambda) + (lambda == g_default_lambda ? " (default)" : "");
}

// The default setting against OMPL's PathSimplifier on one scene.
struct SceneSummary {
  std::string scene;
  Row ompl, bspline;  // samples of the same raw paths, in the same order
};

void write_summary(std::ostream& out, const std::vector<SceneSummary>& summaries) {
  out << "\n### Default (lambda = " << label(g_default_lambda)
      << ") against OMPL PathSimplifier (target: lower max curvature, higher min clearance, length <= 1.05 "
         "x; "
         "medians over seeds)\n\n"
         "| scene | seeds | length ratio (of medians) | median per-seed length ratio | max curvature (1/m) "
         "B-spline / "
         "OMPL | min clearance (m) B-spline / OMPL | colliding | target "
         "|\n|---|---|---|---|---|---|---|---|\n";
  int met = 0;
  for (const SceneSummary& s : summaries) {
    std::vector<double> len_b, len_o, ratio, kap_b, kap_o, clr_b, clr_o;
    int colliding = 0;
    for (size_t i = 0; i < s.bspline.samples.size(); ++i) {
      const Sample &b = s.bspline.samples[i], &o = s.ompl.samples[i];
      len_b.push_back(b.length);
      len_o.push_back(o.length);
      ratio.push_back(b.length / o.length);
      kap_b.push_back(b.max_curvature);
      kap_o.push_back(o.max_curvature);
      clr_b.push_back(b.min_clearance);
      clr_o.push_back(o.min_clearance);
      colliding += b.colliding;
    }
    const double length_ratio = median(len_b) / median(len_o);
    const bool ok = length_ratio <= 1.05 && median(ratio) <= 1.05 && median(kap_b) < median(kap_o) &&
                    median(clr_b) > median(clr_o) && colliding == 0;
    met += ok;
    out << "| " << s.scene << " | " << s.bspline.samples.size() << " | " << fmt(length_ratio, 3) << " | "
        << fmt(median(ratio), 3) << " | " << fmt(median(kap_b), 2) << " / " << fmt(median(kap_o), 2) << " | "
        << fmt(median(clr_b), 3) << " / " << fmt(median(clr_o), 3) << " | " << colliding << "/"
        << s.bspline.samples.size() << " | " << (ok ? "met" : "MISSED") << " |\n";
  }
  out << "\nTarget met on " << met << " of " << summaries.size() << " scenes.\n";
}

amrrt::BSplineOptimizerOptions optimizer_options(double lambda) {
  amrrt::BSplineOptimizerOptions o = g_optimizer_options;
  o.lambda = lambda;
  return o;
}

std::vector<Row> smoothing_rows(const SceneData& d, const std::vector<double>& lambdas, size_t max_paths) {
  std::vector<Row> rows;
  const size_t n = std::min(max_paths, d.paths.size());
  Row raw{"raw planner path", {}};
  Row ompl{"OMPL PathSimplifier", {}};
  for (size_t i = 0; i < n; ++i) {
    raw.samples.push_back(measure_polyline(*d.world, d.paths[i].raw, 0.0));
    ompl.samples.push_back(
        measure_polyline(*d.world, d.paths[i].ompl_smoothed, 1e3 * d.paths[i].ompl_time_s));
  }
  rows.push_back(raw);
  rows.push_back(ompl);
  for (double lambda : lambdas) {
    const amrrt::BSplineOptimizer optimizer(d.world, optimizer_options(lambda));
    Row row{row_name(lambda), {}};
    for (size_t i = 0; i < n; ++i)
      row.samples.push_back(optimize_and_measure(optimizer, *d.world, d.paths[i].raw));
    rows.push_back(std::move(row));
  }
  return rows;
}

void draw_fig4(const SceneData& d, const std::vector<double>& lambdas, const std::string& out_dir) {
  if (d.paths.empty()) return;
  amrrt::SvgCanvas canvas(d.scene.bounds, 100.0, 10.0);
  canvas.draw_scene(d.scene);
  canvas.draw_path(d.paths[0].raw, amrrt::SvgStyle::line("#555555", 1.5, "6 4"), "raw AM-RRT* path (seed 1)");
  canvas.draw_points(d.paths[0].raw, 2.5, amrrt::SvgStyle::filled("#555555"));
  const std::vector<std::string> colours{"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
  for (size_t i = 0; i < lambdas.size(); ++i) {
    const amrrt::BSplineOptimizer optimizer(d.world, optimizer_options(lambdas[i]));
    const auto r = optimizer.optimize(d.paths[0].raw);
    const std::vector<Vec2> curve = r.spline ? r.spline->resample(0.01) : r.path;
    canvas.draw_path(
        curve, amrrt::SvgStyle::line(colours[i % colours.size()], 2.0),
        "B-spline, lambda = " + label(lambdas[i]) + (lambdas[i] == g_default_lambda ? " (default)" : ""));
  }
  canvas.write(out_dir + "/fig4.svg");
}

void compare_solvers(std::ostream& out, const SceneData& d, size_t max_paths) {
  out << "\n### NLopt solver comparison (normal scene, lambda = " << label(g_default_lambda) << ", "
      << std::min(max_paths, d.paths.size())
      << " raw paths)\n\n| solver | median time (ms) | median final E | median evaluations | verified |\n"
         "|---|---|---|---|---|\n";
  for (auto solver : {amrrt::BSplineSolver::Lbfgs, amrrt::BSplineSolver::TruncatedNewton,
                      amrrt::BSplineSolver::Mma, amrrt::BSplineSolver::Slsqp}) {
    amrrt::BSplineOptimizerOptions o = optimizer_options(g_default_lambda);
    o.solver = solver;
    o.max_attempts = 1;
    const amrrt::BSplineOptimizer optimizer(d.world, o);
    std::vector<double> ms, energy, evals;
    int verified = 0;
    for (size_t i = 0; i < std::min(max_paths, d.paths.size()); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = optimizer.optimize(d.paths[i].raw);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      energy.push_back(r.final_energy.total);
      evals.push_back(r.evaluations);
      verified += r.spline.has_value();
    }
    out << "| " << amrrt::to_string(solver) << " | " << fmt(median(ms), 2) << " | " << fmt(median(energy), 3)
        << " | " << fmt(median(evals), 0) << " | " << verified << "/" << ms.size() << " |\n";
  }
}

// ---- Google Benchmark ----------------------------------------------------------------------

void register_benchmarks(const std::vector<SceneData>& scenes, size_t max_paths) {
  for (const SceneData& d : scenes) {
    if (d.paths.empty()) continue;
    auto optimizer = std::make_shared<amrrt::BSplineOptimizer>(d.world, optimizer_options(g_default_lambda));
    std::vector<std::vector<Vec2>> raws;
    for (size_t i = 0; i < std::min(max_paths, d.paths.size()); ++i) raws.push_back(d.paths[i].raw);
    benchmark::RegisterBenchmark(
        ("BSplineOptimize/" + d.scene.name + "/lambda" + label(g_default_lambda)).c_str(),
        [optimizer, raws](benchmark::State& state) {
          size_t next = 0;
          double control_points = 0.0;
          for (auto _ : state) {
            auto r = optimizer->optimize(raws[next]);
            benchmark::DoNotOptimize(r);
            if (r.spline) control_points += r.spline->control_points().size();
            next = (next + 1) % raws.size();
          }
          state.counters["control_points"] =
              benchmark::Counter(control_points, benchmark::Counter::kAvgIterations);
        })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(static_cast<benchmark::IterationCount>(raws.size()))
        ->Repetitions(5)
        ->ReportAggregatesOnly(true);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options options =
      amrrt::apps::parse_command_line(argc, argv, "amrrt_bench_smoothing", kUsage, parse_arguments);
  try {
    g_optimizer_options = options.optimizer;
    g_default_lambda = options.default_lambda;

    std::vector<SceneData> scenes;
    for (const std::string& name : options.scenes) {
      const auto t0 = std::chrono::steady_clock::now();
      scenes.push_back(plan_scene(name, options, options.gbench ? options.fig4_seeds : options.seeds));
      std::cerr << name << ": " << scenes.back().paths.size() << " solved, " << scenes.back().unsolved
                << " unsolved, planning took "
                << fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1)
                << " s\n";
    }

    if (options.gbench) {
      register_benchmarks(scenes, static_cast<size_t>(options.fig4_seeds));
      std::vector<std::string> gbench_argv_text{argv[0]};
      gbench_argv_text.insert(gbench_argv_text.end(), options.gbench_args.begin(), options.gbench_args.end());
      std::vector<char*> gbench_args;
      for (auto& arg : gbench_argv_text) gbench_args.push_back(arg.data());
      int gargc = static_cast<int>(gbench_args.size());
      benchmark::Initialize(&gargc, gbench_args.data());
      benchmark::RunSpecifiedBenchmarks();
      benchmark::Shutdown();
      return 0;
    }

    std::ofstream md(options.out_dir + "/results.md");
    if (!md) throw std::runtime_error("cannot write " + options.out_dir + "/results.md");
    std::ostringstream out;
    out << "Raw paths: " << options.planner << ", " << options.iterations
        << " iterations per run, one run per seed. Metrics at " << amrrt::kDefaultMetricSpacing
        << " m spacing; medians over the solved seeds; time is per call (B-spline: optimize() including "
           "verification; OMPL: shortcutPath + smoothBSpline).\n";
    for (const SceneData& d : scenes) {
      if (d.scene.name == "normal") {
        out << "\n### Fig. 4: normal scene, seeds 1-" << options.fig4_seeds << "\n\n";
        write_table(out, smoothing_rows(d, options.lambdas, static_cast<size_t>(options.fig4_seeds)));
        draw_fig4(d, options.lambdas, options.out_dir);
        if (options.solvers) compare_solvers(out, d, static_cast<size_t>(options.fig4_seeds));
      }
    }
    std::vector<SceneSummary> summaries;
    for (const SceneData& d : scenes) {
      out << "\n### " << d.scene.name << ": " << d.paths.size() << " solved seeds of " << options.seeds
          << "\n\n";
      const std::vector<Row> rows = smoothing_rows(d, options.lambdas, d.paths.size());
      write_table(out, rows);
      summaries.push_back({d.scene.name, rows[1], *std::find_if(rows.begin(), rows.end(), [](const Row& r) {
                             return r.method == row_name(g_default_lambda);
                           })});
    }
    write_summary(out, summaries);
    md << out.str();
    std::cout << out.str();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "amrrt_bench_smoothing: " << e.what() << "\n";
    return 1;
  }
}
