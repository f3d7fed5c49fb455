#pragma once
/// @file
/// The planners amrrt_plan and amrrt_bench compare, by name, and one planning run of any of
/// them under identical conditions:
///  - the same SpaceInformation: make_space_information(scene, world), i.e. the exact
///    CollisionWorld validity and motion checks;
///  - the same goal: an ompl::base::GoalState at the scene goal with threshold
///    scene.goal_tolerance (for an SE(2) robot the threshold applies to OMPL's SE(2) distance);
///  - the same objective: path length (AM-RRT* installs one itself and samples with its own
///    potential-biased informed sampler);
///  - the same termination: ompl::base::IterationTerminationCondition(n) or a time limit (wall
///    or process CPU clock), evaluated through a counter so that every run reports its ptc
///    evaluations;
///  - OMPL's documented defaults for every parameter (BIT* and ABIT* with setUseKNearest(false)
///    so that they keep their names; the r-disc neighbourhood is their published form).
///
/// Determinism: run_planner calls ompl::RNG::setSeed(seed) before it creates any OMPL object.
/// OMPL seeds every RNG created afterwards from that seed sequence, so equal requests give
/// bit-identical results. (After the first call in a process OMPL still reseeds, printing an
/// error that RNGs which already exist are not affected; a run creates all of its RNGs after
/// the call, so run_planner silences that message.)
///
/// OMPL headers stay in the .cpp.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/stop_condition.hpp"
#include "bench_support.hpp"

namespace amrrt::apps {

/// Registry names, in the order tables list them: RRT, RRTstar, InformedRRTstar, AMRRTstar,
/// SORRTstar, RRTsharp, BITstar, ABITstar, AITstar, two ablations of the neighbourhood rule:
/// AMRRTstarKNN (AM-RRT* with OMPL's k-nearest) and InformedRRTstarRadius (Informed RRT* with
/// its radius rule), and three baselines for the attraction: AMRRTstarNoAttraction (AM-RRT*,
/// attraction_probability 0), InformedRRTstarPotential (OMPL's Informed RRT* sampling through
/// PotentialInformedSampler with default PotentialParams) and PRRTstar (prrt_star.hpp).
const std::vector<std::string>& planner_names();

/// A planner name with parameters: "BASE:NAME=VALUE:NAME=VALUE..." (for example
/// "AMRRTstar:attraction_probability=0.3:voronoi_mode=2"); a plain registry name has none.
struct PlannerVariant {
  std::string base;
  std::vector<std::pair<std::string, std::string>> params;
};
/// @throws ArgumentError for an item without '=' or with an empty name.
PlannerVariant parse_planner_variant(const std::string& name);

/// Accepts registry names and variants of them.
/// @throws ArgumentError "unknown planner 'X'; valid planners: ..." for a name not registered.
void require_known_planner(const std::string& name);

/// This process's CPU time as a StopCondition time point (a clock for budgets on the process CPU clock).
StopCondition::Clock::time_point process_cpu_now();

/// One planning run.
struct RunRequest {
  std::string planner = "AMRRTstar";  ///< a registry name
  std::uint32_t seed = 1;             ///< >= 1
  unsigned iterations = 0;            ///< > 0: stop after this many iterations (see RunResult::iterations)
  double time_limit_s = 0.0;          ///< > 0: stop after this much time, seconds
  /// Measure time_limit_s and the improvement times on the process CPU clock instead of the
  /// wall clock: on a loaded machine that is the time the planner actually ran.
  bool cpu_clock = false;
  bool collect_tree = false;  ///< fill RunResult::tree with the graph's edges
  /// Planner parameters (OMPL ParamSet names such as "range" or "attraction_probability") set
  /// after the planner's defaults, before setup().
  std::vector<std::pair<std::string, std::string>> params;
  /// If set, called with true as the run's clock starts (the objective's graph, then solve()) and
  /// with false as it stops: amrrt_bench --gbench pauses Google Benchmark's timers outside, so that its
  /// CPU column is the planner's, not the harness's (space, planner set-up, PlannerData export).
  std::function<void(bool running)> on_run_clock;
};

/// What a run of `request` on the scene named `scene` reports before it has run: the scene, planner,
/// seed, limits and clock set, not solved, path length, cost and reference length NaN. run_planner
/// fills in the rest; a run whose process failed reports it with its status and error.
RunResult unsolved_result(const std::string& scene, const RunRequest& request);

/// Plans `request.planner` (a name or variant; the variant's parameters are set before
/// request.params) on the scene (setup() is timed apart from solve(); the attraction graph of
/// InformedRRTstarPotential's objective, built before setup(), is counted in solve()'s time and clock
/// like AM-RRT*'s, which is built inside solve(), and in RunResult::solve_setup_s). Exactly one of
/// iterations and time_limit_s must be positive. An iteration limit is an
/// IterationTerminationCondition(n), i.e. the planner stops at its (n+1)-th evaluation of the
/// termination condition, which RRT-family planners do once per iteration.
/// Never throws for planner failures: an exception inside setup() or solve() gives status
/// "error" with the message in RunResult::error and solved = exact = false.
/// RunResult::reference_length is left NaN for the caller to fill.
/// @throws ArgumentError for an unknown planner, seed 0, not exactly one limit, or a parameter
///         the planner does not declare or rejects (the message lists its parameters).
RunResult run_planner(const Scene& scene, const std::shared_ptr<const CollisionWorld>& world,
                      const RunRequest& request);

}  // namespace amrrt::apps
