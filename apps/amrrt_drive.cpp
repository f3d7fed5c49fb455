// amrrt_drive: the paper's on-site drive (Fig. 6-7) as a closed-loop simulation with replanning
// at 10 Hz through amrrt::Replanner, tracked by the library's ArcPathTracker (drive_simulation.hpp). Writes
// the speed-over-time plot with the stages marked, the driven trajectory over the map, and a JSON log; exits
// 1 unless the drive met every check.
#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amrrt/pipeline/logging.hpp"
#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "command_line.hpp"
#include "drive_simulation.hpp"
#include "support/checked_int.hpp"

namespace {

using namespace amrrt;
using namespace amrrt::drive;

constexpr const char* kUsage = R"(usage: amrrt_drive [COURSE.yaml] [options]

Simulates the on-site test of the paper on a ring road (default scenes/drive_course.yaml): a
passenger car (5-DOF dynamic bicycle) drives at 7 km/h behind a slower car (4 km/h, predicted at
constant velocity), follows it while the adjacent lane is closed, overtakes when it is free, returns
to the target speed, turns and stops at the goal. Every 0.1 s amrrt::Replanner gets the ego state and
the predictions and returns the trajectory (the path around the slow car is its decision); the
library's path tracker (ArcPathTracker) steers along it, a speed controller follows its v(t).

Checks (an oracle independent of the planner: dense samples of the car's rectangle against every
obstacle's true shape at each 5 ms step): goal reached, no collision, gap to the other car >= d_danger,
speed <= v_max. The summary adds the overtaking time and the Replanner calls' CPU time.

options:
  --fig7 FILE     speed over time with the stages marked (default docs/images/fig7_speed.svg)
  --fig6 FILE     driven trajectory over the map (default docs/images/fig6_drive.svg)
  --log FILE      JSON log, decimated to 0.5 s (default docs/drive-log.json)
  --seed N        AM-RRT* / s-t RRT seed, >= 1 (default 1)
  --budget S      seconds of wall time per Replanner call, its deadline (default 0.1)
  --around S      seconds of it the search for a way around a slow car may take (default 0.05)
  --help          this text

exit status: 0 solved (every check met), 1 no solution or unsafe (a check failed),
2 bad arguments or input (or another error)
)";

struct Options {
  std::string course = "scenes/drive_course.yaml";
  std::string fig7 = "docs/images/fig7_speed.svg", fig6 = "docs/images/fig6_drive.svg",
              log = "docs/drive-log.json";
  std::uint32_t seed = 1;
  double budget = 0.1;
  double around = 0.05;
};

Options parse_arguments(apps::CommandLine& args) {
  Options o;
  while (args.next()) {
    if (args.is("--fig7"))
      o.fig7 = args.value();
    else if (args.is("--fig6"))
      o.fig6 = args.value();
    else if (args.is("--log"))
      o.log = args.value();
    else if (args.is("--seed"))
      o.seed = args.seed_value();
    else if (args.is("--budget"))
      o.budget = args.seconds_value();
    else if (args.is("--around"))
      o.around = args.seconds_value();
    else
      args.collect_positional();
  }
  if (args.positionals().size() > 1) throw apps::ArgumentError("only one course");
  if (!args.positionals().empty()) o.course = args.positionals().front();
  return o;
}

const char* phase_colour(Phase p) {
  switch (p) {
    case Phase::Cruise:
      return "#cfe8cf";
    case Phase::Follow:
      return "#f6d6a8";
    case Phase::Overtake:
      return "#c9d8f0";
    case Phase::Turn:
      return "#e6cdee";
    case Phase::Stop:
      return "#f2c4c4";
  }
  return "#ffffff";
}

void ensure_parent(const std::string& file) {
  const auto parent = std::filesystem::path(file).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

void write_fig7(const std::string& file, const DriveResult& r, const DriveConfig& c) {
  const double t1 = std::max(r.time, 1.0);
  const double v_top = c.speed_limit * 3.6 + 1.5;
  SvgPlot plot({0.0, t1}, {0.0, v_top}, "t (s)", "v (km/h)", "closed-loop drive: speed and stages", 900, 420);
  // Stage bands, merged over consecutive cycles of the same phase.
  std::vector<bool> labelled(5, false);
  for (size_t i = 0; i < r.cycles.size();) {
    size_t j = i;
    while (j + 1 < r.cycles.size() && r.cycles[j + 1].phase == r.cycles[i].phase) ++j;
    const double a = r.cycles[i].t, b = j + 1 < r.cycles.size() ? r.cycles[j + 1].t : r.time;
    const Phase p = r.cycles[i].phase;
    const auto id = static_cast<size_t>(p);
    plot.add_polygon({Vec2(a, 0), Vec2(b, 0), Vec2(b, v_top), Vec2(a, v_top)},
                     SvgStyle::filled(phase_colour(p), 0.8), labelled[id] ? "" : "stage: " + to_string(p));
    labelled[id] = true;
    i = j + 1;
  }
  plot.add_polyline({Vec2(0, c.speed_limit * 3.6), Vec2(t1, c.speed_limit * 3.6)},
                    SvgStyle::line("#555555", 1.0, "2 3"), "v_max 8 km/h");
  plot.add_polyline({Vec2(0, c.target_speed * 3.6), Vec2(t1, c.target_speed * 3.6)},
                    SvgStyle::line("#2ca02c", 1.0, "6 3"), "target 7 km/h");
  std::vector<Vec2> v, lead_v, planned;
  for (size_t i = 0; i < r.cycles.size(); ++i) {
    v.emplace_back(r.cycles[i].t, r.cycles[i].v * 3.6);
    planned.emplace_back(r.cycles[i].t, r.cycles[i].planned_v * 3.6);
    if (i > 0) {
      const double d = (r.cycles[i].lead.position() - r.cycles[i - 1].lead.position()).norm();
      lead_v.emplace_back(r.cycles[i].t, d / (r.cycles[i].t - r.cycles[i - 1].t) * 3.6);
    }
  }
  plot.add_polyline(lead_v, SvgStyle::line("#7f7f7f", 1.5, "4 2"), "other car");
  plot.add_polyline(planned, SvgStyle::line("#1f77b4", 1.0), "planned v (next cycle)");
  plot.add_polyline(v, SvgStyle::line("#d62728", 2.4), "ego v");
  plot.write(file);
}

void write_fig6(const std::string& file, const Scene& course, const DriveResult& r) {
  SvgCanvas canvas(course.bounds, 9.0);
  canvas.draw_scene(course, 0.0, 0.0);
  for (size_t i = 0; i < r.planned_paths.size(); ++i)
    canvas.draw_path(r.planned_paths[i], SvgStyle::line("#1f77b4", 0.8, "3 2"),
                     i == 0 ? "new paths of the Replanner (rear axle)" : "");
  std::vector<Vec2> ego, lead;
  for (const CycleRecord& c : r.cycles) ego.push_back(c.ego.position()), lead.push_back(c.lead.position());
  canvas.draw_path(lead, SvgStyle::line("#7f7f7f", 2.0), "other car (driven)");
  canvas.draw_path(ego, SvgStyle::line("#d62728", 2.2), "ego (driven)");
  // Footprints every 5 s, the other car's in grey.
  for (size_t i = 0; i < r.cycles.size(); i += 50) {
    canvas.draw_shape(course.robot.at(r.cycles[i].ego), SvgStyle::filled("#d62728", 0.35, "#d62728", 0.8));
    canvas.draw_shape(course.dynamic_obstacles[0].footprint.at(r.cycles[i].lead),
                      SvgStyle::filled("#7f7f7f", 0.35, "#555555", 0.8));
    canvas.draw_text(r.cycles[i].ego.position() + Vec2(-1.0, 2.6),
                     std::to_string(static_cast<int>(r.cycles[i].t)) + " s", 10.0, "#d62728");
  }
  canvas.write(file);
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  // Nearest rank, at least the first (q = 0 gave rank 0 - 1: the largest value).
  const size_t rank =
      amrrt::detail::checked_size(std::ceil(q * static_cast<double>(values.size())), "percentile rank");
  return values[std::min(std::max<size_t>(rank, 1), values.size()) - 1];
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = apps::parse_command_line(argc, argv, "amrrt_drive", kUsage, parse_arguments);
  set_log_level(LogLevel::Warning);  // OMPL's progress messages would drown the summary
  return apps::run_tool("amrrt_drive", [&] {
    const Scene course = load_scene(o.course);
    DriveConfig config;
    config.seed = o.seed;
    config.cycle_budget = o.budget;
    config.around_budget = o.around;
    const DriveResult r = run_drive(course, load_motion_planner_config(o.course), config);

    std::vector<double> wall, cpu;
    for (const CycleRecord& c : r.cycles)
      wall.push_back(c.planning.wall_ms), cpu.push_back(c.planning.cpu_ms);
    std::vector<std::string> order;
    for (const CycleRecord& c : r.cycles)
      if (order.empty() || order.back() != to_string(c.phase)) order.push_back(to_string(c.phase));
    std::map<std::string, int> statuses;
    for (const CycleRecord& c : r.cycles) ++statuses[c.status];
    const bool gap_ok = r.min_gap >= config.danger_distance;
    const bool speed_ok = r.max_speed <= config.speed_limit + 1e-6;
    std::cout << o.course << ": " << (r.reached_goal ? "goal reached" : "goal NOT reached") << " after "
              << r.time << " s; collision (oracle): "
              << (r.collision ? "YES, " + r.collision_with + " at " + std::to_string(r.collision_time) + " s"
                              : std::string("no"))
              << "; min gap to the other car " << r.min_gap << " m (d_danger " << config.danger_distance
              << " m" << (gap_ok ? "" : ", VIOLATED") << "); top speed " << r.max_speed * 3.6
              << " km/h (limit " << config.speed_limit * 3.6 << (speed_ok ? "" : ", VIOLATED")
              << ")\n  overtook: "
              << (r.overtake_time >= 0.0 ? "yes, at " + std::to_string(r.overtake_time) + " s"
                                         : std::string("no"))
              << "\n  stages:";
    for (const std::string& s : order) std::cout << " " << s;
    std::cout << "\n  Replanner statuses:";
    for (const auto& [status, n] : statuses) std::cout << " " << status << " " << n;
    std::cout << "; new paths " << r.path_replans << "\n"
              << "  Replanner calls: " << r.cycles.size() << ", CPU median " << percentile(cpu, 0.5)
              << " ms, p95 " << percentile(cpu, 0.95) << " ms, max " << percentile(cpu, 1.0)
              << " ms; wall median " << percentile(wall, 0.5) << " ms, p95 " << percentile(wall, 0.95)
              << " ms, max " << percentile(wall, 1.0) << " ms (budget " << o.budget * 1e3 << " ms)\n";

    ensure_parent(o.fig7);
    write_fig7(o.fig7, r, config);
    ensure_parent(o.fig6);
    write_fig6(o.fig6, course, r);
    nlohmann::json samples = nlohmann::json::array();
    double next = 0.0;
    for (const CycleRecord& c : r.cycles) {
      if (c.t + 1e-9 < next) continue;
      next += 0.5;
      const auto round3 = [](double x) { return std::round(x * 1000.0) / 1000.0; };
      samples.push_back({{"t", round3(c.t)},
                         {"x", round3(c.ego.x)},
                         {"y", round3(c.ego.y)},
                         {"heading", round3(c.ego.heading)},
                         {"v", round3(c.v)},
                         {"steering", round3(c.steering)},
                         {"other_x", round3(c.lead.x)},
                         {"other_y", round3(c.lead.y)},
                         {"gap", round3(c.gap)},
                         {"phase", to_string(c.phase)},
                         {"status", c.status},
                         {"message", c.message},
                         {"planning_ms_cpu", round3(c.planning.cpu_ms)}});
    }
    nlohmann::json log{{"course", o.course},
                       {"reached_goal", r.reached_goal},
                       {"collision", r.collision},
                       {"overtake_time_s", r.overtake_time},
                       {"seed", o.seed},
                       {"cycle_budget_s", o.budget},
                       {"around_budget_s", o.around},
                       {"time_s", r.time},
                       {"min_gap_m", r.min_gap},
                       {"d_danger_m", config.danger_distance},
                       {"max_speed_kmh", r.max_speed * 3.6},
                       {"speed_limit_kmh", config.speed_limit * 3.6},
                       {"target_speed_kmh", config.target_speed * 3.6},
                       {"stages", order},
                       {"path_replans", r.path_replans},
                       {"cycle_ms",
                        {{"wall_median", percentile(wall, 0.5)},
                         {"wall_p95", percentile(wall, 0.95)},
                         {"wall_max", percentile(wall, 1.0)},
                         {"cpu_median", percentile(cpu, 0.5)},
                         {"cpu_p95", percentile(cpu, 0.95)},
                         {"cpu_max", percentile(cpu, 1.0)}}},
                       {"samples_every_0.5s", samples}};
    ensure_parent(o.log);
    std::ofstream f(o.log);
    if (!f) throw std::runtime_error("cannot write " + o.log);
    f << log.dump(1) << "\n";
    std::cout << "  wrote " << o.fig7 << ", " << o.fig6 << ", " << o.log << "\n";
    return r.reached_goal && !r.collision && gap_ok && speed_ok ? apps::kExitSolved : apps::kExitNoSolution;
  });
}
