// Scene files: the documented format, its defaults, maps and scenarios, exact start/goal checks,
// and one test per malformed case (each checks the file, the field path and the line).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"

namespace amrrt {
namespace {

using ::testing::HasSubstr;

const std::string kData = AMRRT_TEST_DATA_DIR;
const std::string kSource = "inline.yaml";

// A valid scene; the numbers on the right are the 1-based lines the tests below refer to.
const std::vector<std::string> kBase = {
    "name: base",                                                                        // 1
    "bounds: {min: [0, 0], max: [10, 10]}",                                              // 2
    "robot: {footprint: {type: disk, radius: 0.5}}",                                     // 3
    "start: {x: 1, y: 1, heading: 0}",                                                   // 4
    "goal: {x: 9, y: 9, tolerance: 0.1}",                                                // 5
    "obstacles:",                                                                        // 6
    "  - {type: circle, center: [5, 5], radius: 1, name: c}",                            // 7
    "  - {type: rectangle, center: [2, 8], length: 2, width: 1, heading: 0.5}",          // 8
    "  - {type: polygon, vertices: [[6, 1], [9, 1], [9, 3], [7.5, 2], [6, 3]]}",         // 9
    "dynamic_obstacles:",                                                                // 10
    "  - name: walker",                                                                  // 11
    "    footprint: {type: disk, radius: 0.3}",                                          // 12
    "    trajectory: {type: constant_velocity, start: {x: 0, y: 5}, velocity: [1, 0]}",  // 13
    "  - name: car",                                                                     // 14
    "    footprint: {type: rectangle, length: 2, width: 1}",                             // 15
    "    trajectory:",                                                                   // 16
    "      type: waypoints",                                                             // 17
    "      points:",                                                                     // 18
    "        - {t: 0, x: 1, y: 9}",                                                      // 19
    "        - {t: 2, x: 5, y: 9, heading: 1}",                                          // 20
};

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

// The base scene with line `line` (1-based) replaced by `text` (which may span several lines).
std::string with_line(int line, const std::string& text) {
  std::vector<std::string> lines = kBase;
  lines.at(static_cast<size_t>(line - 1)) = text;
  return join(lines);
}
// The base scene with lines [first, last] removed.
std::string without_lines(int first, int last) {
  std::vector<std::string> lines = kBase;
  lines.erase(lines.begin() + (first - 1), lines.begin() + last);
  return join(lines);
}

InputError scene_error(const std::string& yaml, const std::string& base_dir = "") {
  try {
    parse_scene(yaml, kSource, base_dir);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError for:\n" << yaml;
  return InputError("", "", 0, "");
}

void expect_error(const InputError& e, const std::string& field, int line, const std::string& message_part,
                  const std::string& file = kSource) {
  EXPECT_EQ(e.file(), file) << e.what();
  EXPECT_EQ(e.field(), field) << e.what();
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_THAT(e.message(), HasSubstr(message_part)) << e.what();
  const std::string where = file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": ";
  EXPECT_THAT(std::string(e.what()), HasSubstr(where));
  if (!field.empty()) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("'" + field + "'"));
  }
}

std::string temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "amrrt_scene_io" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string write_file(const std::string& path, const std::string& contents) {
  std::ofstream(path, std::ios::binary) << contents;
  return path;
}

// ---- valid scenes -------------------------------------------------------------------------------

TEST(SceneIo, BaseSceneReadsEveryField) {
  const Scene s = parse_scene(join(kBase), kSource, "");
  EXPECT_EQ(s.name, "base");
  EXPECT_EQ(s.source, kSource);
  EXPECT_EQ(s.bounds.min, Vec2(0, 0));
  EXPECT_EQ(s.bounds.max, Vec2(10, 10));
  ASSERT_TRUE(s.robot.is_disk());
  EXPECT_DOUBLE_EQ(s.robot.radius, 0.5);
  EXPECT_DOUBLE_EQ(s.start.x, 1.0);
  EXPECT_DOUBLE_EQ(s.goal.y, 9.0);
  EXPECT_DOUBLE_EQ(s.goal.heading, 0.0);  // default
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.1);
  ASSERT_EQ(s.obstacles.size(), 3u);
  const auto& circle = std::get<Circle>(s.obstacles[0].shape);
  EXPECT_EQ(circle.center, Vec2(5, 5));
  EXPECT_DOUBLE_EQ(circle.radius, 1.0);
  EXPECT_EQ(s.obstacles[0].name, "c");
  const auto& box = std::get<OrientedBox>(s.obstacles[1].shape);
  EXPECT_DOUBLE_EQ(box.length, 2.0);
  EXPECT_DOUBLE_EQ(box.width, 1.0);
  EXPECT_DOUBLE_EQ(box.heading, 0.5);
  EXPECT_EQ(s.obstacles[1].name, "");
  EXPECT_EQ(std::get<Polygon>(s.obstacles[2].shape).vertices.size(), 5u);
  ASSERT_EQ(s.dynamic_obstacles.size(), 2u);
  const DynamicObstacle& walker = s.dynamic_obstacles[0];
  EXPECT_EQ(walker.name, "walker");
  EXPECT_EQ(walker.trajectory.kind, Trajectory::Kind::ConstantVelocity);
  EXPECT_DOUBLE_EQ(walker.trajectory.start_time, 0.0);  // default
  EXPECT_EQ(walker.trajectory.velocity, Vec2(1, 0));
  const DynamicObstacle& car = s.dynamic_obstacles[1];
  ASSERT_FALSE(car.footprint.is_disk());
  EXPECT_EQ(car.footprint.center_offset, Vec2(0, 0));  // default
  ASSERT_EQ(car.trajectory.kind, Trajectory::Kind::Waypoints);
  ASSERT_EQ(car.trajectory.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(car.trajectory.waypoints[0].pose.heading, 0.0);  // default
  EXPECT_DOUBLE_EQ(car.trajectory.waypoints[1].t, 2.0);
  EXPECT_DOUBLE_EQ(car.trajectory.waypoints[1].pose.heading, 1.0);
}

TEST(SceneIo, MinimalSceneUsesDefaultsAndTheSourceStemAsName) {
  const Scene s = parse_scene(
      "bounds: {min: [-1, -2], max: [3, 4]}\nrobot: {footprint: {type: rectangle, length: 0.6, width: 0.4, "
      "center_offset: [0.1, 0]}}\nstart: {x: 0, y: 0}\ngoal: {x: 2, y: 3}\n",
      "/some/dir/my_scene.yaml", "");
  EXPECT_EQ(s.name, "my_scene");
  EXPECT_DOUBLE_EQ(s.start.heading, 0.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.0);
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_TRUE(s.dynamic_obstacles.empty());
  EXPECT_EQ(s.robot.center_offset, Vec2(0.1, 0.0));
}

TEST(SceneIo, BlockStyleIsEquivalentToFlowStyle) {
  const Scene s = parse_scene(
      "bounds:\n  min:\n    - 0\n    - 0\n  max: [4, 4]\nrobot:\n  footprint:\n    type: disk\n    radius: "
      "0.25\n"
      "start:\n  x: 1\n  y: 1\ngoal:\n  x: 3\n  y: 3\n",
      kSource, "");
  EXPECT_EQ(s.bounds.max, Vec2(4, 4));
  EXPECT_DOUBLE_EQ(s.robot.radius, 0.25);
}

// The worked example in docs/scene-format.md must stay a valid scene.
TEST(SceneIo, DocumentedWorkedExampleIsValid) {
  const std::string doc_path = std::string(AMRRT_SCENES_DIR) + "/../docs/scene-format.md";
  std::ifstream in(doc_path);
  ASSERT_TRUE(in) << doc_path;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::string fence = "```yaml\n";
  const size_t begin = doc.find(fence);
  ASSERT_NE(begin, std::string::npos);
  const size_t end = doc.find("```", begin + fence.size());
  ASSERT_NE(end, std::string::npos);
  const Scene s =
      parse_scene(doc.substr(begin + fence.size(), end - begin - fence.size()), "example.yaml", "");
  EXPECT_EQ(s.name, "worked_example");
  EXPECT_FALSE(s.obstacles.empty());
  EXPECT_FALSE(s.dynamic_obstacles.empty());
}

TEST(SceneIo, LoadSceneResolvesARosMapRelativeToTheSceneFile) {
  const Scene s = load_scene(kData + "/scene_ros.yaml");
  EXPECT_EQ(s.name, "scene_ros");
  EXPECT_EQ(s.source, kData + "/scene_ros.yaml");
  // The post, then the three boxes that cover the map's occupied cells, all named "map".
  ASSERT_EQ(s.obstacles.size(), 4u);
  EXPECT_EQ(s.obstacles[0].name, "post");
  for (size_t i = 1; i < 4; ++i) EXPECT_EQ(s.obstacles[i].name, "map");
  const OccupancyGrid grid = load_ros_map(kData + "/ros_map.yaml");
  const auto boxes = merge_occupied_cells(grid);
  ASSERT_EQ(boxes.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto& b = std::get<OrientedBox>(s.obstacles[i + 1].shape);
    EXPECT_EQ(b.center, boxes[i].center);
    EXPECT_EQ(b.length, boxes[i].length);
    EXPECT_EQ(b.width, boxes[i].width);
  }
  EXPECT_DOUBLE_EQ(s.goal.heading, 1.5);
}

TEST(SceneIo, MovingAiScenarioProvidesStartGoalAndTheMapProvidesBounds) {
  const Scene s = load_scene(kData + "/scene_movingai.yaml");
  EXPECT_EQ(s.name, "small_movingai");
  // Extent of a 6 x 4 map at 0.5 m per cell from (1, 2).
  EXPECT_EQ(s.bounds.min, Vec2(1.0, 2.0));
  EXPECT_EQ(s.bounds.max, Vec2(4.0, 4.0));
  // Problem 0: start cell (2, 0) and goal cell (4, 3), rows counted from the top.
  EXPECT_NEAR(s.start.x, 1.0 + 0.5 * 2.5, 1e-12);
  EXPECT_NEAR(s.start.y, 2.0 + 0.5 * 3.5, 1e-12);
  EXPECT_NEAR(s.goal.x, 1.0 + 0.5 * 4.5, 1e-12);
  EXPECT_NEAR(s.goal.y, 2.0 + 0.5 * 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(s.start.heading, 0.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.0);
  EXPECT_EQ(s.obstacles.size(), 4u);
}

// Writes a scene next to copies of the MovingAI fixtures so that relative paths resolve.
class MapScene : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir();
    for (const char* f : {"small.map", "small.map.scen", "ros_map.yaml", "map_p5.pgm"})
      std::filesystem::copy_file(kData + "/" + f, dir_ + "/" + f);
  }
  std::string scene_path() const { return dir_ + "/scene.yaml"; }
  // Loads "robot: ..." followed by the given text (so the given text starts on line 2).
  Scene load(const std::string& rest) const {
    return load_scene(write_file(scene_path(), "robot: {footprint: {type: disk, radius: 0.1}}\n" + rest));
  }
  InputError error(const std::string& rest) const {
    try {
      load(rest);
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "expected an InputError for:\n" << rest;
    return InputError("", "", 0, "");
  }
  std::string dir_;
};

TEST_F(MapScene, ExplicitStartGoalAndBoundsOverrideTheMap) {
  const Scene s = load(
      "bounds: {min: [0, 0], max: [6, 4]}\nstart: {x: 0.5, y: 0.5, heading: 1}\ngoal: {x: 5.5, y: 3.5, "
      "tolerance: 0.2}\n"
      "map: {type: movingai, file: small.map, scenario: {file: small.map.scen, index: 0}}\n");
  EXPECT_EQ(s.bounds.max, Vec2(6, 4));
  EXPECT_DOUBLE_EQ(s.start.heading, 1.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.2);
}

TEST_F(MapScene, ScenarioMapPathIsComparedByFileName) {
  // Problem 1 names "maps/other/small.map": the same file name, accepted.
  const Scene s =
      load("map: {type: movingai, file: small.map, scenario: {file: small.map.scen, index: 1}}\n");
  EXPECT_NEAR(s.start.x, 0.5, 1e-12);  // cell (0, 3): bottom-left
  EXPECT_NEAR(s.start.y, 0.5, 1e-12);
}

TEST_F(MapScene, MovingAiDefaultsToOneMetrePerCellAtTheOrigin) {
  const Scene s =
      load("start: {x: 2.5, y: 0.5}\ngoal: {x: 5.5, y: 3.5}\nmap: {type: movingai, file: small.map}\n");
  EXPECT_EQ(s.bounds.min, Vec2(0, 0));
  EXPECT_EQ(s.bounds.max, Vec2(6, 4));
}

TEST_F(MapScene, MapFileNotFound) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: absent.map}\n"),
               "map.file", 4, "cannot read map file", scene_path());
}
TEST_F(MapScene, MissingMapFile) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai}\n"), "map.file", 4,
               "missing required field 'file'", scene_path());
}
TEST_F(MapScene, UnknownMapType) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: tiled, file: small.map}\n"),
               "map.type", 4, "unknown value 'tiled'", scene_path());
}
TEST_F(MapScene, UnknownMapKey) {
  expect_error(
      error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: small.map, scale: 2}\n"),
      "map.scale", 4, "unknown key 'scale'", scene_path());
}
TEST_F(MapScene, RosMapRejectsResolution) {
  expect_error(
      error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: ros, file: ros_map.yaml, resolution: 1}\n"),
      "map.resolution", 4, "unknown key 'resolution'", scene_path());
}
TEST_F(MapScene, RosMapRejectsScenario) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap:\n  type: ros\n  file: ros_map.yaml\n"
                     "  scenario: {file: small.map.scen, index: 0}\n"),
               "map.scenario", 7, "unknown key 'scenario'", scene_path());
}
TEST_F(MapScene, MovingAiResolutionZero) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap:\n  type: movingai\n  file: small.map\n"
                     "  resolution: 0\n"),
               "map.resolution", 7, "must be > 0", scene_path());
}
TEST_F(MapScene, MovingAiResolutionNegative) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: small.map, "
                     "resolution: -1}\n"),
               "map.resolution", 4, "must be > 0", scene_path());
}
TEST_F(MapScene, MovingAiResolutionNaN) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: small.map, "
                     "resolution: .nan}\n"),
               "map.resolution", 4, "finite", scene_path());
}
TEST_F(MapScene, MovingAiOriginWrongLength) {
  expect_error(
      error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: small.map, origin: [1]}\n"),
      "map.origin", 4, "sequence of 2 numbers", scene_path());
}
TEST_F(MapScene, MovingAiOriginInf) {
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: small.map, "
                     "origin: [.inf, 0]}\n"),
               "map.origin[0]", 4, "finite", scene_path());
}
TEST_F(MapScene, ScenarioMissingIndex) {
  expect_error(error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen}\n"),
               "map.scenario.index", 5, "missing required field 'index'", scene_path());
}
TEST_F(MapScene, ScenarioIndexNegative) {
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: -1}\n"),
      "map.scenario.index", 5, "must be >= 0", scene_path());
}
TEST_F(MapScene, ScenarioIndexNotAnInteger) {
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: 1.5}\n"),
      "map.scenario.index", 5, "expected an integer, got '1.5'", scene_path());
}
TEST_F(MapScene, ScenarioIndexOutOfRange) {
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: 3}\n"),
      "map.scenario.index", 5, "out of range", scene_path());
}
TEST_F(MapScene, ScenarioFileNotFound) {
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: absent.scen, index: 0}\n"),
      "map.scenario.file", 5, "cannot read scenario file", scene_path());
}
TEST_F(MapScene, ScenarioUnknownKey) {
  expect_error(error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: "
                     "0, seed: 1}\n"),
               "map.scenario.seed", 5, "unknown key 'seed'", scene_path());
}
TEST_F(MapScene, ScenarioForAnotherMapName) {
  write_file(dir_ + "/other.map", "type octile\nheight 4\nwidth 6\nmap\n......\n......\n......\n......\n");
  expect_error(
      error("map:\n  type: movingai\n  file: other.map\n  scenario: {file: small.map.scen, index: 0}\n"),
      "map.scenario.index", 5, "is for map 'small.map', not 'other.map'", scene_path());
}
TEST_F(MapScene, ScenarioForAnotherMapSize) {
  write_file(dir_ + "/small.map", "type octile\nheight 2\nwidth 6\nmap\n......\n......\n");
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: 0}\n"),
      "map.scenario.index", 5, "is for a 6 x 4 map, but the map is 6 x 2", scene_path());
}
TEST_F(MapScene, ScenarioStartInABlockedCell) {
  // Problem 2 starts in cell (0, 0), an '@': reported at the scenario's line.
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: 2}\n"),
      "start", 5, "overlaps static obstacle", scene_path());
}
TEST_F(MapScene, MalformedMapFileIsReportedInThatFile) {
  write_file(dir_ + "/small.map", "type octile\nheight 2\nwidth 6\nmap\n......\n.....\n");
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: movingai, file: small.map}\n"),
               "row 1", 6, "has 5 characters", dir_ + "/small.map");
}
TEST_F(MapScene, MalformedScenarioFileIsReportedInThatFile) {
  write_file(dir_ + "/small.map.scen", "version 1\n0\tsmall.map\t6\t4\t9\t0\t4\t3\t4.4\n");
  expect_error(
      error("map:\n  type: movingai\n  file: small.map\n  scenario: {file: small.map.scen, index: 0}\n"),
      "start_x", 2, "must be in [0, 6)", dir_ + "/small.map.scen");
}
TEST_F(MapScene, MalformedRosMapIsReportedInThatFile) {
  write_file(dir_ + "/ros_map.yaml", "image: map_p5.pgm\nresolution: 0\n");
  expect_error(error("start: {x: 1, y: 1}\ngoal: {x: 2, y: 2}\nmap: {type: ros, file: ros_map.yaml}\n"),
               "resolution", 2, "must be > 0", dir_ + "/ros_map.yaml");
}
TEST_F(MapScene, StartInCollisionWithTheMap) {
  // Cell (0, 3) from the top-left of small.map is '@' at world (0.5, 3.5) with the defaults.
  expect_error(
      error("start: {x: 0.5, y: 3.5}\ngoal: {x: 5.5, y: 3.5}\nmap: {type: movingai, file: small.map}\n"),
      "start", 2, "overlaps static obstacle obstacles[2] ('map')", scene_path());
}
TEST_F(MapScene, MissingStartWithoutScenario) {
  expect_error(error("goal: {x: 5.5, y: 3.5}\nmap: {type: movingai, file: small.map}\n"), "start", 1,
               "missing required field 'start'", scene_path());
}
TEST_F(MapScene, MissingGoalWithoutScenario) {
  expect_error(error("start: {x: 2.5, y: 0.5}\nmap: {type: movingai, file: small.map}\n"), "goal", 1,
               "missing required field 'goal'", scene_path());
}

