// amrrt_bench_pipeline: Google Benchmark of the whole pipeline (MotionPlanner on the normal
// scene: world, AM-RRT*, B-spline, chained s-t RRT horizons; and for the passenger car on
// drive_course and the three car scenes, with median and p95, cold and warm: see main) and of the drive's
// replanning cycle (speed replanning along the next 25 m with the predicted lead car; the drive's own
// per-cycle timing, path replans included, is printed by amrrt_drive).
// Manual time = wall time of one plan; the CPU column is the benchmark thread's CPU time.
#include <benchmark/benchmark.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "drive_simulation.hpp"
#include "support/checked_int.hpp"

namespace {

using namespace amrrt;

// One timed plan of `scene` with its own planner config, with the stage CPU times as counters. Each
// repetition is a fresh call of the benchmark function (Iterations(1)), so the seed is counted per
// scene here: repetitions k = 1, 2, ... plan with seed k.
// warm: the world is built and MotionPlanner::prepare(world) done before the timed plan (a stack
// replanning at 10 Hz in the same map); cold: plan(scene) builds the world and its distance field.
MotionPlan timed_plan(benchmark::State& state, const Scene& scene, bool warm = false) {
  static std::map<std::string, std::uint32_t> next_seed[2];
  MotionPlannerConfig config = load_motion_planner_config(scene.source);
  config.path.seed = ++next_seed[warm][scene.name];
  MotionPlanner planner(config);
  std::shared_ptr<const CollisionWorld> world;
  if (warm) {
    state.PauseTiming();
    world = std::make_shared<const CollisionWorld>(scene);
    planner.prepare(world);
    state.ResumeTiming();
  }
  const auto start = std::chrono::steady_clock::now();
  MotionPlan plan = warm ? planner.plan(world, motion_request(scene)) : planner.plan(scene);
  state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (plan.status != MotionPlanStatus::Ok) state.SkipWithError(("status " + to_string(plan.status)).c_str());
  state.counters["path_ms_cpu"] = plan.path_planning_time.cpu_ms;
  state.counters["smooth_ms_cpu"] = plan.optimization_time.cpu_ms;
  state.counters["speed_ms_cpu"] = plan.speed_planning_time.cpu_ms;
  return plan;
}

void BM_PipelineNormalScene(benchmark::State& state) {
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/normal.yaml");
  for (auto _ : state) timed_plan(state, scene);
}
BENCHMARK(BM_PipelineNormalScene)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(21)
    ->ReportAggregatesOnly(false);

// The 95th percentile of a benchmark's repetitions (nearest rank).
double percentile95(const std::vector<double>& values) {
  std::vector<double> v = values;
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0
                   : v[amrrt::detail::checked_size(std::ceil(0.95 * static_cast<double>(v.size())),
                                                   "percentile rank") -
                       1];
}

// The whole pipeline for a passenger car (scene argument): a new seed per repetition; the
// trajectory's peak curvature and the dynamic bicycle's tracking error beside the times.
void BM_PipelineCar(benchmark::State& state, const std::string& scene_name, bool warm) {
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/" + scene_name + ".yaml");
  for (auto _ : state) {
    const MotionPlan plan = timed_plan(state, scene, warm);
    state.counters["total_ms_cpu"] = plan.total_time.cpu_ms;
    state.counters["tracking_error_m"] = plan.tracking_error ? *plan.tracking_error : NAN;
    state.counters["max_curvature"] = plan.max_curvature;
  }
}

// One speed-stage plan with the drive's limits (drive_simulation.hpp) while following: 25 m of lane
// ahead, the lead car 6 m ahead at 4 km/h predicted at constant velocity, the ego at 5 km/h.
void BM_DriveSpeedCycle(benchmark::State& state) {
  const drive::DriveConfig c;
  MotionPlannerConfig config;
  config.speed.st_rrt.limits = {c.speed_limit, -c.max_deceleration, c.max_acceleration, 1.0};
  config.speed.st_rrt.cost.expected_speed = c.target_speed;
  config.speed.danger_distance = c.danger_distance + c.planning_margin;
  config.speed.segments = 1;
  config.speed.time_step = 0.1;
  config.speed.s_step = 0.1;
  std::vector<Vec2> lane;
  for (int i = 0; i <= 100; ++i) lane.emplace_back(20.0 + 0.25 * i, 1.75);
  const Footprint car = Footprint::rectangle(4.4, 1.8, Vec2(-0.2, 0.0));
  const std::vector<DynamicObstacle> lead{
      drive::predict_constant_velocity("lead", car, Pose2{30.4, 1.75, 0.0}, Vec2(4.0 / 3.6, 0.0), 0.0)};
  std::uint64_t seed = 1;
  for (auto _ : state) {
    config.speed.st_rrt.seed = seed++;
    const MotionPlanner planner(config);
    MotionPlan plan;
    const auto start = std::chrono::steady_clock::now();
    planner.plan_speed(lane, car, SpeedPlanStart{0.0, 0.0, 5.0 / 3.6, 0.0}, lead, plan);
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
}
BENCHMARK(BM_DriveSpeedCycle)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(101)
    ->ReportAggregatesOnly(false);

}  // namespace

int main(int argc, char** argv) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  // BM_PipelineCar/SCENE: cold (the world and its distance field built in the plan);
  // BM_PipelineCarWarm/SCENE: the same seeds with MotionPlanner::prepare(world) done before.
  for (const bool warm : {false, true})
    for (const char* scene : {"drive_course", "car_parking", "car_two_lane", "car_grid"})
      benchmark::RegisterBenchmark(
          ((warm ? "BM_PipelineCarWarm/" : "BM_PipelineCar/") + std::string(scene)).c_str(), BM_PipelineCar,
          std::string(scene), warm)
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->Repetitions(21)
          ->ComputeStatistics("p95", percentile95)
          ->ComputeStatistics(
              "max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); })
          ->ReportAggregatesOnly(true);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
