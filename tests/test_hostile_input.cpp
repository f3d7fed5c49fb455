// Hostile input (issue 15): every case below once hung, crashed, allocated without bound or wrote
// outside the output folder. Each must now end quickly with an error naming the field. Cases that
// could hang or allocate run in a child process with a deadline and a memory cap, so a regression
// fails the test instead of stalling the suite.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <thread>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/speed_planning/reference_line.hpp"
#include "amrrt/speed_planning/st_obstacle_space.hpp"
#include "scratch_dir.hpp"

namespace amrrt {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// GCC defines __SANITIZE_ADDRESS__, clang answers __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define AMRRT_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AMRRT_UNDER_ASAN 1
#endif
#endif
#ifndef AMRRT_UNDER_ASAN
#define AMRRT_UNDER_ASAN 0
#endif

const std::string kData = AMRRT_TEST_DATA_DIR;

// Runs `work` in a child process limited to 1 GiB of address space (not under ASan). Returns what it
// returned, or "exception: WHAT" for an exception; std::nullopt when it did not end within `seconds` (it is
// killed then) or died from a signal.
std::optional<std::string> run_with_deadline(const std::function<std::string()>& work,
                                             double seconds = 10.0) {
  int fds[2];
  if (pipe(fds) != 0) return std::nullopt;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
#if !AMRRT_UNDER_ASAN
    // Not under AddressSanitizer, whose shadow memory needs terabytes of address space (the
    // deadline still ends a runaway allocation there).
    const rlimit cap{1ull << 30, 1ull << 30};
    setrlimit(RLIMIT_AS, &cap);
#endif
    std::string result;
    try {
      result = work();
    } catch (const std::exception& e) {
      result = std::string("exception: ") + e.what();
    }
    for (size_t done = 0; done < result.size();) {
      const ssize_t n = write(fds[1], result.data() + done, result.size() - done);
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      close(fds[0]);
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;)
    output.append(buffer, static_cast<size_t>(n));
  close(fds[0]);
  if (!WIFEXITED(status)) return std::nullopt;
  return output;
}

// The InputError of `work` as "FIELD|LINE|MESSAGE", or what else happened.
std::string input_error_of(const std::function<void()>& work) {
  try {
    work();
  } catch (const InputError& e) {
    return e.field() + "|" + std::to_string(e.line()) + "|" + e.message();
  }
  return "no error";
}

fs::path temp_dir() { return test::scratch_dir("amrrt_hostile"); }

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path path = temp_dir() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

// ---- 1. YAML that made yaml-cpp 0.7's LoadAll loop forever ------------------------------------

struct YamlTrigger {
  const char* text;
  int line;             // where the error must point
  const char* message;  // part of the message
};

// Every trigger found (a token that cannot start a node where a document would begin), and
// neighbours that always ended with an error, to pin their messages.
const YamlTrigger kTriggers[] = {
    {",\n", 1, "unexpected ','"},
    {",", 1, "unexpected ','"},
    {" ,", 1, "unexpected ','"},
    {"- a\n,", 2, "unexpected ','"},
    {"[a]\n,", 2, "unexpected ','"},
    {"[a],", 1, "unexpected ','"},
    {"\"x\" ,", 1, "unexpected ','"},
    {"&x ,", 1, "unexpected ','"},
    {"!t ,", 1, "unexpected ','"},
    {"---\n,", 2, "unexpected ','"},
    {"...\n,", 2, "unexpected ','"},
    {"%YAML 1.2\n---\n,", 3, "unexpected ','"},
    {"a\n---\n,", 2, "a second YAML document starts here"},
    {"[,", 1, "invalid YAML"},
    {"{,", 1, "invalid YAML"},
    {"]", 1, "invalid YAML"},
    {"}", 1, "invalid YAML"},
};

class YamlTriggerTest : public ::testing::TestWithParam<YamlTrigger> {};

void expect_clean_yaml_error(const std::function<void()>& parse, const YamlTrigger& trigger) {
  const auto outcome = run_with_deadline([&] { return input_error_of(parse); });
  ASSERT_TRUE(outcome.has_value()) << "hung or crashed on " << ::testing::PrintToString(trigger.text);
  EXPECT_THAT(*outcome, HasSubstr(trigger.message)) << ::testing::PrintToString(trigger.text);
  EXPECT_EQ(outcome->substr(0, outcome->find('|', 1) + 1), "|" + std::to_string(trigger.line) + "|")
      << *outcome;
}

TEST_P(YamlTriggerTest, SceneParserEndsWithError) {
  expect_clean_yaml_error([&] { parse_scene(GetParam().text, "t.yaml", ""); }, GetParam());
}
TEST_P(YamlTriggerTest, SceneFileEndsWithError) {
  const std::string path = write_file("trigger.yaml", GetParam().text);
  expect_clean_yaml_error([&] { load_scene(path); }, GetParam());
}
TEST_P(YamlTriggerTest, RosMapYamlEndsWithError) {
  const std::string path = write_file("trigger_map.yaml", GetParam().text);
  expect_clean_yaml_error([&] { load_ros_map(path); }, GetParam());
}
TEST_P(YamlTriggerTest, PlannerConfigEndsWithError) {
  expect_clean_yaml_error([&] { parse_motion_planner_config(GetParam().text, "t.yaml"); }, GetParam());
}
TEST_P(YamlTriggerTest, VehicleBlockEndsWithError) {
  expect_clean_yaml_error([&] { parse_vehicle(GetParam().text, "t.yaml"); }, GetParam());
}
INSTANTIATE_TEST_SUITE_P(Triggers, YamlTriggerTest, ::testing::ValuesIn(kTriggers));

TEST(YamlFrontEnd, ValidDocumentStillLoads) {
  const Scene s = parse_scene(
      "---\nbounds: {min: [0, 0], max: [4, 4]}\nrobot: {footprint: {type: disk, radius: 0.2}}\n"
      "start: {x: 1, y: 1}\ngoal: {x: 3, y: 3}\n...\n",
      "t.yaml", "");
  EXPECT_DOUBLE_EQ(s.goal.x, 3.0);
}

TEST(InputFiles, EndlessDeviceIsRejected) {
  const std::string text =
      "map: {type: ros, file: /dev/zero}\nrobot: {footprint: {type: disk, radius: 0.2}}\nstart: {x: 1, y: "
      "1}\n"
      "goal: {x: 2, y: 2}\n";
  const auto outcome =
      run_with_deadline([&] { return input_error_of([&] { parse_scene(text, "t.yaml", ""); }); });
  ASSERT_TRUE(outcome.has_value()) << "hung or ran out of memory";
  EXPECT_THAT(*outcome, HasSubstr("map.file|1|cannot read map file '/dev/zero': is a device, not a file"));
}

// ---- 2. magnitudes ---------------------------------------------------------------------------

std::string scene_text(const std::string& obstacles,
                       const std::string& bounds = "{min: [0, 0], max: [10, 10]}",
                       const std::string& extra = "") {
  return "bounds: " + bounds +
         "\n"                                               // 1
         "robot: {footprint: {type: disk, radius: 0.5}}\n"  // 2
         "start: {x: 1, y: 1}\n"                            // 3
         "goal: {x: 9, y: 9}\n"                             // 4
         "obstacles:\n" +                                   // 5
         obstacles +
         extra;
}

TEST(Magnitudes, HugeObstacleCoordinateNamesTheField) {
  // Two obstacles at 1e155 m crashed FCL's broadphase build.
  const std::string text = scene_text(
      "  - {type: circle, center: [5, 5], radius: 1}\n"
      "  - {type: circle, center: [1e155, 1e155], radius: 1}\n");
  EXPECT_EQ(input_error_of([&] { parse_scene(text, "t.yaml", ""); }).substr(0, 27),
            "obstacles[1].center[0]|7|is");
}
TEST(Magnitudes, FarObstacleNamesTheField) {
  const std::string text = scene_text("  - {type: circle, center: [2e8, 5], radius: 1}\n");
  EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }),
              HasSubstr("obstacles[0].center[0]|6|is out of range: 2e+08 m exceeds +-100000 m"));
}
TEST(Magnitudes, HugeBoundsNameTheField) {
  // max [1e20, 1] overflowed an int in the collision grid (std::bad_alloc, no field named).
  const std::string text = scene_text("  []\n", "{min: [0, 0], max: [1e20, 10]}");
  EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }),
              HasSubstr("bounds.max[0]|1|is out of range"));
}
TEST(Magnitudes, HugeRectangleNamesTheField) {
  // A 1e26 m rectangle gave false collisions.
  const std::string text = scene_text("  - {type: rectangle, center: [5, 5], length: 1e26, width: 1}\n");
  EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }),
              HasSubstr("obstacles[0].length|6|is out of range: 1e+26 m is not in [1e-06, 100000] m"));
}
TEST(Magnitudes, TinyRadiusNamesTheField) {
  const std::string text = scene_text("  - {type: circle, center: [5, 5], radius: 1e-300}\n");
  EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }), HasSubstr("obstacles[0].radius|6|"));
}
TEST(Magnitudes, HugeVelocityNamesTheField) {
  const std::string text =
      scene_text("  []\n", "{min: [0, 0], max: [10, 10]}",
                 "dynamic_obstacles:\n"
                 "  - footprint: {type: disk, radius: 0.3}\n"
                 "    trajectory: {type: constant_velocity, start: {x: 0, y: 5}, velocity: [1e300, 0]}\n");
  EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }),
              HasSubstr("dynamic_obstacles[0].trajectory.velocity[0]|9|is out of range: 1e+300 m/s"));
}
TEST(Magnitudes, HugeWaypointTimeNamesTheField) {
  const std::string text =
      scene_text("  []\n", "{min: [0, 0], max: [10, 10]}",
                 "dynamic_obstacles:\n"
                 "  - footprint: {type: disk, radius: 0.3}\n"
                 "    trajectory: {type: waypoints, points: [{t: 0, x: 0, y: 5}, {t: 1e7, x: 1, y: 5}]}\n");
  EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }),
              HasSubstr("dynamic_obstacles[0].trajectory.points[1].t|"));
}
TEST(Magnitudes, RosMapOriginFarAwayNamesTheMapFile) {
  const std::string map =
      write_file("far_map.yaml", "image: " + kData +
                                     "/map_p5.pgm\nresolution: 0.5\norigin: [1e308, 1e308, 0]\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n");
  const std::string text = "map: {type: ros, file: " + map +
                           "}\nrobot: {footprint: {type: disk, radius: 0.2}}\nstart: {x: 1, y: 1}\n"
                           "goal: {x: 2, y: 2}\n";
  const auto outcome =
      run_with_deadline([&] { return input_error_of([&] { parse_scene(text, "t.yaml", ""); }); });
  ASSERT_TRUE(outcome.has_value());
  EXPECT_THAT(*outcome, HasSubstr("map.file|1|"));
  EXPECT_THAT(*outcome, HasSubstr("out of range"));
}
TEST(Magnitudes, SceneBuiltInCodeIsCheckedToo) {
  Scene s = parse_scene(scene_text("  []\n"), "t.yaml", "");
  s.goal.heading = 1e300;
  EXPECT_THAT(input_error_of([&] { validate_scene(s); }), HasSubstr("goal.heading|0|is out of range"));
}

