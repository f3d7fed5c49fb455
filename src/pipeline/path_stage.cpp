// Stage 1 of MotionPlanner: AM-RRT* in R^2 through OMPL, seeded reproducibly.
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "attraction_cache.hpp"
#include "motion_planner_impl.hpp"

namespace amrrt {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// OMPL seeds every ompl::RNG it constructs from one process-wide seed sequence; re-seeding that
// sequence and constructing all of a run's generators while holding this lock gives each run
// the same generator seeds whatever other instances do on other threads.
std::mutex& ompl_seed_mutex() {
  static std::mutex mutex;
  return mutex;
}

// ompl::RNG::setSeed re-seeds the sequence on every call but logs an error after the first
// (generators that already exist keep their seeds, which is what we want); silence it.
void reseed_ompl(std::uint32_t seed) {
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(level);
}

// Gaps of a car's guide blocked (and the guide planned again) at most, per plan.
constexpr int kGapRetries = 3;
// Iterations a guide retry may run without a path into the goal region, as a multiple of the first
// guide's: without the cap it would search until the stage's deadline where the blocked gap was the
// only way (seconds per cycle for the Replanner's search around a slow obstacle).
constexpr std::uint64_t kGapRetryIterations = 2;

// Share of stage 1's time the AM-RRT* setup (its attraction graph) may take: the sampling keeps the
// rest even when the setup falls back (attraction_graph()).
constexpr double kSetupShare = 0.5;

StopCondition setup_budget(const StopCondition& stop) {
  if (!stop.deadline) return stop;
  const StopCondition::Clock::time_point now = stop.now();
  const auto left = std::max(*stop.deadline - now, StopCondition::Clock::duration{0});
  return stop.until(now + std::chrono::duration_cast<StopCondition::Clock::duration>(left * kSetupShare));
}

}  // namespace

std::vector<Vec2> MotionPlanner::Impl::plan_polyline(
    const std::shared_ptr<const CollisionWorld>& world, const Pose2& start, const Pose2& goal,
    double goal_tolerance, const std::vector<Vec2>& warm_start, const StopCondition& stop, MotionPlan& plan,
    const std::shared_ptr<const CollisionWorld>& attraction_world, std::uint64_t give_up_after) const {
  Scene problem;  // make_space_information reads the space's kind and bounds from a scene
  problem.bounds = world->bounds();
  problem.robot = world->robot();
  problem.start = start;
  problem.goal = goal;
  problem.goal_tolerance = goal_tolerance;

  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<AMRRTstar> planner;
  VoronoiInput built = VoronoiInput::None;
  {
    std::lock_guard<std::mutex> lock(ompl_seed_mutex());
    reseed_ompl(config.path.seed);
    si = make_space_information(problem, world);
    // OMPL's goal test is strict (distance < threshold): a tolerance of 0 means "on the goal",
    // which the goal-biased samples reach exactly.
    pdef = make_problem_definition(si, start, goal, std::max(goal_tolerance, kExactGoalThreshold));
    if (!attraction) attraction = std::make_shared<detail::AttractionCache>();
    // AM-RRT* reports the input of the graph it uses, which before any graph is built is its initial
    // default; the plan reports what the setup actually built (None when the stop cut it first).
    AttractionSource source =
        attraction->source_for(attraction_world ? attraction_world : world, setup_budget(stop));
    planner = std::make_shared<AMRRTstar>(
        si, [source = std::move(source), &built](double margin, const std::function<bool()>& stop_setup) {
          std::optional<VoronoiGraph> graph = source(margin, stop_setup);
          if (graph) built = graph->input;
          return graph;
        });
    if (config.path.range > 0.0) planner->setRange(config.path.range);
    planner->setGoalBias(config.path.goal_bias);
    planner->setRewireFactor(config.path.rewire_factor);
    planner->setPotentialParams(config.path.potential);
    planner->setProblemDefinition(pdef);
    planner->setup();  // creates the last of the run's generators (the sampler's)
  }
  if (!warm_start.empty()) {
    og::PathGeometric previous(si);
    ob::ScopedState<> state(si->getStateSpace());
    for (const Vec2& p : warm_start) {
      from_pose(*si->getStateSpace(), Pose2{p.x(), p.y(), 0.0}, state.get());
      previous.append(state.get());
    }
    planner->setWarmStartPath(previous);
  }
  // The iteration budget once a path into the goal region exists; until then the time limit.
  const AMRRTstar* tree = planner.get();
  const std::uint64_t budget = config.path.iterations;
  const ob::PlannerTerminationCondition ptc([tree, budget, give_up_after, &stop] {
    const bool solved = std::isfinite(tree->best_cost());
    return stop.should_stop() || (tree->iterations() >= budget && solved) ||
           (give_up_after > 0 && !solved && tree->iterations() >= give_up_after);
  });
  const ob::PlannerStatus status = planner->solve(ptc);

  plan.planner_iterations = planner->iterations();
  plan.attraction_seconds = planner->setup_time();
  plan.attraction_input = built;
  plan.warm_start_states = planner->warmStartStates();
  const ob::StateSpace& space = *si->getStateSpace();
  plan.tree_nodes = planner->tree_size();
  plan.tree_edges = planner->tree_segments();  // a guide planned again replaces the one before
  std::vector<Vec2> polyline;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return polyline;
  const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  for (const ob::State* state : path->getStates()) {
    const Vec2 p = to_pose(space, state).position();
    if (polyline.empty() || (p - polyline.back()).norm() > 1e-9) polyline.push_back(p);
  }
  return polyline;
}

GuidedDubinsResult MotionPlanner::Impl::guide_around_gaps(
    const std::shared_ptr<const CollisionWorld>& world,
    const std::shared_ptr<const CollisionWorld>& proxy_world, const MotionRequest& request,
    const StopCondition& stop, const std::function<GuidedDubinsResult(const std::vector<Vec2>&)>& along,
    GuidedDubinsResult guided, MotionPlan& plan) const {
  std::vector<StaticObstacle> obstacles = world->obstacles();
  const std::uint64_t give_up_after =
      kGapRetryIterations * std::max<std::uint64_t>(plan.planner_iterations, config.path.iterations);
  for (int retry = 0; retry < kGapRetries && !guided.found && guided.bottleneck && !stop.should_stop();
       ++retry) {
    // The free disk about the bottleneck touches the obstacles on both sides of a gap through it: the
    // proxy cannot pass there any more, while the room elsewhere stays as it was.
    const Vec2 gap = *guided.bottleneck;
    const double room = world->point_clearance(gap);
    if (!(room > 0.0)) break;
    obstacles.push_back(StaticObstacle{Circle{gap, room}, "a gap the car cannot pass"});
    auto blocked = std::make_shared<const CollisionWorld>(proxy_world->with_obstacles(obstacles));
    if (!blocked->is_valid(request.start) || !blocked->is_valid(request.goal)) break;
    // The proxy world's attraction graph (cached) still guides the samples: the disk only removes room.
    // Planned into a copy: a retry that finds no guide leaves the plan describing the guide it keeps
    // (its tree, iterations and attraction), not the failed search's.
    MotionPlan searched = plan;
    std::vector<Vec2> guide =
        plan_polyline(blocked, request.start, request.goal, request.goal_tolerance, request.warm_start_path,
                      stop, searched, proxy_world, give_up_after);
    plan.blocked_gaps.push_back(gap);
    if (guide.empty()) break;
    searched.blocked_gaps = plan.blocked_gaps;
    plan = std::move(searched);
    plan.raw_path = plan.guide_path = std::move(guide);
    guided = along(plan.guide_path);
  }
  return guided;
}

}  // namespace amrrt