TEST(SceneFile, FileNotFound) {
  const std::string path = temp_dir() + "/absent.yaml";
  expect_error(
      [&] {
        try {
          load_scene(path);
        } catch (const InputError& e) {
          return e;
        }
        return InputError("", "", 0, "");
      }(),
      "", 0, "cannot read file", path);
}

TEST(SceneFile, PathIsADirectory) {
  const std::string path = temp_dir();
  expect_error(
      [&] {
        try {
          load_scene(path);
        } catch (const InputError& e) {
          return e;
        }
        return InputError("", "", 0, "");
      }(),
      "", 0, "is a directory", path);
}

// ---- exact start/goal placement -----------------------------------------------------------------

Scene placement_scene(const Footprint& robot, const Pose2& start, const Shape& obstacle) {
  Scene s;
  s.bounds = {{0, 0}, {10, 10}};
  s.robot = robot;
  s.start = start;
  s.goal = {8, 8, 0};
  s.obstacles.push_back({obstacle, "o"});
  return s;
}

bool placement_valid(const Footprint& robot, const Pose2& start, const Shape& obstacle) {
  try {
    validate_scene(placement_scene(robot, start, obstacle));
    return true;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "start");
    EXPECT_THAT(e.message(), HasSubstr("overlaps static obstacle obstacles[0] ('o')"));
    return false;
  }
}

