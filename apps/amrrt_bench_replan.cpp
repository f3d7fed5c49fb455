// amrrt_bench_replan: Google Benchmark of the 10 Hz replanning cycle (amrrt::Replanner). One
// repetition drives 5 s: 50 cycles, each from the ego state the previous trajectory gives 0.1 s
// later (perfect tracking), with the scene's dynamic obstacles as predictions and a whole-call
// deadline of `deadline_ms` (the benchmark's argument; the first cycle, the initial plan, gets 30 s of
// wall time: on a loaded machine the office's initial plan, 0.5 s of CPU, took 3.5 s). Scenes:
// corridor_lead_car (a 4.5 x 1.8 m car behind a lead car at 1 m/s), drive_course (the passenger car behind
// the 4 km/h lead car) and office_car (a ROS occupancy-grid map of an office floor, 60 x 54 m at 0.1 m, a
// 1.0 x 0.6 m car-like robot behind a pedestrian); one s-t horizon per cycle (speed.segments = 1). Counters
// per repetition: median, p95 and max CPU ms of a cycle (the thread's CPU clock), the largest wall-time
// overshoot of the deadline over all 50 cycles (ms, elapsed - deadline, <= 0 when kept), the largest CPU
// time of a cycle beyond its deadline budget (cpu_over_budget_max_ms: what a cycle on a core of its own
// would overshoot by; on a loaded machine the wall-time overshoot includes waiting for a core), full replans,
// cycles cut by the deadline (cut), cycles with a reused path, cycles that ended without an Ok trajectory,
// cycles that took a path around a slow obstacle (around) and the ego's largest y (ego_max_y: its lane).
// The first cycle is reported alone (first_cpu_ms, first_wall_ms); the other counters are over the other
// 49: the wall overshoot's distribution (over_median_ms, over_p95_ms, over_max_ms: wall time at return
// minus the deadline), cycles over it by more than 2 ms (over_2ms).
// The `_cpu_clock` runs put the deadline on the planning thread's CPU clock
// (ReplanRequest::clock): their overshoot is what the code itself runs past its deadline (a stage that
// does not poll it, a step after it), free of the wait for a core on a loaded machine.
// Repetition k plans with seed k.
// BM_PullOutStop/office_car: one call of the Replanner's pull_out_stop (where to stop behind an obstacle
// standing still so as to pull out past it; each call builds a collision world of the standing obstacles),
// as in every cycle of an approach: office_car's car-like robot along the south corridor behind the
// pedestrian standing 6 m ahead (the corridor too narrow to pull out: every S-curve is tried).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amrrt/pipeline/logging.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "pipeline/followed_curve.hpp"
#include "pipeline/replanner_stops.hpp"
#include "support/checked_int.hpp"

namespace {

using namespace amrrt;

constexpr double kCycle = 0.1;  // seconds between cycles (10 Hz)
constexpr int kCycles = 50;     // 5 s
// The first cycle (from rest, nothing to stitch or reuse) is the initial plan: it gets this deadline
// and its CPU time is reported alone (first_cpu_ms); the statistics are over the other 49 cycles.
constexpr auto kFirstDeadline = std::chrono::milliseconds(30000);

double nearest_rank(std::vector<double> values, double share) {
  std::sort(values.begin(), values.end());
  if (values.empty()) return 0.0;
  const std::size_t rank =
      amrrt::detail::checked_size(std::ceil(share * static_cast<double>(values.size())), "nearest rank");
  return values[std::max<std::size_t>(rank, 1) - 1];
}

// The ego after perfect tracking: the trajectory's state at time t.
EgoState ego_on(const std::vector<TrajectoryPoint>& trajectory, double t) {
  const TrajectoryPoint p = trajectory_point_at(trajectory, t);
  return EgoState{p.x, p.y, p.heading, p.curvature, std::max(0.0, p.v), p.a, t};
}

// The planning thread's CPU clock as a steady_clock time point (a deadline on it counts only the time the
// thread ran; AMRRT_BENCH_VERBOSE=1 prints every cycle over it by more than 2 ms).
std::chrono::steady_clock::time_point thread_cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return std::chrono::steady_clock::time_point(std::chrono::seconds(ts.tv_sec) +
                                               std::chrono::nanoseconds(ts.tv_nsec));
}