TEST(Magnitudes, CollisionWorldRejectsHugeCoordinatesWithTheField) {
  const Bounds2 bounds{{0, 0}, {10, 10}};
  const std::vector<StaticObstacle> obstacles = {{Circle{{5, 5}, 1}, ""}, {Circle{{1e155, 1e155}, 1}, "far"}};
  const auto outcome = run_with_deadline([&] {
    try {
      CollisionWorld world(bounds, Footprint::disk(0.5), obstacles);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("built");
  });
  ASSERT_TRUE(outcome.has_value()) << "crashed";
  EXPECT_THAT(*outcome, HasSubstr("obstacles[1].center[0]"));
}
TEST(Magnitudes, CollisionWorldRejectsHugeBounds) {
  EXPECT_THROW(CollisionWorld({{0, 0}, {1e20, 1}}, Footprint::disk(0.1), {{Circle{{5, 0.5}, 0.2}, ""}}),
               std::invalid_argument);
}
TEST(Magnitudes, ElongatedBoundsAgreeWithExactDistances) {
  // 2e5 m x 1e-3 m with a 1e-4 m robot: the collision grid used to get 4e9 cells along x.
  const Bounds2 bounds{{-1e5, 0.0}, {1e5, 1e-3}};
  const Circle post{{0.0, 0.0005}, 0.0002};
  const double r = 1e-4;
  const CollisionWorld world(bounds, Footprint::disk(r), {{post, "post"}});
  for (double x = -0.002; x <= 0.002; x += 1e-5) {
    const Pose2 p{x, 0.0005, 0.0};
    const bool clear = (p.position() - post.center).norm() > post.radius + r;  // the oracle
    EXPECT_EQ(world.is_valid(p), clear) << "x = " << x;
  }
  // A motion along the whole strip crosses the post.
  EXPECT_FALSE(world.is_motion_valid({-9e4, 0.0005, 0.0}, {9e4, 0.0005, 0.0}));
}

ReferenceLine straight_road() { return ReferenceLine({{0.0, 0.0}, {20.0, 0.0}}); }

std::string st_space_error(const std::vector<StaticObstacle>& obstacles,
                           const std::vector<DynamicObstacle>& dynamic, const StSpaceConfig& config = {}) {
  const ReferenceLine road = straight_road();
  const auto outcome = run_with_deadline([&] {
    try {
      StObstacleSpace space(road, Footprint::disk(0.5), obstacles, dynamic, config);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("built");
  });
  return outcome.value_or("hung or crashed");
}

DynamicObstacle walker(const Vec2& start, const Vec2& velocity) {
  DynamicObstacle d;
  d.footprint = Footprint::disk(0.3);
  d.trajectory.kind = Trajectory::Kind::ConstantVelocity;
  d.trajectory.start = {start.x(), start.y(), 0.0};
  d.trajectory.velocity = velocity;
  return d;
}

TEST(Magnitudes, StSpaceRejectsFarObstacleWithTheField) {
  // 1.07e8 m from the road overflowed an int in the sweep (rc 139).
  EXPECT_THAT(st_space_error({{Circle{{5.0, 2e8}, 1.0}, ""}}, {}), HasSubstr("obstacles[0].center[1]"));
  EXPECT_THAT(st_space_error({}, {walker({5.0, 2e8}, {0.0, 0.0})}),
              HasSubstr("dynamic_obstacles[0].trajectory.start.y"));
}
TEST(Magnitudes, StSpaceRejectsHugeVelocityWithTheField) {
  EXPECT_THAT(st_space_error({}, {walker({5.0, 3.0}, {1e300, 0.0})}),
              HasSubstr("dynamic_obstacles[0].trajectory.velocity[0]"));
}
TEST(Magnitudes, StSpaceSweepsExtremeButValidMotion) {
  // In range, but 2e11 m/s between two waypoints: the skip counts of the sweep exceed an int.
  DynamicObstacle d;
  d.footprint = Footprint::disk(0.3);
  d.trajectory.kind = Trajectory::Kind::Waypoints;
  d.trajectory.waypoints = {{0.0, {10.0, -1e5, 0.0}}, {1e-6, {10.0, 1e5, 0.0}}};
  const ReferenceLine road = straight_road();
  const StObstacleSpace space(road, Footprint::disk(0.5), {{Circle{{10.0, 9e4}, 1.0}, "far"}}, {d}, {});
  // After the crossing it rests 1e5 m away, the static one 9e4 m away: all free (oracle: distances).
  for (double t = 1.0; t <= 5.0; t += 0.5)
    for (double s = 0.0; s <= 20.0; s += 0.5) EXPECT_TRUE(space.is_free(s, t)) << s << ", " << t;
}

// ---- 3. memory estimates before large allocations ---------------------------------------------

std::string config_error(const std::string& speed_block) {
  const std::string text = "planner:\n  speed: {" + speed_block + "}\n";
  const auto outcome =
      run_with_deadline([&] { return input_error_of([&] { parse_motion_planner_config(text, "t.yaml"); }); });
  return outcome.value_or("hung or crashed");
}

TEST(MemoryCaps, SpeedStepsTooFineNameTheField) {
  EXPECT_THAT(config_error("s_step: 1e-9"), HasSubstr("planner.speed.s_step|2|must be in [0.001"));
  EXPECT_THAT(config_error("sample_step: 1e-9"), HasSubstr("planner.speed.sample_step|2|"));
  EXPECT_THAT(config_error("path_spacing: 1e-9"), HasSubstr("planner.speed.path_spacing|2|"));
  EXPECT_THAT(config_error("time_step: 1e-9"), HasSubstr("planner.speed.time_step|2|"));
  EXPECT_THAT(config_error("horizon: 1e9"), HasSubstr("planner.speed.horizon|2|"));
  EXPECT_THAT(config_error("iterations: 1000000"), HasSubstr("planner.speed.iterations|2|"));
  EXPECT_THAT(config_error("iterations: 20000"),
              HasSubstr("planner.speed.iterations|2|must be an integer in [0, 10000]"));
  EXPECT_THAT(config_error("horizon: 1000, sample_step: 0.001"), HasSubstr("planner.speed.sample_step|2|"));
  EXPECT_THAT(config_error("stall_iterations: -1"), HasSubstr("planner.speed.stall_iterations|2|"));
  EXPECT_THAT(config_error("stall_tolerance: 1"),
              HasSubstr("planner.speed.stall_tolerance|2|must be in [0, 1)"));
}
TEST(MemoryCaps, ConfigBuiltInCodeIsCheckedToo) {
  MotionPlannerConfig c;
  c.speed.sample_step = 1e-9;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = MotionPlannerConfig{};
  c.speed.time_step = 1e-7;
  try {
    c.validate();
    ADD_FAILURE() << "accepted time_step 1e-7";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("speed.time_step"));
  }
  c = MotionPlannerConfig{};
  c.speed.st_rrt.stall_tolerance = std::nan("");
  try {
    c.validate();
    ADD_FAILURE() << "accepted stall_tolerance NaN";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("speed.stall_tolerance"));
  }
}
TEST(MemoryCaps, StSpaceEstimatesBeforeAllocating) {
  StSpaceConfig config;
  config.s_step = 1e-7;  // 2e8 samples over the 20 m road: gigabytes
  EXPECT_THAT(st_space_error({}, {}, config), HasSubstr("raise s_step"));
  config = StSpaceConfig{};
  config.time_step = 1e-6;
  EXPECT_THAT(st_space_error({}, {}, config), HasSubstr("raise time_step"));
  config = StSpaceConfig{};
  config.horizon = 2000.0;  // 4e4 slices x 401 samples: over the cell cap
  EXPECT_THAT(st_space_error({}, {}, config), HasSubstr("in all"));
}