constexpr double kEps = 1e-9;

TEST(ScenePlacement, DiskAgainstCircleTouchingCounts) {
  const Circle c{{5, 5}, 1.0};
  EXPECT_FALSE(placement_valid(Footprint::disk(0.5), {6.5, 5, 0}, c));  // centres 1.5 = r1 + r2 apart
  EXPECT_TRUE(placement_valid(Footprint::disk(0.5), {6.5 + kEps, 5, 0}, c));
  EXPECT_FALSE(placement_valid(Footprint::disk(0.5), {5, 5, 0}, c));
}

TEST(ScenePlacement, DiskAgainstRotatedBoxUsesTheTrueCorner) {
  // A unit square turned 45 degrees: its corner reaches sqrt(0.5) along +x from the centre.
  const OrientedBox box{{5, 5}, 1.0, 1.0, M_PI / 4};
  const double reach = std::sqrt(0.5);
  EXPECT_FALSE(placement_valid(Footprint::disk(0.5), {5 + reach + 0.5 - 1e-6, 5, 0}, box));
  EXPECT_TRUE(placement_valid(Footprint::disk(0.5), {5 + reach + 0.5 + 1e-6, 5, 0}, box));
  // Along the diagonal the face is only 0.5 away.
  const double d = 0.5 + 0.5 + 1e-6;
  EXPECT_TRUE(
      placement_valid(Footprint::disk(0.5), {5 + d / std::sqrt(2.0), 5 + d / std::sqrt(2.0), 0}, box));
}

