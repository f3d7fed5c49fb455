// amrrt_bench_scaling: Google Benchmark of how the pipeline scales with the map.
//  - BM_Disks/N: N random disks (radius 0.5 m, seed N) in a 100 x 100 m map, disk robot 0.25 m.
//  - BM_Grid/N: an N x N cell ROS map at 0.1 m per cell, tiled from scenes/maps/office_map.pgm.
//  - BM_Checkerboard/N: an N x N cell ROS map (PGM, 0.05 m per cell) that is a checkerboard of single
//    cells except a free 3 m band along its bottom and right edges; loaded by load_scene from a
//    file written once before timing (a checkerboard cannot be merged: it becomes a grid layer).
//  - BM_DistanceField/K: one ObstacleDistanceField build at 0.05 m with the optimizer's band for a
//    0.25 m disk (0.7 m) on scenes/normal.yaml (K = 0), scenes/office.yaml (1), the 1000 disks (2).
//  - BM_OptimizerFieldDriveCourse: the B-spline optimizer's field of scenes/drive_course.yaml, once.
// Per run: "load" (scene into CollisionWorld; for grids the merge of the occupied cells), "prepare"
// (MotionPlanner::prepare: the smoothing's distance field, built once per world, under a budget of
// --time / (1 - stage_reserve); counter prepared: 1 built, 0 cut, -1 refused), then one
// MotionPlanner::plan under the pipeline's budget rule: a whole-call deadline of
// --time / (1 - stage_reserve) (MotionRequest's default reserve 0.4), so that the path stage (AM-RRT*,
// iterations unbounded, its Voronoi setup included: half of the stage at most, then a coarser input)
// ends at --time and stages 2 (smoothing) and 3 (speed) share the reserve, stage 2 skipped when less
// than half the reserve is left. Reported: the path stage's wall and CPU time over --time
// (time_ratio_*: 1.0 is exactly on time), the smoothing's over its budget, the reserve
// (smooth_ratio_*), the whole call's over the whole deadline (total_ratio_*), and what the setup built
// the attraction from (attraction: 0 boundaries, 1 obstacle centres, 2 none); spline: 1 when the followed
// path is the optimizer's B-spline (0: the stage-1 path, rounded for a disk robot). The reference shortest
// path is timed alone (reference_ms, 10 s limit). Manual time = wall time of load + plan (prepare not
// included).
// --cpu-clock puts the deadlines on the planning thread's CPU clock (MotionRequest::clock): the ratios
// then show what the code itself runs past them, apart from the waits for a core on a shared machine.
// peak_rss_mb: the process's peak resident set after a planning row (run the row alone to read it).
// Usage: kUsage below.
#include <benchmark/benchmark.h>
#include <ompl/util/Console.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/path_optimization/obstacle_distance_field.hpp"
#include "amrrt/path_planning/reference_shortest_path.hpp"
#include "amrrt/path_planning/voronoi_points.hpp"
#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace {

using namespace amrrt;

constexpr const char* kUsage =
    R"(usage: amrrt_bench_scaling [--time SECONDS] [--cpu-clock] [Google Benchmark flags]

Load + plan + smoothing time against the map's size (rows: see the file comment, or
--benchmark_list_tests). The path stage gets --time, the whole MotionPlanner::plan call
--time / 0.6; the counters time_ratio_wall / time_ratio_cpu are the path stage over --time.

options:
  --time SECONDS   the path stage's time limit, in (0, 86400] (default 0.5)
  --cpu-clock      put the deadlines on the planning thread's CPU clock
  --help           this text, then Google Benchmark's flags
Counters differ between the planning rows (BM_Disks, BM_Grid, BM_Checkerboard, BM_Star) and the
others: --benchmark_format=csv needs a filter selecting rows of one kind.

exit status: 0 done, 2 bad arguments
)";

