#include "bench_runner.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "amrrt/path_planning/reference_shortest_path.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "planner_registry.hpp"

namespace amrrt::apps {

namespace {

namespace fs = std::filesystem;

std::string scene_file(const std::string& name_or_path, const std::string& scenes_dir) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  if (is_path) return name_or_path;
  const fs::path direct = fs::path(scenes_dir) / (name_or_path + ".yaml");
  const fs::path study = fs::path(scenes_dir) / "attraction" / (name_or_path + ".yaml");  // scenes/README.md
  return (!fs::exists(direct) && fs::exists(study) ? study : direct).string();
}

RunRequest job_request(const Job& job, const RunSettings& o) {
  RunRequest request;
  request.planner = job.planner;
  request.seed = job.seed;
  request.iterations = job.anytime ? 0 : o.iterations;
  request.time_limit_s = job.anytime ? o.budget_s : 0.0;
  request.cpu_clock = o.cpu_clock;  // improvement times of table runs too
  request.collect_tree = job.tree;
  return request;
}

RunResult failed_result(const Job& job, const SceneEntry& entry, const RunSettings& o,
                        const std::string& status, const std::string& error) {
  RunResult r = unsolved_result(entry.scene.name, job_request(job, o));
  r.status = status;
  r.error = error;
  r.reference_length = entry.optimum;
  return r;
}

struct RunningChild {
  std::size_t job = 0;
  pid_t pid = 0;
  std::string result_file;
  std::chrono::steady_clock::time_point started;
  bool killed = false;
};

}  // namespace

SceneEntry load_scene_entry(const std::string& name_or_path, const std::string& scenes_dir,
                            double reference_time_s, const StopCondition& reference_stop) {
  SceneEntry e;
  e.file = scene_file(name_or_path, scenes_dir);
  e.scene = load_scene(e.file);
  e.world = std::make_shared<const CollisionWorld>(e.scene);
  if (e.scene.robot.is_disk()) {
    ReferenceOptions options;
    options.time_limit_s = reference_time_s;
    options.stop = reference_stop;
    const auto reference = reference_shortest_path(e.scene, *e.world, options);
    e.reference_cut = reference.timed_out;
    if (reference.found) {
      e.reference_path = reference.waypoints;
      e.reference_to_goal = reference.length;
      e.optimum = goal_region_optimum(reference.length, e.scene.goal_tolerance);
    }
  }
  return e;
}

void execute(const std::vector<Job>& jobs, const std::vector<SceneEntry>& scenes, const RunSettings& o,
             const std::function<void(std::size_t, const RunResult&)>& on_done) {
  const fs::path tmp_dir = fs::temp_directory_path();
  std::vector<RunningChild> running;
  std::size_t next = 0;
  std::cout.flush();
  std::fflush(nullptr);  // nothing buffered may be written twice by a child
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && running.size() < o.jobs) {
      const Job& job = jobs[next];
      const SceneEntry& entry = scenes[job.scene];
      RunningChild child;
      child.job = next;
      child.result_file =
          (tmp_dir / ("amrrt_bench-" + std::to_string(getpid()) + "-" + std::to_string(next) + ".json"))
              .string();
      child.started = std::chrono::steady_clock::now();
      child.pid = fork();
      if (child.pid < 0) {
        on_done(next, failed_result(job, entry, o, "error", "fork failed"));
        ++next;
        continue;
      }
      if (child.pid == 0) {
        int code = 0;
        try {
          auto result = run_planner(entry.scene, entry.world, job_request(job, o));
          result.reference_length = entry.optimum;
          std::ofstream out(child.result_file);
          out << run_result_json(result, job.tree, -1);
          code = out ? 0 : 4;
        } catch (const std::exception& e) {
          std::fprintf(stderr, "amrrt_bench: run failed: %s\n", e.what());
          code = 3;
        }
        std::fflush(nullptr);
        _exit(code);
      }
      running.push_back(child);
      ++next;
    }
    int status = 0;
    const pid_t done = waitpid(-1, &status, WNOHANG);
    if (done <= 0) {
      const auto now = std::chrono::steady_clock::now();
      for (auto& child : running)
        if (!child.killed && std::chrono::duration<double>(now - child.started).count() > o.run_timeout_s) {
          kill(child.pid, SIGKILL);
          child.killed = true;
        }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    const auto it =
        std::find_if(running.begin(), running.end(), [&](const RunningChild& c) { return c.pid == done; });
    if (it == running.end()) continue;
    const Job& job = jobs[it->job];
    const SceneEntry& entry = scenes[job.scene];
    RunResult result;
    if (it->killed) {
      result = failed_result(job, entry, o, "crashed",
                             "killed after the run timeout of " + std::to_string(o.run_timeout_s) + " s");
    } else if (WIFSIGNALED(status)) {
      result = failed_result(job, entry, o, "crashed",
                             std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                                 strsignal(WTERMSIG(status)) + ")");
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      result = failed_result(job, entry, o, "error",
                             "run process exited with status " + std::to_string(WEXITSTATUS(status)));
    } else {
      std::ifstream in(it->result_file);
      std::stringstream text;
      text << in.rdbuf();
      try {
        result = parse_run_result_json(text.str(), it->result_file);
      } catch (const ArgumentError& e) {
        result = failed_result(job, entry, o, "error", e.what());
      }
    }
    std::error_code ignored;
    fs::remove(it->result_file, ignored);
    const std::size_t index = it->job;
    running.erase(it);
    on_done(index, result);
  }
}

}  // namespace amrrt::apps