TEST(ScenePlacement, DiskInsideTheNotchOfAConcavePolygonIsFree) {
  // A "U": the notch x in [4, 6], y in [5, 8] is outside the polygon.
  const Polygon u{{{3, 4}, {7, 4}, {7, 8}, {6, 8}, {6, 5}, {4, 5}, {4, 8}, {3, 8}}};
  EXPECT_TRUE(placement_valid(Footprint::disk(0.4), {5, 6.5, 0}, u));
  EXPECT_FALSE(placement_valid(Footprint::disk(1.01), {5, 6.5, 0}, u));   // reaches the inner walls
  EXPECT_FALSE(placement_valid(Footprint::disk(0.1), {3.5, 6.5, 0}, u));  // inside an arm
}

TEST(ScenePlacement, DiskFullyInsideALargePolygonCollides) {
  const Polygon big{{{1, 1}, {8, 1}, {8, 8}, {1, 8}}};
  EXPECT_FALSE(placement_valid(Footprint::disk(0.1), {4, 4, 0}, big));
}

TEST(ScenePlacement, RectangleRobotHeadingAndOffsetMatter) {
  // A 2 x 0.4 robot whose centre is 0.5 ahead of the reference point, near a circle of radius 0.5 at (5, 5).
  const Footprint car = Footprint::rectangle(2.0, 0.4, {0.5, 0.0});
  const Circle c{{5, 5}, 0.5};
  // Heading 0 at (2.9, 5): the front face is at x = 2.9 + 0.5 + 1 = 4.4 < 4.5: free.
  EXPECT_TRUE(placement_valid(car, {2.9, 5, 0}, c));
  // At (3.1, 5) the front is at 4.6: overlaps.
  EXPECT_FALSE(placement_valid(car, {3.1, 5, 0}, c));
  // Turned to face +y at (3.1, 5) the box spans x in [2.9, 3.3]: free.
  EXPECT_TRUE(placement_valid(car, {3.1, 5, M_PI / 2}, c));
}

TEST(ScenePlacement, RectangleRobotAgainstPolygonAndBox) {
  const Footprint car = Footprint::rectangle(1.0, 1.0);
  const OrientedBox wall{{5, 5}, 1.0, 1.0, 0.0};
  EXPECT_FALSE(placement_valid(car, {6.0, 5.0, 0}, wall));  // faces touch
  EXPECT_TRUE(placement_valid(car, {6.0 + kEps, 5.0, 0}, wall));
  // Turned 45 degrees its corner reaches sqrt(0.5) ahead.
  EXPECT_FALSE(placement_valid(car, {5.5 + std::sqrt(0.5) - 1e-6, 5.0, M_PI / 4}, wall));
  EXPECT_TRUE(placement_valid(car, {5.5 + std::sqrt(0.5) + 1e-6, 5.0, M_PI / 4}, wall));
  // A triangle wholly inside the robot (no edge crossing) still collides.
  const Polygon small{{{4.9, 4.9}, {5.1, 4.9}, {5.0, 5.1}}};
  EXPECT_FALSE(placement_valid(car, {5.0, 5.0, 0.3}, small));
}

TEST(ScenePlacement, FootprintMustStayInsideTheBounds) {
  Scene s = placement_scene(Footprint::disk(0.5), {0.5, 5, 0}, Circle{{5, 5}, 0.1});
  EXPECT_NO_THROW(validate_scene(s));  // touching the wall from inside is allowed
  s.start.x = 0.5 - 1e-9;
  try {
    validate_scene(s);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<scene>");
    EXPECT_EQ(e.field(), "start");
    EXPECT_THAT(e.message(), HasSubstr("crosses the bounds"));
  }
  // A 1 x 0.2 rectangle at x = 9.4: its front face is at 9.9 (inside); turned to 90 degrees it is still
  // inside; at x = 9.6 the front face at 10.1 crosses the wall.
  s = placement_scene(Footprint::rectangle(1.0, 0.2), {9.4, 5, 0}, Circle{{5, 5}, 0.1});
  EXPECT_NO_THROW(validate_scene(s));
  s.start.heading = M_PI / 2;
  EXPECT_NO_THROW(validate_scene(s));
  s.start = {9.6, 5, 0};
  EXPECT_THROW(validate_scene(s), InputError);
}

// ---- validate_scene on scenes built in code ------------------------------------------------------

Scene valid_scene() { return parse_scene(join(kBase), kSource, ""); }

void expect_invalid(const Scene& s, const std::string& field, const std::string& message_part) {
  try {
    validate_scene(s);
    ADD_FAILURE() << "expected an InputError for field " << field;
  } catch (const InputError& e) {
    expect_error(e, field, 0, message_part, "<scene>");
  }
}