double g_time_limit = 0.5;  // seconds, --time
bool g_cpu_clock = false;   // --cpu-clock: the deadlines on the planning thread's CPU clock
constexpr double kRobotRadius = 0.25;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The planning thread's CPU time as a steady_clock time point (MotionRequest::clock): a deadline on it
/// counts only the time the thread ran, so what it overshoots is the code's own, not the waits for a core.
std::chrono::steady_clock::time_point thread_cpu_clock() {
  return std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(thread_cpu_seconds())));
}

struct Stopwatch {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = thread_cpu_seconds();
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  }
  double cpu_s() const { return thread_cpu_seconds() - cpu; }
};

Scene disk_scene(int disks) {
  Scene scene;
  scene.name = "disks" + std::to_string(disks);
  scene.bounds = {Vec2(0, 0), Vec2(100, 100)};
  scene.robot = Footprint::disk(kRobotRadius);
  scene.start = {1.0, 1.0, 0.0};
  scene.goal = {99.0, 99.0, 0.0};
  scene.goal_tolerance = 0.5;
  std::mt19937_64 rng(static_cast<std::uint64_t>(disks));
  std::uniform_real_distribution<double> coord(0.0, 100.0);
  while (static_cast<int>(scene.obstacles.size()) < disks) {
    const Vec2 c(coord(rng), coord(rng));
    if ((c - scene.start.position()).norm() < 1.5 || (c - scene.goal.position()).norm() < 1.5) continue;
    StaticObstacle disk;
    disk.shape = Circle{c, 0.5};
    disk.name = "disk";
    scene.obstacles.push_back(std::move(disk));
  }
  return scene;
}

