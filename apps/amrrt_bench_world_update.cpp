// amrrt_bench_world_update: Google Benchmark of updating a replanner's per-world data where obstacles
// change, against building it from scratch (issue 13). Scenes: drive_course (the passenger car behind the
// 4 km/h lead car) and office_car (a ROS occupancy-grid map of an office floor, 60 x 54 m at 0.1 m, 3880
// merged boxes, a 1.0 x 0.6 m car-like robot behind a pedestrian).
//  - BM_WorldChange/<scene>/<update|rebuild>: one change of the path stage's world around the slow
//    obstacles, as a Replanner makes it: the static obstacles plus the slow obstacles' predicted occupancy
//    (predicted_occupancy, 1 s steps over the 5 s horizon) at the next sample time, cycling over the
//    first 10 s of the drive, so every iteration's pieces differ from the last one's. `update`:
//    CollisionWorld::with_obstacles from the static world, BSplineOptimizer::set_world (the distance field
//    updated where the pieces moved) and the car's disk proxy updated (with_obstacles); `rebuild`: the world,
//    the optimizer and the proxy built from scratch. CPU time per change (the CPU column).
//  - BM_ReplanWorlds/<scene>/<update|rebuild>: the 10 Hz cycle of amrrt_bench_replan (50 cycles, perfect
//    tracking, 100 ms deadline, the first cycle 30 s and left out) with ReplannerConfig::update_worlds on
//    or off, and a static obstacle that perception moves once a second (a 0.3 m cone near the map's lower
//    left corner, off the route, 0.2 m further each second: Replanner::set_obstacles before every tenth
//    cycle); counters: median, p95 and max CPU ms of a cycle with its set_obstacles (the thread's CPU
//    clock), cycles that planned around a slow obstacle. Repetition k plans with seed k.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/pipeline/logging.hpp"
#include "amrrt/pipeline/predicted_occupancy.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "support/checked_int.hpp"