// ---- 4. output names -------------------------------------------------------------------------

TEST(OutputNames, LoaderRejectsNamesThatLeaveTheFolder) {
  for (const char* name : {"../escaped_by_name", "/tmp/abs", "a/b", "..", ".hidden", "a\\\\b", "x y"}) {
    const std::string text = std::string("name: \"") + name + "\"\n" + scene_text("  []\n");
    EXPECT_THAT(input_error_of([&] { parse_scene(text, "t.yaml", ""); }), HasSubstr("name|1|")) << name;
  }
  EXPECT_EQ(parse_scene("name: my-scene_1.v2\n" + scene_text("  []\n"), "t.yaml", "").name, "my-scene_1.v2");
}
TEST(OutputNames, SafeStemStaysInTheFolder) {
  const fs::path dir = "/out/dir";
  const std::vector<std::string> names = {"../escaped",
                                          "/etc/passwd",
                                          "a/b",
                                          "..",
                                          ".",
                                          "",
                                          "C:\\\\x",
                                          "a/../../b",
                                          std::string(500, 'n'),
                                          std::string("nul\0byte", 8)};
  for (const std::string& name : names) {
    const std::string stem = safe_file_stem(name);
    EXPECT_TRUE(is_safe_file_stem(stem)) << name;
    const fs::path file = (dir / (stem + ".json")).lexically_normal();  // the oracle: the path itself
    EXPECT_EQ(file.parent_path(), dir) << name;
    EXPECT_EQ(file.filename().string(), stem + ".json") << name;
  }
  EXPECT_EQ(safe_file_stem("normal"), "normal");
}

// Inputs the fuzz targets (fuzz/) found crashing, each replayed as the target does: parse, and build
// the world of what parses. Under UBSan (the CI's sanitizer run) undefined behaviour kills the child.
TEST(FuzzRegressions, EachFoundCrashEndsCleanly) {
  int replayed = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(kData + "/fuzz_regressions")) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto outcome = run_with_deadline([&text] {
      try {
        const Scene scene = parse_scene(text, "fuzz.yaml", kData);
        const CollisionWorld world(scene);
        return std::string(world.is_valid(scene.start) ? "built" : "start invalid");
      } catch (const InputError& e) {
        return std::string("input error: ") + e.what();
      }
    });
    ASSERT_TRUE(outcome.has_value()) << entry.path() << " crashed or hung";
    EXPECT_EQ(outcome->rfind("exception", 0), std::string::npos) << entry.path() << ": " << *outcome;
    ++replayed;
  }
  EXPECT_GE(replayed, 1);
}

}  // namespace
}  // namespace amrrt
