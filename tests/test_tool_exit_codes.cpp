// The tools' one exit-status convention (0 solved, 1 no solution or unsafe, 2 bad arguments or
// input), their --help stating it, and output names that never leave --out-dir. Runs the built
// binaries (paths from tests/CMakeLists.txt) under `timeout`, so a hang fails instead of stalling.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::vector<std::string> kTools = {AMRRT_PLAN_BIN, AMRRT_SCENE_BIN, AMRRT_SPEED_BIN, AMRRT_MOTION_BIN,
                                         AMRRT_DRIVE_BIN};
const std::string kScenes = AMRRT_SCENES_DIR;

fs::path temp_dir() { return amrrt::test::scratch_dir("amrrt_exit_codes"); }

std::string write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

struct ToolRun {
  int status = -1;  // exit status; 124 when `timeout` stopped it
  std::string out;  // stdout
};

ToolRun run(const std::string& tool, const std::string& arguments, int seconds = 60) {
  const fs::path out = temp_dir() / "stdout.txt";
  const std::string command = "timeout " + std::to_string(seconds) + " " + quoted(tool) + " " + arguments +
                              " >" + quoted(out.string()) + " 2>/dev/null";
  const int raw = std::system(command.c_str());
  ToolRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(out);
  std::ostringstream text;
  text << in.rdbuf();
  r.out = text.str();
  return r;
}

const std::string kOpenScene =
    "bounds: {min: [0, 0], max: [10, 4]}\n"
    "robot: {footprint: {type: disk, radius: 0.3}}\n"
    "start: {x: 1, y: 2}\n"
    "goal: {x: 9, y: 2, tolerance: 0.2}\n";

TEST(ToolExitCodes, HelpStatesTheConvention) {
  for (const std::string& tool : kTools) {
    const ToolRun r = run(tool, "--help");
    EXPECT_EQ(r.status, 0) << tool;
    EXPECT_THAT(r.out, HasSubstr("exit status: 0 solved")) << tool;
    EXPECT_THAT(r.out, HasSubstr("1 no solution or unsafe")) << tool;
    EXPECT_THAT(r.out, HasSubstr("2 bad arguments or")) << tool;
  }
}

TEST(ToolExitCodes, BadArgumentsAndBadInputGiveTwo) {
  const std::string trigger = write_file(temp_dir() / "comma.yaml", ",\n");  // once hung every tool
  const std::string far =
      write_file(temp_dir() / "far.yaml", kOpenScene +
                                              "obstacles:\n"
                                              "  - {type: circle, center: [5, 1], radius: 0.5}\n"
                                              "  - {type: circle, center: [1e155, 1e155], "
                                              "radius: 1}\n");
  for (const std::string& tool : kTools) {
    EXPECT_EQ(run(tool, "--no-such-option").status, 2) << tool;
    EXPECT_EQ(run(tool, quoted((temp_dir() / "missing.yaml").string())).status, 2) << tool;
    EXPECT_EQ(run(tool, quoted(trigger), 20).status, 2) << tool;
    EXPECT_EQ(run(tool, quoted(far), 20).status, 2) << tool;
  }
}

TEST(ToolExitCodes, PlanSolvedAndUnsolvable) {
  const std::string open = write_file(temp_dir() / "open.yaml", kOpenScene);
  EXPECT_EQ(run(AMRRT_PLAN_BIN, quoted(open) + " --iterations 3000").status, 0);
  const std::string walled = write_file(temp_dir() / "walled.yaml",
                                        kOpenScene +
                                            "obstacles:\n  - {type: rectangle, center: [5, 2], length: 0.5, "
                                            "width: 4}\n");
  EXPECT_EQ(run(AMRRT_PLAN_BIN, quoted(walled) + " --iterations 300").status, 1);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ToolExitCodes, PlanBoundsTheReferencePathByTime) {
  const fs::path json = temp_dir() / "reference.json";
  const std::string open = write_file(temp_dir() / "open.yaml", kOpenScene);
  // Without --time: its own 10 s; found on the open scene.
  ASSERT_EQ(run(AMRRT_PLAN_BIN, quoted(open) + " --iterations 3000 --json " + quoted(json.string())).status,
            0);
  EXPECT_THAT(read_text(json), HasSubstr("\"reference_status\": \"found\""));
  EXPECT_THAT(read_text(json), HasSubstr("\"reference_time_limit_s\": 10.0"));
  // --reference-time never exceeds --time.
  ASSERT_EQ(
      run(AMRRT_PLAN_BIN, quoted(open) + " --time 0.5 --reference-time 20 --json " + quoted(json.string()))
          .status,
      0);
  EXPECT_THAT(read_text(json), HasSubstr("\"reference_time_limit_s\": 0.5"));
  EXPECT_THAT(
      run(AMRRT_PLAN_BIN, quoted(open) + " --no-reference --iterations 300 --json " + quoted(json.string()))
          .out,
      HasSubstr("reference skipped"));
  EXPECT_THAT(read_text(json), HasSubstr("\"reference_status\": \"skipped\""));
  // The office map's reference path (a grid search over 60 x 54 m) takes far longer than 1 ms: cut at
  // --time, the run goes on and says so.
  const ToolRun cut =
      run(AMRRT_PLAN_BIN, quoted(kScenes + "/office.yaml") + " --time 0.001 --json " + quoted(json.string()));
  EXPECT_EQ(cut.status, 1);
  EXPECT_THAT(cut.out, HasSubstr("reference path cut at its limit of 0.001 s, from --time"));
  EXPECT_THAT(read_text(json), HasSubstr("\"reference_status\": \"cut\""));
  EXPECT_THAT(read_text(json), HasSubstr("\"reference_time_limit_s\": 0.001"));
}

