// amrrt_speed: speed planning along a scene's road (straight from start to goal) with the
// s-t RRT and the DP baseline; writes the s-t picture of Fig. 5 (obstacle regions, the
// unreachable region, the RRT tree, the chosen profile), a v(t) plot and a JSON result.
#include <chrono>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/dp_speed.hpp"
#include "amrrt/speed_planning/speed_scenarios.hpp"
#include "amrrt/speed_planning/st_rrt.hpp"
#include "amrrt/visualization/svg.hpp"
#include "command_line.hpp"
#include "st_plot.hpp"

namespace {

using namespace amrrt;

constexpr const char* kUsage = R"(usage: amrrt_speed SCENE.yaml [options]

Plans the speed along the scene's road (the straight line from start to goal) over a 5 s
horizon with the s-t RRT and the DP baseline, prints both results, and writes pictures.

options:
  --initial-speed V   robot speed at t = 0, m/s (default 2.5)
  --seed N            RRT seed (default 1)
  --st-svg FILE       write the s-t diagram (obstacle regions, unreachable region, tree, profiles)
  --vt-svg FILE       write the v(t) plot
  --json FILE         write both profiles (samples every 0.1 s with timed poses) as JSON
  --help              this text

exit status: 0 solved (the s-t RRT or the DP found a safe profile), 1 no solution or unsafe
(both NoSafeProfile), 2 bad arguments or input (or another error)
)";

struct Options {
  std::string scene, st_svg, vt_svg, json;
  double initial_speed = 2.5;
  std::uint64_t seed = 1;
};

Options parse_arguments(apps::CommandLine& args) {
  Options o;
  while (args.next()) {
    if (args.is("--initial-speed"))
      o.initial_speed = args.number_value(apps::NumberRange::at_least(0.0));
    else if (args.is("--seed"))
      o.seed = args.unsigned_value(0, std::numeric_limits<std::uint64_t>::max());
    else if (args.is("--st-svg"))
      o.st_svg = args.value();
    else if (args.is("--vt-svg"))
      o.vt_svg = args.value();
    else if (args.is("--json"))
      o.json = args.value();
    else
      args.collect_positional();
  }
  if (args.positionals().empty()) throw apps::ArgumentError("no scene given");
  if (args.positionals().size() > 1) throw apps::ArgumentError("only one scene");
  o.scene = args.positionals().front();
  return o;
}

const char* kColours[] = {"#4a78c2", "#3d9a5b", "#b05fc0", "#c28a2c", "#5aa6b0"};

void write_st_picture(const std::string& file, const StObstacleSpace& space, const StRrtResult& rrt,
                      const SpeedProfile& dp, const SpeedState& start, const SpeedLimits& limits,
                      const std::string& title, const std::vector<std::string>& obstacle_names) {
  const double t0 = start.t, t1 = space.t_end(), s_top = start.s + limits.v_max * (t1 - t0);
  SvgPlot plot({t0, t1}, {start.s, s_top}, "t (s)", "s (m)", title, 720, 480);
  const double half = 0.5 * space.config().time_step;
  std::vector<bool> labelled(obstacle_names.size(), false);
  for (int k = 0; k < space.slice_count(); ++k) {
    const double t = space.slice_time(k);
    for (const auto& in : space.obstacle_intervals(k)) {
      const double lo = std::max(in.s_lo, start.s), hi = std::min(in.s_hi, s_top);
      if (hi <= lo) continue;
      const size_t id = static_cast<size_t>(in.obstacle);
      const std::string label = labelled[id] ? "" : "obstacle region: " + obstacle_names[id];
      labelled[id] = true;
      plot.add_polygon({Vec2(std::max(t0, t - half), lo), Vec2(std::min(t1, t + half), lo),
                        Vec2(std::min(t1, t + half), hi), Vec2(std::max(t0, t - half), hi)},
                       SvgStyle::filled(kColours[id % 5], 0.55), label);
    }
  }
  // Unreachable region: above full acceleration, below full braking from the start state.
  std::vector<Vec2> above{Vec2(t0, s_top)}, below{Vec2(t0, start.s)};
  for (int i = 0; i <= 100; ++i) {
    const double u = (t1 - t0) * i / 100.0;
    const double accel_time = (limits.v_max - start.v) / limits.a_max;
    const double s_hi =
        start.s + (u < accel_time ? start.v * u + 0.5 * limits.a_max * u * u
                                  : start.v * accel_time + 0.5 * limits.a_max * accel_time * accel_time +
                                        limits.v_max * (u - accel_time));
    const double stop_time = start.v / -limits.a_min;
    const double s_lo =
        start.s + (u < stop_time ? start.v * u + 0.5 * limits.a_min * u * u : start.v * stop_time / 2.0);
    above.emplace_back(t0 + u, std::min(s_hi, s_top));
    below.emplace_back(t0 + u, s_lo);
  }
  above.emplace_back(t1, s_top);
  below.emplace_back(t1, start.s);
  plot.add_polygon(above, SvgStyle::filled("#9bb7d9", 0.45), "unreachable region");
  plot.add_polygon(below, SvgStyle::filled("#9bb7d9", 0.45));
  bool first = true;
  for (const auto& node : rrt.tree.nodes) {
    if (node.parent < 0) continue;
    plot.add_polyline(apps::st_curve(node.edge.pieces), SvgStyle::line("#9a9a9a", 0.6),
                      first ? "RRT tree" : "");
    first = false;
  }
  if (dp.status == SpeedStatus::Ok)
    plot.add_polyline(apps::st_curve(dp.pieces), SvgStyle::line("#1f4fb4", 1.6, "6 4"), "DP baseline");
  plot.add_polyline(
      apps::st_curve(rrt.profile.pieces), SvgStyle::line("#d62728", 2.4),
      rrt.profile.status == SpeedStatus::Ok ? "s-t RRT profile" : "braking profile (NoSafeProfile)");
  plot.write(file);
}

