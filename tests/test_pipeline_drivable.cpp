// The whole pipeline judged by the independent drivability oracle (drivability_oracle.hpp): for every
// scene file in scenes/ and AMRRT_DRIVABLE_SEEDS seeds, MotionPlanner::plan with the scene's own planner
// configuration must return a trajectory that is collision-free for the real footprint (static and moving
// obstacles), within the curvature (cars), yaw-rate, acceleration and speed limits, heading along its
// path without cusps, reaching the goal; it must not throw, must find a path (every scene is solvable)
// and must not answer no_safe_speed where nothing moves. One summary line per scene goes to stdout.
// The disk-robot scenes run a second time with a small car in the disk's place (PipelineDrivableCarVariant).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/speed_envelope.hpp"
#include "drivability_oracle.hpp"

#ifndef AMRRT_DRIVABLE_SEEDS
#define AMRRT_DRIVABLE_SEEDS 20
#endif

namespace amrrt {
namespace {

namespace fs = std::filesystem;

#ifndef AMRRT_DRIVABLE_OFFICE_SEEDS
#define AMRRT_DRIVABLE_OFFICE_SEEDS 20
#endif

// The two office-floor maps (60 x 54 m, 3880 boxes): office.yaml for a disk robot and office_car.yaml
// for a 1.0 x 0.6 m car-like robot take 0.35-0.5 s CPU per plan and check (2 s for some office_car
// seeds: the guided Dubins path through the boxes), so their seeds run in shards of kShardSeeds,
// one test each, to keep every test within a few seconds.
bool building_map(const fs::path& scene) {
  return scene.filename() == "office.yaml" || scene.filename() == "office_car.yaml";
}
constexpr std::uint32_t kShardSeeds = 5;

// Runs that may answer no_path (a status with its reason, not a violation); when they plan, the oracle
// judges them as every other run. office_car seed 7: AM-RRT*'s guide for the car runs east past the
// entrance of the north-south corridor (x 35.3 m) and comes back to it (x 33.1 m); the guided
// Dubins lattice finds no curvature-bounded path along that reversal in the 1.6 m corridor (a
// lattice twice as dense ran into the 20 s limit; the guide's greedy shortcut planned, but the
// oracle measured a yaw rate of 1.04 rad/s against 1 on that trajectory, so it was not taken). Since
// the guide's bottleneck is blocked and the guide planned again (MotionPlan::blocked_gaps) it plans in
// 3.7 s CPU, drivable by the oracle; on a loaded machine that can pass the 30 s wall-clock limit (a
// run at ~12 % of a core did): then it answers no_path.
struct KnownNoPath {
  const char* scene;
  std::uint32_t seed;
};
constexpr KnownNoPath kKnownNoPath[] = {{"office_car", 7}};
bool known_no_path(const std::string& scene, std::uint32_t seed) {
  return std::any_of(std::begin(kKnownNoPath), std::end(kKnownNoPath),
                     [&](const KnownNoPath& k) { return scene == k.scene && seed == k.seed; });
}

std::vector<std::string> scene_files() {
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(AMRRT_SCENES_DIR))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml" && !building_map(entry.path()))
      files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// The scene files of scene_files() whose robot is a disk (the building maps are not among them).
std::vector<std::string> disk_scene_files() {
  std::vector<std::string> files;
  for (const std::string& file : scene_files())
    if (load_scene(file).robot.kind == Footprint::Kind::Disk) files.push_back(file);
  return files;
}

// Runs with at least one violation of a check, and the worst value over those runs.
struct Tally {
  int runs = 0;
  double worst = 0.0;
  void add(const oracle::Check& check) {
    if (check.violations == 0) return;
    worst = runs++ == 0 ? check.worst : std::max(worst, check.worst);
  }
};

struct SceneTally {
  int runs = 0, ok = 0, throws = 0, no_path = 0, no_safe_speed = 0;
  int known_no_path = 0;               // runs of kKnownNoPath answering no_path
  int slow = 0;                        // runs beyond 1.15 x the time-optimal duration (static scenes)
  std::vector<double> duration_ratio;  // duration / time-optimal duration (static scenes)
  Tally collision, dynamic, curvature, yaw_rate, acceleration, speed, speed_consistency, off_path, heading,
      start_heading, cusp, end;
  std::vector<double> cpu_ms;
  std::string first_error;
};

std::string format(const char* name, const Tally& t) {
  char buf[96];
  std::snprintf(buf, sizeof buf, " %s %d", name, t.runs);
  std::string out = buf;
  if (t.runs) {
    std::snprintf(buf, sizeof buf, " (%.3g)", t.worst);
    out += buf;
  }
  return out;
}

// Plans `scene` for `seeds` seeds, judges every run by the oracle, prints one summary line
// and expects every run drivable.
// Plans seeds first_seed .. first_seed + seeds - 1 and judges each with the oracle.
void expect_every_seed_drivable(const Scene& scene, const MotionPlannerConfig& base,
                                std::uint32_t seeds = AMRRT_DRIVABLE_SEEDS, std::uint32_t first_seed = 1) {
  const oracle::Limits limits = oracle::limits_of(base);
  const bool moving = !scene.dynamic_obstacles.empty();
  SceneTally s;
  for (std::uint32_t seed = first_seed; seed < first_seed + seeds; ++seed) {
    ++s.runs;
    MotionPlannerConfig config = base;
    config.path.seed = seed;
    config.speed.st_rrt.seed = seed;
    // The iteration budget decides, not the wall clock: the counts must not depend on the machine's load.
    config.path.time_limit = 30.0;
    // The oracle takes v^2 as linear in s between trajectory samples; a profile whose
    // acceleration changes between two samples (braking into a curve, accelerating out of it)
    // breaks that by up to a_max x dt, so the trajectory is sampled finely enough (5 ms) that
    // this stays well inside the oracle's 1 % tolerance.
    config.speed.sample_step = 0.005;
    MotionPlan plan;
    try {
      MotionPlanner planner(config);
      plan = planner.plan(scene);
    } catch (const std::exception& e) {
      if (s.throws++ == 0) s.first_error = "seed " + std::to_string(seed) + ": " + e.what();
      continue;
    }
    s.cpu_ms.push_back(plan.total_time.cpu_ms);
    if (known_no_path(scene.name, seed) && plan.status == MotionPlanStatus::NoPath) {
      ++s.known_no_path;
      continue;
    }
    if (plan.status != MotionPlanStatus::Ok && plan.status != MotionPlanStatus::NoSafeSpeed) {
      ++s.no_path;  // also an invalid start or goal, which these scenes do not have
      continue;
    }
    const bool braking = plan.status == MotionPlanStatus::NoSafeSpeed;
    s.no_safe_speed += braking;
    if (plan.trajectory.empty()) {
      ++s.end.runs;
      continue;
    }
    // A braking fallback is reported as unsafe: it need not avoid the moving obstacles nor arrive, but it
    // must keep the static obstacles and the limits.
    oracle::CheckOptions options;
    options.dynamic_obstacles = !braking;
    options.end = !braking;
    const oracle::DrivabilityReport r =
        oracle::check_motion(scene, plan.optimized_path, plan.trajectory, limits, options);
    s.collision.add(r.static_collision);
    s.dynamic.add(r.dynamic_collision);
    s.curvature.add(r.curvature);
    s.yaw_rate.add(r.yaw_rate);
    s.acceleration.add(r.acceleration);
    s.speed.add(r.speed);
    s.speed_consistency.add(r.speed_consistency);
    s.off_path.add(r.off_path);
    s.heading.add(r.heading);
    s.start_heading.add(r.start_heading);
    s.cusp.add(r.cusp);
    s.end.add(r.end);
    // Without moving obstacles the duration is within 1.15 x the time-optimal profile along the same
    // curve under the same limits, with speeds up to the expected speed (forward-backward pass).
    if (!moving) {
      const ReferenceLine line = plan.optimized_path_curvature.empty()
                                     ? ReferenceLine(plan.optimized_path)
                                     : ReferenceLine(plan.optimized_path, plan.optimized_path_curvature);
      const double optimum = time_optimal_profile(line, config.speed.st_rrt.limits, 0.0, 0.0,
                                                  config.speed.st_rrt.cost.expected_speed)
                                 .t_end();
      const double ratio = (plan.trajectory.back().t - plan.trajectory.front().t) / optimum;
      s.duration_ratio.push_back(ratio);
      if (ratio > 1.15) ++s.slow;
    }
    const bool car_heading_ok = !limits.max_curvature || r.start_heading.violations == 0;
    if (!braking && r.ok() && car_heading_ok) ++s.ok;
  }

  std::vector<double> cpu = s.cpu_ms;
  std::sort(cpu.begin(), cpu.end());
  const double median = cpu.empty() ? 0.0 : cpu[cpu.size() / 2];
  const double max = cpu.empty() ? 0.0 : cpu.back();
  std::string line = "drivable " + scene.name + ": runs " + std::to_string(s.runs) + " ok " +
                     std::to_string(s.ok) + " throws " + std::to_string(s.throws) + " no_path " +
                     std::to_string(s.no_path) + " (known " + std::to_string(s.known_no_path) +
                     ") no_safe_speed " + std::to_string(s.no_safe_speed) + " |";
  line += format("collision", s.collision) + format("dynamic", s.dynamic) + format("kappa", s.curvature) +
          format("yaw_rate", s.yaw_rate) + format("accel", s.acceleration) + format("speed", s.speed) +
          format("speed_consistency", s.speed_consistency) + format("off_path", s.off_path) +
          format("heading", s.heading) + format("start_heading", s.start_heading) + format("cusp", s.cusp) +
          format("end", s.end);
  std::vector<double> ratios = s.duration_ratio;
  std::sort(ratios.begin(), ratios.end());
  char timing[160];
  std::snprintf(timing, sizeof timing,
                " | duration / time-optimal median %.3f max %.3f (> 1.15: %d) | cpu ms median %.1f max %.1f",
                ratios.empty() ? 0.0 : ratios[ratios.size() / 2], ratios.empty() ? 0.0 : ratios.back(),
                s.slow, median, max);
  std::printf("%s%s\n", line.c_str(), timing);

  EXPECT_EQ(s.throws, 0) << s.first_error;
  EXPECT_EQ(s.no_path, 0) << "every scene is solvable (tests/test_scenes.cpp)";
  if (!moving) {
    EXPECT_EQ(s.no_safe_speed, 0) << "nothing moves in " << scene.name;
  }
  EXPECT_EQ(s.collision.runs, 0) << "static collisions, deepest " << s.collision.worst << " m";
  EXPECT_EQ(s.dynamic.runs, 0) << "collisions with moving obstacles, deepest " << s.dynamic.worst << " m";
  EXPECT_EQ(s.curvature.runs, 0) << "curvature up to " << s.curvature.worst << " 1/m";
  EXPECT_EQ(s.yaw_rate.runs, 0) << "yaw rate up to " << s.yaw_rate.worst << " rad/s";
  EXPECT_EQ(s.acceleration.runs, 0) << "acceleration beyond its limits by " << s.acceleration.worst;
  EXPECT_EQ(s.speed.runs, 0) << "speed beyond [0, v_max] by " << s.speed.worst;
  EXPECT_EQ(s.speed_consistency.runs, 0) << "speeds off the motion by " << s.speed_consistency.worst;
  EXPECT_EQ(s.off_path.runs, 0) << "samples off the path by " << s.off_path.worst << " m";
  EXPECT_EQ(s.heading.runs, 0) << "heading off the direction of travel by " << s.heading.worst << " rad";
  EXPECT_EQ(s.cusp.runs, 0) << "cusps (turn of " << s.cusp.worst << " rad)";
  EXPECT_EQ(s.end.runs, 0) << "ends short of the goal by up to " << s.end.worst << " m";
  if (limits.max_curvature) {
    EXPECT_EQ(s.start_heading.runs, 0) << "a car starts in its own heading";
  }
  EXPECT_EQ(s.slow, 0) << "durations beyond 1.15 x the time-optimal profile";
  EXPECT_EQ(s.ok + s.known_no_path, s.runs);
}

class PipelineDrivable : public testing::TestWithParam<std::string> {};

TEST_P(PipelineDrivable, EverySeedGivesADrivableTrajectory) {
  expect_every_seed_drivable(load_scene(GetParam()), load_motion_planner_config(GetParam()));
}

// A building map's seeds first .. first + kShardSeeds - 1 (at most AMRRT_DRIVABLE_OFFICE_SEEDS in all).
class PipelineDrivableBuildingMap : public testing::TestWithParam<std::tuple<std::string, std::uint32_t>> {};

TEST_P(PipelineDrivableBuildingMap, EverySeedGivesADrivableTrajectory) {
  const auto& [file, first] = GetParam();
  const std::uint32_t seeds = std::min<std::uint32_t>(kShardSeeds, AMRRT_DRIVABLE_OFFICE_SEEDS - first + 1);
  expect_every_seed_drivable(load_scene(file), load_motion_planner_config(file), seeds, first);
}

std::vector<std::tuple<std::string, std::uint32_t>> building_map_shards() {
  std::vector<std::tuple<std::string, std::uint32_t>> shards;
  for (const char* name : {"office.yaml", "office_car.yaml"})
    for (std::uint32_t first = 1; first <= AMRRT_DRIVABLE_OFFICE_SEEDS; first += kShardSeeds)
      shards.emplace_back(std::string(AMRRT_SCENES_DIR) + "/" + name, first);
  return shards;
}

// The disk-robot scenes again with a car in the disk's place: a 1:10-scale car (F1TENTH-like) scaled
// with the disk radius r (r = 0.2 m: 0.5 x 0.28 m, reference point the rear axle 0.085 m ahead of the
// tail, wheelbase 0.33 m, steering limit 0.6 rad: kappa_max 2.08 1/m), so that a disk scene's passages
// stay as narrow for the car as for the disk. The car starts in the scene's start heading.
class PipelineDrivableCarVariant : public testing::TestWithParam<std::string> {};

TEST_P(PipelineDrivableCarVariant, EverySeedGivesADrivableTrajectory) {
  Scene scene = load_scene(GetParam());
  ASSERT_EQ(scene.robot.kind, Footprint::Kind::Disk);
  const double scale = scene.robot.radius / 0.2;
  scene.robot = Footprint::rectangle(0.5 * scale, 0.28 * scale, {0.165 * scale, 0.0});
  scene.name += "_car";
  MotionPlannerConfig config = load_motion_planner_config(GetParam());
  config.vehicle = KinematicBicycleParams{0.33 * scale, 0.6};
  expect_every_seed_drivable(scene, config);
}

// The disk-robot scenes with stage 2 off: the followed path is the planner's polyline with its corners
// rounded (rounded_polyline.hpp), the fallback a 10 Hz cycle gets when the deadline skips stage 2.
class PipelineDrivableWithoutStage2 : public testing::TestWithParam<std::string> {};

TEST_P(PipelineDrivableWithoutStage2, EverySeedGivesADrivableTrajectory) {
  MotionPlannerConfig config = load_motion_planner_config(GetParam());
  config.optimize = false;
  Scene scene = load_scene(GetParam());
  scene.name += "_no_stage2";
  expect_every_seed_drivable(scene, config);
}

std::string scene_stem(const testing::TestParamInfo<std::string>& info) {
  return fs::path(info.param).stem().string();
}

INSTANTIATE_TEST_SUITE_P(Scenes, PipelineDrivable, testing::ValuesIn(scene_files()), scene_stem);
INSTANTIATE_TEST_SUITE_P(Maps, PipelineDrivableBuildingMap, testing::ValuesIn(building_map_shards()),
                         [](const testing::TestParamInfo<std::tuple<std::string, std::uint32_t>>& info) {
                           return fs::path(std::get<0>(info.param)).stem().string() + "_seeds_" +
                                  std::to_string(std::get<1>(info.param));
                         });
INSTANTIATE_TEST_SUITE_P(DiskScenes, PipelineDrivableCarVariant, testing::ValuesIn(disk_scene_files()),
                         scene_stem);
INSTANTIATE_TEST_SUITE_P(DiskScenes, PipelineDrivableWithoutStage2, testing::ValuesIn(disk_scene_files()),
                         scene_stem);

}  // namespace
}  // namespace amrrt
