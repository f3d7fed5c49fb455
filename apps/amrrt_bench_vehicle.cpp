// amrrt_bench_vehicle: the paper's Table 2 and Fig. 3 (steering-constrained AM-RRT* with the
// kinematic and the 5-DOF dynamic bicycle, delta_max 45 and 30 degrees, Normal scene, 5000
// iterations), plus OMPL's control-based SST and RRT on the same models.
//
// Every planner run is one seed in a forked child process, so that ompl::RNG::setSeed applies
// before any OMPL object exists (AM-RRT* runs are then bit-identical per seed). The parent
// drives each returned path with its model end to end (drive_path: the dynamic model is
// re-simulated continuously from the start), measures it, checks it with an independent dense
// pose check, and writes medians and interquartile ranges as markdown, plus the Fig. 3 picture.

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "amrrt/path_optimization/path_metrics.hpp"
#include "amrrt/path_planning/arc_path_check.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/path_planning/vehicle_ompl.hpp"
#include "amrrt/path_planning/vehicle_planning.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "child_process.hpp"
#include "command_line.hpp"
#include "support/checked_int.hpp"
#include "vehicle_runs.hpp"

namespace {

using amrrt::Pose2;
using amrrt::Vec2;
using amrrt::VehicleModelKind;
using amrrt::apps::run_vehicle_amrrt;
using amrrt::apps::run_vehicle_control;
using amrrt::apps::VehicleRun;

const char* kUsage = R"(usage: amrrt_bench_vehicle [options]

Table 2 / Fig. 3: steering-constrained AM-RRT*, {kinematic, dynamic} x {45, 30} deg, and OMPL's SST/RRT (control).
  --scene F           scene file (default the source tree's scenes/normal.yaml)
  --seeds N           AM-RRT* seeds 1..N per configuration (default 20)
  --iterations N      AM-RRT* iterations per run (default 5000)
  --speed V           vehicle speed, m/s (default 1.0)
  --wheelbase L       kinematic wheelbase, m (default 0.33; the dynamic model is the 1:10 scale car)
  --angle-spacing H   resampling spacing of the max-angle metric, m (default 0.1)
  --control-seeds N   seeds per control-based planner and configuration (default 10; 0 skips them)
  --control-time T    seconds per control-based run (default 5)
  --markdown F        write the markdown report to F (default: none)
  --svg F             write the Fig. 3 picture to F (default: none)
  --command S         command line recorded in the report
  --help              this text
Exit status: 0 done, 1 failure, 2 bad arguments.
)";

struct Options {
  std::string scene = std::string(AMRRT_SCENES_DIR) + "/normal.yaml";
  int seeds = 20, control_seeds = 10;  // AM-RRT* seeds, control-planner seeds
  unsigned iterations = 5000;
  double speed = 1.0, wheelbase = 0.33, angle_spacing = 0.1;  // m/s, m, m
  double control_time = 5.0;                                  // s
  std::string markdown, svg, command;
};

struct Config {
  std::string name;
  VehicleModelKind model;
  double steering_deg;
};

const std::vector<Config> kConfigs = {{"45 deg kinematic", VehicleModelKind::Kinematic, 45.0},
                                      {"45 deg dynamic", VehicleModelKind::Dynamic, 45.0},
                                      {"30 deg kinematic", VehicleModelKind::Kinematic, 30.0},
                                      {"30 deg dynamic", VehicleModelKind::Dynamic, 30.0}};

amrrt::VehiclePlanningOptions vehicle_options(const Options& o, const Config& c) {
  amrrt::VehiclePlanningOptions v;
  v.model = c.model;
  v.speed = o.speed;
  v.kinematic.wheelbase = o.wheelbase;
  v.kinematic.max_steering = c.steering_deg * M_PI / 180.0;
  v.dynamic = amrrt::DynamicBicycleParams::scale_car();
  v.dynamic.max_steering = c.steering_deg * M_PI / 180.0;
  return v;
}

// The model's curvature limit, 1/m: tan(delta_max) / L (kinematic), the steady-state curvature
// at delta_max (dynamic; below tan(delta_max) / L for this understeering linear-tyre car).
double curvature_limit(const amrrt::VehiclePlanningOptions& v) {
  if (v.model == VehicleModelKind::Kinematic) return v.kinematic.max_curvature();
  return amrrt::dynamic_steady_state_curvature(v.dynamic, v.speed, v.dynamic.max_steering);
}

// ---- one run, in a child process ------------------------------------------------------------

// Runs one seed of `run` (a callable returning a VehicleRun) in a child process.
template <class Run>
VehicleRun run_in_child(std::uint32_t seed, const Run& run) {
  const auto message = amrrt::apps::run_in_child_process(
      [&] {
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        ompl::RNG::setSeed(seed);
        const VehicleRun r = run();
        amrrt::apps::ChildMessage m;
        m.put(r.solved, r.time_s, r.nodes, r.states);
        return m;
      },
      "seed " + std::to_string(seed));
  VehicleRun r;
  if (message && !amrrt::apps::ChildMessageReader(*message).get(r.solved, r.time_s, r.nodes, r.states))
    r.solved = false;
  return r;
}

// ---- measuring ----------------------------------------------------------------------------

struct Measured {
  bool solved = false, feasible = false, collision_free = false, dense_free = false, within_limit = false;
  double time_s = NAN, nodes = NAN, length = NAN, max_angle_deg = NAN, max_curvature = NAN;
  double planned_curvature = NAN;  // AM-RRT*: largest |kappa| of the Dubins edges (the planned path)
  std::vector<Vec2> positions;
};

// Independent check: every pose of the driven polyline and poses every 2 mm between them.
bool dense_collision_free(const amrrt::CollisionWorld& world, const std::vector<Pose2>& poses) {
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    const Pose2& a = poses[i];
    const Pose2& b = poses[i + 1];
    const int n =
        std::max(1, amrrt::detail::checked_int(std::ceil((b.position() - a.position()).norm() / 0.002),
                                               "amrrt_bench_vehicle: n"));
    const double turn = amrrt::wrap_angle(b.heading - a.heading);
    for (int k = 0; k < n; ++k) {
      const double u = static_cast<double>(k) / n;
      const Vec2 p = (1 - u) * a.position() + u * b.position();
      if (!world.is_valid(Pose2{p.x(), p.y(), a.heading + u * turn})) return false;
    }
  }
  return poses.empty() || world.is_valid(poses.back());
}

