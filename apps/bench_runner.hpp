#pragma once
/// @file
/// amrrt_bench's runs: the scenes of a sweep with their reference optima, the jobs (one seeded
/// planner run each), and the pool that runs each job in its own forked child process, so that
/// every run starts from the same process state (as `amrrt_plan --seed N` does) and a planner
/// that crashes or hangs costs one unsolved run, never the sweep. POSIX only (fork, waitpid).
///
/// Units: metres and seconds.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/scene.hpp"
#include "amrrt/scene/stop_condition.hpp"
#include "bench_support.hpp"

namespace amrrt::apps {

/// A scene of the sweep and what the reports measure against.
struct SceneEntry {
  std::string file;  ///< the YAML file it was loaded from
  Scene scene;
  std::shared_ptr<const CollisionWorld> world;
  double optimum = std::numeric_limits<double>::quiet_NaN();            ///< goal-region optimum, metres
  std::vector<Vec2> reference_path;                                     ///< to the goal point
  double reference_to_goal = std::numeric_limits<double>::quiet_NaN();  ///< its length, metres
  bool reference_cut = false;  ///< its time limit ended the reference path first (no optimum)
};

/// The reference shortest path's time limit in amrrt_bench (`--reference-time`), seconds.
inline constexpr double kDefaultReferenceTime = 10.0;

/// Loads a scene given by name (resolved to `scenes_dir`/NAME.yaml, else `scenes_dir`/attraction/NAME.yaml)
/// or by path (containing a '/' or ending in ".yaml"), with its reference shortest path and optimum when the
/// robot is a disk (NaN and empty otherwise, or when no path exists). The reference path gets at most
/// `reference_time_s` seconds (> 0) on `reference_stop`'s clock, and stops at its deadline or cancel flag
/// too: when cut, the entry has reference_cut and no optimum.
/// @throws InputError for an unreadable or invalid scene file.
SceneEntry load_scene_entry(const std::string& name_or_path, const std::string& scenes_dir,
                            double reference_time_s = kDefaultReferenceTime,
                            const StopCondition& reference_stop = {});

/// One run: a planner on a scene (an index into the sweep's scenes) with a seed.
struct Job {
  std::size_t scene = 0;
  std::string planner;
  std::uint32_t seed = 1;
  bool anytime = false;  ///< limited by the time budget instead of iterations
  bool tree = false;     ///< collect the tree (Fig. 2 reruns)
};

/// The settings every run of a pool shares.
struct RunSettings {
  unsigned iterations = 10000;  ///< iteration limit of non-anytime jobs
  double budget_s = 1.0;        ///< time budget of anytime jobs, seconds
  bool cpu_clock = true;  ///< the budget and all improvement times are on the process CPU clock (else wall)
  unsigned jobs = 1;      ///< child processes at a time, >= 1
  double run_timeout_s = 600.0;  ///< wall seconds after which a child is killed
};

/// Runs the jobs, at most settings.jobs at a time, each in a forked child process, and calls
/// on_done(job index, result) in completion order. A child that is killed after the timeout or
/// by a signal gives status "crashed", one that fails otherwise status "error", with the reason
/// in RunResult::error; reference_length is the scene's optimum.
void execute(const std::vector<Job>& jobs, const std::vector<SceneEntry>& scenes, const RunSettings& settings,
             const std::function<void(std::size_t, const RunResult&)>& on_done);

}  // namespace amrrt::apps