/// The office map tiled to n x n cells, with its outer wall opened where the corridors meet it
/// (x 28.8-31.2 m, y 17-19.4 m and 35-37.4 m), so that the tiles connect.
OccupancyGrid tiled_office(int n) {
  static const OccupancyGrid office = [] {
    OccupancyGrid map = load_ros_map(std::string(AMRRT_SCENES_DIR) + "/maps/office_map.yaml");
    const auto in = [](int v, int lo, int hi) { return v >= lo && v < hi; };
    for (int y = 0; y < map.height; ++y)
      for (int x = 0; x < map.width; ++x) {
        const bool outer_wall = x < 3 || y < 3 || x >= map.width - 3 || y >= map.height - 3;
        const bool corridor = in(x, 290, 310) || in(y, 172, 192) || in(y, 352, 372);
        if (outer_wall && corridor) map.occupied[static_cast<std::size_t>(y) * map.width + x] = 0;
      }
    return map;
  }();
  OccupancyGrid grid;
  grid.width = grid.height = n;
  grid.resolution = office.resolution;
  grid.occupied.resize(static_cast<std::size_t>(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      grid.occupied[static_cast<std::size_t>(y) * n + x] =
          office.is_occupied(x % office.width, y % office.height);
  return grid;
}

/// The first valid pose scanning from `from` along the diagonal towards `towards`.
Pose2 free_pose_near(const CollisionWorld& world, const Vec2& from, const Vec2& towards) {
  for (double t = 0.0; t <= 1.0; t += 1e-4) {
    const Vec2 p = from + t * (towards - from);
    if (world.is_valid({p.x(), p.y(), 0.0}, 0.1)) return {p.x(), p.y(), 0.0};
  }
  return {from.x(), from.y(), 0.0};
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

void plan_and_report(benchmark::State& state, const Scene& scene,
                     const std::shared_ptr<const CollisionWorld>& world, double load_wall_s,
                     double load_cpu_s) {
  MotionPlannerConfig config;
  config.path.iterations = 100'000'000u;  // the documented maximum: the time limit ends the path stage
  config.path.time_limit = g_time_limit;
  MotionPlanner planner(config);
  MotionRequest request;
  request.start = scene.start;
  request.goal = scene.goal;
  request.goal_tolerance = scene.goal_tolerance;
  const double call_budget_s = g_time_limit / (1.0 - request.stage_reserve);
  if (g_cpu_clock) request.clock = thread_cpu_clock;
  // What a deployed planner does once per world (the Replanner does it when its world is set): the
  // smoothing's distance field, built here under a budget of its own, the whole call's, and reported
  // apart (prepared: 1 built, 0 cut by that budget, -1 refused: a map over the field's node cap).
  // Unprepared, plan() builds the field in stage 2 within the call's deadline or skips the stage.
  const Stopwatch prepare_clock;
  try {
    StopCondition prepare_stop;
    prepare_stop.clock = request.clock;
    prepare_stop.deadline =
        prepare_stop.now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(call_budget_s));
    state.counters["prepared"] = planner.prepare(world, prepare_stop) ? 1.0 : 0.0;
  } catch (const std::invalid_argument&) {
    state.counters["prepared"] = -1.0;
  }
  state.counters["prepare_ms"] = 1e3 * prepare_clock.wall_s();
  state.counters["prepare_ms_cpu"] = 1e3 * prepare_clock.cpu_s();
  const Stopwatch plan_clock;
  request.deadline = (g_cpu_clock ? thread_cpu_clock() : plan_clock.wall) +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(call_budget_s));
  const MotionPlan plan = planner.plan(world, request);
  state.SetIterationTime(load_wall_s + plan_clock.wall_s());

  ReferenceOptions reference_options;
  reference_options.time_limit_s = 10.0;
  const Stopwatch reference_clock;
  const ReferencePath reference = reference_shortest_path(scene, *world, reference_options);
  state.counters["reference_ms"] = 1e3 * reference_clock.wall_s();
  state.counters["reference_m"] = reference.found ? reference.length : -1.0;
  state.counters["reference_cut"] = reference.timed_out ? 1.0 : 0.0;
  // Every planning row has the same counters, so that --benchmark_format=csv can print them together.
  state.counters["grid_layer"] = world->occupancy() ? 1.0 : 0.0;
  state.counters["peak_rss_mb"] = peak_rss_mb();

  state.counters["obstacles"] = static_cast<double>(scene.obstacles.size());
  state.counters["load_ms"] = 1e3 * load_wall_s;
  state.counters["load_ms_cpu"] = 1e3 * load_cpu_s;
  state.counters["path_ms"] = plan.path_planning_time.wall_ms;
  state.counters["path_ms_cpu"] = plan.path_planning_time.cpu_ms;
  state.counters["smooth_ms"] = plan.optimization_time.wall_ms;
  state.counters["smooth_ms_cpu"] = plan.optimization_time.cpu_ms;
  state.counters["time_ratio_wall"] = plan.path_planning_time.wall_ms / (1e3 * g_time_limit);
  state.counters["time_ratio_cpu"] = plan.path_planning_time.cpu_ms / (1e3 * g_time_limit);
  const double reserve_ms = 1e3 * (call_budget_s - g_time_limit);
  state.counters["smooth_ratio_wall"] = plan.optimization_time.wall_ms / reserve_ms;
  state.counters["smooth_ratio_cpu"] = plan.optimization_time.cpu_ms / reserve_ms;
  state.counters["total_ratio_wall"] = plan.total_time.wall_ms / (1e3 * call_budget_s);
  state.counters["total_ratio_cpu"] = plan.total_time.cpu_ms / (1e3 * call_budget_s);
  state.counters["attraction"] = static_cast<double>(plan.attraction_input);
  state.counters["iterations"] = static_cast<double>(plan.planner_iterations);
  state.counters["solved"] =
      plan.status == MotionPlanStatus::Ok || plan.status == MotionPlanStatus::NoSafeSpeed;
  state.counters["path_m"] = plan.optimized_path_length;
  state.counters["spline"] =
      plan.path_source == PathSource::Spline ? 1.0 : 0.0;  // the optimizer's result kept
}

void BM_Disks(benchmark::State& state) {
  for (auto _ : state) {
    const Stopwatch load_clock;
    const Scene scene = disk_scene(static_cast<int>(state.range(0)));
    const auto world = std::make_shared<const CollisionWorld>(scene);
    plan_and_report(state, scene, world, load_clock.wall_s(), load_clock.cpu_s());
  }
}
BENCHMARK(BM_Disks)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(5000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_Grid(benchmark::State& state) {
  const OccupancyGrid grid = tiled_office(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Stopwatch load_clock;
    Scene scene;
    scene.name = "grid" + std::to_string(state.range(0));
    scene.bounds = grid.extent();
    scene.robot = Footprint::disk(kRobotRadius);
    for (const OrientedBox& box : merge_occupied_cells(grid)) scene.obstacles.push_back({box, "map"});
    const auto world = std::make_shared<const CollisionWorld>(scene);
    const double load_wall = load_clock.wall_s(), load_cpu = load_clock.cpu_s();
    const Vec2 lo = scene.bounds.min + Vec2(1.0, 1.0), hi = scene.bounds.max - Vec2(1.0, 1.0);
    scene.start = free_pose_near(*world, lo, hi);
    scene.goal = free_pose_near(*world, hi, lo);
    scene.goal_tolerance = 0.5;
    plan_and_report(state, scene, world, load_wall, load_cpu);
  }
}
BENCHMARK(BM_Grid)
    ->Arg(256)
    ->Arg(512)
    ->Arg(1024)
    ->Arg(2048)
    ->Arg(4096)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

/// Writes the checkerboard map and a scene using it into a temporary directory; returns the scene path.
std::string write_checkerboard(int n) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("amrrt_bench_checkerboard_" + std::to_string(n));
  std::filesystem::create_directories(dir);
  constexpr int kBand = 60;  // free cells: 3 m at 0.05 m
  std::string pixels(static_cast<std::size_t>(n) * n, '\0');
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const int row_from_bottom = n - 1 - r;
      const bool free_band = row_from_bottom < kBand || c >= n - kBand;
      pixels[static_cast<std::size_t>(r) * n + c] = free_band || (r + c) % 2 ? static_cast<char>(254) : '\0';
    }
  std::ofstream(dir / "board.pgm", std::ios::binary) << "P5\n" << n << " " << n << "\n255\n" << pixels;
  std::ofstream(dir / "board.yaml") << "image: board.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";
  const double side = 0.05 * n;
  std::ofstream(dir / "scene.yaml") << "robot: {footprint: {type: disk, radius: " << kRobotRadius << "}}\n"
                                    << "start: {x: 1.5, y: 1.5, heading: 0}\n"
                                    << "goal: {x: " << side - 1.5 << ", y: " << side - 1.5
                                    << ", heading: 0, tolerance: 0.5}\n"
                                    << "map: {type: ros, file: board.yaml}\n";
  return (dir / "scene.yaml").string();
}