std::string with_tolerance(const std::string& tolerance) {
  return write_file(temp_dir() / ("tolerance_" + tolerance + ".yaml"),
                    "bounds: {min: [0, 0], max: [10, 4]}\nrobot: {footprint: {type: disk, radius: 0.3}}\n"
                    "start: {x: 1, y: 2}\ngoal: {x: 9, y: 2, tolerance: " +
                        tolerance + "}\n");
}

TEST(ToolExitCodes, PlanWithGoalRegionOverTheStartPrintsNoNan) {
  // 1e6 m is past the documented range (it printed "-nan x reference optimum").
  EXPECT_EQ(run(AMRRT_PLAN_BIN, quoted(with_tolerance("1e6"))).status, 2);
  for (const std::string tolerance : {"8", "20000"}) {  // the goal region reaches the start
    const ToolRun r = run(AMRRT_PLAN_BIN, quoted(with_tolerance(tolerance)) + " --iterations 300");
    EXPECT_THAT(r.out, ::testing::Not(HasSubstr("nan"))) << r.out;
    EXPECT_THAT(r.out, HasSubstr("the start lies in the goal region")) << r.out;
    EXPECT_EQ(r.status, 0) << r.out;
  }
  // Start and goal equal, tolerance 0 (OMPL's strict goal test never accepts it).
  const std::string same = write_file(temp_dir() / "same.yaml",
                                      "bounds: {min: [0, 0], max: [10, 4]}\nrobot: {footprint: {type: disk, "
                                      "radius: 0.3}}\nstart: {x: 1, y: 2}\ngoal: {x: 1, y: 2}\n");
  EXPECT_EQ(run(AMRRT_PLAN_BIN, quoted(same)).status, 0);
}

TEST(ToolExitCodes, SpeedWithBothProfilesUnsafeGivesOne) {
  // A car parked on the robot at rest: no profile keeps the danger distance.
  const std::string parked =
      write_file(temp_dir() / "parked.yaml",
                 "bounds: {min: [0, -5], max: [30, 5]}\nrobot: {footprint: {type: disk, radius: 0.5}}\n"
                 "start: {x: 1, y: 0}\ngoal: {x: 29, y: 0}\n"
                 "dynamic_obstacles:\n  - footprint: {type: disk, radius: 0.5}\n"
                 "    trajectory: {type: constant_velocity, start: {x: 1.5, y: 0}, velocity: [0, 0]}\n");
  const ToolRun r = run(AMRRT_SPEED_BIN, quoted(parked) + " --initial-speed 0");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("NoSafeProfile"));
  EXPECT_EQ(run(AMRRT_SPEED_BIN, quoted(kScenes + "/speed_free.yaml")).status, 0);
}

TEST(ToolExitCodes, OutputNamesStayInTheOutputFolder) {
  const fs::path root = temp_dir() / "names";
  const fs::path out = root / "out";
  // A name that would leave the folder is rejected at load, naming the field.
  const std::string escaping = write_file(root / "escaping.yaml", "name: ../escaped_by_name\n" + kOpenScene);
  EXPECT_EQ(run(AMRRT_MOTION_BIN, quoted(escaping) + " --out-dir " + quoted(out.string())).status, 2);
  EXPECT_EQ(run(AMRRT_SCENE_BIN, quoted(escaping) + " --out-dir " + quoted(out.string())).status, 2);
  EXPECT_FALSE(fs::exists(root / "escaped_by_name.json"));
  EXPECT_FALSE(fs::exists(root / "escaped_by_name.svg"));
  // A file stem that is no safe name (the default name) is made one.
  const std::string odd = write_file(root / "odd name;x.yaml", kOpenScene);
  EXPECT_EQ(run(AMRRT_SCENE_BIN, quoted(odd) + " --out-dir " + quoted(out.string())).status, 0);
  EXPECT_TRUE(fs::exists(out / "odd_name_x.svg"));
  EXPECT_TRUE(fs::exists(out / "odd_name_x.json"));
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    EXPECT_TRUE(entry.path().parent_path() == out || entry.path().parent_path() == root) << entry.path();
  }
}

}  // namespace