void BM_ReplanCycle(benchmark::State& state, const std::string& scene_name, bool cpu_clock) {
  static std::map<std::string, std::uint32_t> next_seed;
  set_log_level(LogLevel::Warning);
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/" + scene_name + ".yaml");
  ReplannerConfig config;
  config.planner = load_motion_planner_config(scene.source);
  config.planner.speed.segments = 1;
  config.planner.path.seed =
      ++next_seed[scene_name + std::to_string(state.range(0)) + (cpu_clock ? "c" : "")];
  const auto deadline_budget = std::chrono::milliseconds(state.range(0));
  std::vector<double> cpu_ms, wall_ms, over_ms;
  double first_cpu_ms = 0.0, first_wall_ms = 0.0, overshoot_ms = -1e9, cpu_over_budget_ms = -1e9;
  int full = 0, reused = 0, not_ok = 0, around = 0, cut = 0;
  double max_y = 0.0;
  for (auto _ : state) {
    Replanner replanner(config, scene);  // builds the world and its distance field
    ReplanRequest request;
    request.predictions = scene.dynamic_obstacles;
    request.ego = EgoState{scene.start.x, scene.start.y, scene.start.heading, 0.0, 0.0, 0.0, 0.0};
    if (cpu_clock) request.clock = thread_cpu_now;
    const auto now = [cpu_clock] { return cpu_clock ? thread_cpu_now() : std::chrono::steady_clock::now(); };
    for (int k = 0; k < kCycles; ++k) {
      const auto start = now();
      request.deadline = start + (k == 0 ? kFirstDeadline : deadline_budget);
      const ReplanResult result = replanner.cycle(request);
      const auto end = now();
      const double over = std::chrono::duration<double, std::milli>(end - *request.deadline).count();
      overshoot_ms = std::max(overshoot_ms, over);
      if (k > 0) {
        over_ms.push_back(over);
        wall_ms.push_back(result.total_time.wall_ms);
        if (over > 2.0 && std::getenv("AMRRT_BENCH_VERBOSE"))
          std::fprintf(stderr, "%s %d ms seed %u cycle %d: over by %.2f ms (cpu %.2f ms, wall %.2f ms): %s\n",
                       scene_name.c_str(), static_cast<int>(state.range(0)), config.planner.path.seed, k,
                       over, result.total_time.cpu_ms, result.total_time.wall_ms, result.message.c_str());
      }
      cpu_over_budget_ms = std::max(
          cpu_over_budget_ms,
          result.total_time.cpu_ms -
              std::chrono::duration<double, std::milli>(k == 0 ? kFirstDeadline : deadline_budget).count());
      if (k == 0) {
        first_cpu_ms = result.total_time.cpu_ms;
        first_wall_ms = result.total_time.wall_ms;
      } else {
        cpu_ms.push_back(result.total_time.cpu_ms);
        full += result.full_plan.has_value();
        cut += result.deadline_cut;
        reused += result.path_reused;
        not_ok += result.status != ReplanStatus::Ok;
        around += result.message.find("full replan around") != std::string::npos;
      }
      if (result.trajectory.empty()) {
        state.SkipWithError(
            ("cycle " + std::to_string(k) + ": " + to_string(result.status) + ": " + result.message).c_str());
        break;
      }
      request.ego = ego_on(result.trajectory, request.ego.t + kCycle);
      max_y = std::max(max_y, request.ego.y);
    }
  }
  state.counters["first_cpu_ms"] = first_cpu_ms;
  state.counters["first_wall_ms"] = first_wall_ms;
  state.counters["cpu_median_ms"] = nearest_rank(cpu_ms, 0.5);
  state.counters["cpu_p95_ms"] = nearest_rank(cpu_ms, 0.95);
  state.counters["cpu_max_ms"] = nearest_rank(cpu_ms, 1.0);
  state.counters["wall_median_ms"] = nearest_rank(wall_ms, 0.5);
  state.counters["wall_p95_ms"] = nearest_rank(wall_ms, 0.95);
  state.counters["wall_max_ms"] = nearest_rank(wall_ms, 1.0);
  state.counters["over_median_ms"] = nearest_rank(over_ms, 0.5);
  state.counters["over_p95_ms"] = nearest_rank(over_ms, 0.95);
  state.counters["over_max_ms"] = nearest_rank(over_ms, 1.0);
  state.counters["over_2ms"] =
      static_cast<double>(std::count_if(over_ms.begin(), over_ms.end(), [](double o) { return o > 2.0; }));
  state.counters["overshoot_max_ms"] = overshoot_ms;
  state.counters["cpu_over_budget_max_ms"] = cpu_over_budget_ms;
  state.counters["full_replans"] = full;
  state.counters["reused"] = reused;
  state.counters["not_ok"] = not_ok;
  state.counters["cut"] = cut;
  state.counters["around"] = around;
  state.counters["ego_max_y"] = max_y;
}

void BM_PullOutStop(benchmark::State& state) {
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/office_car.yaml");
  const MotionPlannerConfig config = load_motion_planner_config(scene.source);
  const CollisionWorld world(scene);
  std::vector<Vec2> points;  // along the south corridor, every 0.1 m
  for (double x = scene.start.x; x <= scene.start.x + 20.0; x += 0.1) points.emplace_back(x, scene.start.y);
  const ReferenceLine line(points);
  DynamicObstacle pedestrian = scene.dynamic_obstacles.at(0);
  pedestrian.trajectory.start.x = scene.start.x + 6.0;
  pedestrian.trajectory.velocity = Vec2::Zero();
  const std::vector<DynamicObstacle> predictions{pedestrian};
  const double horizon = config.speed.horizon, danger = config.speed.danger_distance;
  const auto gap = replan::standing_obstacle_stop(line, world.bounds(), world.robot(), 0.0, line.length(),
                                                  0.0, predictions, horizon, danger);
  if (!gap || !config.vehicle) {
    state.SkipWithError("no stop behind the pedestrian, or no vehicle");
    return;
  }
  const double kappa = planning_curvature_limit(*config.vehicle, config.speed.st_rrt.limits);
  std::optional<double> room;
  for (auto _ : state) {
    room = replan::pull_out_stop(line, world, *gap, 0.0, predictions, horizon, danger, kappa);
    benchmark::DoNotOptimize(room);
  }
  state.counters["gap_s"] = *gap;
  state.counters["room_s"] = room ? *room : -1.0;  // -1: no side clear
}
BENCHMARK(BM_PullOutStop)->Name("BM_PullOutStop/office_car")->Unit(benchmark::kMicrosecond);

// Every scene at both deadlines (100 and 20 ms), on the wall clock and on the planning thread's CPU clock.
[[maybe_unused]] const bool registered = [] {
  for (const bool cpu_clock : {false, true})
    for (const char* scene : {"corridor_lead_car", "drive_course", "office_car"})
      benchmark::RegisterBenchmark(
          (std::string("BM_ReplanCycle/") + scene + (cpu_clock ? "_cpu_clock" : "")).c_str(),
          [scene, cpu_clock](benchmark::State& state) { BM_ReplanCycle(state, scene, cpu_clock); })
          ->Arg(100)
          ->Arg(20)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->Repetitions(5);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