namespace {

using namespace amrrt;

Scene scene_named(const std::string& name) {
  return load_scene(std::string(AMRRT_SCENES_DIR) + "/" + name + ".yaml");
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double nearest_rank(std::vector<double> values, double share) {
  std::sort(values.begin(), values.end());
  if (values.empty()) return 0.0;
  const std::size_t rank =
      amrrt::detail::checked_size(std::ceil(share * static_cast<double>(values.size())), "nearest rank");
  return values[std::max<std::size_t>(rank, 1) - 1];
}

void BM_WorldChange(benchmark::State& state, const std::string& name, bool update) {
  set_log_level(LogLevel::Warning);
  const Scene scene = scene_named(name);
  const MotionPlannerConfig config = load_motion_planner_config(scene.source);
  const OccupancyOptions occupancy = ReplannerConfig::SlowObstacles{}.occupancy(config.speed);
  BSplineOptimizerOptions smoothing = config.smoothing;
  const auto world = std::make_shared<const CollisionWorld>(scene);
  const bool car = !scene.robot.is_disk();
  const Footprint proxy_robot = Footprint::disk(car ? 0.45 * scene.robot.width : scene.robot.radius);
  const auto with_pieces = [&](double t) {
    std::vector<StaticObstacle> all = scene.obstacles;
    const std::vector<StaticObstacle> pieces = predicted_occupancy(scene.dynamic_obstacles, t, occupancy);
    all.insert(all.end(), pieces.begin(), pieces.end());
    return all;
  };
  std::shared_ptr<const CollisionWorld> current =
      std::make_shared<const CollisionWorld>(world->with_obstacles(with_pieces(0.0)));
  auto optimizer = std::make_unique<BSplineOptimizer>(current, smoothing);
  auto proxy = std::make_shared<const CollisionWorld>(scene.bounds, proxy_robot, current->obstacles(),
                                                      scene.occupancy);
  double t = 0.0;
  std::size_t pieces = 0;
  for (auto _ : state) {
    t = std::fmod(t + occupancy.step, 10.0);  // the first 10 s of the drive, over and over
    const std::vector<StaticObstacle> all = with_pieces(t);
    pieces = all.size() - scene.obstacles.size();
    if (update) {
      current = std::make_shared<const CollisionWorld>(world->with_obstacles(all));
      optimizer->set_world(current);
      proxy = std::make_shared<const CollisionWorld>(proxy->with_obstacles(all));
    } else {
      current = std::make_shared<const CollisionWorld>(scene.bounds, scene.robot, all, scene.occupancy);
      optimizer = std::make_unique<BSplineOptimizer>(current, smoothing);
      proxy = std::make_shared<const CollisionWorld>(scene.bounds, proxy_robot, all, scene.occupancy);
    }
    benchmark::DoNotOptimize(optimizer->distance_field().num_nodes());
  }
  state.counters["static_obstacles"] = static_cast<double>(scene.obstacles.size());
  state.counters["pieces"] = static_cast<double>(pieces);
  state.counters["field_nodes"] = static_cast<double>(optimizer->distance_field().num_nodes());
  state.counters["field_updated_nodes"] =
      static_cast<double>(optimizer->distance_field().num_updated_nodes());
}

void BM_ReplanWorlds(benchmark::State& state, const std::string& name, bool update) {
  static std::map<std::string, std::uint32_t> next_seed;
  set_log_level(LogLevel::Warning);
  const Scene scene = scene_named(name);
  ReplannerConfig config;
  config.planner = load_motion_planner_config(scene.source);
  config.planner.speed.segments = 1;
  config.planner.path.seed = ++next_seed[name + (update ? "u" : "r")];
  config.update_worlds = update;
  std::vector<double> cpu_ms;
  int around = 0;
  for (auto _ : state) {
    Replanner replanner(config, scene);
    ReplanRequest request;
    request.predictions = scene.dynamic_obstacles;
    request.ego = EgoState{scene.start.x, scene.start.y, scene.start.heading, 0.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < 50; ++k) {
      const double cpu_start = thread_cpu_ms();
      if (k > 0 && k % 10 == 0) {
        std::vector<StaticObstacle> obstacles = scene.obstacles;
        obstacles.push_back({Circle{scene.bounds.min + Vec2(0.5 + 0.02 * k, 0.5), 0.3}, "cone"});
        replanner.set_obstacles(obstacles);
      }
      request.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(k == 0 ? 30000 : 100);
      const ReplanResult result = replanner.cycle(request);
      if (k > 0) {
        cpu_ms.push_back(thread_cpu_ms() - cpu_start);
        around += result.message.find("full replan around") != std::string::npos;
      }
      if (result.trajectory.empty()) {
        state.SkipWithError(("cycle " + std::to_string(k) + ": " + result.message).c_str());
        break;
      }
      const TrajectoryPoint p = trajectory_point_at(result.trajectory, request.ego.t + 0.1);
      request.ego = EgoState{p.x, p.y, p.heading, p.curvature, std::max(0.0, p.v), p.a, p.t};
    }
  }
  state.counters["cpu_median_ms"] = nearest_rank(cpu_ms, 0.5);
  state.counters["cpu_p95_ms"] = nearest_rank(cpu_ms, 0.95);
  state.counters["cpu_max_ms"] = nearest_rank(cpu_ms, 1.0);
  state.counters["around"] = around;
}

[[maybe_unused]] const bool registered = [] {
  for (const char* scene : {"drive_course", "office_car"})
    for (const bool update : {true, false}) {
      const std::string suffix = std::string("/") + scene + (update ? "/update" : "/rebuild");
      benchmark::RegisterBenchmark(("BM_WorldChange" + suffix).c_str(), [scene,
                                                                         update](benchmark::State& state) {
        BM_WorldChange(state, scene, update);
      })->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(
          ("BM_ReplanWorlds" + suffix).c_str(),
          [scene, update](benchmark::State& state) { BM_ReplanWorlds(state, scene, update); })
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->Repetitions(3);
    }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