TEST(ValidateScene, AcceptsAValidScene) { EXPECT_NO_THROW(validate_scene(valid_scene())); }
TEST(ValidateScene, BoundsMinNotBelowMax) {
  Scene s = valid_scene();
  s.bounds.max.y() = s.bounds.min.y();
  expect_invalid(s, "bounds", "min must be < max");
}
TEST(ValidateScene, NaNBounds) {
  Scene s = valid_scene();
  s.bounds.max.x() = std::nan("");
  expect_invalid(s, "bounds.max[0]", "finite");
}
TEST(ValidateScene, ZeroRobotRadius) {
  Scene s = valid_scene();
  s.robot.radius = 0.0;
  expect_invalid(s, "robot.footprint.radius", "must be > 0");
}
TEST(ValidateScene, NegativeRectangleWidth) {
  Scene s = valid_scene();
  s.robot = Footprint::rectangle(1.0, -0.5);
  expect_invalid(s, "robot.footprint.width", "must be > 0");
}
TEST(ValidateScene, InfiniteStart) {
  Scene s = valid_scene();
  s.start.y = std::numeric_limits<double>::infinity();
  expect_invalid(s, "start.y", "finite");
}
TEST(ValidateScene, NegativeTolerance) {
  Scene s = valid_scene();
  s.goal_tolerance = -0.01;
  expect_invalid(s, "goal.tolerance", "must be >= 0");
}
TEST(ValidateScene, ZeroObstacleRadius) {
  Scene s = valid_scene();
  std::get<Circle>(s.obstacles[0].shape).radius = 0.0;
  expect_invalid(s, "obstacles[0].radius", "must be > 0");
}
TEST(ValidateScene, SelfIntersectingPolygon) {
  Scene s = valid_scene();
  s.obstacles[2].shape = Polygon{{{6, 1}, {8, 3}, {8, 1}, {6, 3}}};
  expect_invalid(s, "obstacles[2].vertices", "not simple");
}
TEST(ValidateScene, GoalOutsideTheBounds) {
  Scene s = valid_scene();
  s.goal.x = 11.0;
  expect_invalid(s, "goal", "outside the bounds");
}
TEST(ValidateScene, DynamicWaypointsNotIncreasing) {
  Scene s = valid_scene();
  s.dynamic_obstacles[1].trajectory.waypoints[1].t = 0.0;
  expect_invalid(s, "dynamic_obstacles[1].trajectory.points[1].t", "increase strictly");
}
TEST(ValidateScene, DynamicWaypointsEmpty) {
  Scene s = valid_scene();
  s.dynamic_obstacles[1].trajectory.waypoints.clear();
  expect_invalid(s, "dynamic_obstacles[1].trajectory.points", "at least one waypoint");
}
TEST(ValidateScene, DynamicFootprintZeroLength) {
  Scene s = valid_scene();
  s.dynamic_obstacles[1].footprint.length = 0.0;
  expect_invalid(s, "dynamic_obstacles[1].footprint.length", "must be > 0");
}
TEST(ValidateScene, DynamicVelocityNaN) {
  Scene s = valid_scene();
  s.dynamic_obstacles[0].trajectory.velocity.y() = std::nan("");
  expect_invalid(s, "dynamic_obstacles[0].trajectory.velocity[1]", "finite");
}

// ---- malformed documents: syntax and structure ---------------------------------------------------

TEST(SceneError, InvalidYamlSyntax) {
  expect_error(scene_error(with_line(4, "start: {x: 1, y: 1, heading: 0")), "", 5, "invalid YAML");
}
TEST(SceneError, TabIndentation) {
  expect_error(scene_error(with_line(6, "obstacles:\n\t- 1")), "", 7, "invalid YAML");
}
TEST(SceneError, TwoDocuments) {
  // Reported at the `---` that starts it.
  expect_error(scene_error(join(kBase) + "---\nname: second\n"), "", 21,
               "a second YAML document starts here");
}
TEST(SceneError, EmptyDocument) { expect_error(scene_error(""), "", 1, "the scene is empty"); }
TEST(SceneError, TopLevelSequence) {
  expect_error(scene_error("- a\n- b\n"), "", 1, "expected a mapping, got a sequence");
}
TEST(SceneError, TopLevelScalar) {
  expect_error(scene_error("hello\n"), "", 1, "expected a mapping, got 'hello'");
}
TEST(SceneError, UnknownTopLevelKey) {
  expect_error(scene_error(with_line(1, "nmae: base")), "nmae", 1,
               "unknown key 'nmae' (allowed here: name, bounds");
}
TEST(SceneError, DuplicateTopLevelKey) {
  expect_error(scene_error(join(kBase) + "start: {x: 2, y: 2}\n"), "start", 21,
               "duplicate key 'start' (first given on line 4)");
}
TEST(SceneError, DuplicateNestedKey) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: 1, radius: 2}")),
               "obstacles[0].radius", 7, "duplicate key 'radius'");
}
TEST(SceneError, NonScalarKey) {
  expect_error(scene_error(with_line(1, "? [a, b]\n: 1")), "", 1, "keys must be plain strings");
}

// ---- name ----

TEST(SceneError, NameIsASequence) {
  expect_error(scene_error(with_line(1, "name: [a]")), "name", 1, "expected a string");
}
TEST(SceneError, NameIsEmpty) {
  expect_error(scene_error(with_line(1, "name: ''")), "name", 1, "must not be empty");
}

// ---- bounds ----

TEST(SceneError, MissingBounds) {
  expect_error(scene_error(without_lines(2, 2)), "bounds", 1, "missing required field 'bounds'");
}
TEST(SceneError, BoundsNotAMapping) {
  expect_error(scene_error(with_line(2, "bounds: [0, 0, 10, 10]")), "bounds", 2, "expected a mapping");
}
TEST(SceneError, BoundsUnknownKey) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, 0], max: [10, 10], margin: 1}")), "bounds.margin",
               2, "unknown key 'margin'");
}
TEST(SceneError, BoundsMissingMin) {
  expect_error(scene_error(with_line(2, "bounds: {max: [10, 10]}")), "bounds.min", 2,
               "missing required field 'min'");
}
TEST(SceneError, BoundsMissingMax) {
  expect_error(scene_error(with_line(2, "bounds:\n  min: [0, 0]\n")), "bounds.max", 2,
               "missing required field 'max'");
}
TEST(SceneError, BoundsMinOneNumber) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0], max: [10, 10]}")), "bounds.min", 2,
               "expected a sequence of 2 numbers, got 1 element(s)");
}
TEST(SceneError, BoundsMinThreeNumbers) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, 0, 0], max: [10, 10]}")), "bounds.min", 2,
               "sequence of 2 numbers, got 3");
}
TEST(SceneError, BoundsMinString) {
  expect_error(scene_error(with_line(2, "bounds: {min: [zero, 0], max: [10, 10]}")), "bounds.min[0]", 2,
               "expected a number, got 'zero'");
}
TEST(SceneError, BoundsMaxQuotedNumber) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, 0], max: [10, \"10\"]}")), "bounds.max[1]", 2,
               "quoted string \"10\"");
}
TEST(SceneError, BoundsMaxNull) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, 0], max: [10, ~]}")), "bounds.max[1]", 2,
               "expected a number, got nothing (null)");
}
TEST(SceneError, BoundsMinNaN) {
  expect_error(scene_error(with_line(2, "bounds: {min: [.nan, 0], max: [10, 10]}")), "bounds.min[0]", 2,
               "finite");
}
TEST(SceneError, BoundsMaxInf) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, 0], max: [.inf, 10]}")), "bounds.max[0]", 2,
               "finite");
}
TEST(SceneError, BoundsMinNegativeInf) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, -.Inf], max: [10, 10]}")), "bounds.min[1]", 2,
               "finite");
}
TEST(SceneError, BoundsMinEqualsMaxInX) {
  expect_error(scene_error(with_line(2, "bounds: {min: [10, 0], max: [10, 10]}")), "bounds", 2,
               "min must be < max");
}
TEST(SceneError, BoundsMinAboveMaxInY) {
  expect_error(scene_error(with_line(2, "bounds: {min: [0, 11], max: [10, 10]}")), "bounds", 2,
               "min must be < max");
}

// ---- robot ----

