// Tests of amrrt_bench's runner (scene entries, the child-process pool) and report writers.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "../apps/bench_report.hpp"
#include "../apps/bench_runner.hpp"
#include "amrrt/scene/input_error.hpp"

namespace amrrt::apps {
namespace {

namespace fs = std::filesystem;

const SceneEntry& bug() {
  static const SceneEntry entry = load_scene_entry("bug", AMRRT_SCENES_DIR);
  return entry;
}

TEST(LoadSceneEntry, NameAndPathGiveTheSameSceneAndItsReferenceOptimum) {
  const SceneEntry by_path = load_scene_entry(std::string(AMRRT_SCENES_DIR) + "/bug.yaml", "/nonexistent");
  EXPECT_EQ(bug().file, std::string(AMRRT_SCENES_DIR) + "/bug.yaml");
  EXPECT_EQ(by_path.scene.name, bug().scene.name);
  ASSERT_GE(bug().reference_path.size(), 2u);
  // The reference path's own polyline length, summed here, is the stated length to the goal.
  double length = 0.0;
  for (std::size_t i = 1; i < bug().reference_path.size(); ++i)
    length += (bug().reference_path[i] - bug().reference_path[i - 1]).norm();
  EXPECT_NEAR(length, bug().reference_to_goal, 1e-9);
  EXPECT_NEAR(bug().optimum, bug().reference_to_goal - bug().scene.goal_tolerance, 1e-12);
  EXPECT_DOUBLE_EQ(by_path.optimum, bug().optimum);
  // No path is shorter than the straight line.
  EXPECT_GE(bug().reference_to_goal, (bug().scene.goal.position() - bug().scene.start.position()).norm());
}

TEST(LoadSceneEntry, TheReferencePathStopsAtItsLimitOnTheGivenClockAndLeavesNoOptimum) {
  // A fake clock, 1 us per reading: the limit is a count of readings, not the machine's speed.
  std::int64_t readings = 0;
  StopCondition fake;
  fake.clock = [&readings] {
    return StopCondition::Clock::time_point{} + std::chrono::microseconds(++readings);
  };
  const SceneEntry cut = load_scene_entry("bug", AMRRT_SCENES_DIR, 5e-6, fake);
  EXPECT_TRUE(cut.reference_cut);
  EXPECT_TRUE(std::isnan(cut.optimum));
  EXPECT_TRUE(cut.reference_path.empty());
  EXPECT_LT(readings, 100);  // stopped near its limit, not after the whole search
  // A set cancel flag stops it too; the default limit (10 s) leaves the bug scene's path uncut.
  std::atomic<bool> cancel{true};
  StopCondition cancelled;
  cancelled.cancel = &cancel;
  EXPECT_TRUE(load_scene_entry("bug", AMRRT_SCENES_DIR, kDefaultReferenceTime, cancelled).reference_cut);
  EXPECT_FALSE(bug().reference_cut);
  EXPECT_FALSE(std::isnan(bug().optimum));
}

TEST(LoadSceneEntry, MissingSceneIsAnInputError) {
  EXPECT_THROW(load_scene_entry("no_such_scene", AMRRT_SCENES_DIR), InputError);
}

std::map<std::size_t, RunResult> run_all(const std::vector<Job>& jobs, const RunSettings& settings) {
  std::map<std::size_t, RunResult> results;
  execute(jobs, {bug()}, settings, [&](std::size_t index, const RunResult& r) {
    EXPECT_TRUE(results.emplace(index, r).second) << "job " << index << " reported twice";
  });
  return results;
}

TEST(Execute, EveryJobOnceDeterministicForAnyPoolSize) {
  RunSettings settings;
  settings.iterations = 300;
  const std::vector<Job> jobs = {{0, "RRTstar", 1}, {0, "RRTstar", 2}, {0, "RRTstar", 1}};
  settings.jobs = 2;
  const auto pooled = run_all(jobs, settings);
  settings.jobs = 1;
  const auto serial = run_all(jobs, settings);
  ASSERT_EQ(pooled.size(), jobs.size());
  ASSERT_EQ(serial.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const RunResult& r = pooled.at(i);
    EXPECT_EQ(r.planner, jobs[i].planner);
    EXPECT_EQ(r.seed, jobs[i].seed);
    EXPECT_EQ(r.scene, "bug");
    EXPECT_EQ(r.iteration_limit, 300u);
    EXPECT_EQ(r.ptc_evaluations, 301u);  // the limit, plus the evaluation that stops
    EXPECT_DOUBLE_EQ(r.reference_length, bug().optimum);
    EXPECT_EQ(r.nodes, serial.at(i).nodes);
    EXPECT_EQ(r.exact, serial.at(i).exact);
    ASSERT_EQ(r.path.size(), serial.at(i).path.size());
    for (std::size_t k = 0; k < r.path.size(); ++k)
      EXPECT_EQ(r.path[k].position(), serial.at(i).path[k].position());
  }
  // The same seed in another child gives the same run.
  EXPECT_EQ(pooled.at(0).nodes, pooled.at(2).nodes);
  EXPECT_EQ(pooled.at(0).path.size(), pooled.at(2).path.size());
}

TEST(Execute, RunPastTheTimeoutIsKilledAndCountedCrashed) {
  RunSettings settings;
  settings.iterations = 2'000'000'000u;  // RRT* does not stop at its first solution
  settings.run_timeout_s = 0.2;
  const auto results = run_all({{0, "RRTstar", 1}}, settings);
  ASSERT_EQ(results.size(), 1u);
  const RunResult& r = results.at(0);
  EXPECT_EQ(r.status, "crashed");
  EXPECT_NE(r.error.find("run timeout"), std::string::npos) << r.error;
  EXPECT_FALSE(r.solved);
  EXPECT_TRUE(std::isnan(r.path_length));
  EXPECT_EQ(r.iteration_limit, settings.iterations);
  EXPECT_DOUBLE_EQ(r.reference_length, bug().optimum);
}

TEST(Execute, ChildThatThrowsGivesAnErrorRun) {
  RunSettings settings;
  settings.budget_s = 0.5;
  const auto results = run_all({{0, "NoSuchPlanner", 3, true}}, settings);
  ASSERT_EQ(results.size(), 1u);
  const RunResult& r = results.at(0);
  EXPECT_EQ(r.status, "error");
  EXPECT_EQ(r.error, "run process exited with status 3");
  EXPECT_EQ(r.seed, 3u);
  EXPECT_EQ(r.iteration_limit, 0u);
  EXPECT_DOUBLE_EQ(r.time_limit_s, 0.5);
  EXPECT_TRUE(r.cpu_clock);
}

// Three iteration-limited runs with hand-picked values: nodes 10, 20, 40 have median 20 and
// quartiles 15 and 30 (linear interpolation between order statistics).
std::vector<RunResult> three_runs() {
  std::vector<RunResult> runs;
  const std::size_t nodes[] = {10, 20, 40};
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    RunResult r;
    r.scene = "bug";
    r.planner = "RRT";
    r.seed = seed;
    r.iteration_limit = 2000;
    r.solved = r.exact = true;
    r.status = "Exact solution";
    r.nodes = nodes[seed - 1];
    r.path_length = r.path_cost = bug().optimum * (1.0 + 0.1 * seed);
    r.reference_length = bug().optimum;
    r.time_s = r.cpu_time_s = 0.01 * seed;
    runs.push_back(r);
  }
  return runs;
}

TEST(ReportMarkdown, Table1CellsAreMedianAndQuartiles) {
  ReportSettings settings;
  settings.command = "amrrt_bench --test";
  const std::string md = report_markdown(three_runs(), {bug()}, settings, machine_info(), 0.0, "NOTE");
  EXPECT_NE(md.find("| RRT | 3/3 | 20 [15, 30] |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1.2000 [1.1500, 1.2500] |"), std::string::npos) << md;  // length / optimum
  EXPECT_NE(md.find("`amrrt_bench --test`"), std::string::npos);
  EXPECT_EQ(md.find("## Anytime"), std::string::npos);  // no anytime runs, no anytime table
  EXPECT_EQ(md.substr(md.size() - 5), "NOTE\n");
}

TEST(OmplLogs, OneLogPerSceneAndModeWithEveryRun) {
  ReportSettings settings;
  settings.out_dir = (fs::temp_directory_path() / ("test_bench_runner-" + std::to_string(getpid()))).string();
  const auto files = write_ompl_logs(three_runs(), {bug()}, settings, 1.5, machine_info());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0], fs::path(settings.out_dir) / "ompl" / "bug-2000-iterations.log");
  std::ifstream in(files[0]);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  fs::remove_all(settings.out_dir);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[1], "Experiment bug-2000-iterations");
  // Each run line holds the 12 declared properties, each followed by "; ".
  std::size_t run_lines = 0;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i] == "3 runs" && i >= 1 && lines[i - 1] == "status VARCHAR(64)")
      for (std::size_t k = 1; k <= 3; ++k) {
        std::size_t fields = 0;
        for (std::size_t at = lines[i + k].find("; "); at != std::string::npos;
             at = lines[i + k].find("; ", at + 2))
          ++fields;
        EXPECT_EQ(fields, 12u) << lines[i + k];
        ++run_lines;
      }
  EXPECT_EQ(run_lines, 3u);
  EXPECT_NE(std::find(lines.begin(), lines.end(), "1 planners"), lines.end());
}

}  // namespace
}  // namespace amrrt::apps