Measured measure(const amrrt::CollisionWorld& world, const amrrt::VehiclePlanningOptions& v,
                 const VehicleRun& r, bool drive_tree_states, double angle_spacing) {
  Measured m;
  m.time_s = r.time_s;
  m.nodes = r.nodes;
  if (!r.solved || r.states.size() < 2) return m;
  m.solved = true;
  std::vector<Pose2> poses;
  if (drive_tree_states) {
    const amrrt::DrivenPath driven = amrrt::drive_path(world, v, r.states);
    poses = driven.poses;
    m.planned_curvature = 0.0;
    for (const amrrt::ArcSegment& piece : driven.reference)
      m.planned_curvature = std::max(m.planned_curvature, std::abs(piece.curvature));
    m.feasible = driven.feasible;
    m.collision_free = driven.collision_free;
  } else {
    poses = r.states;   // control planners: the propagated states are the drive
    m.feasible = true;  // controls are within their bounds by construction
    m.collision_free = amrrt::check_pose_polyline(world, poses, v.max_chord_margin);
  }
  m.dense_free = dense_collision_free(world, poses);
  // A drive that was aborted (tracking bound exceeded) has no complete path to measure.
  if (!m.feasible) return m;
  for (const Pose2& p : poses) m.positions.push_back(p.position());
  const amrrt::PathMetrics angle = amrrt::compute_path_metrics(m.positions, nullptr, angle_spacing);
  const amrrt::PathMetrics curvature =
      amrrt::compute_path_metrics(m.positions, nullptr, amrrt::kDefaultMetricSpacing);
  m.length = angle.length;
  m.max_angle_deg = angle.max_heading_change * 180.0 / M_PI;
  m.max_curvature = curvature.max_curvature;
  // The planned path (AM-RRT*: the Dubins edges; control planners: the propagated states) must
  // stay within the model's limit; 2% allows for the resampling of a polyline.
  m.within_limit = std::isfinite(m.planned_curvature)
                       ? m.planned_curvature <= curvature_limit(v) * (1.0 + 1e-9)
                       : m.max_curvature <= curvature_limit(v) * 1.02;
  return m;
}