TEST(SceneError, MissingRobot) {
  expect_error(scene_error(without_lines(3, 3)), "robot", 1, "missing required field 'robot'");
}
TEST(SceneError, RobotUnknownKey) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: 0.5}, speed: 1}")),
               "robot.speed", 3, "unknown key 'speed'");
}
TEST(SceneError, RobotMissingFootprint) {
  expect_error(scene_error(with_line(3, "robot: {}")), "robot.footprint", 3,
               "missing required field 'footprint'");
}
TEST(SceneError, FootprintMissingType) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {radius: 0.5}}")), "robot.footprint.type", 3,
               "missing required field 'type'");
}
TEST(SceneError, FootprintUnknownType) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: triangle, radius: 0.5}}")),
               "robot.footprint.type", 3, "unknown value 'triangle' (expected one of: disk, rectangle)");
}
TEST(SceneError, FootprintUnknownKey) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: 0.5, height: 1}}")),
               "robot.footprint.height", 3, "unknown key 'height'");
}
TEST(SceneError, DiskWithRectangleKey) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: 0.5, length: 1}}")),
               "robot.footprint.length", 3, "unknown key 'length' (allowed here: type, radius)");
}
TEST(SceneError, DiskMissingRadius) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk}}")), "robot.footprint.radius", 3,
               "missing required field 'radius'");
}
TEST(SceneError, DiskZeroRadius) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: 0}}")),
               "robot.footprint.radius", 3, "must be > 0");
}
TEST(SceneError, DiskNegativeRadius) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: -0.5}}")),
               "robot.footprint.radius", 3, "must be > 0, got -0.5");
}
TEST(SceneError, DiskNaNRadius) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: .nan}}")),
               "robot.footprint.radius", 3, "finite");
}
TEST(SceneError, DiskInfRadius) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: .inf}}")),
               "robot.footprint.radius", 3, "finite");
}
TEST(SceneError, DiskRadiusString) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: small}}")),
               "robot.footprint.radius", 3, "expected a number, got 'small'");
}
TEST(SceneError, DiskRadiusBoolean) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: disk, radius: true}}")),
               "robot.footprint.radius", 3, "expected a number, got 'true'");
}
TEST(SceneError, RectangleMissingWidth) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: rectangle, length: 1}}")),
               "robot.footprint.width", 3, "missing required field 'width'");
}
TEST(SceneError, RectangleZeroLength) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: rectangle, length: 0, width: 0.5}}")),
               "robot.footprint.length", 3, "must be > 0");
}
TEST(SceneError, RectangleNegativeWidth) {
  expect_error(scene_error(with_line(3, "robot: {footprint: {type: rectangle, length: 1, width: -0.5}}")),
               "robot.footprint.width", 3, "must be > 0");
}
TEST(SceneError, RectangleFootprintWithRadius) {
  expect_error(
      scene_error(with_line(3, "robot: {footprint: {type: rectangle, length: 1, width: 1, radius: 1}}")),
      "robot.footprint.radius", 3, "unknown key 'radius'");
}
TEST(SceneError, RectangleCenterOffsetScalar) {
  expect_error(scene_error(with_line(
                   3, "robot: {footprint: {type: rectangle, length: 1, width: 1, center_offset: 0.1}}")),
               "robot.footprint.center_offset", 3, "expected a sequence");
}
TEST(SceneError, RectangleCenterOffsetNaN) {
  expect_error(
      scene_error(with_line(
          3, "robot: {footprint: {type: rectangle, length: 1, width: 1, center_offset: [0, .nan]}}")),
      "robot.footprint.center_offset[1]", 3, "finite");
}

// ---- start and goal ----

TEST(SceneError, MissingStart) {
  expect_error(scene_error(without_lines(4, 4)), "start", 1, "missing required field 'start'");
}
TEST(SceneError, StartNotAMapping) {
  expect_error(scene_error(with_line(4, "start: [1, 1]")), "start", 4, "expected a mapping");
}
TEST(SceneError, StartMissingX) {
  expect_error(scene_error(with_line(4, "start: {y: 1}")), "start.x", 4, "missing required field 'x'");
}
TEST(SceneError, StartYString) {
  expect_error(scene_error(with_line(4, "start: {x: 1, y: one}")), "start.y", 4,
               "expected a number, got 'one'");
}
TEST(SceneError, StartHeadingNaN) {
  expect_error(scene_error(with_line(4, "start: {x: 1, y: 1, heading: .nan}")), "start.heading", 4, "finite");
}
TEST(SceneError, StartHasNoTolerance) {
  expect_error(scene_error(with_line(4, "start: {x: 1, y: 1, tolerance: 0.1}")), "start.tolerance", 4,
               "unknown key 'tolerance' (allowed here: x, y, heading)");
}
TEST(SceneError, StartOutsideTheBounds) {
  expect_error(scene_error(with_line(4, "start: {x: -1, y: 1}")), "start", 4,
               "start position (-1, 1) is outside the bounds");
}
TEST(SceneError, StartFootprintCrossesTheBounds) {
  expect_error(scene_error(with_line(4, "start: {x: 0.4, y: 1}")), "start", 4,
               "the robot footprint at the start pose crosses the bounds");
}
TEST(SceneError, StartInCollisionWithCircle) {
  expect_error(scene_error(with_line(4, "start: {x: 5, y: 3.6}")), "start", 4,
               "overlaps static obstacle obstacles[0] ('c')");
}
TEST(SceneError, StartInCollisionWithRectangle) {
  expect_error(scene_error(with_line(4, "start:\n  x: 2.0\n  y: 7.0")), "start", 4,
               "overlaps static obstacle obstacles[1]");
}
TEST(SceneError, StartInCollisionWithPolygon) {
  expect_error(scene_error(with_line(4, "start: {x: 8.5, y: 1.5}")), "start", 4,
               "overlaps static obstacle obstacles[2]");
}
TEST(SceneError, StartInThePolygonNotchIsValid) {
  // The notch of the polygon on line 9 is above its reflex vertex (7.5, 2): (7.5, 3.0) with r 0.5 is clear of
  // both slanted edges (distance 1.5 / sqrt(3.25) = 0.83).
  EXPECT_NO_THROW(parse_scene(with_line(4, "start: {x: 7.5, y: 3.0}"), kSource, ""));
}
TEST(SceneError, MissingGoal) {
  expect_error(scene_error(without_lines(5, 5)), "goal", 1, "missing required field 'goal'");
}
TEST(SceneError, GoalMissingY) {
  expect_error(scene_error(with_line(5, "goal: {x: 9}")), "goal.y", 5, "missing required field 'y'");
}
TEST(SceneError, GoalUnknownKey) {
  expect_error(scene_error(with_line(5, "goal: {x: 9, y: 9, radius: 0.1}")), "goal.radius", 5,
               "unknown key 'radius'");
}
TEST(SceneError, GoalToleranceNegative) {
  expect_error(scene_error(with_line(5, "goal: {x: 9, y: 9, tolerance: -0.1}")), "goal.tolerance", 5,
               "must be >= 0");
}
TEST(SceneError, GoalToleranceString) {
  expect_error(scene_error(with_line(5, "goal: {x: 9, y: 9, tolerance: loose}")), "goal.tolerance", 5,
               "expected a number");
}
TEST(SceneError, GoalToleranceInf) {
  expect_error(scene_error(with_line(5, "goal: {x: 9, y: 9, tolerance: .inf}")), "goal.tolerance", 5,
               "finite");
}
TEST(SceneError, GoalOutsideTheBounds) {
  expect_error(scene_error(with_line(5, "goal: {x: 9, y: 10.5}")), "goal", 5,
               "goal position (9, 10.5) is outside the bounds");
}
TEST(SceneError, GoalFootprintCrossesTheBounds) {
  expect_error(scene_error(with_line(5, "goal: {x: 9.6, y: 9}")), "goal", 5, "crosses the bounds");
}
TEST(SceneError, GoalInCollision) {
  expect_error(scene_error(with_line(5, "goal:\n  x: 5.5\n  y: 5.5")), "goal", 5,
               "overlaps static obstacle obstacles[0]");
}