void write_vt_plot(const std::string& file, const SpeedProfile& rrt, const SpeedProfile& dp,
                   const SpeedLimits& limits, double expected, const std::string& title) {
  SvgPlot plot({rrt.t_begin(), rrt.t_end()}, {0.0, limits.v_max + 0.5}, "t (s)", "v (m/s)", title, 720, 360);
  plot.add_polyline({Vec2(rrt.t_begin(), limits.v_max), Vec2(rrt.t_end(), limits.v_max)},
                    SvgStyle::line("#555555", 1.0, "2 3"), "v_max");
  plot.add_polyline({Vec2(rrt.t_begin(), expected), Vec2(rrt.t_end(), expected)},
                    SvgStyle::line("#2ca02c", 1.0, "6 3"), "expected speed");
  auto curve = [](const SpeedProfile& p) {
    std::vector<Vec2> points;
    for (double t = p.t_begin(); t <= p.t_end() + 1e-9; t += 0.02) points.emplace_back(t, p.v_at(t));
    return points;
  };
  if (dp.status == SpeedStatus::Ok)
    plot.add_polyline(curve(dp), SvgStyle::line("#1f4fb4", 1.6, "6 4"), "DP baseline");
  plot.add_polyline(curve(rrt), SvgStyle::line("#d62728", 2.4),
                    rrt.status == SpeedStatus::Ok ? "s-t RRT" : "braking (NoSafeProfile)");
  plot.write(file);
}

nlohmann::json profile_json(const SpeedProfile& p, double plan_ms) {
  nlohmann::json samples = nlohmann::json::array();
  for (const SpeedSample& x : p.samples)
    samples.push_back({{"t", x.t},
                       {"s", x.s},
                       {"v", x.v},
                       {"a", x.a},
                       {"x", x.pose.x},
                       {"y", x.pose.y},
                       {"heading", x.pose.heading}});
  nlohmann::json j{{"status", to_string(p.status)}, {"plan_ms", plan_ms}, {"samples", samples}};
  if (p.status == SpeedStatus::Ok)
    j["cost"] = p.cost;
  else if (!std::isnan(p.first_conflict_time))
    j["first_conflict_time"] = p.first_conflict_time;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = apps::parse_command_line(argc, argv, "amrrt_speed", kUsage, parse_arguments);
  return apps::run_tool("amrrt_speed", [&] {
    const Scene scene = load_scene(o.scene);
    const SpeedScenario sc = speed_scenario_from_scene(scene, o.initial_speed);
    const SpeedLimits limits;
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    const StObstacleSpace space = make_st_obstacle_space(sc, limits);
    const double space_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    StRrtConfig rrt_config;
    rrt_config.seed = o.seed;
    t0 = clock::now();
    const StRrtResult rrt = plan_speed_st_rrt(space, sc.start, rrt_config);
    const double rrt_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    t0 = clock::now();
    const DpSpeedResult dp = plan_speed_dp(space, sc.start, DpSpeedConfig{});
    const double dp_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();

    std::cout << scene.name << ": obstacle space " << space_ms << " ms (" << space.precompute_queries()
              << " FCL queries)\n  s-t RRT: " << to_string(rrt.profile.status) << ", " << rrt_ms << " ms, "
              << rrt.tree.nodes.size() << " nodes, s(5) = " << rrt.profile.s_at(space.t_end())
              << " m, v(5) = " << rrt.profile.v_at(space.t_end())
              << " m/s\n  DP:      " << to_string(dp.profile.status) << ", " << dp_ms
              << " ms, s(5) = " << dp.profile.s_at(space.t_end())
              << " m, v(5) = " << dp.profile.v_at(space.t_end()) << " m/s\n";

    std::vector<std::string> names;
    for (const auto& d : sc.dynamic_obstacles) names.push_back(d.name.empty() ? "dynamic" : d.name);
    for (const auto& s : sc.obstacles) names.push_back(s.name.empty() ? "static" : s.name);
    const std::string title = "speed planning: " + scene.name;
    if (!o.st_svg.empty()) write_st_picture(o.st_svg, space, rrt, dp.profile, sc.start, limits, title, names);
    if (!o.vt_svg.empty())
      write_vt_plot(o.vt_svg, rrt.profile, dp.profile, limits, rrt_config.cost.expected_speed, title);
    if (!o.json.empty()) {
      std::ofstream f(o.json);
      if (!f) throw std::runtime_error("cannot write " + o.json);
      nlohmann::json j{{"scene", scene.name},
                       {"source", o.scene},
                       {"initial_speed", o.initial_speed},
                       {"danger_distance", space.config().danger_distance},
                       {"space_ms", space_ms},
                       {"rrt", profile_json(rrt.profile, rrt_ms)},
                       {"dp", profile_json(dp.profile, dp_ms)}};
      j["rrt"]["tree_nodes"] = rrt.tree.nodes.size();
      f << j.dump(2) << "\n";
    }
    const bool safe = rrt.profile.status == SpeedStatus::Ok || dp.profile.status == SpeedStatus::Ok;
    return safe ? apps::kExitSolved : apps::kExitNoSolution;
  });
}