void BM_Checkerboard(benchmark::State& state) {
  const std::string path = write_checkerboard(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Stopwatch load_clock;
    const Scene scene = load_scene(path);
    const auto world = std::make_shared<const CollisionWorld>(scene);
    const double load_wall = load_clock.wall_s(), load_cpu = load_clock.cpu_s();
    plan_and_report(state, scene, world, load_wall, load_cpu);
  }
}
BENCHMARK(BM_Checkerboard)->Arg(4096)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_DistanceField(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Scene scene =
      which == 2 ? disk_scene(1000)
                 : load_scene(std::string(AMRRT_SCENES_DIR) + (which == 0 ? "/normal.yaml" : "/office.yaml"));
  const CollisionWorld world(scene);
  for (auto _ : state) {
    const ObstacleDistanceField field(world, 0.05, 0.7);
    state.counters["nodes"] = static_cast<double>(field.num_nodes());
    state.counters["exact_nodes"] = static_cast<double>(field.num_exact_nodes());
  }
}
BENCHMARK(BM_DistanceField)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

/// The B-spline optimizer's own field of scenes/drive_course.yaml (its planner block's smoothing
/// options, the car's cover): what a cold MotionPlanner::plan builds in stage 2. One build per run, so
/// that `valgrind --tool=callgrind --toggle-collect='amrrt::ObstacleDistanceField::ObstacleDistanceField*'`
/// counts exactly one.
void BM_OptimizerFieldDriveCourse(benchmark::State& state) {
  const Scene scene = load_scene(std::string(AMRRT_SCENES_DIR) + "/drive_course.yaml");
  const MotionPlannerConfig config = load_motion_planner_config(scene.source);
  const auto world = std::make_shared<const CollisionWorld>(scene);
  for (auto _ : state) {
    const BSplineOptimizer optimizer(world, config.smoothing);
    state.counters["nodes"] = static_cast<double>(optimizer.distance_field().num_nodes());
    state.counters["exact_nodes"] = static_cast<double>(optimizer.distance_field().num_exact_nodes());
  }
}
BENCHMARK(BM_OptimizerFieldDriveCourse)->Iterations(1)->Unit(benchmark::kMillisecond);