// ---- obstacles ----

TEST(SceneError, ObstaclesNotASequence) {
  expect_error(scene_error(without_lines(7, 9)), "obstacles", 6, "expected a sequence, got nothing (null)");
}
TEST(SceneError, ObstacleNotAMapping) {
  expect_error(scene_error(with_line(7, "  - circle")), "obstacles[0]", 7,
               "expected a mapping, got 'circle'");
}
TEST(SceneError, ObstacleMissingType) {
  expect_error(scene_error(with_line(7, "  - {center: [5, 5], radius: 1}")), "obstacles[0].type", 7,
               "missing required field 'type'");
}
TEST(SceneError, ObstacleUnknownType) {
  expect_error(scene_error(with_line(7, "  - {type: disk, center: [5, 5], radius: 1}")), "obstacles[0].type",
               7, "unknown value 'disk' (expected one of: circle, rectangle, polygon)");
}
TEST(SceneError, ObstacleUnknownKey) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: 1, colour: red}")),
               "obstacles[0].colour", 7, "unknown key 'colour'");
}
TEST(SceneError, ObstacleNameIsAMapping) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: 1, name: {a: 1}}")),
               "obstacles[0].name", 7, "expected a string");
}
TEST(SceneError, CircleMissingCenter) {
  expect_error(scene_error(with_line(7, "  - {type: circle, radius: 1}")), "obstacles[0].center", 7,
               "missing required field 'center'");
}
TEST(SceneError, CircleMissingRadius) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5]}")), "obstacles[0].radius", 7,
               "missing required field 'radius'");
}
TEST(SceneError, CircleZeroRadius) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: 0}")),
               "obstacles[0].radius", 7, "must be > 0");
}
TEST(SceneError, CircleNegativeRadius) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: -1}")),
               "obstacles[0].radius", 7, "must be > 0");
}
TEST(SceneError, CircleNaNRadius) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: .NAN}")),
               "obstacles[0].radius", 7, "finite");
}
TEST(SceneError, CircleRadiusString) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: \"1\"}")),
               "obstacles[0].radius", 7, "quoted string");
}
TEST(SceneError, CircleCenterWrongLength) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5, 5], radius: 1}")),
               "obstacles[0].center", 7, "sequence of 2 numbers");
}
TEST(SceneError, CircleCenterInf) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, -.inf], radius: 1}")),
               "obstacles[0].center[1]", 7, "finite");
}
TEST(SceneError, CircleWithVertices) {
  expect_error(scene_error(with_line(7, "  - {type: circle, center: [5, 5], radius: 1, vertices: []}")),
               "obstacles[0].vertices", 7,
               "unknown key 'vertices' (allowed here: type, name, center, radius)");
}
TEST(SceneError, RectangleMissingLength) {
  expect_error(scene_error(with_line(8, "  - {type: rectangle, center: [2, 8], width: 1}")),
               "obstacles[1].length", 8, "missing required field 'length'");
}
TEST(SceneError, RectangleZeroWidth) {
  expect_error(scene_error(with_line(8, "  - {type: rectangle, center: [2, 8], length: 2, width: 0}")),
               "obstacles[1].width", 8, "must be > 0");
}
TEST(SceneError, RectangleNegativeLength) {
  expect_error(scene_error(with_line(8, "  - {type: rectangle, center: [2, 8], length: -2, width: 1}")),
               "obstacles[1].length", 8, "must be > 0");
}
TEST(SceneError, RectangleHeadingInf) {
  expect_error(
      scene_error(with_line(8, "  - {type: rectangle, center: [2, 8], length: 2, width: 1, heading: .inf}")),
      "obstacles[1].heading", 8, "finite");
}
TEST(SceneError, RectangleHeadingString) {
  expect_error(
      scene_error(with_line(8, "  - {type: rectangle, center: [2, 8], length: 2, width: 1, heading: north}")),
      "obstacles[1].heading", 8, "expected a number, got 'north'");
}
TEST(SceneError, RectangleObstacleWithRadius) {
  expect_error(
      scene_error(with_line(8, "  - {type: rectangle, center: [2, 8], length: 2, width: 1, radius: 1}")),
      "obstacles[1].radius", 8, "unknown key 'radius'");
}
TEST(SceneError, PolygonMissingVertices) {
  expect_error(scene_error(with_line(9, "  - {type: polygon}")), "obstacles[2].vertices", 9,
               "missing required field 'vertices'");
}
TEST(SceneError, PolygonVerticesNotASequence) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: 3}")), "obstacles[2].vertices", 9,
               "expected a sequence");
}
TEST(SceneError, PolygonTwoVertices) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: [[6, 1], [9, 1]]}")),
               "obstacles[2].vertices", 9, "at least 3 vertices, got 2");
}
TEST(SceneError, PolygonNoVertices) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: []}")), "obstacles[2].vertices", 9,
               "at least 3 vertices, got 0");
}
TEST(SceneError, PolygonSelfIntersecting) {
  // A bow tie: edges (6,1)-(8,3) and (8,1)-(6,3) cross.
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: [[6, 1], [8, 3], [8, 1], [6, 3]]}")),
               "obstacles[2].vertices", 9, "not simple");
}
TEST(SceneError, PolygonRepeatedVertex) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: [[6, 1], [8, 1], [8, 1], [8, 3]]}")),
               "obstacles[2].vertices", 9, "not simple");
}
TEST(SceneError, PolygonCollinear) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: [[6, 1], [7, 1], [8, 1]]}")),
               "obstacles[2].vertices", 9, "not simple");
}
TEST(SceneError, PolygonVertexNaN) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: [[6, 1], [8, .nan], [8, 3]]}")),
               "obstacles[2].vertices[1][1]", 9, "finite");
}
TEST(SceneError, PolygonVertexWrongLength) {
  expect_error(scene_error(with_line(9, "  - {type: polygon, vertices: [[6, 1], [8], [8, 3]]}")),
               "obstacles[2].vertices[1]", 9, "sequence of 2 numbers");
}
TEST(SceneError, PolygonVertexOnItsOwnLine) {
  expect_error(scene_error(with_line(
                   9, "  - type: polygon\n    vertices:\n      - [6, 1]\n      - [8, x]\n      - [8, 3]")),
               "obstacles[2].vertices[1][1]", 12, "expected a number, got 'x'");
}