struct Stat {
  double median = NAN, q1 = NAN, q3 = NAN;
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = amrrt::detail::checked_size(std::floor(pos), "quantile rank");
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

Stat stat_of(const std::vector<Measured>& runs, double Measured::*field, bool solved_only) {
  std::vector<double> values;
  for (const Measured& m : runs)
    if ((!solved_only || m.solved) && std::isfinite(m.*field)) values.push_back(m.*field);
  if (values.empty()) return {};
  return {quantile(values, 0.5), quantile(values, 0.25), quantile(values, 0.75)};
}

std::string cell(const Stat& s, int precision) {
  if (!std::isfinite(s.median)) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(precision) << s.median << " [" << s.q1 << ", " << s.q3 << "]";
  return o.str();
}

struct Row {
  std::string method;
  amrrt::VehiclePlanningOptions vehicle;
  std::vector<Measured> runs;
  std::size_t median_run = 0;  // the solved run whose length is nearest the median (for Fig. 3)
};

int count(const std::vector<Measured>& runs, bool Measured::*flag) {
  return static_cast<int>(
      std::count_if(runs.begin(), runs.end(), [flag](const Measured& m) { return m.*flag; }));
}

std::string machine() {
  struct utsname u {};
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  ::uname(&u);
  return cpu + ", " + std::to_string(::sysconf(_SC_NPROCESSORS_ONLN)) + " cores, " + u.sysname + " " +
         u.release;
}

Options parse_arguments(amrrt::apps::CommandLine& args) {
  using amrrt::apps::NumberRange;
  Options o;
  while (args.next()) {
    if (args.is("--scene"))
      o.scene = args.value();
    else if (args.is("--seeds"))
      o.seeds = static_cast<int>(args.unsigned_value(1, 100000));
    else if (args.is("--iterations"))
      o.iterations = static_cast<unsigned>(args.unsigned_value(1, 100000000));
    else if (args.is("--speed"))
      o.speed = args.number_value(NumberRange::above(0.0));
    else if (args.is("--wheelbase"))
      o.wheelbase = args.number_value(NumberRange::above(0.0));
    else if (args.is("--angle-spacing"))
      o.angle_spacing = args.number_value(NumberRange::above(0.0));
    else if (args.is("--control-seeds"))
      o.control_seeds = static_cast<int>(args.unsigned_value(0, 100000));
    else if (args.is("--control-time"))
      o.control_time = args.seconds_value();
    else if (args.is("--markdown"))
      o.markdown = args.value();
    else if (args.is("--svg"))
      o.svg = args.value();
    else if (args.is("--command"))
      o.command = args.value();
    else
      args.collect_positional();
  }
  if (!args.positionals().empty())
    throw amrrt::apps::ArgumentError("unexpected argument '" + args.positionals().front() + "'");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o =
      amrrt::apps::parse_command_line(argc, argv, "amrrt_bench_vehicle", kUsage, parse_arguments);
  try {
    const amrrt::Scene scene = amrrt::load_scene(o.scene);
    const auto world = std::make_shared<const amrrt::CollisionWorld>(scene);
    std::vector<Row> rows;
    for (const Config& c : kConfigs) {
      Row row{"AM-RRT* " + c.name, vehicle_options(o, c), {}, 0};
      for (int seed = 1; seed <= o.seeds; ++seed) {
        const VehicleRun r = run_in_child(static_cast<std::uint32_t>(seed), [&] {
          return run_vehicle_amrrt(scene, world, row.vehicle, o.iterations);
        });
        row.runs.push_back(measure(*world, row.vehicle, r, true, o.angle_spacing));
        const Measured& m = row.runs.back();
        std::cerr << row.method << " seed " << seed << ": " << (m.solved ? "solved" : "UNSOLVED")
                  << " t=" << m.time_s << " s nodes=" << m.nodes << " length=" << m.length
                  << " angle=" << m.max_angle_deg << " kappa=" << m.max_curvature
                  << (m.collision_free && m.dense_free ? "" : " COLLIDING")
                  << (m.feasible ? "" : " INFEASIBLE") << "\n";
      }
      rows.push_back(std::move(row));
    }
    for (const std::string planner : {"SST", "RRT"}) {
      if (o.control_seeds == 0) break;
      for (const Config& c : kConfigs) {
        Row row{"OMPL control " + planner + " " + c.name, vehicle_options(o, c), {}, 0};
        for (int seed = 1; seed <= o.control_seeds; ++seed) {
          const VehicleRun r = run_in_child(static_cast<std::uint32_t>(seed), [&] {
            return run_vehicle_control(scene, world, row.vehicle, planner, o.control_time);
          });
          row.runs.push_back(measure(*world, row.vehicle, r, false, o.angle_spacing));
          const Measured& m = row.runs.back();
          std::cerr << row.method << " seed " << seed << ": " << (m.solved ? "solved" : "unsolved")
                    << " length=" << m.length << " angle=" << m.max_angle_deg << " kappa=" << m.max_curvature
                    << (m.solved && !(m.collision_free && m.dense_free) ? " COLLIDING" : "") << "\n";
        }
        rows.push_back(std::move(row));
      }
    }
    for (Row& row : rows) {
      const Stat length = stat_of(row.runs, &Measured::length, true);
      double best = INFINITY;
      for (std::size_t i = 0; i < row.runs.size(); ++i)
        if (row.runs[i].solved && std::abs(row.runs[i].length - length.median) < best)
          best = std::abs(row.runs[i].length - length.median), row.median_run = i;
    }

    std::ostringstream md;
    std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    md << "## Table 2: kinematic vs dynamic model, Normal scene\n\n"
       << "Measured " << date << " on " << machine() << ", Release build.\n\n"
       << "Command: `" << (o.command.empty() ? "amrrt_bench_vehicle" : o.command) << "`\n\n"
       << "Scene `" << scene.name << "` (" << scene.bounds.width() << " x " << scene.bounds.height()
       << " m, disk robot r = " << scene.robot.radius << " m), speed " << o.speed
       << " m/s, kinematic wheelbase " << o.wheelbase
       << " m, dynamic model `DynamicBicycleParams::scale_car()`. AM-RRT*: " << o.iterations
       << " iterations, seeds 1.." << o.seeds << ". OMPL control planners: " << o.control_time
       << " s per run, seeds 1.." << o.control_seeds << ".\n\n"
       << "Each cell: median [first quartile, third quartile] over the solved runs. Time: wall time of "
          "solve(). "
       << "Nodes: tree size at the end. Length, maximum angle and maximum curvature are measured on the path "
       << "as driven by the model (kinematic: the Dubins edges; dynamic: the RK4 track re-simulated end to "
          "end; "
       << "control planners: their propagated states). Maximum angle: largest heading change between "
          "consecutive "
       << "segments of the path resampled every " << o.angle_spacing
       << " m; maximum curvature: largest Menger "
       << "curvature of the path resampled every " << amrrt::kDefaultMetricSpacing << " m "
       << "(path_metrics.hpp). Planned curvature: largest |kappa| of the Dubins edges. Limit: "
          "tan(delta_max)/L "
       << "for the kinematic model, the rear axle's steady-state curvature at delta_max for the dynamic one "
       << "(smaller than tan(delta_max)/L). The last column checks the planned curvature (AM-RRT*) or the "
          "driven "
       << "one (control planners, 2% resampling tolerance) against the limit.\n\n"
       << "| Method | Time (s) | Nodes | Path length (m) | Max angle (deg) | Max curvature, driven (1/m) | "
          "Max curvature, planned (1/m) | Limit (1/m) | Planning radius (m) | Solved | Feasible, "
          "collision-free | "
          "Curvature within limit (of feasible) |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& row : rows) {
      const bool tree = row.method.rfind("AM-RRT*", 0) == 0;
      std::ostringstream radius;
      radius << std::fixed << std::setprecision(3) << amrrt::planning_turning_radius(row.vehicle);
      int ok = 0;
      for (const Measured& m : row.runs) ok += m.solved && m.feasible && m.collision_free && m.dense_free;
      std::ostringstream limit;
      limit << std::fixed << std::setprecision(3) << curvature_limit(row.vehicle);
      md << "| " << row.method << " | " << cell(stat_of(row.runs, &Measured::time_s, false), 2) << " | "
         << cell(stat_of(row.runs, &Measured::nodes, false), 0) << " | "
         << cell(stat_of(row.runs, &Measured::length, true), 3) << " | "
         << cell(stat_of(row.runs, &Measured::max_angle_deg, true), 1) << " | "
         << cell(stat_of(row.runs, &Measured::max_curvature, true), 3) << " | "
         << cell(stat_of(row.runs, &Measured::planned_curvature, true), 3) << " | " << limit.str() << " | "
         << (tree ? radius.str() : "-") << " | " << count(row.runs, &Measured::solved) << "/"
         << row.runs.size() << " | " << ok << "/" << count(row.runs, &Measured::solved) << " | "
         << count(row.runs, &Measured::within_limit) << "/" << count(row.runs, &Measured::feasible) << " |\n";
    }
    // The must-show comparisons, computed from the AM-RRT* rows.
    const auto median_of = [&](std::size_t i, double Measured::*f) {
      return stat_of(rows[i].runs, f, true).median;
    };
    md << "\nChecks (AM-RRT* rows, medians):\n\n"
       << "- 30 deg max angle below 45 deg: kinematic " << median_of(2, &Measured::max_angle_deg) << " < "
       << median_of(0, &Measured::max_angle_deg) << ": "
       << (median_of(2, &Measured::max_angle_deg) < median_of(0, &Measured::max_angle_deg) ? "yes" : "NO")
       << "; dynamic " << median_of(3, &Measured::max_angle_deg) << " < "
       << median_of(1, &Measured::max_angle_deg) << ": "
       << (median_of(3, &Measured::max_angle_deg) < median_of(1, &Measured::max_angle_deg) ? "yes" : "NO")
       << ".\n";
    for (const std::size_t k : {0u, 2u}) {
      const double ratio = median_of(k + 1, &Measured::length) / median_of(k, &Measured::length);
      md << "- dynamic / kinematic median length at " << kConfigs[k].steering_deg
         << " deg: " << std::setprecision(4) << ratio << (ratio <= 1.1 ? " (<= 1.1)" : " (ABOVE 1.1)")
         << ".\n";
    }
    int all = 0, within = 0;
    for (std::size_t i = 0; i < 4; ++i)
      all += count(rows[i].runs, &Measured::feasible), within += count(rows[i].runs, &Measured::within_limit);
    md << "- planned maximum curvature within the model's limit: " << within << " of " << all
       << " planned paths whose drive completed (runs whose end-to-end re-simulation left the tracking bound "
          "are "
          "not measured; see the Feasible column).\n";
    std::cout << md.str();
    if (!o.markdown.empty()) {
      std::ofstream f(o.markdown);
      if (!f) throw std::runtime_error("cannot write " + o.markdown);
      f << md.str();
    }
    if (!o.svg.empty()) {
      amrrt::SvgCanvas canvas(scene.bounds, 100.0, 10.0);
      canvas.draw_scene(scene);
      const char* colours[4] = {"#d62728", "#1f77b4", "#ff7f0e", "#2ca02c"};
      const char* dashes[4] = {"", "", "6 3", "6 3"};
      for (std::size_t i = 0; i < 4 && i < rows.size(); ++i) {
        const Row& row = rows[i];
        if (row.runs.empty() || !row.runs[row.median_run].solved) continue;
        canvas.draw_path(row.runs[row.median_run].positions,
                         amrrt::SvgStyle::line(colours[i], 2.0, dashes[i]),
                         kConfigs[i].name + " (seed " + std::to_string(row.median_run + 1) + ")");
      }
      canvas.write(o.svg);
    }
  } catch (const std::exception& e) {
    std::cerr << "amrrt_bench_vehicle: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