/// A star polygon of 2 * `points` vertices between radii 20 and 60 m (angles jittered, seed 5)
/// in a 140 x 140 m map: the issue's 20,000-vertex polygon for points = 10,000.
Scene star_scene(int points) {
  Scene scene;
  scene.name = "star" + std::to_string(2 * points);
  scene.bounds = {Vec2(-70, -70), Vec2(70, 70)};
  scene.robot = Footprint::disk(kRobotRadius);
  scene.start = {-68.0, -68.0, 0.0};
  scene.goal = {68.0, 68.0, 0.0};
  scene.goal_tolerance = 0.5;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), radius(0.6, 1.0);
  Polygon star;
  for (int k = 0; k < 2 * points; ++k) {
    const double angle = M_PI * (k + jitter(rng)) / points;
    star.vertices.push_back((k % 2 == 0 ? 60.0 * radius(rng) : 20.0) * heading_vector(angle));
  }
  scene.obstacles.push_back({star, "star"});
  return scene;
}

void BM_Star(benchmark::State& state) {
  for (auto _ : state) {
    const Stopwatch load_clock;
    const Scene scene = star_scene(static_cast<int>(state.range(0)) / 2);
    const auto world = std::make_shared<const CollisionWorld>(scene);
    plan_and_report(state, scene, world, load_clock.wall_s(), load_clock.cpu_s());
  }
}
BENCHMARK(BM_Star)->Arg(20000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

/// The AM-RRT* setup alone: voronoi_graph() at the planner's clearance (robot radius + the default 0.02 m
/// margin). K = 10, 100, 1000, 5000: that many disks; K = 20000: the 20,000-vertex star.
void BM_VoronoiSetup(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const Scene scene = k == 20000 ? star_scene(k / 2) : disk_scene(k);
  const CollisionWorld world(scene);
  for (auto _ : state) {
    const VoronoiGraph graph = voronoi_graph(world, kRobotRadius + 0.02);
    state.counters["vertices"] = static_cast<double>(graph.vertices.size());
    state.counters["segments"] = static_cast<double>(graph.segments.size());
  }
}
BENCHMARK(BM_VoronoiSetup)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(5000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--time") == 0 && i + 1 < argc) {
      char* end = nullptr;
      g_time_limit = std::strtod(argv[++i], &end);
      // Bounded: the deadlines are clock ticks, which a larger number of seconds would overflow.
      if (end == argv[i] || *end != '\0' || !(g_time_limit > 0.0 && g_time_limit <= 86400.0)) {
        std::fprintf(stderr,
                     "amrrt_bench_scaling: --time must be a number of seconds in (0, 86400], got '%s'\n",
                     argv[i]);
        return 2;
      }
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::fputs(kUsage, stdout);
      rest.push_back(argv[i]);
    } else if (std::strcmp(argv[i], "--cpu-clock") == 0) {
      g_cpu_clock = true;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(rest.size());
  benchmark::Initialize(&count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(count, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