// ---- dynamic obstacles ----

TEST(SceneError, DynamicObstaclesNotASequence) {
  expect_error(scene_error(without_lines(11, 20) + "\n"), "dynamic_obstacles", 10, "expected a sequence");
}
TEST(SceneError, DynamicUnknownKey) {
  expect_error(scene_error(with_line(11, "  - name: walker\n    speed: 1")), "dynamic_obstacles[0].speed", 12,
               "unknown key 'speed' (allowed here: name, footprint, trajectory)");
}
TEST(SceneError, DynamicMissingFootprint) {
  expect_error(scene_error(with_line(12, "    ")), "dynamic_obstacles[0].footprint", 11,
               "missing required field 'footprint'");
}
TEST(SceneError, DynamicFootprintZeroRadius) {
  expect_error(scene_error(with_line(12, "    footprint: {type: disk, radius: 0}")),
               "dynamic_obstacles[0].footprint.radius", 12, "must be > 0");
}
TEST(SceneError, DynamicFootprintNegativeLength) {
  expect_error(scene_error(with_line(15, "    footprint: {type: rectangle, length: -2, width: 1}")),
               "dynamic_obstacles[1].footprint.length", 15, "must be > 0");
}
TEST(SceneError, DynamicFootprintUnknownType) {
  expect_error(scene_error(with_line(15, "    footprint: {type: box, length: 2, width: 1}")),
               "dynamic_obstacles[1].footprint.type", 15, "unknown value 'box'");
}
TEST(SceneError, DynamicMissingTrajectory) {
  expect_error(scene_error(with_line(13, "    ")), "dynamic_obstacles[0].trajectory", 11,
               "missing required field 'trajectory'");
}
TEST(SceneError, TrajectoryMissingType) {
  expect_error(scene_error(with_line(17, "      ")), "dynamic_obstacles[1].trajectory.type", 16,
               "missing required field 'type'");
}
TEST(SceneError, TrajectoryUnknownType) {
  expect_error(scene_error(with_line(17, "      type: spline")), "dynamic_obstacles[1].trajectory.type", 17,
               "unknown value 'spline' (expected one of: constant_velocity, waypoints)");
}
TEST(SceneError, ConstantVelocityMissingStart) {
  expect_error(scene_error(with_line(13, "    trajectory: {type: constant_velocity, velocity: [1, 0]}")),
               "dynamic_obstacles[0].trajectory.start", 13, "missing required field 'start'");
}
TEST(SceneError, ConstantVelocityMissingVelocity) {
  expect_error(scene_error(with_line(13, "    trajectory: {type: constant_velocity, start: {x: 0, y: 5}}")),
               "dynamic_obstacles[0].trajectory.velocity", 13, "missing required field 'velocity'");
}
TEST(SceneError, ConstantVelocityVelocityNaN) {
  expect_error(
      scene_error(with_line(
          13, "    trajectory: {type: constant_velocity, start: {x: 0, y: 5}, velocity: [.nan, 0]}")),
      "dynamic_obstacles[0].trajectory.velocity[0]", 13, "finite");
}
TEST(SceneError, ConstantVelocityStartTimeString) {
  expect_error(scene_error(with_line(
                   13,
                   "    trajectory: {type: constant_velocity, start_time: soon, start: {x: 0, y: 5}, "
                   "velocity: [1, 0]}")),
               "dynamic_obstacles[0].trajectory.start_time", 13, "expected a number, got 'soon'");
}
TEST(SceneError, ConstantVelocityStartMissingY) {
  expect_error(scene_error(with_line(
                   13, "    trajectory: {type: constant_velocity, start: {x: 0}, velocity: [1, 0]}")),
               "dynamic_obstacles[0].trajectory.start.y", 13, "missing required field 'y'");
}
TEST(SceneError, ConstantVelocityWithPoints) {
  expect_error(scene_error(with_line(
                   13,
                   "    trajectory: {type: constant_velocity, start: {x: 0, y: 5}, velocity: [1, 0], "
                   "points: []}")),
               "dynamic_obstacles[0].trajectory.points", 13,
               "unknown key 'points' (allowed here: type, start_time, start, velocity)");
}
TEST(SceneError, WaypointsWithVelocity) {
  expect_error(scene_error(with_line(17, "      type: waypoints\n      velocity: [1, 0]")),
               "dynamic_obstacles[1].trajectory.velocity", 18,
               "unknown key 'velocity' (allowed here: type, points)");
}
TEST(SceneError, WaypointsMissingPoints) {
  expect_error(scene_error(without_lines(18, 20)), "dynamic_obstacles[1].trajectory.points", 16,
               "missing required field 'points'");
}
TEST(SceneError, WaypointsEmpty) {
  expect_error(scene_error(without_lines(19, 20).substr(0, without_lines(19, 20).size() - 1) + " []\n"),
               "dynamic_obstacles[1].trajectory.points", 18, "needs at least one waypoint");
}
TEST(SceneError, WaypointMissingT) {
  expect_error(scene_error(with_line(20, "        - {x: 5, y: 9}")),
               "dynamic_obstacles[1].trajectory.points[1].t", 20, "missing required field 't'");
}
TEST(SceneError, WaypointTNaN) {
  expect_error(scene_error(with_line(20, "        - {t: .nan, x: 5, y: 9}")),
               "dynamic_obstacles[1].trajectory.points[1].t", 20, "finite");
}
TEST(SceneError, WaypointTimesEqual) {
  expect_error(scene_error(with_line(20, "        - {t: 0, x: 5, y: 9}")),
               "dynamic_obstacles[1].trajectory.points[1].t", 20, "waypoint times must increase strictly");
}
TEST(SceneError, WaypointTimesDecreasing) {
  expect_error(scene_error(with_line(20, "        - {t: 2, x: 5, y: 9}\n        - {t: 1.5, x: 6, y: 9}")),
               "dynamic_obstacles[1].trajectory.points[2].t", 21, "1.500000 follows 2.000000");
}
TEST(SceneError, WaypointUnknownKey) {
  expect_error(scene_error(with_line(20, "        - {t: 2, x: 5, y: 9, speed: 3}")),
               "dynamic_obstacles[1].trajectory.points[1].speed", 20,
               "unknown key 'speed' (allowed here: t, x, y, heading)");
}
TEST(SceneError, WaypointHeadingInf) {
  expect_error(scene_error(with_line(20, "        - {t: 2, x: 5, y: 9, heading: -.inf}")),
               "dynamic_obstacles[1].trajectory.points[1].heading", 20, "finite");
}
TEST(SceneError, DynamicNameIsASequence) {
  expect_error(scene_error(with_line(14, "  - name: [car]")), "dynamic_obstacles[1].name", 14,
               "expected a string");
}

}  // namespace
}  // namespace amrrt
